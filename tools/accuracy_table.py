#!/usr/bin/env python3
"""Compares two integration methods in bench/accuracy_cost.csv as a Markdown table (BENCHMARKS.md).

One row per motion, hold and rate at order n (default 2): each method's final attitude error against
the exact motion (rad), its method error (against the same samples and hold integrated in 64
substeps, bench/accuracy_cost.cpp), and the ratios of the second method's to the first's, the
largest over n = 1..6 beside them.

    python3 tools/accuracy_table.py bench/accuracy_cost.csv [--methods cayley-rk4,cayley-magnus4] [--order 2]

Python 3 standard library only.
"""

import argparse
import csv
import sys


def ratio(b, a):
    return b / a if a > 0 else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv")
    parser.add_argument("--methods", default="cayley-rk4,cayley-magnus4")
    parser.add_argument("--order", type=int, default=2)
    args = parser.parse_args()
    first, second = args.methods.split(",")
    with open(args.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or "method_error" not in rows[0]:
        sys.exit("accuracy_table.py: a CSV of dualpose_accuracy_cost with the method_error column is needed")
    runs = {(r["motion"], r["method"], r["hold"], int(r["order"]), int(r["rate_hz"])): r for r in rows}
    orders = sorted({int(r["order"]) for r in rows})
    print(f"n = {args.order}; the last two columns are the largest ratio over n = {orders[0]}..{orders[-1]}.")
    print()
    print(f"| motion | hold | rate (Hz) | attitude error `{first}` | `{second}` | ratio | "
          f"method error `{first}` | `{second}` | ratio | max ratio, attitude | max ratio, method |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    keys = sorted({(k[0], k[2], k[4]) for k in runs},
                  key=lambda k: (k[0], ["forward", "backward", "linear", "cubic"].index(k[1]), k[2]))
    for motion, hold, rate in keys:
        a = runs.get((motion, first, hold, args.order, rate))
        b = runs.get((motion, second, hold, args.order, rate))
        if not a or not b:
            continue
        att_a, att_b = float(a["attitude_error_rad"]), float(b["attitude_error_rad"])
        met_a, met_b = float(a["method_error"]), float(b["method_error"])
        worst_att = worst_met = 0.0
        for n in orders:
            ra, rb = runs.get((motion, first, hold, n, rate)), runs.get((motion, second, hold, n, rate))
            if ra and rb:
                worst_att = max(worst_att, ratio(float(rb["attitude_error_rad"]), float(ra["attitude_error_rad"])))
                worst_met = max(worst_met, ratio(float(rb["method_error"]), float(ra["method_error"])))
        print(f"| {motion} | {hold} | {rate} | {att_a:.3e} | {att_b:.3e} | {ratio(att_b, att_a):.4f} | "
              f"{met_a:.2e} | {met_b:.2e} | {ratio(met_b, met_a):.3f} | {worst_att:.4f} | {worst_met:.3f} |")


if __name__ == "__main__":
    main()
