#!/usr/bin/env bash
# The paper job: tune smc, smc_bl, sync_smc and fassmc with the same cost,
# scenarios and evaluation budget, then validate the four gain sets on
# held-out scenarios with CVODE and a Monte Carlo over the plant.
# Usage: experiments/tuning/run.sh BUILD_DIR OUT_DIR [JOB_DIR]
# JOB_DIR (default this folder) holds smc.json, smc_bl.json, sync_smc.json,
# fassmc.json and validate.json: experiments/delta/tuning/ is the Delta's.
set -euo pipefail
here=$(cd "${3:-$(dirname "${BASH_SOURCE[0]}")}" && pwd)
build=${1:?build directory}
out=${2:?output directory}
mkdir -p "$out/gains"
for c in smc smc_bl sync_smc fassmc; do
  "$build/fassmc" tune --config "$here/$c.json" --out "$out/gains/$c.json"
done
"$build/fassmc" validate --config "$here/validate.json" \
  --gains "$out/gains/smc.json" "$out/gains/smc_bl.json" "$out/gains/sync_smc.json" "$out/gains/fassmc.json" \
  --out "$out/validation" --quiet
cat "$out/validation/summary.md"
