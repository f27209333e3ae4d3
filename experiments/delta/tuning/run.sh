#!/usr/bin/env bash
# The Delta's tuning job: smc, smc_bl, sync_smc and fassmc tuned on the
# pick-and-place cycle with its payload (the same cost, scenarios and budget
# for all four), then validated on held-out scenarios with CVODE and a Monte
# Carlo (docs/tuning.md).
# Usage: experiments/delta/tuning/run.sh BUILD_DIR OUT_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
exec "$here/../../../scripts/tune-and-validate.sh" "$here" "${1:?build directory}" "${2:?output directory}"
