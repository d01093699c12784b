"""integrate() and Integrator: the same output as the real `dualpose integrate`, bit for bit, for
every method and hold; the screw-motion vectors; option errors."""

import json

import numpy as np
import pytest

import dualpose
from conftest import assert_close, bits_equal, flat, read_jsonl, run_cli, same_pose

TO = ["dual_quaternion", "matrix", "rodrigues", "screw", "exponential", "position_quaternion", "dual_tensor"]


def twist_at(t, phase):
    return {"primal": [0.8 * np.sin(2 * t + phase), 0.5 * np.cos(3 * t), 1.2 + 0.3 * np.sin(t)],
            "dual": [0.4 * np.cos(t + phase), -0.2, 0.6 * np.sin(5 * t)]}


def stream(seed=1, per_body=100):
    """Three interleaved bodies (one in the body frame) with what the CLI must handle: set poses
    before a body's start, inside the history and after the last sample, a repeated seq, a late
    sample, a gap of 1.2 s, a line that is not a sample."""
    rng = np.random.default_rng(seed)
    lines = [{"body": "cam", "stamp_ns": 5_000_000, "set_pose": {"position_quaternion": {
        "position": [1.0, 2.0, 3.0], "orientation": [0.5, 0.5, 0.5, 0.5]}}}]
    bodies = {"arm": ("space", 0), "leg": ("body", 1_500_000), "cam": ("space", 5_000_000)}
    for k in range(per_body):
        for name, (frame, start) in bodies.items():
            stamp = start + k * 1_000_000 + int(rng.integers(-200_000, 200_000)) * (k > 0)
            if name == "leg" and k >= per_body // 2:
                stamp += 1_200_000_000  # the gap
            lines.append({"body": name, "stamp_ns": stamp, "seq": k + 1, "frame": frame,
                          "twist": twist_at(stamp * 1e-9, len(name))})
        if k == 40:
            lines.append(dict(lines[-1]))  # repeated: seq_not_increasing
            late = dict(lines[-3], stamp_ns=lines[-3]["stamp_ns"] - 400_000, seq=lines[-3]["seq"])
            lines.append(late)  # a late one (reordered with a window, else rejected)
        if k == 60:
            lines.append({"body": "arm", "stamp_ns": 45_000_000, "set_pose": {"matrix": [
                0, -1, 0, 0.5, 1, 0, 0, 0, 0, 0, 1, -0.5, 0, 0, 0, 1]}})  # inside the history: rewound
        if k == 80:
            lines.append({"body": "cam", "stamp_ns": 10**12, "set_pose": {"dual_quaternion": {
                "real": [1, 0, 0, 0], "dual": [0, 0.5, 0, 0]}}})  # after the last: applied
            lines.append({"body": "arm", "stamp_ns": 1})  # not a sample
    return lines


def cli_args(options):
    args = ["integrate"]
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if key == "to":
            value = ",".join(value)
        elif key == "initial":
            value = json.dumps(value)
        args += [flag, str(value)]
    return args


EXTRA = {"order": 3, "history_s": 0.5, "reorder_window_s": 0.001, "gap_policy": "hold", "max_gap_ns": 2_000_000_000,
         "max_step": 4e-4, "initial": {"matrix": [1, 0, 0, 1, 0, 0, -1, 2, 0, 1, 0, 3, 0, 0, 0, 1]}}


@pytest.mark.parametrize("hold", dualpose.HOLDS)
@pytest.mark.parametrize("method", dualpose.METHODS)
@pytest.mark.parametrize("extra", [False, True], ids=["defaults", "options"])
def test_integrate_is_the_cli_bit_for_bit(method, hold, extra):
    options = {"method": method, "hold": hold, "to": TO, **(EXTRA if extra else {})}
    lines = stream()
    ours = dualpose.integrate(lines, **options)
    theirs = run_cli(cli_args(options), lines)
    assert len(ours) == len(theirs) and len(ours) > 290
    assert sum("error" in line for line in theirs) >= 2
    bits_equal(ours, theirs, "integrate")


