# The service's side of the boundary with the core: the core's specs and results to and from the
# API's messages, the job key, the cross-run analysis of stored runs, and the channels to a
# server. The only library that knows both the core and the API.
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
add_library(siloflow_wire
  spec_convert.cc
  run_report.cc
  job_key.cc
  cross_run_analysis.cc
  channel_credentials.cc
  field_limits.cc
)
target_link_libraries(siloflow_wire PUBLIC siloflow_proto siloflow_protocol
  PRIVATE nlohmann_json::nlohmann_json)
siloflow_warnings(siloflow_wire)
