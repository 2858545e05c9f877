# Probes and analysis that observe the engine: flow rate, exit-line profiles, fits, fluctuations,
# snapshots.
find_package(Boost 1.74 REQUIRED)
add_library(siloflow_measure
  flow_rate_probe.cc
  flow_rate_drift.cc
  flow_rate_error.cc
  exit_line_probe.cc
  least_squares.cc
  profile_fit.cc
  shapiro_wilk.cc
  fluctuations.cc
  cross_run_fit.cc
  snapshot_writer.cc
)
target_link_libraries(siloflow_measure PUBLIC siloflow_dem Eigen3::Eigen Boost::headers)
siloflow_warnings(siloflow_measure)