def test_integrator_push_and_push_many_give_integrates_poses():
    lines = [line for line in stream(seed=2, per_body=300) if "twist" in line and line["seq"] != 41]
    lines.sort(key=lambda line: (line["body"], line["stamp_ns"]))
    expected = dualpose.integrate(lines, to=["dual_quaternion", "matrix"], method="cayley-exact", errors="raise")
    one = dualpose.Integrator(method="cayley-exact")
    statuses = [one.push(x["body"], x["stamp_ns"], x["seq"], x["frame"], x["twist"]["primal"] + x["twist"]["dual"])
                for x in lines]
    assert statuses.count("first_sample") == 3 and "accepted" in statuses
    many = dualpose.Integrator(method="cayley-exact")
    poses = many.push_many([x["body"] for x in lines], np.array([x["stamp_ns"] for x in lines]),
                           np.array([x["seq"] for x in lines], dtype=np.uint64), [x["frame"] for x in lines],
                           np.array([x["twist"]["primal"] + x["twist"]["dual"] for x in lines]))
    for i, line in enumerate(expected):
        assert np.array_equal(poses[i], flat("dual_quaternion", line["dual_quaternion"])), i
    for body in ("arm", "leg", "cam"):
        last = [line for line in expected if line["body"] == body][-1]
        for integrator in (one, many):
            assert np.array_equal(integrator.pose(body, "matrix"), flat("matrix", last["matrix"]))
            assert integrator.stamp_ns(body) == last["stamp_ns"] and integrator.seq(body) == last["seq"]
    assert sorted(many.bodies) == ["arm", "cam", "leg"]


def test_push_many_with_one_body_and_frame_codes():
    n = 1000
    stamps = np.arange(n, dtype=np.int64) * 1_000_000
    twists = np.tile([0.1, 0.2, 0.3, 1.0, 0.0, 0.0], (n, 1))
    a = dualpose.Integrator().push_many("x", stamps, np.arange(1, n + 1), np.ones(n, dtype=np.int8), twists,
                                        form="matrix")
    b = dualpose.Integrator().push_many(["x"] * n, stamps, np.arange(1, n + 1), "body", twists, form="matrix")
    assert a.shape == (n, 4, 4)
    np.testing.assert_array_equal(a, b)


def test_push_many_stops_at_a_rejected_sample_and_keeps_the_ones_before():
    integrator = dualpose.Integrator()
    with pytest.raises(ValueError, match=r"^row 2: x: seq_not_increasing$"):
        integrator.push_many("x", np.array([0, 1000, 2000, 3000]), np.array([1, 2, 2, 3]), "space", np.zeros((4, 6)))
    assert integrator.seq("x") == 2 and integrator.stamp_ns("x") == 1000
    assert integrator.push("x", 3000, 3, "space", np.zeros(6)) == "accepted"


def test_push_rejections_change_nothing():
    integrator = dualpose.Integrator()
    integrator.push("x", 0, 1, "space", [0, 0, 1, 0, 0, 0])
    integrator.push("x", 1_000_000, 2, "space", [0, 0, 1, 0, 0, 0])
    before = integrator.pose("x")
    with pytest.raises(ValueError, match="^x: stamp_not_after_last$"):
        integrator.push("x", 1_000_000, 3, "space", [0, 0, 1, 0, 0, 0])
    with pytest.raises(ValueError, match="^x: frame_changed$"):
        integrator.push("x", 2_000_000, 3, "body", [0, 0, 1, 0, 0, 0])
    with pytest.raises(ValueError, match=r"twist\[2\]: not a finite number"):
        integrator.push("x", 2_000_000, 3, "space", [0, 0, np.inf, 0, 0, 0])
    with pytest.raises(ValueError, match="frame must be"):
        integrator.push("x", 2_000_000, 3, "world", [0, 0, 1, 0, 0, 0])
    with pytest.raises(ValueError, match="longer than 63 bytes"):
        integrator.push("y" * 64, 0, 1, "space", np.zeros(6))
    np.testing.assert_array_equal(integrator.pose("x"), before)
    with pytest.raises(KeyError):
        integrator.pose("nobody")


def test_set_pose_is_the_set_pose_line():
    pose = {"position_quaternion": {"position": [1.0, 0.0, 0.0], "orientation": [0.0, 1.0, 0.0, 0.0]}}
    samples = [{"body": "b", "stamp_ns": k * 1_000_000, "seq": k + 1, "frame": "space",
                "twist": {"primal": [0.0, 0.0, 1.0], "dual": [0.0, 0.0, 0.0]}} for k in range(50)]
    lines = samples[:30] + [{"body": "b", "stamp_ns": 10_500_000, "set_pose": pose}] + samples[30:]
    expected = dualpose.integrate(lines, errors="raise")
    integrator = dualpose.Integrator()
    for x in samples[:30]:
        integrator.push(x["body"], x["stamp_ns"], x["seq"], x["frame"], x["twist"]["primal"] + x["twist"]["dual"])
    assert integrator.set_pose("b", 10_500_000, [1.0, 0, 0, 0, 1, 0, 0], form="position_quaternion") == "rewound"
    for x in samples[30:]:
        integrator.push(x["body"], x["stamp_ns"], x["seq"], x["frame"], x["twist"]["primal"] + x["twist"]["dual"])
    np.testing.assert_array_equal(integrator.pose("b"), flat("dual_quaternion", expected[-1]["dual_quaternion"]))
    assert dualpose.Integrator().set_pose("new", 5, np.eye(4), form="matrix") == "started"
    with pytest.raises(ValueError, match="quaternion norm"):
        integrator.set_pose("b", 10**12, np.zeros(8))


