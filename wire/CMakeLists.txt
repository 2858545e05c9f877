# The service's side of the boundary with the core: the core's specs and results to and from the
# API's messages, the job key, and the channels to a server. The only place that knows both.
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
add_library(siloflow_wire
  spec_convert.cc
  channel_credentials.cc
  run_report.cc
  run_record.cc
)
target_link_libraries(siloflow_wire PUBLIC siloflow_proto siloflow_protocol siloflow_storage
  nlohmann_json::nlohmann_json)
siloflow_warnings(siloflow_wire)
