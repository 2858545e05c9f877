# The run protocol (fill, settle, open, discharge, measure) shared by every front end.
add_library(siloflow_run
  discharge_spec.cc
  discharge.cc
)
target_link_libraries(siloflow_run PUBLIC siloflow_measure)
siloflow_warnings(siloflow_run)

# The run's report (JSON and text) and its record in the run store.
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
add_library(siloflow_report
  run_report.cc
  run_record.cc
)
target_link_libraries(siloflow_report PUBLIC siloflow_run siloflow_storage nlohmann_json::nlohmann_json)
siloflow_warnings(siloflow_report)
