"""Hostile options of continuation, periodic_orbits, bifurcation_curve, campbell and
critical_speeds (issue 25): property tests over NaN, infinities, negative and huge values,
reversed and empty ranges, huge counts and
wrong types. Every call returns a result or raises a typed ``abbsim.AbbError`` (or the documented
``TypeError`` for a ``sp`` that is not a ``SpecialPoint``); never a ``PanicException`` nor any
other exception. The example counts keep the run to a few tens of seconds."""

from __future__ import annotations

import functools
import math
from typing import Any, Callable

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import abbsim

#: Hostile scalars: the non-finite, the signed zeros and extremes, a few legal values, and
#: values of the wrong type (strings, booleans, complex, containers, None).
SCALARS = st.one_of(
    st.sampled_from(
        [math.nan, math.inf, -math.inf, -1.0, -0.0, 0.0, 5e-324, 1e-300, 1e300, -1e300, 1.7e308, 0.5, 1.08, 1.3, 2.0]
    ),
    st.floats(-5.0, 5.0),
    st.sampled_from(["1", "nan", None, True, False, 1j, [1.0], (1.0, 2.0)]),
)
#: Ranges: pairs of hostile scalars (reversed, empty, non-finite), and things that are not pairs.
RANGES = st.one_of(
    st.tuples(SCALARS, SCALARS),
    st.sampled_from(["ab", None, (1.0,), (0.5, 1.0, 2.0), 5, [0.9, 1.3], (0.9, 1.3)]),
)
#: Counts: negative, zero, small, huge (beyond i32, u64), non-integers and booleans.
COUNTS = st.one_of(
    st.sampled_from([-1, 0, 1, 2, 3, 2**31, 2**62, 2**63, 2**64, 10**30, True, 1.5, "3", None]),
    st.integers(0, 4),
)
NAMES = st.sampled_from(
    ["omega_ratio", "mass_ratio", "zeta_t", "drag_ratio", "eccentricity_ratio", "n_balls", "omega", "m", "no_such", "", 5, None]
)


@functools.lru_cache(maxsize=None)
def _hopf() -> abbsim.SpecialPoint:
    return abbsim.continuation(abbsim.Params.paper(), "omega_ratio", (0.9, 1.3)).special_points[0]


def _typed(call: Callable[[], Any], type_error_ok: bool = False) -> None:
    """Run ``call``: a result, an AbbError, or (if documented) a TypeError; anything else —
    above all a PanicException, which is a BaseException — fails the test."""
    try:
        call()
    except abbsim.AbbError:
        pass
    except TypeError:
        if not type_error_ok:
            raise
    except BaseException as e:  # noqa: BLE001 - the point of the test
        raise AssertionError(f"{type(e).__name__} escaped: {e}") from e


def _overrides(options: dict[str, Any]) -> Any:
    """Lists of up to two (option, hostile value) pairs: each call is a legal call with one or
    two options replaced, so that the checks deep in the call are reached too."""
    return st.lists(st.one_of(*(st.tuples(st.just(k), v) for k, v in options.items())), max_size=2)


CONTINUATION = {
    "name": NAMES,
    "range": RANGES,
    "start": st.sampled_from([None, [0.0] * 6, [math.nan] * 6, [0.0] * 3, "q", 5, [[0.0] * 6]]),
}


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(over=_overrides(CONTINUATION))
def test_continuation_options(over: list[tuple[str, Any]]) -> None:
    args: dict[str, Any] = {"name": "omega_ratio", "range": (0.9, 1.3), "start": None}
    args.update(over)
    _typed(lambda: abbsim.continuation(abbsim.Params.paper(), args["name"], args["range"], start=args["start"]))


