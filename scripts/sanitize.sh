#!/usr/bin/env bash
# The whole test suite built with AddressSanitizer and UndefinedBehaviorSanitizer
# (GCC, -O1) in a second build folder, build-asan/ or $FASSMC_ASAN_BUILD_DIR.
# Any report fails the run: UBSan aborts on its first finding, ASan on a bad
# access, LeakSanitizer on a leak at exit.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${FASSMC_ASAN_BUILD_DIR:-$root/build-asan}
jobs=${FASSMC_JOBS:-$(nproc)}
"$root/scripts/install-deps.sh"
mkdir -p "$build"
echo "sanitize: configuring $build (ASan + UBSan)"
# Without MPI: Open MPI's own allocations would be reported as leaks. The
# study's scheduler runs here on local threads; its MPI path is tested by the
# normal build (mpirun -n 2).
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=None -DFASSMC_SANITIZE=ON -DFASSMC_WITH_MPI=OFF -DFASSMC_BUILD_BENCHMARKS=OFF \
  >"$build/configure.log" 2>&1 || {
  cat "$build/configure.log" >&2
  exit 1
}
start=$SECONDS
cmake --build "$build" -j "$jobs"
echo "sanitize: built in $((SECONDS - start)) s"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
# Left out: the five tests that compare gradients by forward-mode Jets over
# the whole 7 s paper scenario (up to 41 tunables). Instrumented they take
# 100 to 300 s each (measured 2026-12-16), which would put CI past its time;
# the adjoint, the Jets and the loop run under the sanitizers in the shorter
# gradient tests (five-bar, noise and torque limit, checkpointing, 125 rules).
slow="AdjointTest.EqualsForwardModeAndCentralDifferencesOnTheSmoothWorstCase|AdjointTest.EqualsForwardModeOnThePaperScenario"
slow+="|AdjointTest.AWrongStageDerivativeFailsTheCheck|TuningTest.GradientEqualsCentralDifferencesOnThePaperScenario"
slow+="|TuningCliTest.GradcheckWritesTheTableAndAgrees"
# And the study run five ways to compare their fronts byte for byte (115 s
# instrumented, measured 2026-12-18): the scheduler, the records and the
# resume run under the sanitizers in the stopped-and-resumed study and the
# multistart tune.
slow+="|StudyTest.EveryWayOfRunningGivesOneFront"
# And, for another reason, the install test: the project it builds against
# the installed libraries, instrumented here, is compiled without the
# sanitizers and so cannot link them. The normal build runs it.
slow+="|InstallTest.DownstreamExampleBuildsAndRuns"
# And the URDF twins' script: instrumented, each of its two gradchecks takes
# about 5 minutes (measured 2026-12-25; its comparisons and the 3-RRR's
# gradcheck ran clean). The twins' models run under the sanitizers in
# io_test (1,000 states each) and the typed model tests.
slow+="|urdf_twins_test"
cd "$build"
start=$SECONDS
ctest --output-on-failure -j "$jobs" --timeout 1200 -E "^($slow)\$"

echo "sanitize: tests passed in $((SECONDS - start)) s"
