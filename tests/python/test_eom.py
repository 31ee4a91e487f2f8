"""abbsim.eom from Python: shapes, layouts, errors."""

from __future__ import annotations

import numpy as np
import pytest

import abbsim


def test_shapes_and_equilibrium(paper: abbsim.Params) -> None:
    a = 2 * np.pi / 3
    M, N = abbsim.eom(paper, [0, 0, 0, 0, a, -a], np.zeros(6))
    assert M.shape == (6, 6) and N.shape == (6,)
    assert np.abs(N).max() < 1e-9
    assert M[0, 0] == pytest.approx(paper.M + 2 * paper.m)


def test_any_layout_and_dtype(paper: abbsim.Params) -> None:
    rng = np.random.default_rng(0)
    q = rng.normal(size=12)[::2] * 1e-3  # non-contiguous view
    qd = np.asfortranarray(rng.normal(size=6)).astype(np.float32)
    M1, N1 = abbsim.eom(paper, q, qd)
    M2, N2 = abbsim.eom(paper, np.array(q), np.array(qd, dtype=float))
    np.testing.assert_array_equal(M1, M2)
    np.testing.assert_array_equal(N1, N2)


@pytest.mark.parametrize(
    "q, qd, match",
    [
        (np.zeros(5), np.zeros(6), "q"),
        (np.zeros(6), np.zeros(7), "qdot"),
        (np.zeros((2, 3)), np.zeros(6), "shape"),
        ([0, 0, np.nan, 0, 0, 0], np.zeros(6), r"q\[2\]"),
        (np.zeros(6), [0, 0, 0, np.inf, 0, 0], r"qdot\[3\]"),
        (["a"] * 6, np.zeros(6), "real numbers"),
    ],
)
def test_bad_states(paper: abbsim.Params, q: object, qd: object, match: str) -> None:
    with pytest.raises(abbsim.ParameterError, match=match):
        abbsim.eom(paper, q, qd)
