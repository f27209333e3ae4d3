#!/usr/bin/env bash
# fassmc as another CMake project sees it. Installs the build tree into a
# temporary prefix and checks, from there:
#   - every header of src/, tuning/ and identification/ is installed, with
#     the generated ones (a missing one fails here, used or not);
#   - examples/downstream, a project of its own, finds the package (its core
#     alone, without Ceres), builds its own controller and runs the paper's
#     scenario with it (it exits 1 when the controller does not track the
#     circle);
#   - the installed fassmc runs the paper's scenario from
#     experiments/paper/paper.json and gets the computed-torque metrics the
#     example got by building that scenario in C++;
#   - tests/install/headers compiles every installed header with only what
#     the package config finds, and links a function of each library.
# Usage: downstream_test.sh BUILD_DIR SOURCE_DIR CMAKE CXX_COMPILER CONFIG GENERATOR
set -euo pipefail
build=$1 source=$2 cmake=$3 cxx=$4 config=$5 generator=$6
work=$(mktemp -d "${TMPDIR:-/tmp}/fassmc-install-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

fail() { echo "install test: $*" >&2; exit 1; }
# Runs a command with its output in a log, shown when it fails.
logged() {
  local log=$1; shift
  "$@" >"$log" 2>&1 || { cat "$log" >&2; fail "failed: $*"; }
}

start=$SECONDS
logged "$work/install.log" "$cmake" --install "$build" --prefix "$prefix" --config "$config"
echo "install test: installed into $prefix"

# The headers: every one of the source tree's, and the two generated ones.
expected=$( (cd "$source/src" && find . -name '*.h'; cd "$source" && find tuning identification -name '*.h' | sed 's|^|./|';
             echo ./models/mechanism_list.h; echo ./common/version.h) | sed 's|^\./||' | sort)
installed=$(cd "$prefix/include/fassmc" && find . -name '*.h' | sed 's|^\./||' | sort)
diff <(echo "$expected") <(echo "$installed") >"$work/headers.diff" ||
  { cat "$work/headers.diff" >&2; fail "installed headers (>) differ from the source tree's (<)"; }
for f in lib/cmake/fassmc/fassmcConfig.cmake lib/cmake/fassmc/fassmcConfigVersion.cmake bin/fassmc share/doc/fassmc/LICENSE; do
  [[ -e $prefix/$f ]] || fail "$f is not installed"
done

# Configures and builds the project SOURCE in BINARY against the prefix
# alone: the package registry is off, and the fassmc found must be the one
# just installed.
build_project() {
  local src=$1 bin=$2
  logged "$bin.configure.log" "$cmake" -S "$src" -B "$bin" -G "$generator" -DCMAKE_BUILD_TYPE="$config" \
    -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  grep -q "^fassmc_DIR:PATH=$prefix/" "$bin/CMakeCache.txt" ||
    fail "$src found another fassmc: $(grep '^fassmc_DIR' "$bin/CMakeCache.txt")"
  logged "$bin.build.log" "$cmake" --build "$bin" --config "$config"
}

build_project "$source/examples/downstream" "$work/downstream"
# It asks for the core alone, which needs no Ceres: the config does not look for it.
! grep -q '^Ceres_DIR:' "$work/downstream/CMakeCache.txt" || fail "the core alone made the config look for Ceres"
example=$(find "$work/downstream" -name paper_pd -type f -perm -u+x | head -1)
[[ -n $example ]] || fail "no paper_pd built"
"$example" | tee "$work/example.out" || fail "examples/downstream failed (exit status ${PIPESTATUS[0]})"

# The example's scenario is paper.json's: fassmc's computed torque on both
# gives the same planar RMS (to the 1e-4 mm the example prints).
logged "$work/cli.log" "$prefix/bin/fassmc" simulate --config "$source/experiments/paper/paper.json" \
  --controller computed_torque --out "$work/cli" --no-figures --quiet
cli=$(python3 -c 'import json, sys; print("%.4f" % (1e3 * json.load(open(sys.argv[1]))["planar_error_m"]["rms"]))' \
        "$work/cli/metrics.json")
mine=$(sed -n 's/^computed_torque .*planar RMS \([0-9.]*\) mm.*/\1/p' "$work/example.out")
[[ -n $mine && $mine == "$cli" ]] ||
  fail "computed torque: planar RMS ${mine:-?} mm in the example, $cli mm by fassmc simulate on paper.json"
echo "install test: fassmc simulate on paper.json agrees (computed torque, planar RMS $cli mm)"

build_project "$source/tests/install/headers" "$work/headers"
"$(find "$work/headers" -name installed_headers -type f -perm -u+x | head -1)" || fail "tests/install/headers failed"
echo "install test: passed in $((SECONDS - start)) s"
