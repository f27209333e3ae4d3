#!/usr/bin/env bash
# The 3-PRR tuning job: smc, smc_bl, sync_smc and fassmc tuned with the paper
# job's cost, scenarios and budget, then validated on held-out scenarios
# (docs/urdf.md#tutorial-a-3-prr).
# Usage: experiments/3prr/tuning/run.sh BUILD_DIR OUT_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
exec "$here/../../../scripts/tune-and-validate.sh" "$here" "${1:?build directory}" "${2:?output directory}"
