#!/usr/bin/env python3
"""Integrate a twist stream with dualpose and plot the body's trajectory to a PNG.

The stream is a body flying a helix-like screw while it spins (body-frame twists at 100 Hz, what
`dualpose send --motion` or a sensor sends). The script integrates it with dualpose.Integrator
(the code of `dualpose integrate` and of the service), then draws the path of the body origin with
the body's axes, and the screw axis of the last second's displacement at three instants.

    PYTHONPATH=build/python python3 examples/python/plot_trajectory.py [OUT.png]

Live instead: pass --live to read poses from a running dualposed for a few seconds
(dualpose.PoseSubscriber) instead of integrating offline.
"""

import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import dualpose  # noqa: E402

RATE_HZ = 100
DURATION_S = 12.0


def body_twists(t):
    """Body-frame twists (N, 6): turning about z and pitching slowly, flying forward along x."""
    w = np.stack([0.15 * np.sin(0.5 * t), 0.25 * np.cos(0.3 * t), 0.6 + 0.1 * np.sin(t)], axis=1)
    v = np.stack([1.0 + 0.2 * np.cos(0.7 * t), np.zeros_like(t), 0.15 * np.sin(0.4 * t)], axis=1)
    return np.concatenate([w, v], axis=1)


def integrate_offline():
    t = np.arange(0.0, DURATION_S, 1.0 / RATE_HZ)
    stamps = np.round(t * 1e9).astype(np.int64)
    integrator = dualpose.Integrator(method="cayley-rk4", hold="linear")
    dq = integrator.push_many("drone", stamps, np.arange(1, len(t) + 1), "body", body_twists(t))
    return t, dq


def read_live(seconds):
    with dualpose.PoseSubscriber() as subscriber:
        got = []
        end = seconds
        while end > 0:
            got += subscriber.take(timeout=0.5)
            end -= 0.5
    if not got:
        sys.exit("no pose received (is dualposed running, and something sending twists?)")
    body = got[-1][0]
    rows = [(stamp, value) for b, stamp, _, value in got if b == body]
    t = np.array([s for s, _ in rows]) * 1e-9
    return t - t[0], np.array([v for _, v in rows])


def plot(t, dq, out):
    m = dualpose.convert(dq, "dual_quaternion", "matrix")
    position = m[:, :3, 3]
    fig = plt.figure(figsize=(8, 6.5), dpi=100)
    ax = fig.add_subplot(projection="3d")
    ax.plot(*position.T, color="0.3", lw=1.5, label="body origin")
    every = max(1, len(t) // 24)
    for k in range(0, len(t), every):
        for axis, colour in zip(range(3), ("tab:red", "tab:green", "tab:blue")):
            ax.quiver(*position[k], *(0.35 * m[k, :3, axis]), color=colour, lw=1.2, arrow_length_ratio=0.25)
    # The displacement over the last second, m[k] m[k - step]^-1 (world frame), as a screw: its axis.
    step = int(RATE_HZ)
    for k in range(step, len(t), 4 * step):
        s = dualpose.convert(m[k] @ np.linalg.inv(m[k - step]), "matrix", "screw")
        if np.isnan(s[2]):
            continue
        axis, point = s[2:5], s[8:11]
        line = point[None, :] + np.linspace(-1.5, 1.5, 2)[:, None] * axis[None, :]
        ax.plot(*line.T, ls="--", color="tab:purple", lw=1)
    ax.plot([], [], ls="--", color="tab:purple", label="screw axis of the last second's motion")
    ax.scatter(*position[0], color="k", s=20, label="start")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    span = (position.max(axis=0) - position.min(axis=0)).max() / 2
    centre = (position.max(axis=0) + position.min(axis=0)) / 2
    ax.set_xlim(centre[0] - span, centre[0] + span)
    ax.set_ylim(centre[1] - span, centre[1] + span)
    ax.set_zlim(centre[2] - span, centre[2] + span)
    ax.set_title(f"dualpose: {len(t)} poses integrated from body twists at {RATE_HZ} Hz\n"
                 "body axes x (red), y (green), z (blue)")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(out)
    print(f"wrote {out}: {len(t)} poses, final position {np.round(position[-1], 3)} m")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", nargs="?", default="trajectory.png")
    parser.add_argument("--live", type=float, metavar="SECONDS", help="read a running dualposed instead")
    args = parser.parse_args()
    t, dq = read_live(args.live) if args.live else integrate_offline()
    plot(t, dq, args.out)


if __name__ == "__main__":
    main()
