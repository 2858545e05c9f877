find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)

add_library(siloflow_cli_core
  units.cc
  run_options.cc
  run_report.cc
  progress_display.cc
  run_record.cc
  query_commands.cc
)
target_link_libraries(siloflow_cli_core PUBLIC siloflow_run siloflow_storage nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(siloflow_cli_core PUBLIC
  SILOFLOW_ENGINE_VERSION="${SILOFLOW_ENGINE_VERSION}")
siloflow_warnings(siloflow_cli_core)

add_executable(siloflow main.cc)
target_link_libraries(siloflow PRIVATE siloflow_cli_core)
siloflow_warnings(siloflow)
