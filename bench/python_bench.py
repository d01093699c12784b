#!/usr/bin/env python3
"""The Python module's speed, each figure beside its baseline measured in the same run (issue 20):

  1. convert dual_quaternion -> matrix over 10^6 poses, against scipy's
     Rotation.from_quat(...).as_matrix() plus the translation, and a pure-numpy version;
  2. the per-call overhead of one small call (one pose), against a small numpy call;
  3. Integrator.push_many (and push in a Python loop) against the C++ BodyTimeline::push of
     bench/integrator_bench.cpp (timeline/cayley-rk4/history:0.5s: the same configuration, the
     Integrator's default), run as a child process in the same run.

    PYTHONPATH=build/python python3 bench/python_bench.py [--bench-binary build/bin/dualpose_integrator_bench]

Times are the best of --repeat runs (interleaved, so that each pair shares the machine's state).
Build Release (the default). A plain script, no pytest: it prints a table and exits 0.
"""

import argparse
import json
import subprocess
import sys
import time
import timeit
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

import dualpose


def random_dq(n, rng):
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    t = rng.uniform(-2, 2, size=(n, 3))
    w, x, y, z = q.T
    tx, ty, tz = t.T
    dual = 0.5 * np.stack([-tx * x - ty * y - tz * z, tx * w + ty * z - tz * y, -tx * z + ty * w + tz * x,
                           tx * y - ty * x + tz * w], axis=1)
    return np.ascontiguousarray(np.concatenate([q, dual], axis=1))


def translation(dq):
    """rho = 2 vec(q_d q_r^*), vectorized."""
    w, x, y, z = dq[:, 0], dq[:, 1], dq[:, 2], dq[:, 3]
    dw, dx, dy, dz = dq[:, 4], dq[:, 5], dq[:, 6], dq[:, 7]
    return 2.0 * np.stack([-dw * x + dx * w - dy * z + dz * y,
                           -dw * y + dx * z + dy * w - dz * x,
                           -dw * z - dx * y + dy * x + dz * w], axis=1)


def scipy_matrix(dq):
    out = np.zeros((len(dq), 4, 4))
    out[:, :3, :3] = Rotation.from_quat(dq[:, [1, 2, 3, 0]]).as_matrix()
    out[:, :3, 3] = translation(dq)
    out[:, 3, 3] = 1.0
    return out


def numpy_matrix(dq):
    w, x, y, z = dq[:, 0], dq[:, 1], dq[:, 2], dq[:, 3]
    out = np.zeros((len(dq), 4, 4))
    out[:, 0, 0] = 1 - 2 * (y * y + z * z)
    out[:, 0, 1] = 2 * (x * y - w * z)
    out[:, 0, 2] = 2 * (x * z + w * y)
    out[:, 1, 0] = 2 * (x * y + w * z)
    out[:, 1, 1] = 1 - 2 * (x * x + z * z)
    out[:, 1, 2] = 2 * (y * z - w * x)
    out[:, 2, 0] = 2 * (x * z - w * y)
    out[:, 2, 1] = 2 * (y * z + w * x)
    out[:, 2, 2] = 1 - 2 * (x * x + y * y)
    out[:, :3, 3] = translation(dq)
    out[:, 3, 3] = 1.0
    return out


def best(functions, repeat):
    """Best wall time (s) of each function over `repeat` interleaved rounds."""
    times = [float("inf")] * len(functions)
    for _ in range(repeat):
        for i, f in enumerate(functions):
            start = time.perf_counter()
            f()
            times[i] = min(times[i], time.perf_counter() - start)
    return times


def per_call(stmt, number, repeat, namespace):
    return min(timeit.repeat(stmt, number=number, repeat=repeat, globals=namespace)) / number


