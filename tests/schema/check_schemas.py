#!/usr/bin/env python3
"""Every config shipped in experiments/ and tests/, and every kind of file fassmc
writes for another command to read, validates against the JSON Schema that
`fassmc schema NAME` prints; broken configs do not. The validator is an
independent implementation (python3-jsonschema, draft 2020-12).

Usage: check_schemas.py FASSMC_BINARY SOURCE_DIR WORK_DIR
Prints one line per check and a closing 'N passed, N failed' line; exits 1 on
any failure."""

import copy
import json
import os
import subprocess
import sys
import time

from jsonschema import Draft202012Validator

fassmc, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)

KINDS = ["scenario", "tuning", "validation", "study", "identify", "robot", "gain-set", "trajectory",
         "fuzzy-snapshot", "tune-checkpoint", "tune-starts-checkpoint", "tune-progress", "gradcheck",
         "metrics", "manifest", "identification", "excitation",
         "study-meta", "calibration", "study-request", "study-record", "front", "scaling"]
# Each shipped config and the kind of file it is.
SHIPPED = {
    "experiments/paper/paper.json": "scenario",
    "experiments/five_bar/five_bar.json": "scenario",
    "experiments/five_bar/five_bar_urdf.json": "scenario",
    "experiments/paper/3rrr_urdf.json": "scenario",
    "experiments/delta/delta_urdf.json": "scenario",
    "experiments/3prr/3prr.json": "scenario",
    "experiments/3prr/tuning/smc.json": "tuning",
    "experiments/3prr/tuning/smc_bl.json": "tuning",
    "experiments/3prr/tuning/sync_smc.json": "tuning",
    "experiments/3prr/tuning/fassmc.json": "tuning",
    "experiments/3prr/tuning/validate.json": "validation",
    "experiments/delta/delta.json": "scenario",
    "experiments/delta/tuning/smc.json": "tuning",
    "experiments/delta/tuning/smc_bl.json": "tuning",
    "experiments/delta/tuning/sync_smc.json": "tuning",
    "experiments/delta/tuning/fassmc.json": "tuning",
    "experiments/delta/tuning/validate.json": "validation",
    "experiments/delta/identification/record.json": "scenario",
    "experiments/delta/identification/record_noisy.json": "scenario",
    "experiments/delta/identification/heldout_trajectory.json": "trajectory",
    "experiments/delta/identification/identify_noisy.json": "identify",
    "experiments/paper/identification/record.json": "scenario",
    "experiments/paper/identification/record_noisy.json": "scenario",
    "experiments/paper/identification/record_robot.json": "scenario",
    "experiments/paper/identification/compare_models.json": "scenario",
    "experiments/paper/identification/heldout_trajectory.json": "trajectory",
    "experiments/paper/identification/identify_noisy.json": "identify",
    "experiments/paper/identification/identify_robot.json": "identify",
    "experiments/paper/identification/identify_output_error.json": "identify",
    "experiments/paper/identification/tune_fassmc.json": "tuning",
    "experiments/paper/identification/validate.json": "validation",
    "experiments/paper/tuning/smc.json": "tuning",
    "experiments/paper/tuning/smc_bl.json": "tuning",
    "experiments/paper/tuning/sync_smc.json": "tuning",
    "experiments/paper/tuning/fassmc.json": "tuning",
    "experiments/paper/tuning/validate.json": "validation",
    "tests/regression/smc_bl_short.json": "tuning",
    "experiments/paper/study/default.json": "study",
    "tests/regression/study_short.json": "study",
}

passed, failed = 0, 0


def check(ok, what):
    global passed, failed
    print(("ok      " if ok else "FAILED  ") + what)
    if ok:
        passed += 1
    else:
        failed += 1


def run(*args):
    return subprocess.run([fassmc, *args], check=True, capture_output=True, text=True).stdout


def errors(kind, document):
    return [e.message for e in validators[kind].iter_errors(document)]


validators = {}
for kind in KINDS:
    schema = json.loads(run("schema", kind))
    Draft202012Validator.check_schema(schema)  # the schema itself is well formed
    validators[kind] = Draft202012Validator(schema)
check(True, "every kind's schema is a valid draft 2020-12 schema")

# Every config shipped with the project.
listed = set(SHIPPED)
for root in ("experiments", "tests"):
    for directory, _, files in os.walk(os.path.join(source, root)):
        if os.path.relpath(directory, source).startswith("tests/fuzz"):
            continue  # the fuzzers' seeds: bad input on purpose
        for name in files:
            rel = os.path.relpath(os.path.join(directory, name), source)
            if name.endswith(".json") and not name.endswith(".golden.json"):
                check(rel in listed, f"{rel} is listed with its kind")
for rel, kind in SHIPPED.items():
    with open(os.path.join(source, rel)) as f:
        e = errors(kind, json.load(f))
    check(not e, f"{rel} is a valid {kind} file" + ("" if not e else f": {e[0]}"))

