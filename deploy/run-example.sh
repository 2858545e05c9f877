#!/usr/bin/env bash
# Installs what the build needs, builds siloflow, and runs one small discharge in this process:
# an 8 cm silo with a 1.5 cm orifice, 2000 beads kept steady by reinjection, 16 flow-rate blocks.
# About a minute on 2 cores. Extra arguments go to `siloflow run` (try --json).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
# clang: its kernels run 3-4 % faster than GCC 12's, to the same bits (bench/RESULTS.md).
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build build -j "$(nproc 2>/dev/null || echo 2)" --target siloflow
exec ./build/client/siloflow run --width 8cm --radius 0.75cm --beads 2000 --reinject --blocks 16 "$@"
