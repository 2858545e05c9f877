# siloflowd: gRPC services, job queue and scheduler, worker leases, auth, event fan-out.
find_package(gRPC CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
add_library(siloflow_server
  auth.cc
  executor.cc
  read_pool.cc
  service.cc
)
target_link_libraries(siloflow_server PUBLIC siloflow_wire siloflow_storage
  spdlog::spdlog)
siloflow_warnings(siloflow_server)

add_executable(siloflowd main.cc)
target_link_libraries(siloflowd PRIVATE siloflow_server gRPC::grpc++_reflection CLI11::CLI11
  tomlplusplus::tomlplusplus)
siloflow_warnings(siloflowd)
