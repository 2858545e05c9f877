# Probes and analysis that observe the engine: flow rate, exit-line profiles, fits, snapshots.
add_library(siloflow_measure
  flow_rate_probe.cc
)
target_link_libraries(siloflow_measure PUBLIC siloflow_dem)
siloflow_warnings(siloflow_measure)
