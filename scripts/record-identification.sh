#!/usr/bin/env bash
# The recording half of an identification job: an excitation design for the
# job's robot, then 12 s along it and 8 s of the held-out trajectory, each
# clean and with sensor noise. JOB_DIR holds record.json, record_noisy.json
# and heldout_trajectory.json; writes OUT_DIR/excite.json and
# OUT_DIR/{record,record_noisy}/{excite,heldout}/recording.csv.
# Usage: scripts/record-identification.sh JOB_DIR BUILD_DIR OUT_DIR
set -euo pipefail
job=${1:?job directory}
build=${2:?build directory}
out=${3:?output directory}
fassmc="$build/fassmc"
mkdir -p "$out"

echo "== excitation design"
"$fassmc" excite --robot "$job/record.json" --out "$out/excite.json" --max-evaluations 800 --quiet
grep -E '"(condition_number|initial_condition_number|evaluations|seconds)"' "$out/excite.json" | sed 's/^ */  /'

echo "== recordings (12 s excitation, 8 s held out; clean and noisy)"
for kind in record record_noisy; do
  "$fassmc" simulate --config "$job/$kind.json" --trajectory "$out/excite.json" --out "$out/$kind/excite" --no-figures --quiet
  "$fassmc" simulate --config "$job/$kind.json" --trajectory "$job/heldout_trajectory.json" --out "$out/$kind/heldout" --no-figures --quiet
done
