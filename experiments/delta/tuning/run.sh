#!/usr/bin/env bash
# The Delta job: smc, smc_bl, sync_smc and fassmc tuned on the pick-and-place
# cycle with its payload (the same cost, scenarios and budget for all four),
# then validated on held-out scenarios with CVODE and a Monte Carlo; the
# paper job's script run on this folder's files.
# Usage: experiments/delta/tuning/run.sh BUILD_DIR OUT_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
exec "$here/../../tuning/run.sh" "${1:?build directory}" "${2:?output directory}" "$here"
