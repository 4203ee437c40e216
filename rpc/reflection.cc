#include "rpc/reflection.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <grpcpp/impl/server_builder_option.h>
#include <grpcpp/impl/server_builder_plugin.h>
#include <grpcpp/impl/server_initializer.h>

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/base/mutex.h"
#include "grpc/reflection/v1/reflection.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"

namespace hl::rpc {
namespace {

namespace pb = ::google::protobuf;
namespace v1 = ::grpc::reflection::v1;
namespace v1alpha = ::grpc::reflection::v1alpha;

// What the two versions of one server share: its service names, and the count of open streams.
class ReflectionState {
 public:
  // Set once, when the server is built, before any call.
  void set_services(const std::vector<std::string>* services) { services_ = services; }
  const std::vector<std::string>* services() const { return services_; }

  // A stream slot, false when kMaxReflectionStreams are taken.
  bool TakeStream() {
    base::MutexLock lock(&mu_);
    if (open_streams_ >= kMaxReflectionStreams) return false;
    ++open_streams_;
    return true;
  }
  void ReturnStream() {
    base::MutexLock lock(&mu_);
    --open_streams_;
  }

 private:
  const std::vector<std::string>* services_ = nullptr;
  base::Mutex mu_;
  int open_streams_ ABSL_GUARDED_BY(mu_) = 0;
};

// One version of the service: `Api` is its generated service class, `Request` and `Response` its
// stream's messages (the same fields in both versions).
template <typename Api, typename Request, typename Response>
class ReflectionService final : public Api::Service {
 public:
  explicit ReflectionService(std::shared_ptr<ReflectionState> state) : state_(std::move(state)) {}

  grpc::Status ServerReflectionInfo(grpc::ServerContext* context,
                                    grpc::ServerReaderWriter<Response, Request>* stream) override {
    if (!state_->TakeStream()) {
      return {grpc::StatusCode::RESOURCE_EXHAUSTED,
              "too many reflection streams are open on this server; try again later"};
    }
    std::set<std::string> sent;  // files this stream has sent
    Request request;
    while (stream->Read(&request)) {
      Response response;
      response.set_valid_host(request.host());
      *response.mutable_original_request() = request;
      Answer(request, sent, response);
      if (!stream->Write(response)) break;
    }
    state_->ReturnStream();
    return grpc::Status::OK;
  }

 private:
  static void Error(grpc::StatusCode code, const std::string& message, Response& response) {
    response.mutable_error_response()->set_error_code(static_cast<int>(code));
    response.mutable_error_response()->set_error_message(message);
  }

  // `file` (always: the client asked for it) and, depth first, the files it imports that `sent`
  // does not hold yet.
  template <typename FileResponse>
  static void AddFile(const pb::FileDescriptor* file, std::set<std::string>& sent,
                      FileResponse& out, bool asked = true) {
    if (!sent.insert(file->name()).second && !asked) return;
    pb::FileDescriptorProto proto;
    file->CopyTo(&proto);
    proto.SerializeToString(out.add_file_descriptor_proto());
    for (int i = 0; i < file->dependency_count(); ++i) {
      AddFile(file->dependency(i), sent, out, false);
    }
  }

  void Answer(const Request& request, std::set<std::string>& sent, Response& response) const {
    const pb::DescriptorPool* pool = pb::DescriptorPool::generated_pool();
    const pb::FileDescriptor* file = nullptr;
    switch (request.message_request_case()) {
      case Request::kListServices:
        if (const std::vector<std::string>* services = state_->services(); services != nullptr) {
          for (const std::string& name : *services) {
            response.mutable_list_services_response()->add_service()->set_name(name);
          }
        }
        return;
      case Request::kFileByFilename:
        file = pool->FindFileByName(request.file_by_filename());
        break;
      case Request::kFileContainingSymbol:
        file = pool->FindFileContainingSymbol(request.file_containing_symbol());
        break;
      case Request::kFileContainingExtension: {
        const pb::Descriptor* type =
            pool->FindMessageTypeByName(request.file_containing_extension().containing_type());
        const pb::FieldDescriptor* extension =
            type == nullptr ? nullptr
                            : pool->FindExtensionByNumber(
                                  type, request.file_containing_extension().extension_number());
        if (extension != nullptr) file = extension->file();
        break;
      }
      case Request::kAllExtensionNumbersOfType: {
        const pb::Descriptor* type =
            pool->FindMessageTypeByName(request.all_extension_numbers_of_type());
        if (type == nullptr) {
          Error(grpc::StatusCode::NOT_FOUND,
                "no message type '" + request.all_extension_numbers_of_type() + "'", response);
          return;
        }
        std::vector<const pb::FieldDescriptor*> extensions;
        pool->FindAllExtensions(type, &extensions);
        auto* out = response.mutable_all_extension_numbers_response();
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

  const std::shared_ptr<ReflectionState> state_;
};

using ReflectionV1 = ReflectionService<v1::ServerReflection, v1::ServerReflectionRequest,
                                       v1::ServerReflectionResponse>;
using ReflectionV1Alpha =
    ReflectionService<v1alpha::ServerReflection, v1alpha::ServerReflectionRequest,
                      v1alpha::ServerReflectionResponse>;

// Registers both versions with the server being built (which keeps them, the builder may go) and
// hands them the server's service names once they are all known.
class ReflectionPlugin final : public grpc::ServerBuilderPlugin {
 public:
  std::string name() override { return "hl_reflection"; }
  void InitServer(grpc::ServerInitializer* si) override {
    si->RegisterService(v1_);
    si->RegisterService(v1alpha_);
  }
  void Finish(grpc::ServerInitializer* si) override { state_->set_services(si->GetServiceList()); }
  void ChangeArguments(const std::string&, void*) override {}
  bool has_sync_methods() const override { return true; }

 private:
  const std::shared_ptr<ReflectionState> state_ = std::make_shared<ReflectionState>();
  const std::shared_ptr<ReflectionV1> v1_ = std::make_shared<ReflectionV1>(state_);
  const std::shared_ptr<ReflectionV1Alpha> v1alpha_ = std::make_shared<ReflectionV1Alpha>(state_);
};

class ReflectionOption final : public grpc::ServerBuilderOption {
 public:
  void UpdateArguments(grpc::ChannelArguments*) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    plugins->push_back(std::make_unique<ReflectionPlugin>());
  }
};

}  // namespace

void AddReflection(grpc::ServerBuilder& builder) {
  builder.SetOption(std::make_unique<ReflectionOption>());
}

}  // namespace hl::rpc
