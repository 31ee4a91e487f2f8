"""Reliability (issue 8) of Params and eom from Python: hostile values and property tests.

Every call returns a value or raises a typed ``abbsim.AbbError`` subclass naming what was wrong;
never another exception, never a crash, never NaN in a value that was accepted.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import abbsim

FIELDS = ["M", "m", "R", "L", "EI", "J", "Jz", "eps", "D", "c_t", "c_r", "omega"]
RATIOS = ["omega_ratio", "mass_ratio", "eccentricity_ratio", "drag_ratio", "zeta_t", "zeta_r", "length_ratio"]
HOSTILE = [math.nan, math.inf, -math.inf, -1.0, -0.0, 0.0, 1e-320, 1e-300, 1e300, 1.7e308, -1.7e308]
HOSTILE_TYPES: list[object] = ["1.0x", None, [1.0], {"a": 1}, 1 + 2j]


@pytest.mark.parametrize("name", FIELDS + RATIOS)
@pytest.mark.parametrize("value", HOSTILE)
def test_hostile_values(name: str, value: float) -> None:
    try:
        p = abbsim.Params.paper().replace(**{name: value})
    except abbsim.ParameterError as e:
        msg = str(e)
        assert "`" in msg and ("=" in msg), msg
        return
    # accepted: a legal value, and everything derived is finite
    assert math.isfinite(value) and value >= 0.0
    assert all(math.isfinite(v) for v in p.to_dict().values())


@pytest.mark.parametrize("name", FIELDS + ["n_balls", "omega_ratio"])
@pytest.mark.parametrize("value", HOSTILE_TYPES)
def test_hostile_types(name: str, value: object) -> None:
    with pytest.raises(abbsim.ParameterError, match=name):
        abbsim.Params.paper().replace(**{name: value})  # type: ignore[arg-type]


@settings(max_examples=300, deadline=None)
@given(
    st.dictionaries(
        st.sampled_from(FIELDS + RATIOS + ["n_balls"]),
        st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 300)),
        max_size=5,
    )
)
def test_replace_returns_or_raises_typed(kw: dict[str, float]) -> None:
    try:
        p = abbsim.Params.paper().replace(**kw)
    except abbsim.ParameterError:
        return
    assert all(math.isfinite(v) for v in p.to_dict().values())


@settings(max_examples=200, deadline=None)
@given(
    q=st.lists(st.floats(-1e3, 1e3), min_size=6, max_size=6),
    qd=st.lists(st.floats(-1e3, 1e3), min_size=6, max_size=6),
)
def test_eom_finite_for_finite_states(q: list[float], qd: list[float]) -> None:
    M, N = abbsim.eom(abbsim.Params.paper(), q, qd)
    assert np.all(np.isfinite(M)) and np.all(np.isfinite(N))


@pytest.mark.parametrize(
    "q",
    [np.zeros(0), np.zeros(6, dtype=np.complex128), np.zeros((6, 1)), np.array(["x"] * 6), None],
)
def test_eom_bad_arrays(q: object) -> None:
    with pytest.raises(abbsim.ParameterError):
        abbsim.eom(abbsim.Params.paper(), q, np.zeros(6))
