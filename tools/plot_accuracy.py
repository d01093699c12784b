#!/usr/bin/env python3
"""Plots the accuracy-versus-cost study of the integrator (bench/accuracy_cost.cpp) as a PNG.

Final attitude error (rad) against ns per sample, log-log, one panel per motion (coning,
two-screw), one colour per method and one marker per hold; every point is one order n = 1..6 at
one sample rate. The cost per sample hardly depends on the rate, so the rates stack vertically
(100 Hz on top, 10 kHz at the bottom) and the method, hold and order set the abscissa.

    build/bin/dualpose_accuracy_cost > bench/accuracy_cost.csv
    /usr/bin/python3 tools/plot_accuracy.py bench/accuracy_cost.csv bench/accuracy_cost.png

Needs matplotlib (Debian: apt-get install python3-matplotlib, hence /usr/bin/python3); nothing
else outside the standard library.
"""

import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = {"cayley-exact": "tab:blue", "cayley-rk4": "tab:orange", "rodrigues-rk4": "tab:green",
           "cayley-magnus4": "tab:red"}
MARKERS = {"forward": "v", "backward": "^", "linear": "o", "cubic": "s"}
FLOOR = 1e-16  # errors below (exact to rounding) are drawn at the floor


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot_accuracy.py accuracy_cost.csv out.png")
    with open(sys.argv[1], newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    motions = list(dict.fromkeys(r["motion"] for r in rows))
    fig, axes = plt.subplots(1, len(motions), figsize=(6.5 * len(motions), 5.2), squeeze=False)
    for ax, motion in zip(axes[0], motions):
        for method, colour in COLOURS.items():
            for hold, marker in MARKERS.items():
                pts = [(float(r["ns_per_sample"]), max(FLOOR, float(r["attitude_error_rad"])))
                       for r in rows if r["motion"] == motion and r["method"] == method and r["hold"] == hold]
                if pts:
                    ax.scatter([p[0] for p in pts], [p[1] for p in pts], c=colour, marker=marker, s=22,
                               alpha=0.75, label=f"{method} / {hold}")
        rates = sorted({int(r["rate_hz"]) for r in rows if r["motion"] == motion})
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("ns per sample (one step per sample)")
        ax.set_ylabel("final attitude error after 1 s (rad)")
        ax.set_title(f"{motion.replace('_', '-')}: orders n = 1..6, rates {', '.join(f'{r} Hz' for r in rates)}")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][-1].legend(fontsize=7, ncol=2, loc="best")
    fig.suptitle("dualpose integrator: accuracy versus cost (errors in rad; rates give the vertical bands)")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
