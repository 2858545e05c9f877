# The run protocol (fill, settle, open, discharge, measure) shared by every front end.
add_library(siloflow_protocol
  parameter_limits.cc
  discharge_spec.cc
  discharge.cc
)
target_link_libraries(siloflow_protocol PUBLIC siloflow_measure)
siloflow_warnings(siloflow_protocol)
