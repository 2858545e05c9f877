# siloflow-worker: lease → run → stream → complete.
find_package(gRPC CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
add_executable(siloflow-worker worker_main.cc)
target_link_libraries(siloflow-worker PRIVATE siloflow_wire spdlog::spdlog
  CLI11::CLI11)
siloflow_warnings(siloflow-worker)