ORBITS = {
    "sp": st.sampled_from(["fold", None, "x", 5]),
    "name": NAMES,
    "range": st.one_of(RANGES, st.sampled_from([(1.0, 1.1), (0.0, 2.0)])),
    "max_points": COUNTS,
    "segments": COUNTS,
    "steps_per_segment": st.one_of(COUNTS, st.sampled_from([150, 2**20])),
    "step": SCALARS,
    "max_step": SCALARS,
    "rotation": st.sampled_from([None, [0, 0], [1, -1], [2**40, 0], [1.5, 0], "ab", [0]]),
    "start": st.sampled_from([((0.0,) * 12, 0.08), ((math.nan,) * 12, 0.08), ((0.0,) * 12, -1.0), "s", ((0.0,) * 3, 1.0)]),
}


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(over=_overrides(ORBITS))
def test_periodic_orbits_options(over: list[tuple[str, Any]]) -> None:
    h = _hopf()
    args: dict[str, Any] = {"sp": h, "name": "omega_ratio", "range": (1.0, 1.1), "max_points": 3}
    args.update(over)
    fake = abbsim.SpecialPoint("fold", h.parameter, h.q, None, None, True)
    sp = fake if args["sp"] == "fold" else args["sp"]
    # a legal call is kept short: at most 4 orbits
    mp = args["max_points"]
    if isinstance(mp, int) and not isinstance(mp, bool) and 4 < mp < 2**31:
        args["max_points"] = 4
    kw = {k: v for k, v in args.items() if k not in ("sp", "name", "range")}
    _typed(
        lambda: abbsim.periodic_orbits(abbsim.Params.paper(), sp, args["name"], args["range"], **kw),
        type_error_ok=not (sp is None or isinstance(sp, abbsim.SpecialPoint)),
    )


CURVES = {
    "kind": st.sampled_from(["fold", "cusp", 3, None]),
    "x": st.one_of(st.tuples(NAMES, SCALARS), st.sampled_from(["omega_ratio", None, (1.08,)])),
    "y": st.one_of(
        st.tuples(st.sampled_from(["mass_ratio", "zeta_t", "omega_ratio", "m", 7]), RANGES),
        st.sampled_from([None, "mass_ratio", ("mass_ratio",)]),
    ),
    "x_window": st.one_of(st.none(), RANGES),
    "x_bounds": st.one_of(st.none(), RANGES),
    "max_step": st.one_of(st.none(), SCALARS),
    "start": st.sampled_from([None, [0.0] * 6, [math.nan] * 6, "q"]),
}


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(over=_overrides(CURVES))
def test_bifurcation_curve_options(over: list[tuple[str, Any]]) -> None:
    args: dict[str, Any] = {"kind": "hopf", "x": ("omega_ratio", 1.08), "y": ("mass_ratio", (0.009, 0.011))}
    args.update(over)
    _typed(lambda: abbsim.bifurcation_curve(abbsim.Params.paper(), **args))


#: Speed lists for campbell: hostile scalars, ragged, reversed, repeated, empty, huge, 2-d.
SPEEDS = st.one_of(
    st.lists(SCALARS, min_size=0, max_size=4),
    st.sampled_from([None, [], [0.0], [0.0, 0.0], [3.0, 1.0], [[0.0, 1.0]], "0:3", 5, [0.0, 1e300], [0.0, 1e6]]),
)
CAMPBELL = {
    "omega_ratio": SPEEDS,
    "balancer": st.sampled_from([True, False, None, 1, "yes", 0.5]),
}
PRESETS = [
    abbsim.Params.paper(),
    abbsim.Params.paper().replace(n_balls=0),
    abbsim.Params.paper().replace(rotor="jeffcott"),
    abbsim.Params.rodrigues_2011(mass_ratio=0.01, eccentricity_ratio=0.005),
]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(over=_overrides(CAMPBELL), which=st.integers(0, len(PRESETS) - 1))
def test_campbell_options(over: list[tuple[str, Any]], which: int) -> None:
    args: dict[str, Any] = {"omega_ratio": [0.0, 1.0, 2.0]}
    args.update(over)
    _typed(lambda: abbsim.campbell(PRESETS[which], **args))


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rng=RANGES, which=st.integers(0, len(PRESETS) - 1))
def test_critical_speeds_options(rng: Any, which: int) -> None:
    _typed(lambda: abbsim.critical_speeds(PRESETS[which], omega_ratio=rng))
