#!/usr/bin/env bash
# The paper tuning job: smc, smc_bl, sync_smc and fassmc tuned on the paper's
# scenario with the same cost, scenarios and budget, then validated on
# held-out scenarios (docs/tuning.md).
# Usage: experiments/paper/tuning/run.sh BUILD_DIR OUT_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
exec "$here/../../../scripts/tune-and-validate.sh" "$here" "${1:?build directory}" "${2:?output directory}"
