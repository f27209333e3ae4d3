#!/usr/bin/env python3
"""The Delta's determined combinations (docs/delta.md#identification), true and
identified, from the recording scenario (its plant block is the truth, over
the identified robot's geometry) and pairs of ID.json and identified robot.

Usage: combinations.py RECORD.json ID.json ROBOT.json [ID.json ROBOT.json ...]
"""
import json
import os
import sys


def combinations(p):
    lam = p["r2"] / p["l2"]
    i2 = p["I2"] / p["l2"] ** 2
    coupling = p["m2"] * lam * (1 - lam) - i2
    weight = p["m_p"] + 3 * p["m2"] * lam
    return [
        ("arm inertia I1 + m1 r1^2 + l1^2 (m2 (1-lambda)^2 + I2/l2^2)",
         p["I1"] + p["m1"] * p["r1"] ** 2 + p["l1"] ** 2 * (p["m2"] * (1 - lam) ** 2 + i2), "kg m^2"),
        ("arm first moment m1 r1 + m2 (1-lambda) l1", p["m1"] * p["r1"] + p["m2"] * (1 - lam) * p["l1"], "kg m"),
        ("platform weight m_p + 3 m2 lambda", weight, "kg"),
        ("forearm coupling m2 lambda (1-lambda) - I2/l2^2", coupling, "kg"),
        ("b_v", p["b_v"], "N m s/rad"),
        ("f_c", p["f_c"], "N m"),
        ("(follows) platform's moving mass m_p + 3 (m2 lambda^2 + I2/l2^2)", weight - 3 * coupling, "kg"),
    ]


def main(argv):
    if len(argv) < 4 or len(argv) % 2:
        sys.exit(__doc__.strip())
    record = json.load(open(argv[1]))
    runs = [(json.load(open(argv[i])), json.load(open(argv[i + 1]))) for i in range(2, len(argv), 2)]
    robot = runs[0][1].get("robot", runs[0][1])
    truth = dict(robot)
    truth.update({k: v for k, v in record["plant"].items() if k in robot})
    want = combinations(truth)
    labels = [os.path.splitext(os.path.basename(argv[i]))[0] for i in range(2, len(argv), 2)]
    header = "| combination | true |" + "".join(f" {label} (error) |" for label in labels)
    print(header)
    print("|" + " --- |" * (2 + len(runs)))
    worst = [0.0] * len(runs)
    for row, (name, value, unit) in enumerate(want):
        cells = f"| {name} [{unit}] | {value:.6g} |"
        for k, (_, got_robot) in enumerate(runs):
            got = combinations(got_robot.get("robot", got_robot))[row][1]
            err = abs(got - value) / abs(value)
            if not name.startswith("(follows)"):
                worst[k] = max(worst[k], err)
            cells += f" {got:.6g} ({100 * err:.3f} %) |"
        print(cells)
    for k, (ident, _) in enumerate(runs):
        at = ident["identifiability"]["at_initial_guess"]
        held = ident.get("validation")
        line = (f"{labels[k]}: rank {at['rank']} of {len(at['free'])} free, "
                f"largest error of the six {100 * worst[k]:.3f} %")
        if held:
            share = ", ".join(f"{100 * s:.3f}" for s in held["share_of_rms_torque"])
            line += f"; held-out torque error {share} % of RMS torque"
        print(line)


if __name__ == "__main__":
    main(sys.argv)