# What fassmc writes: for other commands, the resolved config, a gain set, an
# identified robot, an excitation trajectory, a logger's format; and its
# results, the metrics, the manifest and ID.json (and below, a study folder's files).
paper = os.path.join(source, "experiments/paper/paper.json")
run("simulate", "--config", paper, "--controller", "fassmc", "--duration", "0.05", "--out",
    os.path.join(work, "sim"), "--no-figures", "--quiet")
with open(os.path.join(work, "sim/config.json")) as f:
    e = errors("scenario", json.load(f))
check(not e, "simulate's resolved config.json is a valid scenario" + ("" if not e else f": {e[0]}"))
with open(os.path.join(work, "sim/fuzzy_final.json")) as f:
    e = errors("fuzzy-snapshot", json.load(f))
check(not e, "simulate's fuzzy_final.json is a valid fuzzy-snapshot" + ("" if not e else f": {e[0]}"))
for name, kind in (("metrics.json", "metrics"), ("manifest.json", "manifest")):
    with open(os.path.join(work, "sim", name)) as f:
        e = errors(kind, json.load(f))
    check(not e, f"simulate's {name} is a valid {kind} file" + ("" if not e else f": {e[0]}"))
gains = os.path.join(work, "gains.json")
run("tune", "--config", os.path.join(source, "tests/regression/smc_bl_short.json"), "--out", gains, "--quiet")
with open(gains) as f:
    e = errors("gain-set", json.load(f))
check(not e, "tune's gain set is a valid gain-set" + ("" if not e else f": {e[0]}"))
# tune's other files: its --progress lines, a multistart's gain set, and the
# checkpoints of a search and of a multistart, taken from a tune killed once
# they hold something.
short = os.path.join(source, "tests/regression/smc_bl_short.json")
progress = os.path.join(work, "progress.jsonl")
run("tune", "--config", short, "--out", os.path.join(work, "gains_p.json"), "--progress", progress, "--quiet")
with open(progress) as f:
    e = [m for line in f for m in errors("tune-progress", json.loads(line))]
check(not e, "tune's --progress lines are valid tune-progress lines" + ("" if not e else f": {e[0]}"))
with open(short) as f:
    multi = json.load(f)
multi["tuning"]["starts"] = 2
multi["tuning"]["maxeval"] = 4
multi_file = os.path.join(work, "multi.json")
with open(multi_file, "w") as f:
    json.dump(multi, f)
run("tune", "--config", multi_file, "--out", os.path.join(work, "gains_m.json"), "--threads", "1", "--quiet")
with open(os.path.join(work, "gains_m.json")) as f:
    e = errors("gain-set", json.load(f))
check(not e, "a multistart tune's gain set is a valid gain-set" + ("" if not e else f": {e[0]}"))


def killed_checkpoint(config, out, holds):
    """The checkpoint of a tune killed (SIGKILL) once holds(checkpoint) is true."""
    checkpoint = out[:-len(".json")] + ".checkpoint.json"
    p = subprocess.Popen([fassmc, "tune", "--config", config, "--out", out, "--threads", "1", "--quiet"])
    c = None
    for _ in range(6000):
        try:
            with open(checkpoint) as f:
                c = json.load(f)
            if holds(c):
                break
        except (OSError, ValueError):
            pass
        time.sleep(0.02)
    p.kill()
    p.wait()
    return c


multi["tuning"]["starts"] = 4
multi["tuning"]["maxeval"] = 15
with open(multi_file, "w") as f:
    json.dump(multi, f)
for kind, config, out, holds in [
        ("tune-checkpoint", short, "k1.json", lambda c: len(c.get("evaluations", [])) >= 5),
        ("tune-starts-checkpoint", multi_file, "k2.json", lambda c: len(c.get("finished", [])) >= 1)]:
    c = killed_checkpoint(config, os.path.join(work, out), holds)
    e = ["no checkpoint was written"] if c is None else errors(kind, c)
    check(not e, f"a killed tune's checkpoint is a valid {kind}" + ("" if not e else f": {e[0]}"))
grad = os.path.join(work, "grad.json")
run("gradcheck", "--config", short, "--out", grad)
with open(grad) as f:
    e = errors("gradcheck", json.load(f))
check(not e, "gradcheck's report is a valid gradcheck file" + ("" if not e else f": {e[0]}"))
excite = os.path.join(work, "excite.json")
run("excite", "--robot", paper, "--out", excite, "--max-evaluations", "20", "--quiet")
with open(excite) as f:
    e = errors("trajectory", json.load(f))
check(not e, "excite's trajectory is a valid trajectory file" + ("" if not e else f": {e[0]}"))
with open(excite) as f:
    e = errors("excitation", json.load(f))
check(not e, "excite's trajectory is a valid excitation file" + ("" if not e else f": {e[0]}"))
run("simulate", "--config", os.path.join(source, "experiments/paper/identification/record.json"), "--trajectory", excite,
    "--duration", "3", "--out", os.path.join(work, "rec"), "--no-figures", "--quiet")
robot = os.path.join(work, "robot.json")
run("identify", "--robot", paper, "--log", os.path.join(work, "rec/recording.csv"), "--out",
    os.path.join(work, "id.json"), "--out-robot", robot, "--no-figures", "--quiet")
