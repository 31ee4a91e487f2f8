"""Every public class of abbsim pickles, copies and deep-copies to an equal object (issue 11,
item 4): multiprocessing, joblib and Dask send arguments and results by pickle.

The walk over ``abbsim.__all__`` fails for a class that has no instance below, so a new public
class cannot be added without being pickled here.
"""

from __future__ import annotations

import copy
import functools
import pickle
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np
import pytest

import abbsim


def _raised(call: Callable[[], object], cls: type[BaseException]) -> BaseException:
    try:
        call()
    except cls as exc:
        return exc
    raise AssertionError(f"{call} did not raise {cls.__name__}")


def _convergence_error() -> BaseException:
    p = abbsim.Params.paper().replace(omega_ratio=3.0)
    y0 = abbsim.state_from_paper(p)
    y0[10] = 1e200  # the centrifugal force overflows at once: a real ConvergenceError
    return _raised(lambda: abbsim.simulate(p, 0.01, y0, method="dop853"), abbsim.ConvergenceError)


def _map() -> abbsim.StabilityMap:
    return abbsim.stability_map(
        abbsim.Params.paper(), ("omega_ratio", np.linspace(0.5, 3.0, 12)), ("mass_ratio", [0.005, 0.01, 0.02])
    )


@functools.lru_cache(maxsize=None)
def _orbits() -> abbsim.PeriodicOrbits:
    """The two-plane rotor's small cycles up to their fold (a special point of each class)."""
    p = abbsim.Params.rodrigues_2011(
        mass_ratio=0.01, eccentricity_ratio=0.005, couple=0.005, imbalance_phase=1.0, drag_ratio=0.01, omega_ratio=3.3
    )
    h = [s for s in abbsim.continuation(p, "omega_ratio", (3.3, 3.45)).special_points if s.kind == "hopf"][0]
    return abbsim.periodic_orbits(p, h, "omega_ratio", (3.36, 3.45), max_points=10)


def _ensemble() -> abbsim.Ensemble:
    p = abbsim.Params.paper().replace(omega_ratio=3.0)
    y0 = np.array([abbsim.state_from_paper(p), abbsim.state_from_paper(p, phi_dot=[1e200, 0.0])])
    return abbsim.ensemble(p, y0, t_end=0.002, samples=5, store_times=[0.001])  # one failed member (NaN rows)


#: One instance of each public class, built through the function that returns it where the
#: class has no public constructor.
INSTANCES: dict[str, Callable[[], object]] = {
    "Params": lambda: abbsim.Params.paper().replace(omega_ratio=2.5, n_balls=3),
    "StabilityResult": lambda: abbsim.stability(abbsim.Params.paper().replace(omega_ratio=3.0)),
    "UnbalancedEquilibrium": lambda: abbsim.unbalanced_equilibria(abbsim.Params.paper().replace(omega_ratio=0.5))[0],
    "StabilityMap": _map,
    "UnbalanceResponse": lambda: abbsim.unbalance_response(abbsim.Params.paper(), [0.5, 1.0, 2.0]),
    "DeadBand": lambda: abbsim.dead_band(abbsim.Params.paper().replace(omega_ratio=3.0), 1e-4),
    "HeldState": lambda: abbsim.held_state(abbsim.Params.paper().replace(omega_ratio=3.0), [2.0, -2.0]),
    "StickSet": lambda: abbsim.stick_set(abbsim.Params.paper().replace(omega_ratio=3.0), 1e-2, n=16),
    "Campbell": lambda: abbsim.campbell(abbsim.Params.paper(), omega_ratio=np.linspace(0, 3, 7), balancer=True),
    "BoundaryCurve": lambda: _map().boundary[0],
    "Branch": lambda: abbsim.continuation(abbsim.Params.paper(), "omega_ratio", (0.9, 1.3)),
    "BifurcationCurve": lambda: abbsim.bifurcation_curve(
        abbsim.Params.paper(), "hopf", x=("omega_ratio", 1.08), y=("mass_ratio", (0.0095, 0.0105))
    ),
    "SpecialPoint": lambda: abbsim.continuation(abbsim.Params.paper(), "omega_ratio", (0.9, 1.3)).special_points[0],
    "PeriodicOrbits": lambda: _orbits(),
    "CycleSpecialPoint": lambda: _orbits().special_points[0],
    "Solution": lambda: abbsim.simulate(
        abbsim.Params.paper().replace(omega_ratio=3.0), 0.002, method="dop853", t_eval=np.linspace(0, 0.002, 7)
    ),
    "Spin": lambda: abbsim.Spin.ramp(10.0, 20.0, 1.0, start=0.5),
    "Ensemble": lambda: _ensemble(),
    "BasinMap": lambda: abbsim.basin_map(
        abbsim.Params.paper().replace(omega_ratio=3.0), ("phi_1", [0.0, 1.0]), ("phi_2", [2.0]), t_end=0.002, samples=5
    ),
    "MonteCarlo": lambda: abbsim.monte_carlo(
        abbsim.Params.paper(), {"drag_ratio": lambda rng, n: rng.normal(0.01, 0.02, n)}, 4, seed=3, t_end=0.002, samples=5
    ),
    "Rotor": lambda: abbsim.System.paper().rotor,
    "Balancer": lambda: abbsim.Balancer(0, 3, 0.01, 0.05, 1e-4, offset=0.01, tilt_terms=True),
    "Imbalance": lambda: abbsim.Imbalance(0, 1e-4, phase=0.3, couple=2e-5, couple_phase=-1.0),
    "System": lambda: abbsim.System.paper().replace(**{"rotor.K": 1.5, "omega": 123.0}),
    "BalancedState": lambda: abbsim.balanced_equilibrium(abbsim.System.paper()),
    "AbbError": lambda: abbsim.AbbError("something failed"),
    "ParameterError": lambda: _raised(lambda: abbsim.Params.paper().replace(M=-1.0), abbsim.ParameterError),
    "NoEquilibriumError": lambda: _raised(
        lambda: abbsim.balanced_equilibrium(abbsim.Params.paper().replace(eccentricity_ratio=0.05)),
        abbsim.NoEquilibriumError,
    ),
    "ConvergenceError": _convergence_error,
    "PanicException": lambda: _raised(lambda: abbsim._abbsim._panic_for_tests("pickled"), abbsim.PanicException),
}

