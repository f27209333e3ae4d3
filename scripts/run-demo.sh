#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main jobs on the paper's
# scenario (docs/model.md#the-papers-scenario), writing to runs/ (or the directory given as the
# first argument):
#   1. the comparison of smc, smc_bl, sync_smc, FASSMC and computed torque with
#      reasoned default gains (runs/paper/), printing its summary table;
#   2. the tuning job: the four sliding-mode controllers tuned with the same
#      cost, scenarios and budget (runs/tuning/gains/), then validated on
#      held-out scenarios with CVODE and a Monte Carlo (runs/tuning/validation/),
#      printing the validation table;
#   3. identification (runs/identification/): an excitation design, logs
#      recorded on a plant that differs from the nominal robot (clean and with
#      sensor noise), the robot identified from each and checked on a held-out
#      log, then FASSMC tuned on the identified robot and on the nominal one
#      and both validated on the true plant;
#   4. the Delta's pick-and-place cycle with a payload its model does not
#      know, every controller with reasoned gains (runs/delta/);
#   5. identification on the Delta (runs/delta/identification/): a log of a
#      Delta whose every parameter is moved, clean and noisy, identified with
#      every parameter free, against the closed forms of what it determines;
#   6. a robot read from a URDF file that no hand-written mechanism covers,
#      the planar 3-PRR (runs/3prr/), every controller with reasoned gains.
# Under a minute on two cores once built.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:-$root/runs}
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
build=${FASSMC_BUILD_DIR:-$root/build}
echo
"$build/fassmc" compare --config "$root/experiments/paper/paper.json" --out "$out/paper"
echo
"$root/experiments/paper/tuning/run.sh" "$build" "$out/tuning"
echo
"$root/experiments/paper/identification/run.sh" "$build" "$out/identification"
echo
"$build/fassmc" compare --config "$root/experiments/delta/delta.json" --out "$out/delta"
echo
"$root/experiments/delta/identification/run.sh" "$build" "$out/delta/identification"
echo
"$build/fassmc" compare --config "$root/experiments/3prr/3prr.json" --out "$out/3prr"
