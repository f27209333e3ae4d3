#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite through ctest.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
build=${FASSMC_BUILD_DIR:-$root/build}
cd "$build"
ctest --output-on-failure -j "${FASSMC_JOBS:-$(nproc)}" --timeout 600