#: Special instances whose equality is easy to get wrong: NaN abscissa, -0.0 fields.
SPECIAL: list[Callable[[], object]] = [
    lambda: abbsim.stability(abbsim.Params.paper().replace(eccentricity_ratio=0.05)),  # NaN abscissa
    lambda: abbsim.Params.paper().replace(eps=-0.0, D=-0.0),
    lambda: abbsim.stability(abbsim.Params.paper().replace(omega_ratio=0.0)),
    lambda: abbsim.stability_map(abbsim.Params.paper(), ("omega_ratio", [1.0, 3.0]), ("mass_ratio", [-0.01, 0.01])),
    lambda: abbsim.Spin.constant(-0.0),
    lambda: abbsim.Spin.table([0.0, 1.0, 2.0], [5.0, 6.0, 6.0]),
    lambda: abbsim.Spin.motor(0.5, 900.0, omega_start=20.0, inertia=1e-3),
    lambda: abbsim.simulate(
        abbsim.Params.paper(), 0.002, spin=abbsim.Spin.ramp(100.0, 200.0, 0.001), t_eval=np.linspace(0, 0.002, 5)
    ),
]


def _public_classes() -> list[str]:
    return [name for name in abbsim.__all__ if isinstance(getattr(abbsim, name), type)]


def _attrs(e: BaseException) -> dict[str, str]:
    """The attributes of an exception, as reprs (a NaN residual equals itself)."""
    return {k: repr(v) for k, v in vars(e).items()}


def _same(a: object, b: object) -> bool:
    """Equality; for exceptions (which compare by identity) type, args and attributes."""
    if isinstance(a, BaseException):
        return type(a) is type(b) and a.args == b.args and _attrs(a) == _attrs(b)
    return bool(a == b)


def test_every_public_class_has_an_instance_here() -> None:
    missing = sorted(set(_public_classes()) - set(INSTANCES))
    assert not missing, f"public classes without a pickling test: {missing}"


@pytest.mark.parametrize("name", sorted(INSTANCES))
@pytest.mark.parametrize("protocol", [0, 2, pickle.HIGHEST_PROTOCOL])
def test_pickle_round_trip_is_equal(name: str, protocol: int) -> None:
    obj = INSTANCES[name]()
    assert type(obj).__name__ == name
    back = pickle.loads(pickle.dumps(obj, protocol=protocol))
    assert type(back) is type(obj)
    assert _same(back, obj), name
    if not isinstance(obj, BaseException):
        assert hash(back) == hash(obj) if _hashable(obj) else True


def _hashable(obj: object) -> bool:
    try:
        hash(obj)
    except TypeError:
        return False
    return True


@pytest.mark.parametrize("name", sorted(INSTANCES))
def test_copy_and_deepcopy_are_equal(name: str) -> None:
    obj = INSTANCES[name]()
    for dup in (copy.copy(obj), copy.deepcopy(obj)):
        assert type(dup) is type(obj) and _same(dup, obj), name


@pytest.mark.parametrize("make", SPECIAL)
def test_special_values_round_trip(make: Callable[[], object]) -> None:
    obj = make()
    back = pickle.loads(pickle.dumps(obj))
    assert back == obj and obj == back
    if _hashable(obj):
        assert hash(back) == hash(obj)


def test_convergence_error_keeps_its_attributes() -> None:
    err = _convergence_error()
    back = pickle.loads(pickle.dumps(err))
    assert isinstance(back, abbsim.ConvergenceError) and isinstance(back, abbsim.AbbError)
    assert set(vars(err)) >= {"t", "h", "iterations", "residual"}
    assert _attrs(back) == _attrs(err)
    assert str(back) == str(err)


def test_arrays_stay_read_only_after_unpickling() -> None:
    for obj in (INSTANCES["StabilityMap"](), INSTANCES["Solution"](), INSTANCES["BoundaryCurve"]()):
        back = pickle.loads(pickle.dumps(obj))
        for value in vars(back).values():
            if isinstance(value, np.ndarray):
                assert not value.flags.writeable


def _verdict_in_worker(p: abbsim.Params) -> tuple[abbsim.Params, abbsim.StabilityResult]:
    return p, abbsim.stability(p)


def test_multiprocessing_sends_params_and_results() -> None:
    ps = [abbsim.Params.paper().replace(omega_ratio=w) for w in (0.5, 3.0)]
    with ProcessPoolExecutor(max_workers=1) as pool:
        got = list(pool.map(_verdict_in_worker, ps))
    for p, (p_back, rep) in zip(ps, got):
        assert p_back == p and rep == abbsim.stability(p)


def test_equality_is_by_value_not_identity() -> None:
    p = abbsim.Params.paper().replace(omega_ratio=3.0)
    assert abbsim.stability(p) == abbsim.stability(p)
    assert abbsim.stability(p) != abbsim.stability(p.replace(omega_ratio=0.5))
    a: Any = INSTANCES["Solution"]()
    b: Any = INSTANCES["Solution"]()
    assert a == b and not (a != b)
    assert a != abbsim.simulate(abbsim.Params.paper().replace(omega_ratio=3.0), 0.001, method="dop853")
    assert abbsim.stability(p) != "stable" and a != 1
