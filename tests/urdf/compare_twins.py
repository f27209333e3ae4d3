#!/usr/bin/env python3
"""The shipped URDF robots run as their hand-written twins do.

Usage: compare_twins.py FASSMC_BINARY SOURCE_DIR

Runs `fassmc compare` on each hand-written scenario and on its URDF twin
(the same scenario with the robot read from a URDF, docs/urdf.md) for the
first 2 s, and checks that every controller's log has the same joint
angles to 1e-9 rad and torques to 1e-7 N m at every sample. Then `fassmc gradcheck` on
the FASSMC tuning jobs of the 3-RRR and the Delta (0.5 s), each also with its
robot replaced by the URDF twin: every tunable's gradient (adjoint and forward
mode) equal to 1e-9 relative. A twin whose URDF differs (one link's inertia
10 % off) fails the check: the negative control runs too. Exit status 1 on
any difference.
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

TWINS = [("experiments/five_bar/five_bar.json", "experiments/five_bar/five_bar_urdf.json"),
         ("experiments/paper/paper.json", "experiments/paper/3rrr_urdf.json"),
         ("experiments/delta/delta.json", "experiments/delta/delta_urdf.json")]
DURATION = "2"
# The tuning jobs whose gradients the twins must reproduce, and their twin's scenario.
GRADCHECKS = [("experiments/paper/tuning/fassmc.json", "experiments/paper/3rrr_urdf.json"),
              ("experiments/delta/tuning/fassmc.json", "experiments/delta/delta_urdf.json")]
GRADCHECK_DURATION = 0.5
# The identification logs' length [s] (the paper job's are 12 s and 8 s).
ID_DURATION = "4"


def compare(binary, config, out):
    subprocess.run([binary, "compare", "--config", config, "--out", out, "--duration", DURATION, "--no-figures",
                    "--quiet", "--threads", "2"], check=True)
    return sorted(d for d in os.listdir(out) if os.path.isfile(os.path.join(out, d, "log.csv")))


def largest_differences(a_dir, b_dir, controller):
    with open(os.path.join(a_dir, controller, "log.csv")) as fa, open(os.path.join(b_dir, controller, "log.csv")) as fb:
        a, b = list(csv.reader(fa)), list(csv.reader(fb))
    if len(a) != len(b):
        return float("inf"), float("inf")
    ha, hb = a[0], b[0]
    theta = [n for n in ha if n.startswith("theta") and n[5:].isdigit()]
    tau = [n for n in ha if n.startswith("tau") and n[3:].isdigit()]
    dtheta = dtau = 0.0
    for ra, rb in zip(a[1:], b[1:]):
        for n in theta:
            dtheta = max(dtheta, abs(float(ra[ha.index(n)]) - float(rb[hb.index(n)])))
        for n in tau:
            dtau = max(dtau, abs(float(ra[ha.index(n)]) - float(rb[hb.index(n)])))
    return dtheta, dtau


def twin_agrees(binary, hand, twin, tmp, label):
    hand_out, twin_out = os.path.join(tmp, label + "-hand"), os.path.join(tmp, label + "-urdf")
    controllers = compare(binary, hand, hand_out)
    ok = compare(binary, twin, twin_out) == controllers and controllers
    for c in controllers:
        dtheta, dtau = largest_differences(hand_out, twin_out, c)
        agree = dtheta < 1e-9 and dtau < 1e-7
        ok = ok and agree
        print(f"{label} {c}: largest |theta difference| {dtheta:.3g} rad, |tau difference| {dtau:.3g} N m"
              f" {'ok' if agree else 'DIFFERENT'}")
    return ok


def off_by_ten_percent(src, twin, tmp):
    """The twin's scenario and URDF copied with one link's mass 10 % off."""
    with open(os.path.join(src, twin)) as f:
        scenario = json.load(f)
    urdf = os.path.join(os.path.dirname(os.path.join(src, twin)), scenario["robot"]["urdf"])
    with open(urdf) as f:
        text = f.read()
    first = text.index('<mass value="')
    start = first + len('<mass value="')
    end = text.index('"', start)
    text = text[:start] + repr(float(text[start:end]) * 1.1) + text[end:]
    with open(os.path.join(tmp, "off.urdf"), "w") as f:
        f.write(text)
    scenario["robot"]["urdf"] = "off.urdf"
    path = os.path.join(tmp, "off.json")
    with open(path, "w") as f:
        json.dump(scenario, f)
    return path


def job_for(src, job, twin, tmp, urdf):
    """The tuning job with scenarios both robots have (a plant heavier by
    mass_scale in place of a named parameter such as m_p, which a URDF robot
    does not have), and with `urdf` its robot replaced by the twin's."""
    with open(os.path.join(src, job)) as f:
        j = json.load(f)
    j["tuning"]["scenarios"] = [{"name": "nominal"}, {"name": "heavier", "plant": {"mass_scale": 1.5}}]
    if urdf:
        with open(os.path.join(src, twin)) as f:
            robot = json.load(f)["robot"]
        robot["urdf"] = os.path.abspath(os.path.join(os.path.dirname(os.path.join(src, twin)), robot["urdf"]))
        j["robot"] = robot
    path = os.path.join(tmp, os.path.basename(twin)[:-5] + ("_urdf" if urdf else "_hand") + "_job.json")
    with open(path, "w") as f:
        json.dump(j, f)
    return path


