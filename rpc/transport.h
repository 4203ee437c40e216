// How every server and client of the project talks: TLS (mutual for workers and prior writes),
// bearer tokens, and the rule that a server without them listens on loopback only. No other file
// of the project creates gRPC credentials.
//
// Certificates and keys are PEM files, watched for changes (a renewed certificate is used for new
// connections within `cert_refresh_s`; open streams keep theirs).
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "rpc/auth.h"

namespace hl::rpc {

struct TransportOptions {
  // This side's certificate chain and private key. A server with them serves TLS; a client with
  // them presents them when the server asks (mutual TLS).
  std::string tls_cert;
  std::string tls_key;
  // Server: the CA of client certificates. Given, the server verifies a certificate a client
  // presents, and the worker stream and prior writes require one.
  std::string tls_client_ca;
  // Client: the CA the server's certificate must be signed by; given, the channel uses TLS.
  std::string tls_ca;
  // Client: the name the server's certificate must carry when it is not the target's host.
  std::string tls_server_name;
  // Client: the bearer token sent with every call (empty: none).
  std::string token;
  // Server: the tokens file (auth.h); empty: no tokens.
  std::string tokens_file;
  // Server: serve a non-loopback address without TLS or without tokens anyway.
  bool insecure = false;
  unsigned cert_refresh_s = 5;  // how often certificate files are checked for changes. [s]
};

// True for loopback listen addresses and targets (127.0.0.0/8, ::1, localhost, unix sockets).
bool IsLoopback(absl::string_view address);

// What a server is built with: its port's credentials and the check of its calls.
struct ServerTransport {
  std::shared_ptr<grpc::ServerCredentials> credentials;
  std::shared_ptr<Authenticator> auth;
  bool tls = false;
};

// Checks `options` for a server listening on `listen` (the files exist and parse; a non-loopback
// address has TLS and tokens unless `insecure`) and builds its credentials. Errors name the flag.
[[nodiscard]] absl::StatusOr<ServerTransport> MakeServerTransport(const TransportOptions& options,
                                                                  absl::string_view listen);

// A channel to `target` with `options`' TLS settings and token. Errors name the flag.
[[nodiscard]] absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(
    const std::string& target, const TransportOptions& options,
    const grpc::ChannelArguments& args = {});

// The token a client sends: the first line of `token_file` when given, else HYPERLAYOUT_TOKEN
// (empty when neither is set).
[[nodiscard]] absl::StatusOr<std::string> ReadClientToken(const std::string& token_file);

}  // namespace hl::rpc
