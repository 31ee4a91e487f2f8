"""Typed results across the Python boundary (issue 21 item 5).

The bindings that the result classes ``Solution``, ``Ensemble`` (and so ``BasinMap`` and
``MonteCarlo``), ``StabilityMap``, ``BoundaryCurve``, ``Campbell``, ``Branch``,
``PeriodicOrbits`` and ``BifurcationCurve`` are built from return frozen typed Rust classes
(``RawSolution``, ``RawEnsemble``, ``RawStabilityMap``, ``RawBoundaryCurve``, ``RawCampbell``,
``RawBranch``/``RawSpecialPoint``, ``RawOrbitBranch``/``RawCycleSpecialPoint``, ``RawCurve``) whose getters hand out read-only numpy arrays of a fixed
dtype and rank, and plain ints, bools and strings: no dict keyed by strings and no positional
tuple crosses the boundary. Each test calls the private binding exactly as the wrapper calls it
and checks the raw object's type and every field's type, so a binding that went back to a dict
or a tuple (or dropped, renamed or retyped a field) fails here.
"""

from __future__ import annotations

import numpy as np
import pytest

import abbsim
import abbsim._maps
import abbsim._modal
from abbsim import _abbsim

# name -> expected kind of each field: (dtype, ndim) for an array, else a Python type
ARRAY = tuple
SOLUTION = {
    "t": (np.float64, 1),
    "q": (np.float64, 2),
    "qdot": (np.float64, 2),
    "omega": (np.float64, 1),
    "torque": (np.float64, 1),
    "success": bool,
    "message": str,
    "method": str,
    "nfev": int,
    "njev": int,
    "nlu": int,
    "steps": int,
    "rejected": int,
    "newton_iterations": int,
    "newton_failures": int,
    "event_t": (np.float64, 1),
    "event_ball": (np.int64, 1),
    "event_kind": list,
    "event_mode": list,
}
ENSEMBLE = {
    "codes": (np.uint8, 1),
    "final_q": (np.float64, 2),
    "final_qdot": (np.float64, 2),
    "peak_r": (np.float64, 1),
    "late_peak_r": (np.float64, 1),
    "settle_time": (np.float64, 1),
    "error_index": (np.int64, 1),
    "error_text": list,
    "store_times": (np.float64, 1),
    "stored": (np.float64, 3),
    "sample_times": (np.float64, 1),
    "method": str,
    "ndof": int,
}
MAP = {
    "codes": (np.uint8, 2),
    "abscissa": (np.float64, 2),
    "x": (np.float64, 1),
    "y": (np.float64, 1),
    "method": str,
    "failures": int,
    "first_failure": (str, type(None)),
    "fallbacks": int,
    "curves": tuple,
    "crossings": (np.float64, 2),
    "evaluations": int,
}
CURVE = {
    "from_verdict": str,
    "to_verdict": str,
    "direction": str,
    "x": (np.float64, 1),
    "y": (np.float64, 1),
}
CAMPBELL = {
    "n_modes": int,
    "eigenvalue": (np.complex128, 2),
    "eigenvalue_rotating": (np.complex128, 2),
    "frequency": (np.float64, 2),
    "whirl_code": (np.uint8, 2),
    "log_dec": (np.float64, 2),
    "damping_ratio": (np.float64, 2),
    "rotor_share": (np.float64, 2),
    "ball_share": (np.float64, 2),
    "stable": (np.bool_, 2),
    "line": (np.int64, 2),
}


def _properties(cls: type) -> set[str]:
    return {k for k, v in vars(cls).items() if not k.startswith("_") and hasattr(v, "__get__") and not callable(v)}


def check_raw(raw: object, cls: type, spec: dict[str, object]) -> None:
    """``raw`` is exactly ``cls`` (no dict, tuple or list), has exactly the fields of ``spec``,
    each of its type, arrays read-only; and it is frozen."""
    assert not isinstance(raw, (dict, tuple, list)), f"binding returned a {type(raw).__name__}"
    assert type(raw) is cls, type(raw)
    assert _properties(cls) == set(spec), sorted(_properties(cls) ^ set(spec))
    for name, kind in spec.items():
        v = getattr(raw, name)
        if isinstance(kind, ARRAY) and kind and isinstance(kind[1], int):
            dtype, ndim = kind
            assert isinstance(v, np.ndarray), (name, type(v))
            assert v.dtype == np.dtype(dtype), (name, v.dtype)
            assert v.ndim == ndim, (name, v.shape)
            assert not v.flags.writeable, f"{name} is writeable"
            with pytest.raises(ValueError):
                v[...] = v
            # the same array on every access (no copy per access)
            assert getattr(raw, name) is v
        else:
            assert isinstance(v, kind), (name, type(v))  # type: ignore[arg-type]
            if isinstance(kind, type) and kind is not type(None):
                assert type(v) is kind, (name, type(v))
    with pytest.raises(AttributeError):
        setattr(raw, next(iter(spec)), None)
    with pytest.raises(TypeError):
        cls()


