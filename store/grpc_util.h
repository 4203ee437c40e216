// gRPC utilities shared by every server and client of the project: 1:1 status mapping between
// Abseil and gRPC (the codes are numerically identical by design; never collapsed to UNKNOWN) and
// the standard server plugins. Stateless, thread-safe.
#pragma once

#include <grpcpp/grpcpp.h>

#include <string>

#include "absl/status/status.h"
#include "absl/time/time.h"

namespace hl::store {

grpc::Status ToGrpcStatus(const absl::Status& status);
absl::Status FromGrpcStatus(const grpc::Status& status);

// Turns on the gRPC health checking service (grpc.health.v1.Health, serving status SERVING for "")
// and server reflection for every ServerBuilder created afterwards, so grpcurl and load balancers
// work. Idempotent; call before constructing the ServerBuilder.
void EnableHealthAndReflection();

// Sets `context`'s deadline `timeout` from now.
void SetDeadline(grpc::ClientContext& context, absl::Duration timeout);

}  // namespace hl::store
