// The bounds every server of the project is built with, whatever the network sends. gRPC's
// defaults leave a server open to peers that never authenticate: a TCP connection may take 120 s
// to finish its handshake, one connection may open any number of streams, a connection without
// calls stays open forever, and the connection of a peer that vanished (its machine lost, a cable
// pulled) is held until the kernel gives up on it, which with no traffic is never.
#pragma once

#include <grpcpp/grpcpp.h>

#include <string>

#include "absl/time/time.h"

namespace hl::rpc {

struct ServerLimits {
  // Threads the server's calls may hold (streams and calls in flight, gRPC's sync server); a call
  // past them is refused with RESOURCE_EXHAUSTED.
  int max_threads = 1024;
  int max_message_bytes = 64 << 20;  // received and sent. [bytes]
  // Streams one connection may have open at once; a client's further calls wait for one to end.
  int max_streams_per_connection = 128;
  // A connection that has not finished its TLS handshake and sent HTTP/2's settings by then is
  // closed.
  absl::Duration handshake_timeout = absl::Seconds(10);
  // A connection with no call for this long is closed (GOAWAY); its client reconnects when it
  // next calls.
  absl::Duration idle_timeout = absl::Minutes(10);
  // A connection with calls but no traffic is pinged this often, and closed when a ping is not
  // answered within keepalive_timeout: the calls of a vanished peer end and free their threads.
  absl::Duration keepalive_interval = absl::Minutes(1);
  absl::Duration keepalive_timeout = absl::Seconds(20);
};

// Applies `limits` to `builder`; `name` names its resource quota (in gRPC's logs).
void ApplyServerLimits(grpc::ServerBuilder& builder, const std::string& name,
                       const ServerLimits& limits);

}  // namespace hl::rpc