def test_code_names_agree() -> None:
    """The codes that cross as uint8 are decoded by the Python name tuples in the Rust order."""
    assert _abbsim._OUTCOMES == abbsim.OUTCOMES
    assert _abbsim._MAP_VERDICTS == abbsim._maps.VERDICTS
    assert _abbsim._WHIRLS == abbsim._modal.WHIRLS


@pytest.mark.parametrize("method", ["dop853", "generalized-alpha"])
def test_simulate_raw(paper: abbsim.Params, method: str) -> None:
    p = paper.replace(omega_ratio=3.0)
    t_eval = np.linspace(0.0, 0.01, 5)
    raw = _abbsim._simulate(p, 0.01, None, t_eval, method)
    check_raw(raw, _abbsim.RawSolution, SOLUTION)
    assert raw.q.shape == raw.qdot.shape == (5, p.ndof)
    assert raw.t.shape == raw.omega.shape == raw.torque.shape == (5,)
    assert raw.method == method and raw.success and raw.steps > 0
    sol = abbsim.simulate(p, 0.01, t_eval=t_eval, method=method)
    assert np.array_equal(sol.q, raw.q) and np.array_equal(sol.t, raw.t)
    assert (sol.nfev, sol.message) == (raw.nfev, raw.message)


def test_simulate_raw_jeffcott() -> None:
    p = abbsim.Params.paper().replace(rotor="jeffcott")
    raw = _abbsim._simulate(p, 0.002, None, np.array([0.0, 0.001, 0.002]), "dop853")
    check_raw(raw, _abbsim.RawSolution, SOLUTION)
    assert raw.q.shape == (3, p.ndof) == (3, p.n_balls + 2)


_CRITERIA = (0.1, 0.05, 1e-3, 0.01, 0.25)


def test_ensemble_raw(paper: abbsim.Params) -> None:
    p = paper.replace(omega_ratio=3.0)
    y0 = np.array([abbsim.state_from_paper(p, phi=[a, a + 0.5]) for a in (0.0, 1.0, 2.0)])
    store = np.array([0.0, 0.05])
    raw = _abbsim._ensemble(
        [p], y0.reshape(-1), 3, 0.1, "dop853", 1e-8, 1e-10, 0.8, None, None, 50_000_000, 11, store, _CRITERIA
    )
    check_raw(raw, _abbsim.RawEnsemble, ENSEMBLE)
    d = p.ndof
    assert raw.ndof == d
    assert raw.final_q.shape == raw.final_qdot.shape == (3, d)
    assert raw.stored.shape == (3, 2, 2 * d)
    assert raw.codes.shape == raw.peak_r.shape == (3,)
    assert raw.sample_times.shape == (11,) and raw.method == "dop853"
    assert raw.error_index.shape == (0,) and raw.error_text == []
    e = abbsim.ensemble(p, y0, t_end=0.1, samples=11, store_times=store)
    assert np.array_equal(e.final_q, raw.final_q) and np.array_equal(e.codes, raw.codes)


def test_ensemble_raw_failures(paper: abbsim.Params) -> None:
    """Failed members cross as an int64 index array and a list of their texts."""
    p = paper.replace(omega_ratio=3.0)
    y0 = np.tile(abbsim.state_from_paper(p), (2, 1))
    raw = _abbsim._ensemble(
        [p], y0.reshape(-1), 2, 0.1, "dop853", 1e-8, 1e-10, 0.8, None, None, 3, 11, None, _CRITERIA
    )
    check_raw(raw, _abbsim.RawEnsemble, ENSEMBLE)
    assert raw.error_index.tolist() == [0, 1]
    assert len(raw.error_text) == 2 and all(isinstance(t, str) and t for t in raw.error_text)
    assert raw.codes.tolist() == [abbsim.OUTCOMES.index("failed")] * 2


