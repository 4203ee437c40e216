#include "rpc/transport.h"

#include <grpcpp/security/tls_certificate_provider.h>
#include <grpcpp/security/tls_credentials_options.h>
#include <grpcpp/support/client_interceptor.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "spdlog/spdlog.h"

namespace hl::rpc {
namespace {

namespace gx = grpc::experimental;

// Reads a PEM file given with `flag`; the error names both.
absl::Status CheckPem(absl::string_view flag, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(flag, " '", path, "': cannot be read"));
  std::ostringstream text;
  text << in.rdbuf();
  if (!absl::StrContains(text.str(), "-----BEGIN ")) {
    return absl::InvalidArgumentError(absl::StrCat(flag, " '", path, "': not a PEM file"));
  }
  return absl::OkStatus();
}

// The host of a `host:port`, `[v6]:port` or `dns:///host:port` address.
absl::string_view HostOf(absl::string_view address) {
  absl::ConsumePrefix(&address, "dns:///");
  absl::ConsumePrefix(&address, "ipv4:");
  absl::ConsumePrefix(&address, "ipv6:");
  if (absl::StartsWith(address, "[")) {
    const size_t close = address.find(']');
    return close == absl::string_view::npos ? address : address.substr(1, close - 1);
  }
  const size_t colon = address.rfind(':');
  if (colon != absl::string_view::npos && address.find(':') == colon) {
    return address.substr(0, colon);
  }
  return address;  // no port, or a bare IPv6 address
}

class TokenInterceptor final : public gx::Interceptor {
 public:
  explicit TokenInterceptor(const std::string* header) : header_(header) {}
  void Intercept(gx::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            gx::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->emplace("authorization", *header_);
    }
    methods->Proceed();
  }

 private:
  const std::string* const header_;  // owned by the factory, which the channel keeps
};

class TokenInterceptorFactory final : public gx::ClientInterceptorFactoryInterface {
 public:
  explicit TokenInterceptorFactory(std::string token) : header_("Bearer " + std::move(token)) {}
  gx::Interceptor* CreateClientInterceptor(gx::ClientRpcInfo*) override {
    return new TokenInterceptor(&header_);
  }

 private:
  const std::string header_;
};

}  // namespace

bool IsLoopback(absl::string_view address) {
  if (absl::StartsWith(address, "unix:") || absl::StartsWith(address, "unix-abstract:")) {
    return true;
  }
  const absl::string_view host = HostOf(address);
  if (host == "localhost" || host == "::1") return true;
  std::vector<absl::string_view> octets = absl::StrSplit(host, '.');
  int first = 0;
  return octets.size() == 4 && absl::SimpleAtoi(octets[0], &first) && first == 127;
}

absl::StatusOr<ServerTransport> MakeServerTransport(const TransportOptions& options,
                                                    absl::string_view listen) {
  ServerTransport transport;
  const bool has_cert = !options.tls_cert.empty() || !options.tls_key.empty();
  if (has_cert && (options.tls_cert.empty() || options.tls_key.empty())) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key: give both or neither");
  }
  if (!options.tls_client_ca.empty() && !has_cert) {
    return absl::InvalidArgumentError("--tls-client-ca: needs --tls-cert and --tls-key");
  }
  if (!IsLoopback(listen) && !options.insecure) {
    if (!has_cert) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--listen '", listen,
          "': not a loopback address, and the server has no TLS (--tls-cert/--tls-key); pass "
          "--insecure to serve plaintext anyway"));
    }
    if (options.tokens_file.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--listen '", listen,
          "': not a loopback address, and the server has no --tokens (anyone could call it); "
          "pass --insecure to serve without tokens anyway"));
    }
  }
  AuthOptions auth;
  auth.tokens_file = options.tokens_file;
  auth.client_certificates = !options.tls_client_ca.empty();
  absl::StatusOr<std::shared_ptr<Authenticator>> authenticator = Authenticator::Create(auth);
  if (!authenticator.ok()) return authenticator.status();
  transport.auth = *std::move(authenticator);
  if (!has_cert) {
    transport.credentials = grpc::InsecureServerCredentials();
    return transport;
  }
  if (absl::Status s = CheckPem("--tls-cert", options.tls_cert); !s.ok()) return s;
  if (absl::Status s = CheckPem("--tls-key", options.tls_key); !s.ok()) return s;
  std::shared_ptr<gx::CertificateProviderInterface> provider;
  if (options.tls_client_ca.empty()) {
    provider = std::make_shared<gx::FileWatcherCertificateProvider>(
        options.tls_key, options.tls_cert, options.cert_refresh_s);
  } else {
    if (absl::Status s = CheckPem("--tls-client-ca", options.tls_client_ca); !s.ok()) return s;
    provider = std::make_shared<gx::FileWatcherCertificateProvider>(
        options.tls_key, options.tls_cert, options.tls_client_ca, options.cert_refresh_s);
  }
  gx::TlsServerCredentialsOptions tls(provider);
  tls.watch_identity_key_cert_pairs();
  if (options.tls_client_ca.empty()) {
    tls.set_cert_request_type(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  } else {
    // Clients (users) need no certificate; one that is presented must verify, and the methods
    // that need one check that it was (Authenticator).
    tls.watch_root_certs();
    tls.set_cert_request_type(GRPC_SSL_REQUEST_CLIENT_CERTIFICATE_AND_VERIFY);
  }
  transport.credentials = gx::TlsServerCredentials(tls);
  transport.tls = true;
  return transport;
}

absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const std::string& target,
                                                           const TransportOptions& options,
                                                           const grpc::ChannelArguments& args) {
  grpc::ChannelArguments channel_args = args;
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  const bool has_cert = !options.tls_cert.empty() || !options.tls_key.empty();
  if (has_cert && (options.tls_cert.empty() || options.tls_key.empty())) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key: give both or neither");
  }
  if (options.tls_ca.empty()) {
    if (has_cert) return absl::InvalidArgumentError("--tls-cert: needs --tls-ca (TLS)");
    credentials = grpc::InsecureChannelCredentials();
    if (!options.token.empty() && !IsLoopback(target)) {
      spdlog::warn("{}: the token goes in plaintext (no --tls-ca)", target);
    }
  } else {
    if (absl::Status s = CheckPem("--tls-ca", options.tls_ca); !s.ok()) return s;
    std::shared_ptr<gx::CertificateProviderInterface> provider;
    if (has_cert) {
      if (absl::Status s = CheckPem("--tls-cert", options.tls_cert); !s.ok()) return s;
      if (absl::Status s = CheckPem("--tls-key", options.tls_key); !s.ok()) return s;
      provider = std::make_shared<gx::FileWatcherCertificateProvider>(
          options.tls_key, options.tls_cert, options.tls_ca, options.cert_refresh_s);
    } else {
      provider = std::make_shared<gx::FileWatcherCertificateProvider>(options.tls_ca,
                                                                      options.cert_refresh_s);
    }
    gx::TlsChannelCredentialsOptions tls;
    tls.set_certificate_provider(provider);
    tls.watch_root_certs();
    if (has_cert) tls.watch_identity_key_cert_pairs();
    tls.set_verify_server_certs(true);
    credentials = gx::TlsCredentials(tls);
    if (!options.tls_server_name.empty()) {
      channel_args.SetSslTargetNameOverride(options.tls_server_name);
    }
  }
  if (options.token.empty()) return grpc::CreateCustomChannel(target, credentials, channel_args);
  std::vector<std::unique_ptr<gx::ClientInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(std::make_unique<TokenInterceptorFactory>(options.token));
  return gx::CreateCustomChannelWithInterceptors(target, credentials, channel_args,
                                                 std::move(interceptors));
}

absl::StatusOr<std::string> ReadClientToken(const std::string& token_file) {
  std::string token;
  if (!token_file.empty()) {
    std::ifstream in(token_file, std::ios::binary);
    if (!in) {
      return absl::InvalidArgumentError(
          absl::StrCat("--token-file '", token_file, "': cannot be read"));
    }
    std::getline(in, token);
    token = std::string(absl::StripAsciiWhitespace(token));
    if (token.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--token-file '", token_file, "': the first line is empty"));
    }
    return token;
  }
  if (const char* env = std::getenv("HYPERLAYOUT_TOKEN"); env != nullptr) {
    token = std::string(absl::StripAsciiWhitespace(env));
  }
  return token;
}

}  // namespace hl::rpc
