"""convert, cayley, cayley_inverse: every form against the reference vectors, scipy's Rotation and
`dualpose convert`; round trips; the core's edge cases; bad input."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import dualpose
from conftest import FORMS, assert_close, dq_of, flat, random_poses, read_jsonl, run_cli, same_bits, same_pose

POSES = read_jsonl("poses.jsonl")
INPUT_FORMS = ["position_quaternion", "dual_quaternion", "dual_tensor", "matrix", "screw", "exponential"]


def test_version_is_the_projects():
    assert dualpose.__version__ == "0.1.0"


def test_docstrings_state_the_layouts():
    assert "(..., 4, 4)" in dualpose.__doc__ and "(..., 12)" in dualpose.__doc__
    assert "ValueError" in dualpose.convert.__doc__ and "FORMS[src]" in dualpose.convert.__doc__


@pytest.mark.parametrize("src", INPUT_FORMS)
def test_every_form_to_every_form_matches_the_vectors(src):
    x = np.stack([flat(src, line[src]) for line in POSES])
    for dst in INPUT_FORMS:
        assert_close(dualpose.convert(x, src, dst), np.stack([flat(dst, line[dst]) for line in POSES]), f"{src}->{dst}")


@pytest.mark.parametrize("order", range(1, 7))
def test_rodrigues_branches_match_the_vectors(order):
    x = np.stack([flat("dual_quaternion", line["dual_quaternion"]) for line in POSES])
    expected = np.stack([[flat("rodrigues", b) for b in line["rodrigues_branches"][str(order)]] for line in POSES])
    assert_close(dualpose.cayley_inverse(x, order, "all"), expected, f"order {order}")
    for k in range(order):
        assert_close(dualpose.convert(x, "dual_quaternion", "rodrigues", order=order, branch=k), expected[:, k],
                     f"order {order} branch {k}")
        regular = ~np.isnan(expected[:, k, 0])
        back = dualpose.cayley(expected[regular, k], order)
        assert same_pose(back, x[regular]).max() <= 1e-9, (order, k)


def test_rotations_agree_with_scipy(rng):
    dq = random_poses(2000, rng)
    rotation = Rotation.from_quat(dq[:, [1, 2, 3, 0]])
    m = dualpose.convert(dq, "dual_quaternion", "matrix")
    np.testing.assert_allclose(m[:, :3, :3], rotation.as_matrix(), atol=1e-14)
    np.testing.assert_allclose(dualpose.convert(dq, "dual_quaternion", "exponential")[:, :3], rotation.as_rotvec(),
                               atol=1e-13)
    np.testing.assert_allclose(dualpose.convert(dq, "dual_quaternion", "dual_tensor")[:, 0], rotation.as_matrix(),
                               atol=1e-14)
    # Order-2 Rodrigues branch 0 is tan(alpha/4) u: the modified Rodrigues parameters.
    np.testing.assert_allclose(dualpose.cayley_inverse(dq, 2)[:, :3], rotation.as_mrp(), atol=1e-13)
    # Order 1: tan(alpha/2) u, the Gibbs vector.
    np.testing.assert_allclose(dualpose.cayley_inverse(dq, 1)[:, :3], dq[:, 1:4] / dq[:, :1], rtol=1e-12)
    np.testing.assert_allclose(dualpose.convert(dq, "dual_quaternion", "screw")[:, 0], rotation.magnitude(), atol=1e-13)
    # From scipy's matrices back: the same rotation.
    back = dualpose.convert(np.concatenate([np.concatenate([rotation.as_matrix(), m[:, :3, 3:]], axis=2),
                                            m[:, 3:, :]], axis=1), "matrix", "dual_quaternion")
    assert same_pose(back, dq).max() <= 1e-14


def test_positions_are_the_translation(rng):
    dq = random_poses(1000, rng)
    pq = dualpose.convert(dq, "dual_quaternion", "position_quaternion")
    m = dualpose.convert(dq, "dual_quaternion", "matrix")
    np.testing.assert_allclose(pq[:, :3], m[:, :3, 3], atol=1e-15)
    again = dq_of(pq[:, 3:], pq[:, :3])
    assert same_pose(again, dq).max() <= 1e-15
    np.testing.assert_array_equal(m[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (1000, 1)))


@pytest.mark.parametrize("form", FORMS)
def test_round_trips_over_1e5_random_poses(form, rng):
    dq = random_poses(100_000, rng, scale=10.0)
    for order in (1, 2, 5) if form == "rodrigues" else (2,):
        there = dualpose.convert(dq, "dual_quaternion", form, order=order)
        back = dualpose.convert(there, form, "dual_quaternion", order=order)
        # Near a pole of the branch (order 1 at a half turn) |v| is large and amplifies the rounding.
        size = np.linalg.norm(there[:, :3], axis=1) if form == "rodrigues" else 0.0
        assert (same_pose(back, dq) <= 1e-12 * (1.0 + size)).all(), (form, order)


def test_any_batch_shape(rng):
    dq = random_poses(24, rng).reshape(2, 3, 4, 8)
    m = dualpose.convert(dq, "dual_quaternion", "matrix")
    assert m.shape == (2, 3, 4, 4, 4)
    np.testing.assert_array_equal(m.reshape(24, 4, 4), dualpose.convert(dq.reshape(24, 8), "dual_quaternion", "matrix"))
    assert dualpose.convert(dq[0, 0, 0], "dual_quaternion", "dual_tensor").shape == (2, 3, 3)
    assert dualpose.convert(np.zeros((0, 8)), "dual_quaternion", "screw").shape == (0, 12)
    assert dualpose.convert([1, 0, 0, 0, 0, 0, 0, 0], "dual_quaternion", "position_quaternion").shape == (7,)


@pytest.mark.parametrize("src", INPUT_FORMS + ["rodrigues"])
def test_arrays_hold_the_numbers_dualpose_convert_prints(src, rng):
    dq = random_poses(150, rng)
    dq[0] = [1, 0, 0, 0, 0, 0, 0, 0]            # identity: screw nulls
    dq[1] = dq_of([1, 0, 0, 0], [0.3, -2, 1])[0]  # pure translation: pitch null
    dq[2] = dq_of([0, 0, 1, 0], [1, 2, 3])[0]   # half turn: order-1 branch 0 singular
    x = dualpose.convert(dq, "dual_quaternion", src, order=3)
    cli_in = [{src: _json_of(src, row, 3)} for row in x]
    out = run_cli(["convert", "--to", ",".join(FORMS), "--order", "3"], cli_in, check=True)
    for form in FORMS:
        ours = dualpose.convert(x, src, form, order=3)
        for i, line in enumerate(out):
            assert same_bits(ours[i], flat(form, line[form])), (src, form, i, line[form])


def _json_of(form, row, order):
    """The JSON form of one array row (null for NaN fields), as `dualpose convert` reads it."""
    row = [None if math.isnan(v) else float(v) for v in np.ravel(row)]

    def dual(a):
        return None if a[0] is None else {"primal": a[:3], "dual": a[3:]}

    if form == "dual_quaternion":
        return {"real": row[:4], "dual": row[4:]}
    if form == "dual_tensor":
        return {"primal": row[:9], "dual": row[9:]}
    if form == "matrix":
        return row
    if form == "position_quaternion":
        return {"position": row[:3], "orientation": row[3:]}
    if form == "rodrigues":
        return {"order": order, "vector": dual(row)}
    if form == "screw":
        return {"angle": row[0], "displacement": row[1], "axis": dual(row[2:8]),
                "point": None if row[8] is None else row[8:11], "pitch": row[11]}
    return dual(row)


# ---- edge cases (tests/core/edge_cases_test.cpp) --------------------------------------------------

IDENTITY = np.array([1.0, 0, 0, 0, 0, 0, 0, 0])


def test_identity_in_every_form():
    for form in FORMS:
        for order in (1, 2, 3):
            x = dualpose.convert(IDENTITY, "dual_quaternion", form, order=order)
            np.testing.assert_array_equal(dualpose.convert(x, form, "dual_quaternion", order=order), IDENTITY)
    s = dualpose.convert(IDENTITY, "dual_quaternion", "screw")
    assert s[0] == 0 and s[1] == 0 and np.isnan(s[2:]).all()  # axis, point, pitch null
    np.testing.assert_array_equal(dualpose.convert(IDENTITY, "dual_quaternion", "matrix"), np.eye(4))
    # Every branch k >= 1 of the identity is singular (every axis fits).
    v = dualpose.cayley_inverse(IDENTITY, 4, "all")
    np.testing.assert_array_equal(v[0], np.zeros(6))
    assert np.isnan(v[1:]).all()


@pytest.mark.parametrize("distance", [1e-9, 1.0, 1e3, 1e6])
def test_pure_translation(distance):
    t = np.array([0.6, -0.8, 0.0]) * distance
    dq = dq_of([1, 0, 0, 0], t)[0]
    s = dualpose.convert(dq, "dual_quaternion", "screw")
    assert s[0] == 0 and math.isclose(s[1], distance, rel_tol=1e-15)
    np.testing.assert_allclose(s[2:5], [0.6, -0.8, 0.0], atol=1e-15)  # axis = direction of travel
    np.testing.assert_array_equal(s[5:8], 0.0)                        # moment 0
    np.testing.assert_array_equal(s[8:11], 0.0)                       # point = origin
    assert np.isnan(s[11])                                             # pitch null
    for form in FORMS:
        back = dualpose.convert(dualpose.convert(dq, "dual_quaternion", form), form, "dual_quaternion")
        assert same_pose(back, dq) <= 1e-15 * max(1.0, distance), form


@pytest.mark.parametrize("angle", [math.pi, math.pi - 1e-9])
def test_half_turns(angle):
    axis = np.array([2.0, -1.0, 2.0]) / 3.0
    q = np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * axis])
    dq = dq_of(q, [0.5, 1.0, -1.5])[0]
    for form in FORMS:
        back = dualpose.convert(dualpose.convert(dq, "dual_quaternion", form), form, "dual_quaternion")
        assert same_pose(back, dq) <= 1e-12, form
    log = dualpose.convert(dq, "dual_quaternion", "exponential")
    assert math.isclose(np.linalg.norm(log[:3]), angle, rel_tol=1e-15)
    v1 = dualpose.cayley_inverse(dq, 1)
    if angle == math.pi:
        assert np.isnan(v1).all()                 # order 1, branch 0: singular at the half turn
        with pytest.raises(ValueError, match="singular Rodrigues vector"):
            dualpose.cayley(v1, 1)
    else:
        assert np.isfinite(v1).all() and np.linalg.norm(v1[:3]) > 1e8
    assert np.isfinite(dualpose.cayley_inverse(dq, 2)).all()


@pytest.mark.parametrize("angle", [1e-12, 1e-8, 1e-4])
def test_tiny_angles_stay_exact(angle):
    q = np.array([math.cos(angle / 2), 0.0, math.sin(angle / 2), 0.0])
    dq = dq_of(q, [1.0, 2.0, 3.0])[0]
    s = dualpose.convert(dq, "dual_quaternion", "screw")
    assert math.isclose(s[0], angle, rel_tol=1e-12)
    log = dualpose.convert(dq, "dual_quaternion", "exponential")
    assert math.isclose(log[1], angle, rel_tol=1e-12)
    for form in FORMS:
        for order in (1, 2, 4):
            back = dualpose.convert(dualpose.convert(dq, "dual_quaternion", form, order=order), form,
                                    "dual_quaternion", order=order)
            assert same_pose(back, dq) <= 1e-14, (form, order)


def test_large_translations_round_trip_relative_to_the_translation(rng):
    dq = random_poses(1000, rng, scale=1e6)
    for form in FORMS:
        back = dualpose.convert(dualpose.convert(dq, "dual_quaternion", form), form, "dual_quaternion")
        assert (same_pose(back, dq) <= 1e-15 * 1e6 * 10).all(), form


def test_branch_singularities_approaching_every_pole():
    # Branch k of order n is singular where alpha + 2 k pi = n pi: approach each pole from below.
    axis = np.array([0.0, 0.0, 1.0])
    for n in range(1, 6):
        for k in range(n):
            pole = n * math.pi - 2 * k * math.pi
            if not 0 < pole <= math.pi:
                continue
            for gap in (1e-3, 1e-6):
                alpha = pole - gap
                dq = dq_of(np.concatenate([[math.cos(alpha / 2)], math.sin(alpha / 2) * axis]), [1, 0, 0])[0]
                v = dualpose.convert(dq, "dual_quaternion", "rodrigues", order=n, branch=k)
                assert np.isfinite(v).all() and np.linalg.norm(v[:3]) > 1 / gap / 10, (n, k, gap)
                assert same_pose(dualpose.cayley(v, n), dq) <= 1e-9 * max(1.0, np.linalg.norm(v[:3]) * 1e-6), (n, k)


def test_cayley_of_huge_vectors_is_finite():
    v = np.array([[1e12, 0, 0, 0, 1.0, 0], [0, 1e100, 0, 1, 0, 0]])
    dq = dualpose.cayley(v, 2)
    assert np.isfinite(dq).all()
    np.testing.assert_allclose(np.linalg.norm(dq[:, :4], axis=1), 1.0, atol=1e-15)


def test_cayley_is_convert_from_rodrigues(rng):
    v = rng.normal(size=(100, 6))
    for to in FORMS:
        np.testing.assert_array_equal(dualpose.cayley(v, 3, to=to), dualpose.convert(v, "rodrigues", to, order=3))


# ---- bad input --------------------------------------------------------------------------------------

def test_wrong_shapes_raise_value_error():
    with pytest.raises(ValueError, match=r"x: a dual_quaternion array has shape \(\.\.\., 8\), got \(3, 7\)"):
        dualpose.convert(np.zeros((3, 7)), "dual_quaternion", "matrix")
    with pytest.raises(ValueError, match=r"\(\.\.\., 4, 4\)"):
        dualpose.convert(np.zeros((2, 16)), "matrix", "dual_quaternion")
    with pytest.raises(ValueError, match="shape"):
        dualpose.convert(1.0, "dual_quaternion", "matrix")
    with pytest.raises(TypeError):
        dualpose.convert(["a"] * 8, "dual_quaternion", "matrix")
    with pytest.raises(ValueError, match="unknown form \"quaternion\""):
        dualpose.convert(IDENTITY, "quaternion", "matrix")
    with pytest.raises(ValueError, match="order must be in 1..16"):
        dualpose.convert(IDENTITY, "dual_quaternion", "rodrigues", order=17)
    with pytest.raises(ValueError, match="branch must be in 0..2"):
        dualpose.convert(IDENTITY, "dual_quaternion", "rodrigues", order=3, branch=3)


def test_nan_and_inf_name_the_row_and_field(rng):
    dq = random_poses(5, rng)
    dq[3, 6] = np.nan
    with pytest.raises(ValueError, match=r"^row 3: dual_quaternion\.dual\[2\]: not a finite number$"):
        dualpose.convert(dq, "dual_quaternion", "matrix")
    m = np.tile(np.eye(4), (2, 3, 1, 1))
    m[1, 2, 0, 3] = np.inf
    with pytest.raises(ValueError, match=r"^row \(1, 2\): matrix\[3\]: not a finite number$"):
        dualpose.convert(m, "matrix", "dual_quaternion")
    s = dualpose.convert(random_poses(1, rng), "dual_quaternion", "screw")
    s[0, 3] = np.nan  # one component of the axis: not a null axis
    with pytest.raises(ValueError, match=r"screw\.axis\.primal\[1\]: not a finite number"):
        dualpose.convert(s, "screw", "matrix")


def test_non_unit_and_non_rigid_inputs_are_refused_with_the_clis_tolerance():
    with pytest.raises(ValueError, match=r"^dual_quaternion\.real: quaternion norm 1\.1 is not 1 \(tolerance 1e-06\)$"):
        dualpose.convert([1.1, 0, 0, 0, 0, 0, 0, 0], "dual_quaternion", "matrix")
    dualpose.convert([1 + 0.9e-6, 0, 0, 0, 0, 0, 0, 0], "dual_quaternion", "matrix")  # inside the tolerance
    with pytest.raises(ValueError, match="not orthogonal"):
        dualpose.convert([1, 0, 0, 0, 0.1, 0, 0, 0], "dual_quaternion", "matrix")
    m = np.eye(4)
    m[3, 0] = 0.01
    with pytest.raises(ValueError, match="last row is not 0 0 0 1"):
        dualpose.convert(m, "matrix", "dual_quaternion")
    with pytest.raises(ValueError, match="a reflection"):
        dualpose.convert(np.diag([1.0, 1, -1, 1]), "matrix", "dual_quaternion")
    with pytest.raises(ValueError, match=r"^position_quaternion\.orientation: quaternion norm"):
        dualpose.convert([0, 0, 0, 0, 0, 0, 0], "position_quaternion", "matrix")
    t = np.zeros((2, 3, 3))
    t[0] = np.eye(3)
    t[1] = np.eye(3)  # D R^T = I: not skew
    with pytest.raises(ValueError, match=r"dual_tensor\.dual: not skew\(rho\) R"):
        dualpose.convert(t, "dual_tensor", "matrix")
    with pytest.raises(ValueError, match=r"screw\.axis\.primal: not a unit vector"):
        dualpose.convert([1, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0], "screw", "matrix")
    with pytest.raises(ValueError, match="singular Rodrigues vector"):
        dualpose.convert([np.nan] * 6, "rodrigues", "matrix")


@pytest.mark.parametrize("bad", [
    {"dual_quaternion": {"real": [1.5, 0, 0, 0], "dual": [0, 0, 0, 0]}},
    {"dual_quaternion": {"real": [1, 0, 0, 0], "dual": [0.5, 0, 0, 0]}},
    {"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1]},
    {"matrix": [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]},
    {"position_quaternion": {"position": [0, 0, 0], "orientation": [0.5, 0, 0, 0]}},
    {"screw": {"angle": 1, "displacement": 0, "axis": {"primal": [0, 0, 1], "dual": [0, 0, 1]},
               "point": [0, 0, 0], "pitch": 0}},
    {"screw": {"angle": 1, "displacement": 2, "axis": {"primal": [0, 0, 1], "dual": [0, 0, 0]},
               "point": [0, 0, 0], "pitch": 3}},
    {"exponential": {"primal": [0, 0, 0], "dual": [1e200, 0, 0]}},
])
def test_refusals_carry_the_clis_messages(bad):
    (form, value), = bad.items()
    x = flat(form, value)
    with pytest.raises(ValueError) as raised:
        dualpose.convert(x, form, "dual_quaternion")
    cli = run_cli(["convert", "--to", "matrix"], [bad])
    assert str(raised.value) == cli[0]["error"]


def test_strings_and_objects_are_type_errors():
    with pytest.raises(TypeError):
        dualpose.convert(object(), "dual_quaternion", "matrix")
