# hl_proto: generated protobuf and gRPC code only.
file(GLOB HL_PROTOS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hyperlayout/v1/*.proto
                                      ${CMAKE_CURRENT_SOURCE_DIR}/grpc/reflection/v1/*.proto
                                      ${CMAKE_CURRENT_SOURCE_DIR}/grpc/reflection/v1alpha/*.proto
                                      ${CMAKE_CURRENT_SOURCE_DIR}/grpc/health/v1/*.proto)
set(HL_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${HL_PROTO_OUT})
set(HL_PROTO_SRCS)
foreach(proto ${HL_PROTOS})
  get_filename_component(stem ${proto} NAME_WE)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${proto})
  get_filename_component(rel_dir ${rel} DIRECTORY)
  set(base ${HL_PROTO_OUT}/${rel_dir}/${stem})
  list(APPEND HL_PROTO_SRCS ${base}.pb.cc ${base}.grpc.pb.cc)
  add_custom_command(
    OUTPUT ${base}.pb.cc ${base}.pb.h ${base}.grpc.pb.cc ${base}.grpc.pb.h
    COMMAND ${Protobuf_PROTOC_EXECUTABLE}
            --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
            --cpp_out=${HL_PROTO_OUT} --grpc_out=${HL_PROTO_OUT}
            --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
            ${proto}
    DEPENDS ${proto} ${HL_PROTOS}
    COMMENT "protoc ${stem}.proto")
endforeach()
add_library(hl_proto STATIC ${HL_PROTO_SRCS})
target_include_directories(hl_proto PUBLIC ${HL_PROTO_OUT})
target_link_libraries(hl_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_compile_options(hl_proto PRIVATE -w)