def cpp_push_ns(binary, repetitions):
    name = "timeline/cayley-rk4/history:0.5s"
    done = subprocess.run([str(binary), f"--benchmark_filter=^{name}$", "--benchmark_format=json",
                           f"--benchmark_repetitions={repetitions}", "--benchmark_min_time=0.2"],
                          capture_output=True, text=True, check=True)
    runs = [b for b in json.loads(done.stdout)["benchmarks"] if b.get("run_type") == "iteration"]
    return min(b["real_time"] for b in runs), name


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--poses", type=int, default=1_000_000)
    parser.add_argument("--samples", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--bench-binary", type=Path,
                        default=Path(__file__).resolve().parents[1] / "build" / "bin" / "dualpose_integrator_bench")
    args = parser.parse_args()
    rng = np.random.default_rng(1)

    # 1. The batch.
    dq = random_dq(args.poses, rng)
    ours, theirs, plain = dualpose.convert(dq, "dual_quaternion", "matrix"), scipy_matrix(dq), numpy_matrix(dq)
    assert np.abs(ours - theirs).max() < 1e-12 and np.abs(ours - plain).max() < 1e-12
    t_ours, t_scipy, t_numpy = best([lambda: dualpose.convert(dq, "dual_quaternion", "matrix"),
                                     lambda: scipy_matrix(dq), lambda: numpy_matrix(dq)], args.repeat)
    n = args.poses
    print(f"convert dual_quaternion->matrix, {n} poses (best of {args.repeat}):")
    print(f"  dualpose.convert          {t_ours * 1e3:8.1f} ms  {t_ours / n * 1e9:6.1f} ns/pose")
    print(f"  scipy Rotation + rho      {t_scipy * 1e3:8.1f} ms  {t_scipy / n * 1e9:6.1f} ns/pose"
          f"  (dualpose {t_scipy / t_ours:.2f}x faster)")
    print(f"  pure numpy                {t_numpy * 1e3:8.1f} ms  {t_numpy / n * 1e9:6.1f} ns/pose"
          f"  (dualpose {t_numpy / t_ours:.2f}x faster)")

    # 2. One small call.
    one = dq[0].copy()
    v = np.array([0.1, 0.2, 0.3, 1.0, 2.0, 3.0])
    a, b = np.ones(8), np.ones(8)
    space = {"dualpose": dualpose, "np": np, "one": one, "v": v, "a": a, "b": b}
    calls = {
        "convert(one pose, dq->matrix)": 'dualpose.convert(one, "dual_quaternion", "matrix")',
        "cayley(one vector, 2)": "dualpose.cayley(v, 2)",
        "baseline: np.add(a, b), 8 doubles": "np.add(a, b)",
    }
    print("one small call (best of 5 x 20000):")
    for label, stmt in calls.items():
        print(f"  {label:36s} {per_call(stmt, 20_000, 5, space) * 1e6:6.2f} us")

    # 3. The integrator.
    k = args.samples
    t = np.arange(k) * 1e-3
    twists = np.stack([0.3 * np.sin(t), 0.2 * np.cos(2 * t), 1.0 + 0.1 * np.sin(3 * t),
                       0.5 * np.cos(t), 0.1 * np.ones(k), 0.2 * np.sin(t)], axis=1)
    stamps, seqs = np.arange(k, dtype=np.int64) * 1_000_000, np.arange(1, k + 1, dtype=np.uint64)

    def many():
        dualpose.Integrator(method="cayley-rk4").push_many("b", stamps, seqs, "space", twists)

    def loop():
        integrator = dualpose.Integrator(method="cayley-rk4")
        push = integrator.push
        for i in range(k // 10):
            push("b", int(stamps[i]), int(seqs[i]), "space", twists[i])

    t_many, t_loop = best([many, loop], args.repeat)
    print(f"Integrator (cayley-rk4, linear, n=2, history 0.5 s, 1 kHz), {k} samples:")
    print(f"  push_many                 {t_many / k * 1e9:8.1f} ns/sample")
    print(f"  push in a Python loop     {t_loop / (k // 10) * 1e9:8.1f} ns/sample")
    if args.bench_binary.exists():
        cpp, name = cpp_push_ns(args.bench_binary, 3)
        print(f"  C++ BodyTimeline::push    {cpp:8.1f} ns/sample  ({name}, same run)")
        print(f"  push_many / C++ push      {t_many / k * 1e9 / cpp:8.2f}x")
    else:
        print(f"  (no {args.bench_binary}: cmake --build build --target dualpose_integrator_bench)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
