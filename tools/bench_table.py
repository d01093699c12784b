#!/usr/bin/env python3
"""Runs dualpose_core_bench and prints its figures as a Markdown table (BENCHMARKS.md).

Each core operation is shown beside the naive Eigen baseline it replaces, measured in the same
run, with the ratio core / baseline (below 1: the core is faster) and the core's target.

    python3 tools/bench_table.py [--binary build/bin/dualpose_core_bench] [--repetitions 5]
    python3 tools/bench_table.py --from-json run.json     # format a saved run

ns/call is the median over the repetitions of the CPU time per iteration (CPU time rather than
wall time: the figures then do not count time the process spent descheduled on a shared machine);
"min" is the fastest repetition. Python 3 standard library only.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

# Core operation (benchmark name without "/n:<order>") -> baseline benchmark it is compared with.
BASELINES = {
    "core/compose": "baseline/matrix4d_product",
    "core/inverse": "baseline/matrix4d_inverse",
    "core/exp": "baseline/matrix4d_exp",
    "core/pose_from_screw": "baseline/matrix4d_exp",
    "core/cayley": "baseline/matrix4d_exp",
    "core/cayley_tensor": "baseline/matrix4d_exp",
    "core/log": "baseline/matrix4d_log",
    "core/to_screw": "baseline/matrix4d_log",
    "core/rodrigues_k0": "baseline/matrix4d_log",
    "core/rodrigues_k1": "baseline/matrix4d_log",
    "core/from_matrix": "baseline/matrix4d_to_quaternion_position",
    "core/from_rotation_matrix_position": "baseline/matrix4d_to_quaternion_position",
    "core/from_dual_tensor": "baseline/matrix4d_to_quaternion_position",
    "core/to_matrix": "baseline/quaternion_position_to_matrix4d",
    "core/to_rotation_matrix": "baseline/quaternion_position_to_matrix4d",
    "core/to_dual_tensor": "baseline/quaternion_position_to_matrix4d",
}

# The core's targets: every conversion and cay_n (n <= 4) under 60 ns, a composition under 15 ns.
CONVERSIONS = {
    "core/to_dual_quaternion", "core/to_dual_tensor", "core/to_matrix", "core/to_position",
    "core/to_rotation", "core/to_rotation_matrix", "core/to_screw", "core/log",
    "core/from_dual_quaternion", "core/from_dual_tensor", "core/from_matrix",
    "core/from_rotation_position", "core/from_rotation_matrix_position", "core/pose_from_screw",
    "core/exp", "core/rodrigues_k0", "core/rodrigues_k1",
}


def target_ns(op, order):
    if op == "core/compose":
        return 15.0
    if op in CONVERSIONS:
        return 60.0
    if op in ("core/cayley", "core/cayley_tensor") and order is not None and order <= 4:
        return 60.0
    return None


def split_name(name):
    """'core/cayley/n:3' -> ('core/cayley', 3); 'core/exp' -> ('core/exp', None)."""
    head, _, last = name.rpartition("/")
    if last.startswith("n:"):
        return head, int(last[2:])
    return name, None


def to_ns(value, unit):
    return value * {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[unit]


def collect(report):
    """Benchmark name -> list of CPU ns per iteration, one per repetition, in run order."""
    runs = {}
    for b in report["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration" or b.get("error_occurred"):
            continue
        runs.setdefault(b.get("run_name", b["name"]), []).append(to_ns(b["cpu_time"], b["time_unit"]))
    return runs


def fmt(ns):
    if ns is None:
        return "—"
    if ns >= 1000:
        return f"{ns:,.0f}"
    return f"{ns:.2f}" if ns < 10 else f"{ns:.1f}"


def table(report):
    runs = collect(report)
    median = {k: statistics.median(v) for k, v in runs.items()}
    fastest = {k: min(v) for k, v in runs.items()}
    reps = max((len(v) for v in runs.values()), default=0)
    lines = [
        f"| operation | ns/call (median of {reps}) | min | baseline (same run) | baseline ns/call | ratio | target |",
        "|---|---:|---:|---|---:|---:|---|",
    ]
    missed = []
    for name in runs:
        if not name.startswith("core/"):
            continue
        op, order = split_name(name)
        base = BASELINES.get(op)
        base_ns = median.get(base)
        ratio = f"{median[name] / base_ns:.3f}" if base_ns else "—"
        tgt = target_ns(op, order)
        if tgt is None:
            verdict = "—"
        elif median[name] < tgt:
            verdict = f"< {tgt:.0f} ns: met"
        else:
            verdict = f"< {tgt:.0f} ns: **missed**"
            missed.append(name)
        base_label = f"`{base.split('/', 1)[1]}`" if base else "—"
        lines.append(f"| `{name[5:]}` | {fmt(median[name])} | {fmt(fastest[name])} | {base_label} | "
                     f"{fmt(base_ns)} | {ratio} | {verdict} |")
    lines.append("")
    lines.append("| baseline (plain Eigen) | ns/call (median) | min |")
    lines.append("|---|---:|---:|")
    for name in runs:
        if name.startswith("baseline/") or name.startswith("overhead/"):
            lines.append(f"| `{name.split('/', 1)[1]}` | {fmt(median[name])} | {fmt(fastest[name])} |")
    lines.append("")
    lines.append("Targets missed: " + (", ".join(f"`{m}`" for m in missed) if missed else "none") + ".")
    return "\n".join(lines)


def add_run_arguments(ap, binary, min_time):
    """The options every benchmark table script shares: which binary, how long, or a saved run."""
    ap.add_argument("--binary", default=binary)
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--min-time", default=min_time, help="seconds per repetition (--benchmark_min_time)")
    ap.add_argument("--filter", default=None, help="--benchmark_filter regex")
    ap.add_argument("--interleave", action="store_true",
                    help="interleave the repetitions of all benchmarks in random order, so that the host's speed "
                         "drifting during the run (a shared VM: +-20%% here) moves core and baseline alike")
    ap.add_argument("--save-json", default=None, help="also write the raw JSON report here")
    ap.add_argument("--from-json", default=None, help="format a saved JSON report instead of running")


def load_report(args):
    """Runs the benchmark binary (or reads a saved run) and returns its JSON report."""
    if args.from_json:
        with open(args.from_json, encoding="utf-8") as f:
            return json.load(f)
    cmd = [args.binary, "--benchmark_format=json", f"--benchmark_repetitions={args.repetitions}",
           f"--benchmark_min_time={args.min_time}"]
    if args.filter:
        cmd.append(f"--benchmark_filter={args.filter}")
    if args.interleave:
        cmd.append("--benchmark_enable_random_interleaving=true")
    print("running: " + " ".join(cmd), file=sys.stderr)
    out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True).stdout
    if args.save_json:
        with open(args.save_json, "w", encoding="utf-8") as f:
            f.write(out)
    return json.loads(out)


def print_report(report, table):
    ctx = report.get("context", {})
    print(f"<!-- {ctx.get('date', '?')}, {ctx.get('num_cpus', '?')} CPUs at {ctx.get('mhz_per_cpu', '?')} MHz, "
          f"load {ctx.get('load_avg', '?')} -->")
    print(table(report))


def run_main(doc, binary_name, min_time, make_table):
    """The whole command line of a table script: options, run (or saved run), table on stdout."""
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_arguments(ap, os.path.join(here, "..", "build", "bin", binary_name), min_time)
    print_report(load_report(ap.parse_args()), make_table)


def main():
    run_main(__doc__, "dualpose_core_bench", "0.2", table)


if __name__ == "__main__":
    main()
