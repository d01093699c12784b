"""examples/python/plot_trajectory.py runs and writes its picture; its trajectory is integrate()'s."""

import subprocess
import sys

import numpy as np

import dualpose
from conftest import REPO

EXAMPLE = REPO / "examples" / "python" / "plot_trajectory.py"


def test_the_example_writes_a_png_of_the_integrated_trajectory(tmp_path):
    out = tmp_path / "trajectory.png"
    done = subprocess.run([sys.executable, str(EXAMPLE), str(out)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000
    # The final position it reports is the CLI's integration of the same samples.
    sys.path.insert(0, str(EXAMPLE.parent))
    import plot_trajectory

    t = np.arange(0.0, plot_trajectory.DURATION_S, 1.0 / plot_trajectory.RATE_HZ)
    twists = plot_trajectory.body_twists(t)
    lines = [{"body": "drone", "stamp_ns": int(round(s * 1e9)), "seq": k + 1, "frame": "body",
              "twist": {"primal": list(w[:3]), "dual": list(w[3:])}} for k, (s, w) in enumerate(zip(t, twists))]
    last = dualpose.integrate(lines, to="position_quaternion", errors="raise")[-1]["position_quaternion"]
    assert f"final position {np.round(last['position'], 3)} m" in done.stdout
