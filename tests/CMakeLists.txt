find_package(GTest REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
include(GoogleTest)

# Fast unit tests: contact law, geometry, probes, units, the CLI's errors. Also run under ASan/UBSan.
add_executable(unit_tests
  unit/collision_test.cc
  unit/pair_kernel_test.cc
  unit/pair_sum_test.cc
  unit/kernel_sets_test.cc
  unit/incline_test.cc
  unit/plate_and_edge_test.cc
  unit/lattice_fill_test.cc
  unit/determinism_test.cc
  unit/checkpoint_test.cc
  unit/numerical_health_test.cc
  unit/flow_rate_probe_test.cc
  unit/flow_rate_error_test.cc
  unit/profile_fit_test.cc
  unit/exit_line_test.cc
  unit/units_test.cc
  unit/run_store_test.cc
  unit/job_queue_test.cc
  unit/cli_errors_test.cc
  unit/cli_query_test.cc
  unit/scheduler_test.cc
  unit/spec_limits_test.cc
  unit/auth_test.cc
  unit/field_limits_test.cc
  unit/event_hub_test.cc
  unit/read_pool_test.cc
  unit/validate_claims_test.cc
)
target_link_libraries(unit_tests PRIVATE siloflow_cli_core siloflow_web GTest::gtest_main)
target_compile_definitions(unit_tests PRIVATE SILOFLOW_CLI_PATH="$<TARGET_FILE:siloflow>"
  SILOFLOW_UNITS_CASES="${CMAKE_CURRENT_SOURCE_DIR}/unit/units_cases.json"
  SILOFLOW_PROTO_FILE="${PROJECT_SOURCE_DIR}/proto/siloflow/v1/siloflow.proto")
add_dependencies(unit_tests siloflow)
siloflow_warnings(unit_tests)
gtest_discover_tests(unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# The kernels' objects, one per instruction set, define nothing that one set's copy could stand
# in for in another's (core/dem/kernel_isa.h).
get_property(kernel_object_targets GLOBAL PROPERTY SILOFLOW_KERNEL_OBJECT_TARGETS)
set(kernel_objects "")
foreach(target IN LISTS kernel_object_targets)
  list(APPEND kernel_objects "$<TARGET_OBJECTS:${target}>")
endforeach()
add_test(NAME kernel_objects_define_no_weak_symbol
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/unit/check_kernel_objects.sh ${CMAKE_NM} ${kernel_objects})
set_tests_properties(kernel_objects_define_no_weak_symbol PROPERTIES LABELS unit TIMEOUT 60)

# The threaded tests alone, for the ThreadSanitizer build (deploy/test.sh): the engine's team of
# threads (1 and 2 threads bitwise the same, checkpoints), the server's store thread with its
# scheduler, its read pool beside the writer, the web view's event streams. Not built by default, as
# unit_tests holds the same files; the TSan tree then compiles 5 test files, not 26, and no CLI.
add_executable(thread_tests EXCLUDE_FROM_ALL
  unit/determinism_test.cc
  unit/checkpoint_test.cc
  unit/scheduler_test.cc
  unit/event_hub_test.cc
  unit/read_pool_test.cc
)
target_link_libraries(thread_tests PRIVATE siloflow_web GTest::gtest_main)
siloflow_warnings(thread_tests)

# The analysis commands and `validate --scale tiny` on real (tiny) runs: seconds to a minute of
# simulation, so kept out of the sanitizer build with the physics tests.
add_executable(cli_analysis_tests unit/cli_analysis_test.cc unit/cli_validate_test.cc)
target_link_libraries(cli_analysis_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(cli_analysis_tests PRIVATE SILOFLOW_CLI_PATH="$<TARGET_FILE:siloflow>")
target_include_directories(cli_analysis_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(cli_analysis_tests siloflow)
siloflow_warnings(cli_analysis_tests)
gtest_discover_tests(cli_analysis_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS physics TIMEOUT 600)

# Physics validation: real packings and discharges, minutes of CPU. Labelled so the sanitizer build
# can leave them out.
add_executable(physics_tests
  physics/packing_test.cc
  physics/discharge_test.cc
  physics/resume_test.cc
  physics/settling_test.cc
)
target_link_libraries(physics_tests PRIVATE siloflow_protocol GTest::gtest_main)
siloflow_warnings(physics_tests)
gtest_discover_tests(physics_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS physics TIMEOUT 900)

# The service end to end: real siloflowd, siloflow-worker and siloflow processes on loopback.
find_package(gRPC CONFIG REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
# A test of real processes: it knows where the build put the three programs, reads the store
# itself, and runs one test at a time under `label`.
function(siloflow_process_test target source label timeout)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE siloflow_proto nlohmann_json::nlohmann_json
    SQLite::SQLite3 GTest::gtest_main)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    SILOFLOWD="$<TARGET_FILE:siloflowd>"
    SILOFLOW_WORKER="$<TARGET_FILE:siloflow-worker>"
    SILOFLOW_CLI="$<TARGET_FILE:siloflow>")
  add_dependencies(${target} siloflowd siloflow-worker siloflow)
  siloflow_warnings(${target})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${label} TIMEOUT ${timeout})
endfunction()
siloflow_process_test(integration_tests integration/service_test.cc integration 300)
# Faults, bounded in count and time: the server or the workers SIGKILLed at random instants during
# a sweep, the network cut under a running job.
siloflow_process_test(fault_tests
  "fault/server_kill_test.cc;fault/worker_kill_test.cc;fault/connection_cut_test.cc" fault 600)

# The Python client against a real server and worker. Debian's python3-grpcio and python3-protobuf
# serve the system interpreter, which is therefore preferred to any other python3 on the PATH.
find_program(SILOFLOW_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SILOFLOW_PYTHON)
  find_program(SILOFLOW_PYTHON NAMES python3 REQUIRED)
endif()
# The Python client's units parser on the cases the C++ one passes (units_test.cc). It needs the
# built package, which the sanitizer build does not make.
if(NOT SILOFLOW_SANITIZE)
  add_test(NAME python_units
    COMMAND ${SILOFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/unit/units_cases_test.py)
  set_tests_properties(python_units PROPERTIES LABELS unit TIMEOUT 60
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
endif()

# A Python test of real processes: `env` names the programs it runs (and where its output goes);
# exit status 77 means it cannot run on this machine, and it says why.
function(siloflow_python_test name script label timeout env)
  add_test(NAME ${name} COMMAND ${SILOFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script})
  set_tests_properties(${name} PROPERTIES LABELS ${label} TIMEOUT ${timeout}
    SKIP_RETURN_CODE 77 ENVIRONMENT "${env}")
endfunction()
set(siloflowd "SILOFLOWD=$<TARGET_FILE:siloflowd>")
set(worker "SILOFLOW_WORKER=$<TARGET_FILE:siloflow-worker>")
set(cli "SILOFLOW_CLI=$<TARGET_FILE:siloflow>")

siloflow_python_test(python_client integration/python_client_test.py integration 300
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python;${siloflowd};${worker}")

# Snapshots read back by ASE, an independent reader of LAMMPS dumps (77: ASE not installed).
siloflow_python_test(snapshots_read_by_ase integration/snapshot_ase_test.py integration 300
  "${cli}")

# The web view in headless Chromium (Debian's chromium, chromium-driver and python3-selenium,
# installed by deploy/install-deps.sh --test); screenshots of each page land in the build tree.
siloflow_python_test(web_view_in_a_browser integration/web_view_test.py integration 400
  "${siloflowd};${cli};SILOFLOW_SCREENSHOTS=${CMAKE_BINARY_DIR}/web_view_screenshots")

# deploy/slurm/siloflow-workers.sbatch on a real single-node Slurm started by the test in a
# network namespace of its own (root, slurm-wlm and munge; 77: cannot run here, with the reason).
siloflow_python_test(slurm_workers_resume_a_stopped_job slurm/slurm_workers_test.py slurm 900
  "${siloflowd};${worker};${cli};SILOFLOW_SBATCH=${PROJECT_SOURCE_DIR}/deploy/slurm/siloflow-workers.sbatch")
