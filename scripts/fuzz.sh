#!/usr/bin/env bash
# Fuzzes every reader of user files with libFuzzer, AddressSanitizer and
# UndefinedBehaviorSanitizer:
#   scripts/fuzz.sh [SECONDS per target, default 600] [TARGET ...]
# Targets: scenario tuning validation study identify robot gain_set trajectory csv_log
# (tests/fuzz/fuzz_readers.cc says what each reads and what counts as a finding).
# Builds with clang into build-fuzz/ (or $FASSMC_FUZZ_BUILD_DIR); each target
# starts from the shipped configs and the committed seeds (tests/fuzz/seeds),
# keeps its corpus in build-fuzz/corpus/TARGET between runs and writes what
# it finds to build-fuzz/findings/TARGET/. Exit status 1 when anything was found.
# FASSMC_FUZZ_SKIP_BUILD=1 runs the targets of an existing build as they are.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${FASSMC_FUZZ_BUILD_DIR:-$root/build-fuzz}
jobs=${FASSMC_JOBS:-$(nproc)}
all=(scenario tuning validation study identify robot gain_set trajectory csv_log fuzzy_snapshot fis fll)
case "${1:-}" in
  -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
esac
seconds=${1:-600}
if ! [[ $seconds =~ ^[0-9]+$ ]] || ((seconds < 1)); then
  echo "fuzz.sh: SECONDS must be a positive whole number, got '$seconds' (see --help)" >&2
  exit 2
fi
shift || true
targets=("$@")
((${#targets[@]})) || targets=("${all[@]}")
for t in "${targets[@]}"; do
  [[ " ${all[*]} " == *" $t "* ]] || { echo "fuzz.sh: unknown target '$t' (expected one of: ${all[*]})" >&2; exit 2; }
done

if [[ ${FASSMC_FUZZ_SKIP_BUILD:-0} != 1 ]]; then
"$root/scripts/install-deps.sh" clang libclang-rt-14-dev
flags="-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined"
mkdir -p "$build"
echo "fuzz: configuring $build (clang, libFuzzer, ASan + UBSan)"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="$flags" -DFASSMC_BUILD_FUZZERS=ON -DFASSMC_WITH_MPI=OFF -DFASSMC_BUILD_TESTS=OFF -DFASSMC_BUILD_BENCHMARKS=OFF \
  >"$build/configure.log" 2>&1 || { cat "$build/configure.log" >&2; exit 1; }
cmake --build "$build" -j "$jobs" --target "${targets[@]/#/fuzz_}"
fi

# The seeds of each target: shipped files it reads, and the committed ones.
seeds() {
  local e="$root/experiments" s="$root/tests/fuzz/seeds"
  case $1 in
    scenario) echo "$e/paper/paper.json $e/five_bar/five_bar.json $e/identification/record.json" \
                   "$e/identification/record_noisy.json $e/identification/record_robot.json" \
                   "$e/identification/compare_models.json $s/json/*" ;;
    tuning) echo "$e/tuning/fassmc.json $e/tuning/smc.json $e/tuning/smc_bl.json $e/tuning/sync_smc.json" \
                 "$root/tests/regression/smc_bl_short.json $e/identification/tune_fassmc.json $s/json/*" ;;
    validation) echo "$e/tuning/validate.json $e/identification/validate.json $s/validation/* $s/json/*" ;;
    study) echo "$e/study/default.json $root/tests/regression/study_short.json $s/json/*" ;;
    identify) echo "$e/identification/identify_noisy.json $e/identification/identify_output_error.json" \
                   "$e/identification/identify_robot.json $s/json/*" ;;
    robot) echo "$e/paper/paper.json $e/five_bar/five_bar.json $s/robot/* $s/json/*" ;;
    gain_set) echo "$s/gain_set/* $s/json/*" ;;
    trajectory) echo "$e/identification/heldout_trajectory.json $s/trajectory/* $s/json/*" ;;
    csv_log) echo "$s/csv_log/*" ;;
    fuzzy_snapshot) echo "$s/fuzzy_snapshot/* $s/json/*" ;;
    fis) echo "$s/fis/*" ;;
    fll) echo "$s/fll/*" ;;
  esac
}

found=0
summary=()
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t" findings="$build/findings/$t" log="$build/logs/$t.log"
  mkdir -p "$corpus" "$findings" "$build/logs"
  # Named by folder and file: two seeds may share a file name.
  for f in $(seeds "$t"); do cp "$f" "$corpus/$(basename "$(dirname "$f")")_$(basename "$f")"; done
  dict="$root/tests/fuzz/json.dict"
  [[ $t == csv_log ]] && dict="$root/tests/fuzz/csv.dict"
  [[ $t == fis || $t == fll ]] && dict="$root/tests/fuzz/fuzzy.dict"
  echo "fuzz: $t for $seconds s (log: $log)"
  status=0
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -dict="$dict" -artifact_prefix="$findings/" -print_final_stats=1 "$corpus" >"$log" 2>&1 || status=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  units=$(find "$corpus" -type f | wc -l)
  if ((status)); then
    found=1
    summary+=("$t: FINDING after $runs runs (exit $status): $(ls "$findings" | tr '\n' ' ')")
    grep -m3 -E "ERROR|runtime error|terminate|deadly" "$log" >&2 || true
  else
    summary+=("$t: $seconds s, $runs runs, corpus of $units, no finding")
  fi
done
echo
printf 'fuzz: %s\n' "${summary[@]}"
exit $found
