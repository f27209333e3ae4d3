#!/usr/bin/env bash
# Configures and builds the project (Release, Ninja) into build/ or $FASSMC_BUILD_DIR;
# the benchmark binary too with FASSMC_BUILD_BENCHMARKS=ON (CI builds it).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${FASSMC_BUILD_DIR:-$root/build}
jobs=${FASSMC_JOBS:-$(nproc)}
mkdir -p "$build"
echo "build: configuring $build (Release)"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DFASSMC_BUILD_BENCHMARKS="${FASSMC_BUILD_BENCHMARKS:-OFF}" >"$build/configure.log" 2>&1 || {
  cat "$build/configure.log" >&2
  exit 1
}
cmake --build "$build" -j "$jobs"
