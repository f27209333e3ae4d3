#!/usr/bin/env bash
# Exported .fis files in GNU Octave's fuzzy-logic-toolkit (readfis, evalfis),
# the reference implementation of the format on this machine: for each of
# the four kinds of FASSMC fuzzy system (grid or per-joint, Gaussian or
# triangular), a 2 s paper run's fuzzy_final.json is exported, evaluated on
# random inputs (half of them outside the centres) by fassmc fuzzy-eval and by
# Octave, and the largest difference printed. Exits 1 when one exceeds 1e-12.
# Installs octave and the toolkit when missing; uses the build in build/ (or
# $FASSMC_BUILD_DIR), built by scripts/build.sh. ROWS (default 200) inputs
# each; Octave takes about 0.1 s a row for 125 rules.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${FASSMC_BUILD_DIR:-$root/build}
rows=${ROWS:-200}
"$root/scripts/install-deps.sh" octave octave-fuzzy-logic-toolkit
fassmc="$build/fassmc"
[[ -x $fassmc ]] || { echo "check-fuzzy-octave: no $fassmc; run scripts/build.sh first" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
status=0
for structure in grid per_joint; do
  for membership in gaussian triangular; do
    case=$work/$structure-$membership
    mkdir -p "$case"
    python3 - "$root/experiments/paper/paper.json" "$case/s.json" "$structure" "$membership" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
c = j.pop("controllers")["fassmc"]
c["type"] = "fassmc"
c["fuzzy"].update({"structure": sys.argv[3], "membership": sys.argv[4]})
j["controller"] = c
j["sim"]["duration"] = 2.0
json.dump(j, open(sys.argv[2], "w"), indent=2)
PY
    "$fassmc" simulate --config "$case/s.json" --out "$case/run" --no-figures --quiet
    "$fassmc" export-fuzzy --in "$case/run/fuzzy_final.json" --out "$case/f.fis" --quiet
    python3 - "$case/in.csv" "$rows" <<'PY'
import random, sys
random.seed(7)
with open(sys.argv[1], "w") as f:
    f.write("s1,s2,s3\n")
    for _ in range(int(sys.argv[2])):
        f.write(",".join(repr(random.uniform(-1.5, 1.5)) for _ in range(3)) + "\n")  # centres on [-0.5, 0.5]
PY
    "$fassmc" fuzzy-eval --fis "$case/f.fis" --in "$case/in.csv" --out "$case/fassmc.csv" --quiet
    (cd "$case" && octave-cli -q --eval "
      pkg load fuzzy-logic-toolkit
      fis = readfis('f.fis');
      y = evalfis(dlmread('in.csv', ',', 1, 0), fis);
      f = fopen('octave.csv', 'w'); fprintf(f, 'u1,u2,u3\n'); fprintf(f, '%.17g,%.17g,%.17g\n', y'); fclose(f);" \
      2>&1 | grep -v "ignoring const execution_exception" || true)
    python3 - "$case/fassmc.csv" "$case/octave.csv" "$case/in.csv" "$structure $membership" <<'PY' || status=1
import csv, sys
a = list(csv.reader(open(sys.argv[1])))[1:]
b = list(csv.reader(open(sys.argv[2])))[1:]
x = list(csv.reader(open(sys.argv[3])))[1:]
assert len(a) == len(b) == len(x), "row counts differ"
inside = outside = 0.0
for ra, rb, rx in zip(a, b, x):
    d = max(abs(float(p) - float(q)) for p, q in zip(ra, rb))
    if all(abs(float(v)) <= 0.5 for v in rx):
        inside = max(inside, d)
    else:
        outside = max(outside, d)
print(f"  {sys.argv[4]:<22} {len(a)} inputs: largest |u_fassmc - u_octave| {inside:.2g} inside, {outside:.2g} outside the centres")
sys.exit(0 if max(inside, outside) <= 1e-12 else 1)
PY
  done
done
exit $status
