#!/usr/bin/env bash
# Installs what the build needs, builds siloflow, and runs every test: the systemd units' check,
# the release build's unit, physics, integration, fault and Slurm tests, the unit tests and the
# service's integration tests again under AddressSanitizer + UndefinedBehaviorSanitizer, the
# threaded ones under ThreadSanitizer, and a short libFuzzer run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh --test
bash deploy/systemd/check-units.sh

jobs=$(nproc 2>/dev/null || echo 2)

# The release tree with clang, as deploy/run-example.sh builds it; the sanitizer trees below with
# GCC, so that both compilers' warnings (errors here) see the code.
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build build -j "$jobs"
# Unit tests side by side; the physics tests one at a time (each uses two threads).
ctest --test-dir build -L unit -j "$jobs" --output-on-failure
ctest --test-dir build -L physics --output-on-failure
# The service end to end (real processes on loopback), one test at a time.
ctest --test-dir build -L integration --output-on-failure
# The server or the workers SIGKILLed at random instants during a sweep, the network cut under a
# running job (bounded in count: minutes).
ctest --test-dir build -L fault --output-on-failure
# The Slurm array of workers on a real single-node Slurm: one task stopped, its job resumed.
ctest --test-dir build -L slurm --output-on-failure

# -O1, as the sanitizers' own documentation advises, asserts kept (the Debug configuration): at
# -O0 the engine's tests made the unit stage three times as long (tests/RELIABILITY.md).
cmake -S . -B build-asan -G Ninja -DCMAKE_CXX_COMPILER=g++ -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" -DSILOFLOW_SANITIZE=ON -DSILOFLOW_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j "$jobs" --target unit_tests siloflow
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan -L unit -j "$jobs" --output-on-failure
# The service's integration tests again, against the sanitized siloflowd and CLI. The worker stays
# the release build (its engine at -O0 under ASan is far too slow for these runs; the unit tests
# above run the engine under ASan); the local-workers test is left out, as it starts the workers
# that sit beside siloflowd.
cmake --build build-asan -j "$jobs" --target siloflowd
SILOFLOWD="$PWD/build-asan/server/siloflowd" SILOFLOW_CLI="$PWD/build-asan/client/siloflow" \
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  build/tests/integration_tests --gtest_filter=-Cluster.LocalWorkersRunJobsAndStopWithTheServer

# ThreadSanitizer over the engine's team of threads (1 and 2 threads bitwise the same, checkpoints)
# the server's store thread with its scheduler, its read pool beside the writer, and the web view's
# event streams. A report fails the run (exit status 66).
# Some kernels' address-space layout (vm.mmap_rnd_bits above 28) defeats GCC 12's TSan runtime:
# a two-line program says whether this host can run it at all.
tsan_probe=$(mktemp -d)
printf 'int main() { return 0; }\n' >"$tsan_probe/p.cc"
if g++ -fsanitize=thread "$tsan_probe/p.cc" -o "$tsan_probe/p" && "$tsan_probe/p"; then
  cmake -S . -B build-tsan -G Ninja -DCMAKE_CXX_COMPILER=g++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSILOFLOW_TSAN=ON -DSILOFLOW_BUILD_BENCH=OFF >/dev/null
  cmake --build build-tsan -j "$jobs" --target thread_tests
  TSAN_OPTIONS=halt_on_error=1 build-tsan/tests/thread_tests
else
  echo "test.sh: ThreadSanitizer cannot run on this host (vm.mmap_rnd_bits =" \
    "$(cat /proc/sys/vm/mmap_rnd_bits 2>/dev/null || echo unknown)); its run is skipped" >&2
fi
rm -rf "$tsan_probe"

# libFuzzer over request validation and spec canonicalisation (clang, with ASan and UBSan): 60 s,
# every input within 5 s. A longer run: the same binary with a larger -max_total_time.
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DSILOFLOW_FUZZ=ON -DSILOFLOW_BUILD_TESTS=OFF -DSILOFLOW_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j "$jobs" --target request_fuzzer
mkdir -p build-fuzz/corpus
build-fuzz/tests/fuzz/request_fuzzer -max_total_time=60 -timeout=5 -rss_limit_mb=2048 \
  -print_final_stats=1 build-fuzz/corpus
