// The transport flags of the commands that serve or call gRPC (rpc/transport.h): TLS files,
// tokens and --insecure.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "rpc/transport.h"

namespace hl::cli {

struct TransportFlags {
  rpc::TransportOptions options;
  std::string token_file;  // clients: the token's file (else HYPERLAYOUT_TOKEN)
};

// --tls-cert, --tls-key, --tls-client-ca, --tokens, --insecure.
void AddServerTransportFlags(CLI::App* command, TransportFlags* flags);
// --tls-ca, --tls-cert, --tls-key, --tls-server-name, --token-file. `also_server`: the command
// has the server flags too (the certificate flags are shared).
void AddClientTransportFlags(CLI::App* command, TransportFlags* flags, bool also_server = false);
// --health-listen and --health-port-file: the plaintext health-only server (rpc/health_server.h).
struct HealthFlags {
  std::string listen;  // empty: no health server
  std::string port_file;
};
// `status` says what the overall status ("") reports for this command.
void AddHealthFlags(CLI::App* command, HealthFlags* flags, const std::string& status);

// The options with the client token read.
[[nodiscard]] absl::StatusOr<rpc::TransportOptions> ClientTransport(const TransportFlags& flags);

}  // namespace hl::cli
