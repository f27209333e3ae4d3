#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job: the paper's scenario
# (spec section 3) simulated in closed loop, writing a log, metrics and figures
# to runs/paper/ (or the directory given as the first argument).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:-$root/runs/paper}
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
build=${FASSMC_BUILD_DIR:-$root/build}
echo
"$build/fassmc" simulate --config "$root/experiments/paper/paper.json" --out "$out"
echo
echo "metrics ($out/metrics.json):"
cat "$out/metrics.json"
