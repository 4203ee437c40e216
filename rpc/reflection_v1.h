// Server reflection v1 (proto/grpc/reflection/v1/reflection.proto) beside Debian's v1alpha, for
// every hyperlayout server: AddReflectionV1 puts it on a builder; it lists the services the built
// server has and answers from the descriptors linked into the binary.
#pragma once

#include <grpcpp/grpcpp.h>

namespace hl::rpc {

// Registers grpc.reflection.v1.ServerReflection on `builder` (a builder option: the service learns
// the server's service names when the server is built). Call once per builder.
void AddReflectionV1(grpc::ServerBuilder& builder);

}  // namespace hl::rpc
