// Server reflection v1 beside v1alpha: the same messages on the wire, the server's own services
// listed, and files served with their imports.
#include "rpc/reflection_v1.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

#include <set>
#include <string>

#include "gmock/gmock.h"
#include "grpc/reflection/v1/reflection.grpc.pb.h"
#include "gtest/gtest.h"
#include "hyperlayout/v1/cluster.pb.h"
#include "rpc/health_service.h"
#include "rpc/transport.h"
#include "store/prior_store.h"
#include "store/store_service.h"

namespace hl::rpc {
namespace {

namespace pb = ::google::protobuf;
namespace v1 = ::grpc::reflection::v1;
using ::testing::Contains;

// v1's messages are v1alpha's, field for field: a client of either reads the other's bytes.
TEST(ReflectionV1Test, MessagesMatchV1AlphaFieldForField) {
  const pb::DescriptorPool* pool = pb::DescriptorPool::generated_pool();
  for (const char* name :
       {"ServerReflectionRequest", "ExtensionRequest", "ServerReflectionResponse",
        "FileDescriptorResponse", "ExtensionNumberResponse", "ListServiceResponse",
        "ServiceResponse", "ErrorResponse"}) {
    SCOPED_TRACE(name);
    const pb::Descriptor* ours =
        pool->FindMessageTypeByName(std::string("grpc.reflection.v1.") + name);
    const pb::Descriptor* alpha =
        pool->FindMessageTypeByName(std::string("grpc.reflection.v1alpha.") + name);
    ASSERT_NE(ours, nullptr);
    ASSERT_NE(alpha, nullptr);
    ASSERT_EQ(ours->field_count(), alpha->field_count());
    for (int i = 0; i < alpha->field_count(); ++i) {
      const pb::FieldDescriptor* a = alpha->field(i);
      const pb::FieldDescriptor* o = ours->FindFieldByNumber(a->number());
      ASSERT_NE(o, nullptr) << a->name();
      EXPECT_EQ(o->name(), a->name());
      EXPECT_EQ(o->type(), a->type()) << a->name();
      EXPECT_EQ(o->label(), a->label()) << a->name();
    }
  }
}

TEST(ReflectionV1Test, ListsTheServersServicesAndServesFilesWithTheirImports) {
  EnableReflection();
  std::unique_ptr<store::PriorStore> prior_store = store::NewMemoryStore();
  store::StoreServiceImpl store_service(prior_store.get());
  HealthService health;
  grpc::ServerBuilder builder;
  AddReflectionV1(builder);
  ServeHealth(builder, &health);
  builder.RegisterService(&store_service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_NE(server, nullptr);
  auto stub = v1::ServerReflection::NewStub(server->InProcessChannel(grpc::ChannelArguments()));
  grpc::ClientContext context;
  auto stream = stub->ServerReflectionInfo(&context);

  v1::ServerReflectionRequest list;
  list.set_list_services("");
  ASSERT_TRUE(stream->Write(list));
  v1::ServerReflectionResponse response;
  ASSERT_TRUE(stream->Read(&response));
  std::set<std::string> services;
  for (const auto& s : response.list_services_response().service()) services.insert(s.name());
  EXPECT_THAT(services, Contains("hyperlayout.v1.PriorStoreService"));
  EXPECT_THAT(services, Contains("grpc.health.v1.Health"));
  EXPECT_THAT(services, Contains("grpc.reflection.v1.ServerReflection"));
  EXPECT_THAT(services, Contains("grpc.reflection.v1alpha.ServerReflection"));

  // The file of a method's service, then its imports; a second ask sends only the file itself.
  // (Naming a message of cluster.proto links its descriptors into this test, as into the binary.)
  ASSERT_NE(hyperlayout::v1::SubmitJobRequest::descriptor(), nullptr);
  v1::ServerReflectionRequest symbol;
  symbol.set_file_containing_symbol("hyperlayout.v1.LayoutService.SubmitJob");
  for (int round = 0; round < 2; ++round) {
    ASSERT_TRUE(stream->Write(symbol));
    ASSERT_TRUE(stream->Read(&response));
    ASSERT_TRUE(response.has_file_descriptor_response()) << response.DebugString();
    std::vector<std::string> files;
    for (const std::string& bytes : response.file_descriptor_response().file_descriptor_proto()) {
      pb::FileDescriptorProto file;
      ASSERT_TRUE(file.ParseFromString(bytes));
      files.push_back(file.name());
    }
    ASSERT_FALSE(files.empty());
    EXPECT_EQ(files[0], "hyperlayout/v1/cluster.proto");
    if (round == 0) {
      EXPECT_THAT(files, Contains("hyperlayout/v1/scene.proto"));  // its import
    } else {
      EXPECT_EQ(files.size(), 1u);
    }
  }

  v1::ServerReflectionRequest missing;
  missing.set_file_containing_symbol("no.such.Service");
  ASSERT_TRUE(stream->Write(missing));
  ASSERT_TRUE(stream->Read(&response));
  EXPECT_EQ(response.error_response().error_code(), static_cast<int>(grpc::StatusCode::NOT_FOUND));
  EXPECT_EQ(response.original_request().file_containing_symbol(), "no.such.Service");

  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
  server->Shutdown();
}

}  // namespace
}  // namespace hl::rpc
