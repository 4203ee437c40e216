// Server reflection, v1 (proto/grpc/reflection/v1/reflection.proto) and its older name v1alpha,
// for every hyperlayout server: AddReflection puts both on a builder; they list the services the
// built server has and answer from the descriptors linked into the binary.
#pragma once

#include <grpcpp/grpcpp.h>

namespace hl::rpc {

// Reflection needs no credentials (tools ask before they have any), and each open stream holds a
// server thread: past this many open at once on one server, over both versions, a new stream is
// refused with RESOURCE_EXHAUSTED, so that no caller can take the threads the API needs.
inline constexpr int kMaxReflectionStreams = 4;

// Registers grpc.reflection.v1.ServerReflection and grpc.reflection.v1alpha.ServerReflection on
// `builder` (a builder option: the services learn the server's service names when the server is
// built). Call once per builder.
void AddReflection(grpc::ServerBuilder& builder);

}  // namespace hl::rpc
