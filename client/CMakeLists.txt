find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)

# The units grammar's tables, from units/units.json: the one spec the Python client reads too.
set(units_spec ${PROJECT_SOURCE_DIR}/units/units.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${units_spec})
file(READ ${units_spec} units_json)
foreach(table length_cm time_s angle_deg)
  string(JSON count LENGTH "${units_json}" ${table})
  math(EXPR last "${count} - 1")
  set(rows "")
  foreach(i RANGE ${last})
    string(JSON unit GET "${units_json}" ${table} ${i} 0)
    string(JSON factor GET "${units_json}" ${table} ${i} 1)
    string(APPEND rows "    {\"${unit}\", ${factor}},\n")
  endforeach()
  set(SILOFLOW_UNITS_${table} "${rows}")
endforeach()
string(JSON SILOFLOW_UNITS_length_in_diameters GET "${units_json}" length_in_diameters)
configure_file(units_table.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/client/units_table.h @ONLY)

add_library(siloflow_cli_core
  units.cc
  run_options.cc
  job_counts_display.cc
  progress_display.cc
  json_output.cc
  export_table.cc
  report_text.cc
  run_source.cc
  query_commands.cc
  remote.cc
  sweep_command.cc
  analysis_commands.cc
  plot_command.cc
  run_command.cc
  validate_plan.cc
  validate_claims.cc
  validate_command.cc
  subcommands.cc
)
target_link_libraries(siloflow_cli_core PUBLIC siloflow_wire siloflow_storage CLI11::CLI11
  tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
target_include_directories(siloflow_cli_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
siloflow_warnings(siloflow_cli_core)

add_executable(siloflow main.cc)
target_link_libraries(siloflow PRIVATE siloflow_cli_core)
siloflow_warnings(siloflow)
add_subdirectory(python)
