#!/usr/bin/env bash
# Installs the Debian 12 packages that siloflow's build, tests and tools need (clang builds the
# release tree); `--test` adds those only the test suite uses (clang's runtime for libFuzzer,
# systemd-analyze for the units, Chromium and Selenium for the web view's browser test, a
# single-node Slurm for the workers' array).
# Idempotent: when everything is already there it prints nothing and does not touch apt.
set -euo pipefail

PACKAGES=(
  build-essential clang cmake ninja-build pkgconf
  libeigen3-dev libboost-math-dev
  libgrpc++-dev libgrpc-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libsqlite3-dev libspdlog-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev
  gnuplot-nox openssl libcpp-httplib-dev libjs-chart.js
  python3 python3-grpcio python3-protobuf python3-pandas python3-ase
)
if [ "${1:-}" = "--test" ]; then
  PACKAGES+=(libclang-rt-14-dev systemd chromium chromium-driver python3-selenium
    slurm-wlm munge iproute2)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "siloflow: installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
