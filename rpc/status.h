// Status conversion between Abseil and gRPC, used by every server and client of the project: codes
// map 1:1 (both follow google.rpc.Code; never collapsed to UNKNOWN). Stateless, thread-safe.
#pragma once

#include <grpcpp/grpcpp.h>

#include "absl/status/status.h"
#include "absl/time/time.h"

namespace hl::rpc {

grpc::Status ToGrpcStatus(const absl::Status& status);
absl::Status FromGrpcStatus(const grpc::Status& status);

// Sets `context`'s deadline `timeout` from now.
void SetDeadline(grpc::ClientContext& context, absl::Duration timeout);

}  // namespace hl::rpc
