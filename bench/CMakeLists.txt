add_executable(bench_engine bench_engine.cc)
target_link_libraries(bench_engine PRIVATE siloflow_protocol)
siloflow_warnings(bench_engine)

# Concurrent clients against a running siloflowd (tests/RELIABILITY.md records its figures).
find_package(CLI11 CONFIG REQUIRED)
add_executable(load_driver load_driver.cc)
target_link_libraries(load_driver PRIVATE siloflow_storage siloflow_wire CLI11::CLI11)
siloflow_warnings(load_driver)

# The machine's memory bandwidth and latency, for the engine's limit (bench/RESULTS.md).
find_package(Threads REQUIRED)
add_executable(bench_memory bench_memory.cc)
target_link_libraries(bench_memory PRIVATE Threads::Threads)
siloflow_warnings(bench_memory)
