// Server reflection v1 and v1alpha: the same messages on the wire, the server's own services
// listed, files served with their imports, and a bound on the open streams.
#include "rpc/reflection.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

#include <set>
#include <string>

#include "gmock/gmock.h"
#include "grpc/reflection/v1/reflection.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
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
namespace v1alpha = ::grpc::reflection::v1alpha;
using ::testing::Contains;

// v1's messages are v1alpha's, field for field: a client of either reads the other's bytes.
TEST(ReflectionTest, MessagesMatchV1AlphaFieldForField) {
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

TEST(ReflectionTest, ListsTheServersServicesAndServesFilesWithTheirImports) {
  std::unique_ptr<store::PriorStore> prior_store = store::NewMemoryStore();
  store::StoreServiceImpl store_service(prior_store.get());
  HealthService health;
  grpc::ServerBuilder builder;
  AddReflection(builder);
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

// Open reflection streams are bounded over both versions: each holds a server thread, and no
// credentials are asked. Past the bound a stream is refused, and one opens again once one ends.
TEST(ReflectionTest, OpenStreamsAreBoundedOverBothVersions) {
  grpc::ServerBuilder builder;
  AddReflection(builder);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_NE(server, nullptr);
  const std::shared_ptr<grpc::Channel> channel = server->InProcessChannel(grpc::ChannelArguments());
  auto v1_stub = v1::ServerReflection::NewStub(channel);
  auto alpha_stub = v1alpha::ServerReflection::NewStub(channel);

  // A v1 stream that answers a listing (so the server holds it open), or is refused.
  struct V1Stream {
    grpc::ClientContext context;
    std::unique_ptr<
        grpc::ClientReaderWriter<v1::ServerReflectionRequest, v1::ServerReflectionResponse>>
        stream;
  };
  auto open_v1 = [&](V1Stream& s) {
    s.stream = v1_stub->ServerReflectionInfo(&s.context);
    v1::ServerReflectionRequest list;
    list.set_list_services("");
    v1::ServerReflectionResponse response;
    return s.stream->Write(list) && s.stream->Read(&response);
  };
  std::vector<std::unique_ptr<V1Stream>> held;
  for (int i = 0; i + 1 < kMaxReflectionStreams; ++i) {
    held.push_back(std::make_unique<V1Stream>());
    ASSERT_TRUE(open_v1(*held.back())) << "stream " << i;
  }
  // The last slot goes to v1alpha, which lists the same services.
  grpc::ClientContext alpha_context;
  auto alpha = alpha_stub->ServerReflectionInfo(&alpha_context);
  v1alpha::ServerReflectionRequest alpha_list;
  alpha_list.set_list_services("");
  v1alpha::ServerReflectionResponse alpha_response;
  ASSERT_TRUE(alpha->Write(alpha_list));
  ASSERT_TRUE(alpha->Read(&alpha_response));
  std::set<std::string> services;
  for (const auto& s : alpha_response.list_services_response().service()) {
    services.insert(s.name());
  }
  EXPECT_THAT(services, Contains("grpc.reflection.v1.ServerReflection"));
  EXPECT_THAT(services, Contains("grpc.reflection.v1alpha.ServerReflection"));

  V1Stream refused;
  EXPECT_FALSE(open_v1(refused));
  EXPECT_EQ(refused.stream->Finish().error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);

  ASSERT_TRUE(alpha->WritesDone());
  EXPECT_TRUE(alpha->Finish().ok());
  V1Stream again;
  EXPECT_TRUE(open_v1(again));
  held.push_back(std::make_unique<V1Stream>());
  EXPECT_FALSE(open_v1(*held.back()));  // full again

  for (auto& s : held) s->context.TryCancel();
  again.context.TryCancel();
  server->Shutdown();
}

}  // namespace
}  // namespace hl::rpc
