"""tangent(v, order): S and T against the reference vectors and `dualpose tangent`."""

import numpy as np
import pytest

import dualpose
from conftest import assert_close, flat, read_jsonl, run_cli, same_bits

TANGENT = read_jsonl("tangent.jsonl")


def test_s_and_t_match_the_vectors():
    for i, line in enumerate(TANGENT):
        v = flat("rodrigues", {"vector": line["vector"]})
        s, t = dualpose.tangent(v, line["order"])
        assert_close(s, flat("dual_tensor", line["S"]), f"line {i} S")
        assert_close(t, flat("dual_tensor", line["T"]), f"line {i} T")


@pytest.mark.parametrize("order", [1, 2, 3, 6])
def test_s_and_t_are_what_dualpose_tangent_prints(order, rng):
    v = rng.normal(size=(100, 6)) * rng.choice([1e-9, 1.0, 1e3], size=(100, 1))
    v[0] = 0.0
    v[1, :3] = 0.0  # pure dual
    s, t = dualpose.tangent(v, order)
    out = run_cli(["tangent", "--order", str(order)],
                  [{"vector": {"primal": list(r[:3]), "dual": list(r[3:])}} for r in v], check=True)
    for i, line in enumerate(out):
        assert same_bits(t[i], flat("dual_tensor", line["T"])), i
        assert same_bits(s[i], flat("dual_tensor", line["S"]) if line["S"] else np.full((2, 3, 3), np.nan)), i


def test_s_inverts_t(rng):
    v = rng.normal(size=(500, 6))
    s, t = dualpose.tangent(v, 2)
    # Dual 3x3 product: (A + eps B)(C + eps D) = AC + eps (AD + BC).
    primal = s[:, 0] @ t[:, 0]
    dual = s[:, 0] @ t[:, 1] + s[:, 1] @ t[:, 0]
    np.testing.assert_allclose(primal, np.broadcast_to(np.eye(3), primal.shape), atol=1e-12)
    np.testing.assert_allclose(dual, 0.0, atol=1e-11)


def test_bad_vectors_raise():
    with pytest.raises(ValueError, match=r"^row 1: rodrigues\.vector\.dual\[0\]: not a finite number$"):
        dualpose.tangent([[0.0] * 6, [0, 0, 0, np.nan, 0, 0]], 2)
    with pytest.raises(ValueError, match="shape"):
        dualpose.tangent(np.zeros(5), 2)
    with pytest.raises(ValueError, match="order"):
        dualpose.tangent(np.zeros(6), 0)
