cmake_minimum_required(VERSION 3.25)
project(siloflow VERSION 0.1.4 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SILOFLOW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SILOFLOW_NATIVE "Tune for this machine's CPU (-march=native); results stay bitwise reproducible only on the same CPU family" OFF)
option(SILOFLOW_BUILD_TESTS "Build the tests" ON)
option(SILOFLOW_BUILD_BENCH "Build the benchmarks" ON)
option(SILOFLOW_FUZZ "Build the libFuzzer targets (clang; with ASan and UBSan)" OFF)
option(SILOFLOW_TSAN "Build with ThreadSanitizer" OFF)

# Reproducibility: a run's trajectory must not depend on whether the compiler fused a multiply-add,
# so that the same seed gives the same numbers on every worker built from this tree.
add_compile_options(-ffp-contract=off)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3)
endif()
if(SILOFLOW_NATIVE)
  add_compile_options(-march=native)
endif()
if(SILOFLOW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SILOFLOW_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(SILOFLOW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SILOFLOW_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings are errors on our own targets; generated code gets its own target without them.
function(siloflow_warnings target)
  # -Wrestrict is off: GCC 12 at -O3 reports std::string concatenations falsely (GCC bug 105329).
  # -Wpsabi is off: it notes that 32-byte SIMD lanes (core/dem/simd.h) would pass differently
  # between compilers without AVX; they never cross a library boundary.
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror -Wno-psabi)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
endfunction()

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 CONFIG REQUIRED)

set(SILOFLOW_ENGINE_VERSION "${PROJECT_VERSION}")
# Part of every job key: identical work is only identical for the same engine.
add_compile_definitions(SILOFLOW_ENGINE_VERSION="${SILOFLOW_ENGINE_VERSION}")

# The core (DEM engine, measurements, run protocol) depends on nothing of the service.
add_subdirectory(core/dem)
add_subdirectory(core/measure)
add_subdirectory(core/protocol)
# The service: API messages, the store, the conversions between them and the core, and the three
# programs.
add_subdirectory(proto)
add_subdirectory(storage)
add_subdirectory(wire)
add_subdirectory(server)
add_subdirectory(worker)
add_subdirectory(client)

if(SILOFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SILOFLOW_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SILOFLOW_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
