#!/usr/bin/env bash
# Identify, tune, validate: design an excitation, record logs on a plant whose
# parameters differ from the nominal robot (with and without sensor noise),
# identify the robot from each and predict a held-out log, then tune FASSMC
# on the identified robot and on the nominal one and validate both on the
# true plant.
# Usage: experiments/paper/identification/run.sh BUILD_DIR OUT_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build=${1:?build directory}
out=${2:?output directory}
fassmc="$build/fassmc"
mkdir -p "$out"

"$here/../../../scripts/record-identification.sh" "$here" "$build" "$out"

echo "== identification"
"$fassmc" identify --robot "$here/record.json" --log "$out/record/excite/recording.csv" \
  --validate "$out/record/heldout/recording.csv" --out "$out/id_clean.json" --out-robot "$out/robot_clean.json"
"$fassmc" identify --robot "$here/record.json" --log "$out/record_noisy/excite/recording.csv" \
  --config "$here/identify_noisy.json" --validate "$out/record_noisy/heldout/recording.csv" \
  --out "$out/id_noisy.json" --out-robot "$out/robot_noisy.json"
"$fassmc" identify --robot "$here/record.json" --log "$out/record_noisy/excite/recording.csv" \
  --config "$here/identify_output_error.json" --validate "$out/record_noisy/heldout/recording.csv" \
  --out "$out/id_noisy_output_error.json" --quiet

echo "== identification from a logger's file (500 Hz, 20 % jitter, five 50 ms dropouts, 2^17-count encoders, currents, no velocities)"
"$fassmc" simulate --config "$here/record_robot.json" --trajectory "$out/excite.json" --out "$out/record_robot/excite" --no-figures --quiet
"$fassmc" simulate --config "$here/record_robot.json" --trajectory "$here/heldout_trajectory.json" --out "$out/record_robot/heldout" --no-figures --quiet
head -4 "$out/record_robot/excite/recording.csv" | sed 's/^/  /'
"$fassmc" identify --robot "$here/record.json" --log "$out/record_robot/excite/recording.csv" \
  --config "$here/identify_robot.json" --validate "$out/record_robot/heldout/recording.csv" \
  --out "$out/id_robot.json" --out-robot "$out/robot_from_logger.json" 2>/dev/null
python3 - "$out/id_robot.json" <<'PY'
import json, sys
pre = json.load(open(sys.argv[1]))["preprocessing"]
print("  preprocessing:", pre["description"])
for g in pre["gaps"]:
    print(f"  gap at {g['t']:.3f} s, {1e3 * g['duration_s']:.1f} ms: {g['handled']}")
PY

echo "== the model alone: the same gains with the nominal and with the identified robot as model, on the true plant"
"$fassmc" compare --config "$here/compare_models.json" --out "$out/model_nominal" --no-figures --quiet
"$fassmc" compare --config "$here/compare_models.json" --robot "$out/robot_noisy.json" --out "$out/model_identified" --no-figures --quiet
for model in nominal identified; do
  echo "-- $model model"
  grep '^| ' "$out/model_$model/summary.md"
done

echo "== tuning FASSMC on the identified robot (from the noisy log) and on the nominal one"
"$fassmc" tune --config "$here/tune_fassmc.json" --robot "$out/robot_noisy.json" --out "$out/gains_identified.json" --quiet
"$fassmc" tune --config "$here/tune_fassmc.json" --out "$out/gains_nominal.json" --quiet

echo "== validation on the true plant"
"$fassmc" validate --config "$here/validate.json" --gains "$out/gains_identified.json" "$out/gains_nominal.json" \
  --out "$out/validation" --quiet
cat "$out/validation/summary.md"
