#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job: the paper's
# comparison (spec section 3) of smc, smc_bl, sync_smc, FASSMC and computed
# torque on the paper scenario, writing logs, metrics, a summary table and
# figures to runs/paper/ (or the directory given as the first argument), and
# printing the summary.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:-$root/runs/paper}
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
build=${FASSMC_BUILD_DIR:-$root/build}
echo
"$build/fassmc" compare --config "$root/experiments/paper/paper.json" --out "$out"
