#!/usr/bin/env python3
"""Writes typical_poses.jsonl: typical pose inputs in every JSON form with the exact dual quaternion
`dualpose convert` gives for each (README.md in this folder says why and when to run it).

Usage: python3 tests/data/baseline/make_typical_poses.py DUALPOSE_BINARY > tests/data/baseline/typical_poses.jsonl
"""

import json
import math
import random
import subprocess
import sys

FORMS = ["dual_quaternion", "dual_tensor", "matrix", "position_quaternion", "rodrigues", "screw", "exponential"]


def convert(binary, lines, *options):
    text = "".join(json.dumps(line) + "\n" for line in lines)
    out = subprocess.run([binary, "convert", *options], input=text, capture_output=True, text=True, check=True)
    return [json.loads(line) for line in out.stdout.splitlines()]


def unit_vector(rng):
    v = [rng.gauss(0.0, 1.0) for _ in range(3)]
    norm = math.sqrt(sum(x * x for x in v))
    return [x / norm for x in v]


def main():
    binary = sys.argv[1]
    rng = random.Random(19)
    poses = []
    for i in range(20):  # random rotations, positions from centimetres to kilometres
        q = [rng.gauss(0.0, 1.0) for _ in range(4)]
        norm = math.sqrt(sum(x * x for x in q))
        scale = 10.0 ** rng.uniform(-2.0, 3.0)
        poses.append({"position_quaternion": {"position": [scale * rng.uniform(-1.0, 1.0) for _ in range(3)],
                                              "orientation": [x / norm for x in q]}})
    inputs = []
    for n in range(1, 17):  # each pose in every form, the Rodrigues vector of every order
        forms = FORMS if n == 1 else ["rodrigues"]
        branches = ["--all-branches"] if n in (2, 3) else []
        for out in convert(binary, poses, "--to", ",".join(forms), "--order", str(n), *branches):
            inputs += [{form: out[form]} for form in forms if not (form == "rodrigues" and out[form]["singular"])]
            inputs += [{"rodrigues": v} for v in out.get("rodrigues_branches", [])[1:] if not v["singular"]]
    for n in range(1, 17):  # chart increments as the integrators take them, |v| from 1e-6 to 1
        for _ in range(4):
            size = 10.0 ** rng.uniform(-6.0, 0.0)
            primal = [size * x for x in unit_vector(rng)]
            dual = [size * rng.uniform(-10.0, 10.0) * x for x in unit_vector(rng)]
            inputs.append({"rodrigues": {"order": n, "vector": {"primal": primal, "dual": dual}}})
    for _ in range(20):  # exponentials of held twists: up to 1e3 rad and 1e3 m
        angle = 10.0 ** rng.uniform(-6.0, 3.0)
        inputs.append({"exponential": {"primal": [angle * x for x in unit_vector(rng)],
                                       "dual": [10.0 ** rng.uniform(-3.0, 3.0) * x for x in unit_vector(rng)]}})
    for line, out in zip(inputs, convert(binary, inputs, "--to", "dual_quaternion")):
        print(json.dumps({"input": line, "dual_quaternion": out["dual_quaternion"]}, separators=(",", ":")))


if __name__ == "__main__":
    main()
