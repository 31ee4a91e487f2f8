"""Cross-method: abbsim's integrators against scipy's DOP853 at rtol 1e-12.

The reference integrates the same regular equations M(q) qddot + N(q, qdot) = 0 (mass matrix
and forces from ``abbsim.eom``, which is itself checked against an independent sympy
derivation) with ``scipy.integrate.solve_ivp``, so the time stepping, error control and dense
output are independent of abbsim's. Over the first 0.5 s at omega/omega0 = 0.5 and 3 (the
sensitive transient), both abbsim methods must agree with the reference to within what their
tolerances promise, and their error must fall as rtol is tightened.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import abbsim

T_END = 0.5


def _rhs(p: abbsim.Params):  # type: ignore[no-untyped-def]
    d = p.ndof

    def f(_t: float, y: np.ndarray) -> np.ndarray:
        m, n = abbsim.eom(p, y[:d], y[d:])
        return np.concatenate([y[d:], np.linalg.solve(m, -n)])

    return f


@functools.lru_cache(maxsize=None)
def reference(omega_ratio: float) -> np.ndarray:
    p = abbsim.Params.paper().replace(omega_ratio=omega_ratio)
    y0 = abbsim.state_from_paper(p)
    sol = solve_ivp(_rhs(p), (0.0, T_END), y0, method="DOP853", rtol=1e-12, atol=1e-15)
    assert sol.success, sol.message
    return sol.y[:, -1]


def state_error(p: abbsim.Params, y: np.ndarray, ref: np.ndarray) -> float:
    """Largest error, coordinates scaled by (1 mm, 1 rad) and rates by (1 mm, 1 rad) x omega."""
    d = p.ndof
    scale = np.r_[1e-3, 1e-3, np.ones(d - 2)]
    scale = np.r_[scale, scale * p.omega]
    return float(np.max(np.abs(y - ref) / scale))


@pytest.mark.parametrize("omega_ratio", [0.5, 3.0])
@pytest.mark.parametrize(
    "method, rtols",
    [("dop853", (1e-6, 1e-8, 1e-10)), ("generalized-alpha", (1e-5, 1e-7))],
)
def test_cross_method_against_scipy_dop853(omega_ratio: float, method: str, rtols: tuple[float, ...]) -> None:
    p = abbsim.Params.paper().replace(omega_ratio=omega_ratio)
    ref = reference(omega_ratio)
    errors = []
    for rtol in rtols:
        sol = abbsim.simulate(p, T_END, method=method, rtol=rtol, atol=rtol * 1e-2, t_eval=[T_END])
        assert sol.success
        e = state_error(p, sol.y_end, ref)
        # the promise of local error control: at most ~ (steps x rtol) globally (measured
        # multiples 0.2-4 on this problem; 10 is the bound)
        assert e < 10.0 * sol.steps * rtol, f"{method} rtol {rtol}: error {e:.3e} with {sol.steps} steps"
        errors.append(e)
    # the achieved error falls as rtol is tightened (by 100x per tolerance decade pair for
    # DOP853, and at least 10x for the second-order method)
    factor = 30.0 if method == "dop853" else 10.0
    for a, b in zip(errors, errors[1:]):
        assert b * factor < a, f"{method}: errors {errors}"


def test_dop853_matches_scipy_at_the_same_tolerance() -> None:
    """The same method at rtol 1e-9 gives the same end state as scipy's (to the tolerance)."""
    p = abbsim.Params.paper().replace(omega_ratio=3.0)
    y0 = abbsim.state_from_paper(p)
    theirs = solve_ivp(_rhs(p), (0.0, T_END), y0, method="DOP853", rtol=1e-9, atol=1e-12).y[:, -1]
    ours = abbsim.simulate(p, T_END, method="dop853", rtol=1e-9, atol=1e-12, t_eval=[T_END]).y_end
    ref = reference(3.0)
    assert state_error(p, ours, ref) < 1e-4
    assert state_error(p, theirs, ref) < 1e-4
    assert state_error(p, ours, theirs) < 1e-4
