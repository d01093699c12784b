"""Shared fixtures of the Python module's tests (tests/python, ctest label `python`).

The module comes from PYTHONPATH (build/python); the real binaries from DUALPOSE_BIN_DIR
(build/bin); the reference vectors from tests/data/vectors. ctest sets all three.
"""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import dualpose

REPO = Path(__file__).resolve().parents[2]
VECTORS = REPO / "tests" / "data" / "vectors"
BIN_DIR = Path(os.environ.get("DUALPOSE_BIN_DIR", REPO / "build" / "bin"))
CLI = BIN_DIR / "dualpose"
SERVICE = BIN_DIR / "dualposed"

# Where a reference value is near zero the vectors' README asks for 1e-12 absolute, else 1e-9 relative.
REL, ABS = 1e-9, 1e-12


def read_jsonl(name):
    with open(VECTORS / name, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


def run_cli(args, lines, check=False):
    """Runs `dualpose <args>` over JSON lines; returns its output lines, parsed."""
    if not CLI.exists():
        pytest.skip(f"{CLI} is not built")
    text = "".join(json.dumps(x) + "\n" for x in lines)
    done = subprocess.run([str(CLI), *args], input=text, capture_output=True, text=True, timeout=120)
    if check and done.returncode != 0:
        raise AssertionError(f"dualpose {' '.join(args)} failed: {done.stderr}")
    return [json.loads(line) for line in done.stdout.splitlines()]


def bits_equal(a, b, where="value"):
    """Bit-for-bit equality of two JSON values (floats by their bits: 0.0 != -0.0); raises with the path."""
    if isinstance(a, float) or isinstance(b, float):
        assert isinstance(a, (int, float)) and isinstance(b, (int, float)), f"{where}: {a!r} != {b!r}"
        assert float(a).hex() == float(b).hex(), f"{where}: {a!r} != {b!r}"
    elif isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), f"{where}: keys {list(a)} != {list(b) if isinstance(b, dict) else b}"
        for k in a:
            bits_equal(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{where}: {a!r} != {b!r}"
        for i, (x, y) in enumerate(zip(a, b)):
            bits_equal(x, y, f"{where}[{i}]")
    else:
        assert type(a) is type(b) and a == b, f"{where}: {a!r} != {b!r}"


def same_bits(a, b):
    """Arrays of the same shape holding the same doubles bit for bit (any NaN equal to any NaN)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape or not np.array_equal(np.isnan(a), np.isnan(b)):
        return False
    ok = ~np.isnan(a)
    return bool(np.array_equal(a[ok].view(np.int64), b[ok].view(np.int64)))


def flat(form, value):
    """A JSON form's value as the numbers of its array layout (NaN for null)."""
    nan3 = [float("nan")] * 3

    def vec(v, n=3):
        return [float("nan")] * n if v is None else [float(x) for x in v]

    def dual(v):
        return nan3 + nan3 if v is None else vec(v["primal"]) + vec(v["dual"])

    if form == "dual_quaternion":
        return np.array(vec(value["real"], 4) + vec(value["dual"], 4))
    if form == "dual_tensor":
        return np.array(vec(value["primal"], 9) + vec(value["dual"], 9)).reshape(2, 3, 3)
    if form == "matrix":
        return np.array(vec(value, 16)).reshape(4, 4)
    if form == "position_quaternion":
        return np.array(vec(value["position"]) + vec(value["orientation"], 4))
    if form == "rodrigues":
        return np.array(dual(value["vector"]))
    if form == "screw":
        pitch = value.get("pitch")
        return np.array([value["angle"], value["displacement"]] + dual(value["axis"]) + vec(value.get("point"))
                        + [float("nan") if pitch is None else pitch])
    if form == "exponential":
        return np.array(dual(value))
    raise ValueError(form)


def assert_close(actual, expected, where="", rel=REL, abs_=ABS):
    """Same NaNs; elsewhere |a - e| <= max(abs, rel |e|)."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    assert actual.shape == expected.shape, f"{where}: shape {actual.shape} != {expected.shape}"
    nan_a, nan_e = np.isnan(actual), np.isnan(expected)
    assert np.array_equal(nan_a, nan_e), f"{where}: NaN where {expected} has {actual}"
    ok = ~nan_e
    err = np.abs(actual[ok] - expected[ok])
    bound = np.maximum(abs_, rel * np.abs(expected[ok]))
    assert np.all(err <= bound), f"{where}: max excess {np.max(err - bound):.3g}\n{actual}\n{expected}"


def random_poses(n, rng, scale=2.0):
    """n random unit dual quaternions (..., 8), canonical (w >= 0), positions in [-scale, scale]."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 0] < 0] *= -1
    t = rng.uniform(-scale, scale, size=(n, 3))
    return dq_of(q, t)


def dq_of(q, t):
    """The dual quaternions of rotations q (w x y z) and positions t: dual = 0.5 (0, t) q."""
    q, t = np.atleast_2d(q), np.atleast_2d(t)
    w, x, y, z = q.T
    tx, ty, tz = t.T
    dual = 0.5 * np.stack([-tx * x - ty * y - tz * z,
                           tx * w + ty * z - tz * y,
                           -tx * z + ty * w + tz * x,
                           tx * y - ty * x + tz * w], axis=1)
    return np.concatenate([q, dual], axis=1)


def same_pose(a, b):
    """Dual quaternions equal up to sign: max |a - s b| for the better sign s."""
    a, b = np.asarray(a), np.asarray(b)
    return np.minimum(np.abs(a - b).max(axis=-1), np.abs(a + b).max(axis=-1))


@pytest.fixture
def rng():
    return np.random.default_rng(20)


FORMS = list(dualpose.FORMS)
