# libFuzzer targets: a clang build with SILOFLOW_FUZZ=ON (every library then carries the fuzzer's
# coverage and the address and undefined-behaviour sanitizers).
add_executable(request_fuzzer request_fuzzer.cc)
target_link_libraries(request_fuzzer PRIVATE siloflow_wire)
target_link_options(request_fuzzer PRIVATE -fsanitize=fuzzer)
siloflow_warnings(request_fuzzer)
