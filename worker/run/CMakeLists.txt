# The run protocol (fill, settle, open, discharge, measure) shared by every front end.
add_library(siloflow_run
  discharge_spec.cc
  discharge.cc
)
target_link_libraries(siloflow_run PUBLIC siloflow_measure)
siloflow_warnings(siloflow_run)
