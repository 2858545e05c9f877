find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)

add_library(siloflow_cli_core
  units.cc
  run_options.cc
  progress_display.cc
  query_commands.cc
  remote.cc
  sweep_command.cc
  analysis_commands.cc
)
target_link_libraries(siloflow_cli_core PUBLIC siloflow_wire CLI11::CLI11 tomlplusplus::tomlplusplus)
siloflow_warnings(siloflow_cli_core)

add_executable(siloflow main.cc)
target_link_libraries(siloflow PRIVATE siloflow_cli_core)
siloflow_warnings(siloflow)
add_subdirectory(python)
