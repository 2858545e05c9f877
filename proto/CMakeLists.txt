# The public API: C++ messages and gRPC stubs generated from siloflow/v1/*.proto. Generated code
# builds without our warning flags.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
add_library(siloflow_proto siloflow/v1/siloflow.proto)
target_link_libraries(siloflow_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(siloflow_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET siloflow_proto LANGUAGE cpp)
protobuf_generate(TARGET siloflow_proto LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>")