def test_screw_motion_vectors():
    for i, case in enumerate(read_jsonl("screw_motion.jsonl")):
        stamps = [0, round(case["duration"] * 1e9)]  # the constant twist held over the whole motion
        lines = [{"body": "b", "stamp_ns": s, "seq": k + 1, "frame": case["frame"], "twist": case["twist"]}
                 for k, s in enumerate(stamps)]
        out = dualpose.integrate(lines, to="matrix", method="cayley-exact", hold="forward", initial=case["initial"],
                                 max_step=0.5, max_gap_ns=10**10, errors="raise")
        assert_close(np.array(out[-1]["matrix"]).reshape(4, 4), flat("matrix", case["final"]["matrix"]),
                     f"case {i}", rel=1e-9, abs_=5e-9)  # the stamp is the duration rounded to 0.5 ns


def test_integrators_chart_poses_equal_the_conversions():
    out = dualpose.integrate(stream(seed=3)[:200], to=["dual_quaternion", "rodrigues"], order=4)
    for line in out:
        if "error" in line:
            continue
        dq = flat("dual_quaternion", line["dual_quaternion"])
        assert same_pose(dualpose.cayley(flat("rodrigues", line["rodrigues"]), 4), dq) <= 1e-12


@pytest.mark.parametrize("config, message", [
    ({"order": 0}, "^order: must be in 1..16, got 0$"),
    ({"max_step": 0.0}, "^max_step: must be finite and at least 1e-06 s, got 0$"),
    ({"method": "euler"}, '^method: "euler" is not one of'),
    ({"hold": "zero"}, '^hold: "zero" is not one of'),
    ({"gap_policy": "drop"}, '^gap_policy: "drop" is not one of'),
    ({"history_s": 0.1, "reorder_window_s": 0.2}, "^history_s/reorder_window_s: reorder_window_s must not exceed"),
    ({"initial": {"matrix": [2] * 16}}, "^initial: matrix: not a rigid transform"),
    ({"to": ["matrix", "euler"]}, '^to: "euler" is not one of'),
])
def test_bad_options_raise_value_error_naming_the_option(config, message):
    with pytest.raises(ValueError, match=message):
        dualpose.integrate([], **config)
    if "to" not in config:
        with pytest.raises(ValueError, match=message):
            dualpose.Integrator(**config)


def test_unknown_options_are_type_errors():
    with pytest.raises(TypeError, match="unexpected keyword argument 'rate'"):
        dualpose.integrate([], rate=3)
    with pytest.raises(TypeError):
        dualpose.Integrator(to="matrix")


def test_errors_raise_names_the_sample():
    with pytest.raises(ValueError, match=r'^sample 1: missing field "seq"$'):
        dualpose.integrate([{"body": "a", "stamp_ns": 0, "seq": 1, "frame": "space",
                             "twist": {"primal": [0, 0, 0], "dual": [0, 0, 0]}}, {"body": "a", "stamp_ns": 1}],
                           errors="raise")
    out = dualpose.integrate([{"body": "a", "stamp_ns": 0, "seq": 1, "frame": "space",
                               "twist": {"primal": [0, 0, float("nan")], "dual": [0, 0, 0]}}, 3])
    assert out == [{"error": "twist.primal[2]: not a finite number"}, {"error": "expected a JSON object, got number"}]
    with pytest.raises(TypeError):
        dualpose.integrate([{"body": {1, 2}}])


def test_numpy_values_in_samples():
    line = {"body": "a", "stamp_ns": np.int64(5), "seq": np.uint64(1), "frame": "space",
            "twist": {"primal": np.array([0.0, 0.0, 1.0]), "dual": np.zeros(3)}}
    assert dualpose.integrate([line])[0]["stamp_ns"] == 5