def gradcheck(binary, job, out):
    subprocess.run([binary, "gradcheck", "--config", job, "--out", out, "--set",
                    f"sim.duration={GRADCHECK_DURATION}"], check=True, stdout=subprocess.DEVNULL)
    with open(out) as f:
        return json.load(f)["tunables"]


def gradients_agree(binary, src, job, twin, tmp):
    """Whether the twin's gradient equals the hand-written robot's to 1e-9 relative."""
    label = os.path.basename(twin)[:-5]
    hand = gradcheck(binary, job_for(src, job, twin, tmp, False), os.path.join(tmp, label + "-hand-grad.json"))
    urdf = gradcheck(binary, job_for(src, job, twin, tmp, True), os.path.join(tmp, label + "-urdf-grad.json"))
    if [t["name"] for t in hand] != [t["name"] for t in urdf]:
        print(f"{label}: the tunables differ")
        return False
    largest = {"ad": 0.0, "forward": 0.0}
    for a, b in zip(hand, urdf):
        for k in largest:
            scale = max(abs(a[k]), 1e-300)
            largest[k] = max(largest[k], abs(a[k] - b[k]) / scale)
    agree = all(v < 1e-9 for v in largest.values())
    print(f"{label} gradcheck ({len(hand)} tunables): largest relative difference of the gradient"
          f" {largest['ad']:.3g} (adjoint), {largest['forward']:.3g} (forward) {'ok' if agree else 'DIFFERENT'}")
    return agree


def identification_agrees(binary, src, tmp):
    """The 3-RRR's twin identified from the same clean log as the hand-written
    robot (4 s of a designed excitation; 4 s held out): its held-out torques predicted as well (RMS within 5 % of the
    hand-written model's, or 1e-4 N m), and its report names the base
    combinations of its per-link parameters."""
    job = os.path.join(src, "experiments/paper/identification")
    excite = os.path.join(tmp, "excite.json")
    subprocess.run([binary, "excite", "--robot", os.path.join(job, "record.json"), "--out", excite,
                    "--max-evaluations", "200", "--duration", ID_DURATION, "--quiet"], check=True)
    logs = {}
    for name, trajectory in (("excite", excite), ("heldout", os.path.join(job, "heldout_trajectory.json"))):
        out = os.path.join(tmp, "id-" + name)
        subprocess.run([binary, "simulate", "--config", os.path.join(job, "record.json"), "--trajectory", trajectory,
                        "--out", out, "--duration", ID_DURATION, "--no-figures", "--quiet"], check=True)
        logs[name] = os.path.join(out, "recording.csv")
    with open(os.path.join(src, "experiments/paper/3rrr_urdf.json")) as f:
        robot = json.load(f)["robot"]
    robot["urdf"] = os.path.abspath(os.path.join(src, "experiments/paper", robot["urdf"]))
    urdf_robot = os.path.join(tmp, "urdf_robot.json")
    with open(urdf_robot, "w") as f:
        json.dump(robot, f)
    # Fitted rows enough for the URDF's 72 parameters (10 residuals each) from the short log.
    config = os.path.join(tmp, "identify.json")
    with open(config, "w") as f:
        json.dump({"filter": {"decimation": 10}}, f)
    results = {}
    for label, robot_file in (("hand-written", os.path.join(job, "record.json")), ("URDF", urdf_robot)):
        out = os.path.join(tmp, "id-" + label + ".json")
        subprocess.run([binary, "identify", "--robot", robot_file, "--log", logs["excite"], "--validate",
                        logs["heldout"], "--config", config, "--out", out, "--out-robot", os.path.join(tmp, "id-" + label + "-robot.json"),
                        "--quiet"], check=True)
        with open(out) as f:
            results[label] = json.load(f)
    rms = {k: max(r["validation"]["rms_error_nm"]) for k, r in results.items()}
    base = {k: len(r["base_parameters"]) for k, r in results.items()}
    agree = rms["URDF"] <= 1.05 * rms["hand-written"] + 1e-4
    print(f"identification: held-out RMS error {rms['hand-written']:.3g} N m (hand-written, {base['hand-written']} base"
          f" parameters), {rms['URDF']:.3g} N m (URDF, {base['URDF']} base parameters of"
          f" {len(results['URDF']['parameters'])}) {'ok' if agree else 'WORSE'}")
    return agree


def main(binary, src):
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        for hand, twin in TWINS:
            label = os.path.basename(hand)[:-5]
            ok = twin_agrees(binary, os.path.join(src, hand), os.path.join(src, twin), tmp, label) and ok
        for job, twin in GRADCHECKS:
            ok = gradients_agree(binary, src, job, twin, tmp) and ok
        ok = identification_agrees(binary, src, tmp) and ok
        # The negative control: a twin 10 % off must not agree.
        hand, twin = TWINS[0]
        off = off_by_ten_percent(src, twin, tmp)
        if twin_agrees(binary, os.path.join(src, hand), off, tmp, "negative-control"):
            print("FAILED: a URDF with one link 10 % heavier agrees with the hand-written robot")
            ok = False
        else:
            print("negative control: a URDF with one link 10 % heavier differs, as it must")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
