#include "cli/transport_flags.h"

#include <utility>

namespace hl::cli {

void AddServerTransportFlags(CLI::App* command, TransportFlags* flags) {
  rpc::TransportOptions& o = flags->options;
  command->add_option("--tls-cert", o.tls_cert, "Certificate chain (PEM): serve TLS");
  command->add_option("--tls-key", o.tls_key, "Private key of --tls-cert (PEM)");
  command->add_option("--tls-client-ca", o.tls_client_ca,
                      "CA of client certificates (PEM): workers and prior writes must present one");
  command->add_option("--tokens", o.tokens_file,
                      "Tokens file: lines 'TOKEN PRINCIPAL ROLE' (roles client, worker, admin; "
                      "TOKEN may be sha256:HEX)");
  command->add_flag("--insecure", o.insecure,
                    "Allow a non-loopback --listen without TLS or without --tokens");
}

void AddClientTransportFlags(CLI::App* command, TransportFlags* flags, bool also_server) {
  rpc::TransportOptions& o = flags->options;
  command->add_option("--tls-ca", o.tls_ca,
                      "CA of the server's certificate (PEM): connect with TLS");
  if (!also_server) {
    command->add_option("--tls-cert", o.tls_cert, "Client certificate (PEM), for mutual TLS");
    command->add_option("--tls-key", o.tls_key, "Private key of --tls-cert (PEM)");
  }
  command->add_option("--tls-server-name", o.tls_server_name,
                      "Name the server's certificate must carry (default: the address's host)");
  command->add_option("--token-file", flags->token_file,
                      "File whose first line is the token (default: $HYPERLAYOUT_TOKEN)");
}

void AddHealthFlags(CLI::App* command, HealthFlags* flags, const std::string& status) {
  command->add_option(
      "--health-listen", flags->listen,
      "Also serve gRPC health checking, and nothing else, in plaintext on host:port, for probes "
      "that speak no TLS (the kubelet's gRPC probe). It exposes only health status: service '' " +
          status + ", 'liveness' SERVING while the process runs. Default: off");
  command->add_option("--health-port-file", flags->port_file,
                      "Write the bound health port to this file");
}

absl::StatusOr<rpc::TransportOptions> ClientTransport(const TransportFlags& flags) {
  rpc::TransportOptions options = flags.options;
  absl::StatusOr<std::string> token = rpc::ReadClientToken(flags.token_file);
  if (!token.ok()) return token.status();
  options.token = *std::move(token);
  return options;
}

}  // namespace hl::cli