def test_basin_raw(paper: abbsim.Params) -> None:
    p = paper.replace(omega_ratio=3.0)
    base = _abbsim._paper_initial_state(p)
    xs, ys = np.array([0.0, 2.0]), np.array([1.0, 3.0, 4.0])
    raw = _abbsim._basin(
        p, base, "phi_1", xs, "phi_2", ys, 0, 6, 0.1, "dop853", 1e-8, 1e-10, 0.8, None, None, 50_000_000, 11,
        _CRITERIA,
    )  # fmt: skip
    check_raw(raw, _abbsim.RawEnsemble, ENSEMBLE)
    assert raw.final_q.shape == (6, p.ndof) and raw.stored.shape == (6, 0, 2 * p.ndof)
    b = abbsim.basin_map(p, x=("phi_1", xs), y=("phi_2", ys), t_end=0.1, samples=11)
    assert np.array_equal(b.ensemble.final_q, raw.final_q)


def test_stability_map_raw(paper: abbsim.Params) -> None:
    xs, ys = np.linspace(0.5, 3.0, 7), np.linspace(0.005, 0.02, 4)
    raws = {}
    for boundary in (True, False):
        raw = _abbsim._stability_map(paper, "omega_ratio", xs, "mass_ratio", ys, "fast", None, boundary, 1e-6, None)
        check_raw(raw, _abbsim.RawStabilityMap, MAP)
        assert raw.codes.shape == raw.abscissa.shape == (4, 7)
        assert raw.crossings.shape[1] == 3
        assert raw.first_failure is None and raw.failures == 0
        assert (len(raw.curves) > 0) == boundary
        for c in raw.curves:
            check_raw(c, _abbsim.RawBoundaryCurve, CURVE)
            assert c.x.shape == c.y.shape and c.direction in ("x", "y")
            assert {c.from_verdict, c.to_verdict} <= set(abbsim._maps.VERDICTS)
        raws[boundary] = raw
    m = abbsim.stability_map(paper, x=("omega_ratio", xs), y=("mass_ratio", ys))
    raw = raws[True]
    assert np.array_equal(m.codes, raw.codes) and m.evaluations == raw.evaluations
    assert len(m.boundary) == len(raw.curves)
    for c, r in zip(m.boundary, raw.curves):
        assert isinstance(c, abbsim.BoundaryCurve)
        assert (c.from_verdict, c.to_verdict, c.direction) == (r.from_verdict, r.to_verdict, r.direction)
        assert np.array_equal(c.x, r.x) and np.array_equal(c.y, r.y)


def test_stability_map_raw_failure(paper: abbsim.Params) -> None:
    """A failed cell's description crosses as a typed str field."""
    raw = _abbsim._stability_map(
        paper, "omega_ratio", np.array([1.0, 2.0]), "mass_ratio", np.array([-0.01, 0.01]), "full", None, False,
        1e-6, None,
    )  # fmt: skip
    check_raw(raw, _abbsim.RawStabilityMap, MAP)
    assert raw.failures == 2 and isinstance(raw.first_failure, str)
    assert raw.first_failure.startswith("cell (iy 0, ix 0): ")


def test_trace_map_raw(paper: abbsim.Params) -> None:
    xs, ys = np.linspace(0.5, 3.0, 7), np.linspace(0.005, 0.02, 4)
    m = _abbsim._stability_map(paper, "omega_ratio", xs, "mass_ratio", ys, "fast", None, True, 1e-6, None)
    raw = _abbsim._trace_map(
        paper, "omega_ratio", xs, "mass_ratio", ys, m.codes.reshape(-1), m.abscissa.reshape(-1), "fast", None, 1e-6
    )
    check_raw(raw, _abbsim.RawStabilityMap, MAP)
    assert len(raw.curves) == len(m.curves) > 0
    for a, b in zip(raw.curves, m.curves):
        check_raw(a, _abbsim.RawBoundaryCurve, CURVE)
        assert np.array_equal(a.x, b.x) and np.array_equal(a.y, b.y)
    assert raw.evaluations == m.evaluations


