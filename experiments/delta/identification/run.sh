#!/usr/bin/env bash
# Identification on the Delta: design an excitation, record a log on a Delta
# whose every dynamic parameter differs from the nominal robot (clean and
# with sensor noise), identify the robot from the nominal guess with every
# parameter free, predict a held-out log, and compare what the data
# determines with the truth (the closed forms are in docs/delta.md).
# Usage: experiments/delta/identification/run.sh BUILD_DIR OUT_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build=${1:?build directory}
out=${2:?output directory}
fassmc="$build/fassmc"
mkdir -p "$out"

"$here/../../../scripts/record-identification.sh" "$here" "$build" "$out"

echo "== identification, every parameter free, from the nominal robot"
"$fassmc" identify --robot "$here/record.json" --log "$out/record/excite/recording.csv" \
  --validate "$out/record/heldout/recording.csv" --out "$out/id_clean.json" --out-robot "$out/robot_clean.json" --quiet
"$fassmc" identify --robot "$here/record.json" --log "$out/record_noisy/excite/recording.csv" \
  --config "$here/identify_noisy.json" --validate "$out/record_noisy/heldout/recording.csv" \
  --out "$out/id_noisy.json" --out-robot "$out/robot_noisy.json" --quiet

echo "== what the data determines, against the true robot"
python3 "$here/combinations.py" "$here/record.json" "$out/id_clean.json" "$out/robot_clean.json" \
  "$out/id_noisy.json" "$out/robot_noisy.json"
