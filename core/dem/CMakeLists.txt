# The DEM engine: no RPC, no SQL, no logging framework; Eigen and the standard library only.
add_library(siloflow_dem
  material.cc
  silo_geometry.cc
  simulation_config.cc
  lattice_fill.cc
  thread_team.cc
  simulation.cc
  simulation_state.cc
  pair_kernel.cc
  bead_kernels.cc
)
target_include_directories(siloflow_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(siloflow_dem PUBLIC Threads::Threads)
siloflow_warnings(siloflow_dem)
# Lane-wise square roots become one vector instruction only when they need not set errno.
set_source_files_properties(pair_kernel.cc bead_kernels.cc PROPERTIES COMPILE_OPTIONS -fno-math-errno)