with open(robot) as f:
    e = errors("robot", json.load(f))
check(not e, "identify's robot is a valid robot file" + ("" if not e else f": {e[0]}"))
with open(os.path.join(work, "id.json")) as f:
    e = errors("identification", json.load(f))
check(not e, "identify's ID.json is a valid identification file" + ("" if not e else f": {e[0]}"))
run("simulate", "--config", os.path.join(source, "experiments/paper/identification/record_robot.json"), "--trajectory",
    excite, "--duration", "1", "--out", os.path.join(work, "rec_robot"), "--no-figures", "--quiet")
with open(os.path.join(work, "rec_robot/recording_format.json")) as f:
    e = errors("identify", json.load(f))
check(not e, "simulate's recording_format.json is a valid identify config" + ("" if not e else f": {e[0]}"))

# A study folder's files: a small study, one budget of each kind, one point per controller.
with open(os.path.join(source, "tests/regression/study_short.json")) as f:
    small = json.load(f)
small["study"]["sweep"]["points"] = 1
small["study"]["sweep"]["to"] = small["study"]["sweep"]["from"]
small["study"]["starts"] = 1
small["study"]["budgets"] = [{"name": "evaluations", "evaluations": 2}, {"name": "time", "seconds": 0.05}]
small["study"]["validation"]["monte_carlo"]["samples"] = 1
small_file = os.path.join(work, "small_study.json")
with open(small_file, "w") as f:
    json.dump(small, f)
study_dir = os.path.join(work, "study")
subprocess.run(["rm", "-rf", study_dir], check=True)
run("study", "--config", small_file, "--out", study_dir, "--threads", "1", "--no-figures", "--quiet")
study_files = {"study.json": "study-meta", "calibration.json": "calibration", "front.json": "front",
               "scaling.json": "scaling"}
for directory, _, files in os.walk(os.path.join(study_dir, "jobs")):
    for name in files:
        study_files[os.path.relpath(os.path.join(directory, name), study_dir)] = "study-record"
for rel, kind in sorted(study_files.items()):
    with open(os.path.join(study_dir, rel)) as f:
        e = errors(kind, json.load(f))
    check(not e, f"study's {rel} is a valid {kind}" + ("" if not e else f": {e[0]}"))
check(len(study_files) == 4 + 2 * 2 * 2, "the study wrote a record per job")
check(not errors("study-request", {"kind": "validate", "controller": 0, "weight": 0, "evaluations": 2, "start": 0,
                                   "values": [1.0]}), "a validation request is a valid study-request")
check(bool(errors("study-request", {"kind": "simulate"})), "a request of an unknown kind is rejected")
with open(os.path.join(study_dir, "front.json")) as f:
    front = json.load(f)
front["budgets"][0]["controllers"][0]["points"][0]["colour"] = "red"
check(bool(errors("front", front)), "a front.json point with an unknown key is rejected")

# A file may name its schema for an editor; fassmc and the schema accept that.
with open(paper) as f:
    named = {"$schema": "scenario.schema.json", **json.load(f)}
check(not errors("scenario", named), "a scenario naming its $schema is valid")
named_file = os.path.join(work, "named.json")
with open(named_file, "w") as f:
    json.dump(named, f)
run("simulate", "--config", named_file, "--controller", "smc", "--duration", "0.01", "--out", os.path.join(work, "named"),
    "--no-figures", "--quiet")
check(True, "fassmc reads a scenario naming its $schema")

# Broken configs must fail, so the check can fail.
with open(paper) as f:
    base = json.load(f)
broken = {
    "a mass given as a string": lambda j: j["robot"].__setitem__("m1", "heavy"),
    "a negative mass": lambda j: j["robot"].__setitem__("m1", -1.0),
    "an unknown key": lambda j: j.__setitem__("colour", "red"),
    "an unknown mechanism": lambda j: j["robot"].__setitem__("type", "stewart"),
    "an unknown integrator": lambda j: j["sim"].__setitem__("integrator", "euler"),
    "a key of another trajectory type": lambda j: j["trajectory"].__setitem__("move_time", 1),
    "a gain of another controller": lambda j: j["controllers"]["fassmc"].__setitem__("K", [1, 1, 1]),
    "a non-positive width": lambda j: j["controllers"]["fassmc"]["fuzzy"].__setitem__("range", 0),
}
for what, change in broken.items():
    j = copy.deepcopy(base)
    change(j)
    check(bool(errors("scenario", j)), f"a scenario with {what} is rejected")
check(bool(errors("identify", {"method": "least_squares"})), "an identify file with an unknown method is rejected")
check(bool(errors("tuning", {k: v for k, v in base.items()})), "a tuning file without `tuning` is rejected")

# An unknown kind is bad input: exit status 2 and one line naming it.
bad = subprocess.run([fassmc, "schema", "scenery"], capture_output=True, text=True)
check(bad.returncode == 2 and bad.stderr.count("\n") == 1 and "scenery" in bad.stderr,
      "fassmc schema with an unknown kind exits 2 naming it")

print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
