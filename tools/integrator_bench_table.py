#!/usr/bin/env python3
"""Runs dualpose_integrator_bench and prints ns per step as a Markdown table (BENCHMARKS.md).

One row per method and hold, one column per order n = 1..6 (space frame), each the median over
the repetitions of the CPU time per push; then the ratio to the SE(3)-exponential baseline of
the same run at n = 2, the body-frame figures; then one integration step alone (step/..., the work
the baseline does) and the issue-3 targets (a cayley-exact step under 40 ns, a cayley-rk4 step
under 150 ns, read at the default hold `linear`, n = 2), with the whole push beside them; then the
body as the service keeps it (BodyTimeline: session rule, retained history, reordering, a set pose
rewinding 100 ms), each against the plain push of the same run; then the issue-22 goal, the
default method's BodyTimeline push at most 1.5x a Sophus `SE3d::exp(h xi) * T` step.

    python3 tools/integrator_bench_table.py [--binary build/bin/dualpose_integrator_bench] [--repetitions 5]
    python3 tools/integrator_bench_table.py --from-json run.json     # format a saved run

Python 3 standard library only; the run and JSON parsing are those of tools/bench_table.py.
"""

import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_table import collect, fmt, run_main  # noqa: E402  (same JSON report handling as the core table)

METHODS = ["cayley-exact", "cayley-rk4", "rodrigues-rk4", "cayley-magnus4"]
HOLDS = ["forward", "backward", "linear", "cubic"]
ORDERS = range(1, 7)
TARGETS = {"cayley-exact": 40.0, "cayley-rk4": 150.0}
STEPS = ["cayley-exact", "cayley-rk4", "cayley-magnus4"]  # the methods with a step/... benchmark
BASELINE = "baseline/se3_exp_matrix4d"
SOPHUS = "baseline/sophus_se3_exp"
GOAL = 1.5  # issue 22: the default method's BodyTimeline push at most 1.5x a Sophus step


def table(report):
    runs = collect(report)
    med = {k: statistics.median(v) for k, v in runs.items()}
    reps = max((len(v) for v in runs.values()), default=0)
    base = med.get(BASELINE)
    head = " | ".join(f"n={n}" for n in ORDERS)
    lines = [f"ns per push (1 kHz sample, one substep), CPU time, median of {reps}; space frame.", "",
             f"| method | hold | {head} | n=2 / baseline |", "|---|---|" + "---:|" * (len(ORDERS) + 1)]
    for m in METHODS:
        for h in HOLDS:
            cells = [med.get(f"push/{m}/{h}/n:{n}") for n in ORDERS]
            n2 = cells[1]
            ratio = f"{n2 / base:.2f}" if (n2 and base) else "—"
            lines.append(f"| `{m}` | {h} | " + " | ".join(fmt(c) for c in cells) + f" | {ratio} |")
    lines += ["", "| baseline / body frame (n = 2, linear) | ns per step (median) | / baseline |", "|---|---:|---:|"]
    for name in [BASELINE, BASELINE + "_body", SOPHUS, SOPHUS + "_body"] + [f"push_body/{m}/linear/n:2"
                                                                            for m in METHODS]:
        if name in med:
            base_for = med.get(BASELINE + ("_body" if "body" in name else ""))
            ratio = f"{med[name] / base_for:.2f}" if base_for else "—"
            lines.append(f"| `{name}` | {fmt(med[name])} | {ratio} |")
    lines += ["", "One integration step alone (linear hold of two samples, one substep, compose, re-project: the",
              "work the baseline does), without push()'s validation and history:", "",
              f"| method | {head} | n=2 / baseline | push n=2 / baseline |", "|---|" + "---:|" * (len(ORDERS) + 2)]
    for m in STEPS:
        cells = [med.get(f"step/{m}/linear/n:{n}") for n in ORDERS]
        push = med.get(f"push/{m}/linear/n:2")
        ratio = f"{cells[1] / base:.2f}" if (cells[1] and base) else "—"
        push_ratio = f"{push / base:.2f}" if (push and base) else "—"
        lines.append(f"| `{m}` | " + " | ".join(fmt(c) for c in cells) + f" | {ratio} | {push_ratio} |")
    lines.append("")
    for m, target in TARGETS.items():
        got = med.get(f"step/{m}/linear/n:2")
        push = med.get(f"push/{m}/linear/n:2")
        verdict = "—" if got is None else ("met" if got < target else "**missed**")
        lines.append(f"- `{m}` step (linear, n = 2): {fmt(got)} ns against a target of {target:.0f} ns: {verdict}; "
                     f"the whole push: {fmt(push)} ns.")
    cases = [("timeline/{m}/history:off", "session rule, no history"),
             ("timeline/{m}/history:0.5s", "history 0.5 s kept"),
             ("timeline_reorder/{m}/late_every:8", "1 in 8 late by one, reordered"),
             ("timeline_rewind/{m}/100ms", "push + set pose 100 ms back")]
    if any(c.format(m=m) in med for c, _ in cases for m in METHODS):
        lines += ["", "The body as the service keeps it (BodyTimeline; linear hold, n = 2), ns per push and the ratio",
                  "to the plain push (`push/<method>/linear/n:2`) of the same run:", "",
                  "| case | " + " | ".join(f"`{m}`" for m in METHODS) + " | " +
                  " | ".join(f"/ push ({m})" for m in METHODS) + " |",
                  "|---|" + "---:|" * (2 * len(METHODS))]
        for c, what in cases:
            cells = [med.get(c.format(m=m)) for m in METHODS]
            pushes = [med.get(f"push/{m}/linear/n:2") for m in METHODS]
            ratios = [f"{x / p:.2f}" if (x and p) else "—" for x, p in zip(cells, pushes)]
            lines.append(f"| {what} | " + " | ".join(fmt(x) for x in cells) + " | " + " | ".join(ratios) + " |")
    sophus = med.get(SOPHUS)
    if sophus and base:
        lines += ["", "Issue 22: the BodyTimeline push (history 0.5 s, linear, n = 2) against a Sophus "
                  "`SE3d::exp(h xi) * T` step and the 4x4 baseline of the same run:", "",
                  "| method | timeline (ns) | / Sophus | / 4x4 baseline |", "|---|---:|---:|---:|"]
        for m in METHODS:
            t = med.get(f"timeline/{m}/history:0.5s")
            if t:
                lines.append(f"| `{m}` | {fmt(t)} | {t / sophus:.2f} | {t / base:.2f} |")
        t = med.get("timeline/cayley-magnus4/history:0.5s")
        if t:
            verdict = "met" if t / sophus <= GOAL else "**missed**"
            lines += ["", f"- `cayley-magnus4` (the default) at {t / sophus:.2f}x Sophus against a goal of "
                      f"{GOAL}x: {verdict}."]
    return "\n".join(lines)


def main():
    run_main(__doc__, "dualpose_integrator_bench", "0.1", table)


if __name__ == "__main__":
    main()