@pytest.mark.parametrize("balancer", [False, True])
def test_campbell_raw(paper: abbsim.Params, balancer: bool) -> None:
    omega = (np.linspace(0.1, 3.0, 5) * paper.omega0).tolist()
    raw = _abbsim._campbell(paper, omega, balancer)
    check_raw(raw, _abbsim.RawCampbell, CAMPBELL)
    for name, kind in CAMPBELL.items():
        if isinstance(kind, tuple):
            assert getattr(raw, name).shape == (5, raw.n_modes), name
    c = abbsim.campbell(paper, omega_ratio=np.linspace(0.1, 3.0, 5), balancer=balancer)
    assert raw.n_modes == c.n_modes and (balancer or raw.n_modes == 4)
    assert np.array_equal(c.frequency, raw.frequency, equal_nan=True)
    assert np.array_equal(c.whirl_code, raw.whirl_code)


# ------------------------------------------------------- continuation, periodic orbits, curves

SPECIAL = {
    "kind": str,
    "parameter": float,
    "q": (np.float64, 1),
    "frequency": (float, type(None)),
    "lyapunov": (float, type(None)),
    "located": bool,
}
BRANCH = {
    "parameter": (np.float64, 1),
    "q": (np.float64, 2),
    "stable": (np.bool_, 1),
    "special_points": tuple,
    "structural_zeros": int,
    "stops": list,
}
CYCLE_SPECIAL = {
    "kind": str,
    "parameter": float,
    "period": float,
    "floquet": (np.complex128, 1),
    "y0": (np.float64, 1),
    "located": bool,
}
ORBITS = {
    "parameter": (np.float64, 1),
    "period": (np.float64, 1),
    "floquet": (np.complex128, 2),
    "stable": (np.bool_, 1),
    "amplitude": (np.float64, 1),
    "y0": (np.float64, 2),
    "special_points": tuple,
    "structural_zeros": int,
    "stops": list,
}
BIF_CURVE = {
    "x": (np.float64, 1),
    "y": (np.float64, 1),
    "q": (np.float64, 2),
    "frequency": (np.float64, 1),
    "lyapunov": (np.float64, 1),
    "lyapunov_error": (np.float64, 1),
    "codim2": list,
    "stops": list,
    "start": int,
    "structural_zeros": int,
}


def test_continuation_raw(paper: abbsim.Params) -> None:
    raw = _abbsim._continuation(paper, "omega_ratio", 0.9, 1.3, None)
    check_raw(raw, _abbsim.RawBranch, BRANCH)
    k = raw.parameter.shape[0]
    assert raw.q.shape == (k, paper.ndof) and raw.stable.shape == (k,)
    assert [s.kind for s in raw.special_points] == ["hopf"]
    for s in raw.special_points:
        check_raw(s, _abbsim.RawSpecialPoint, SPECIAL)
        assert s.q.shape == (paper.ndof,)
    assert all(type(a) is str and type(b) is float for a, b in raw.stops)
    br = abbsim.continuation(paper, "omega_ratio", (0.9, 1.3))
    assert np.array_equal(br.q, raw.q) and np.array_equal(br.parameter, raw.parameter)
    assert br.special_points[0].parameter == raw.special_points[0].parameter


def test_periodic_orbits_raw(paper: abbsim.Params) -> None:
    br = abbsim.continuation(paper, "omega_ratio", (0.9, 1.3))
    h = br.special_points[0]
    raw = _abbsim._periodic_orbits(
        paper, "omega_ratio", 0.9, 1.3, (h.parameter, list(h.q)), None, None, 4, 4, 150, 0.01, 0.1
    )
    check_raw(raw, _abbsim.RawOrbitBranch, ORBITS)
    k = raw.parameter.shape[0]
    assert k >= 1 and raw.y0.shape == (k, 2 * paper.ndof) and raw.floquet.shape == (k, 2 * paper.ndof)
    for s in raw.special_points:
        check_raw(s, _abbsim.RawCycleSpecialPoint, CYCLE_SPECIAL)
    assert all(type(s) is str for s in raw.stops)


def test_bifurcation_curve_raw(paper: abbsim.Params) -> None:
    raw = _abbsim._bifurcation_curve(paper, "hopf", "omega_ratio", 1.08, "zeta_t", 0.005, 0.02)
    check_raw(raw, _abbsim.RawCurve, BIF_CURVE)
    k = raw.x.shape[0]
    assert k >= 2 and raw.q.shape == (k, paper.ndof) and raw.y.shape == (k,)
    assert all(type(a) is str and type(b) is float for a, b in raw.stops)
    assert all(type(a) is str for a, _, _ in raw.codim2)
