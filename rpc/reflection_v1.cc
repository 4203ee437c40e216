#include "rpc/reflection_v1.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <grpcpp/impl/server_builder_option.h>
#include <grpcpp/impl/server_builder_plugin.h>
#include <grpcpp/impl/server_initializer.h>

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "grpc/reflection/v1/reflection.grpc.pb.h"

namespace hl::rpc {
namespace {

namespace pb = ::google::protobuf;
namespace v1 = ::grpc::reflection::v1;

class ReflectionV1Service final : public v1::ServerReflection::Service {
 public:
  // Set once, when the server is built, before any call.
  void set_services(const std::vector<std::string>* services) { services_ = services; }

  grpc::Status ServerReflectionInfo(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<v1::ServerReflectionResponse, v1::ServerReflectionRequest>* stream)
      override {
    std::set<std::string> sent;  // files this stream has sent
    v1::ServerReflectionRequest request;
    while (stream->Read(&request)) {
      v1::ServerReflectionResponse response;
      response.set_valid_host(request.host());
      *response.mutable_original_request() = request;
      Answer(request, sent, response);
      if (!stream->Write(response)) break;
    }
    return grpc::Status::OK;
  }

 private:
  static void Error(grpc::StatusCode code, const std::string& message,
                    v1::ServerReflectionResponse& response) {
    response.mutable_error_response()->set_error_code(static_cast<int>(code));
    response.mutable_error_response()->set_error_message(message);
  }

  // `file` (always: the client asked for it) and, depth first, the files it imports that `sent`
  // does not hold yet.
  static void AddFile(const pb::FileDescriptor* file, std::set<std::string>& sent,
                      v1::FileDescriptorResponse& out, bool asked = true) {
    if (!sent.insert(file->name()).second && !asked) return;
    pb::FileDescriptorProto proto;
    file->CopyTo(&proto);
    proto.SerializeToString(out.add_file_descriptor_proto());
    for (int i = 0; i < file->dependency_count(); ++i) {
      AddFile(file->dependency(i), sent, out, false);
    }
  }

  void Answer(const v1::ServerReflectionRequest& request, std::set<std::string>& sent,
              v1::ServerReflectionResponse& response) const {
    const pb::DescriptorPool* pool = pb::DescriptorPool::generated_pool();
    const pb::FileDescriptor* file = nullptr;
    switch (request.message_request_case()) {
      case v1::ServerReflectionRequest::kListServices:
        if (services_ != nullptr) {
          for (const std::string& name : *services_) {
            response.mutable_list_services_response()->add_service()->set_name(name);
          }
        }
        return;
      case v1::ServerReflectionRequest::kFileByFilename:
        file = pool->FindFileByName(request.file_by_filename());
        break;
      case v1::ServerReflectionRequest::kFileContainingSymbol:
        file = pool->FindFileContainingSymbol(request.file_containing_symbol());
        break;
      case v1::ServerReflectionRequest::kFileContainingExtension: {
        const pb::Descriptor* type =
            pool->FindMessageTypeByName(request.file_containing_extension().containing_type());
        const pb::FieldDescriptor* extension =
            type == nullptr ? nullptr
                            : pool->FindExtensionByNumber(
                                  type, request.file_containing_extension().extension_number());
        if (extension != nullptr) file = extension->file();
        break;
      }
      case v1::ServerReflectionRequest::kAllExtensionNumbersOfType: {
        const pb::Descriptor* type =
            pool->FindMessageTypeByName(request.all_extension_numbers_of_type());
        if (type == nullptr) {
          Error(grpc::StatusCode::NOT_FOUND,
                "no message type '" + request.all_extension_numbers_of_type() + "'", response);
          return;
        }
        std::vector<const pb::FieldDescriptor*> extensions;
        pool->FindAllExtensions(type, &extensions);
        v1::ExtensionNumberResponse* out = response.mutable_all_extension_numbers_response();
        out->set_base_type_name(type->full_name());
        for (const pb::FieldDescriptor* e : extensions) out->add_extension_number(e->number());
        return;
      }
      default:
        Error(grpc::StatusCode::UNIMPLEMENTED, "unknown reflection request", response);
        return;
    }
    if (file == nullptr) {
      Error(grpc::StatusCode::NOT_FOUND, "no such file, symbol or extension", response);
      return;
    }
    AddFile(file, sent, *response.mutable_file_descriptor_response());
  }

  const std::vector<std::string>* services_ = nullptr;
};

// Registers the service with the server being built (which keeps it, the builder may go) and
// hands it the server's service names once they are all known.
class ReflectionV1Plugin final : public grpc::ServerBuilderPlugin {
 public:
  std::string name() override { return "hl_reflection_v1"; }
  void InitServer(grpc::ServerInitializer* si) override { si->RegisterService(service_); }
  void Finish(grpc::ServerInitializer* si) override {
    service_->set_services(si->GetServiceList());
  }
  void ChangeArguments(const std::string&, void*) override {}
  bool has_sync_methods() const override { return true; }

 private:
  const std::shared_ptr<ReflectionV1Service> service_ = std::make_shared<ReflectionV1Service>();
};

class ReflectionV1Option final : public grpc::ServerBuilderOption {
 public:
  void UpdateArguments(grpc::ChannelArguments*) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    plugins->push_back(std::make_unique<ReflectionV1Plugin>());
  }
};

}  // namespace

void AddReflectionV1(grpc::ServerBuilder& builder) {
  builder.SetOption(std::make_unique<ReflectionV1Option>());
}

}  // namespace hl::rpc
