#!/usr/bin/env bash
# A tuning job: smc, smc_bl, sync_smc and fassmc tuned with the same cost,
# scenarios and evaluation budget, then the four gain sets validated on
# held-out scenarios with CVODE and a Monte Carlo over the plant.
# Usage: scripts/tune-and-validate.sh JOB_DIR BUILD_DIR OUT_DIR
# JOB_DIR holds smc.json, smc_bl.json, sync_smc.json, fassmc.json and
# validate.json (experiments/paper/tuning/, experiments/delta/tuning/).
set -euo pipefail
job=$(cd "${1:?job directory}" && pwd)
build=${2:?build directory}
out=${3:?output directory}
mkdir -p "$out/gains"
for c in smc smc_bl sync_smc fassmc; do
  "$build/fassmc" tune --config "$job/$c.json" --out "$out/gains/$c.json"
done
"$build/fassmc" validate --config "$job/validate.json" \
  --gains "$out/gains/smc.json" "$out/gains/smc_bl.json" "$out/gains/sync_smc.json" "$out/gains/fassmc.json" \
  --out "$out/validation" --quiet
cat "$out/validation/summary.md"
