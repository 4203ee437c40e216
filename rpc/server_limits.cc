#include "rpc/server_limits.h"

#include <grpcpp/resource_quota.h>

#include <algorithm>
#include <cstdint>
#include <limits>

namespace hl::rpc {
namespace {

// A duration as a channel argument's milliseconds, at least 1 (0 means "off" to some of them).
int Milliseconds(absl::Duration d) {
  const int64_t ms = absl::ToInt64Milliseconds(d);
  return static_cast<int>(std::clamp<int64_t>(ms, 1, std::numeric_limits<int>::max()));
}

}  // namespace

void ApplyServerLimits(grpc::ServerBuilder& builder, const std::string& name,
                       const ServerLimits& limits) {
  grpc::ResourceQuota quota(name);
  quota.SetMaxThreads(limits.max_threads);
  builder.SetResourceQuota(quota);  // the builder keeps its own reference
  builder.SetMaxReceiveMessageSize(limits.max_message_bytes);
  builder.SetMaxSendMessageSize(limits.max_message_bytes);
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS,
                             std::max(1, limits.max_streams_per_connection));
  builder.AddChannelArgument(GRPC_ARG_SERVER_HANDSHAKE_TIMEOUT_MS,
                             Milliseconds(limits.handshake_timeout));
  builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_IDLE_MS, Milliseconds(limits.idle_timeout));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, Milliseconds(limits.keepalive_interval));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, Milliseconds(limits.keepalive_timeout));
  // The server keeps pinging a quiet call (an event stream waiting for a long job): without this,
  // it stops after two pings with no data between them.
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
}

}  // namespace hl::rpc
