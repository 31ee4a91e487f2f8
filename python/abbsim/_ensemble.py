"""Ensembles, basins of attraction and Monte Carlo (the Python face of
``abbsim_sweep::ensemble``).

Every member is one nonlinear simulation (as ``abbsim.simulate``), run in parallel in Rust
and reduced to a summary: the final state, an outcome, the peak displacement over the run and
over a late window, and the settling time. Only summaries are kept (and, if asked, the states
at a few chosen times), so memory stays bounded; a request whose summaries would exceed 1 GiB
is refused before anything runs, with the size in the message.

``t_end`` must cover the transient (a few seconds for the paper's rotor): in a short run the
balls still sweep round the race and the late window calls that ``"circulating"``.

Outcomes (codes in ``OUTCOMES`` order; thresholds are keyword options, all dimensionless).
Write ``w_s`` for the rate scale (omega, or omega0 at omega = 0), ``l = max(eps, 1e-3 R)`` for
the length scale, and let the late window be the samples with
``t >= (1 - late_fraction) t_end``. A sample is *quiet* when every ball rate is at most
``rate_tol * w_s``, the centroid speed at most ``rate_tol * w_s * l`` and every tilt rate at
most ``rate_tol * w_s * l / R``; a member has *settled* when the whole late window is quiet,
and ``settle_time`` is the first sample time from which every later sample is quiet (NaN if it
has not settled).

* ``"circulating"``: some ball's mean rate over the late window is at least
  ``circulating_tol * w_s`` (the balls lag the rotor);
* ``"balanced"``: at t_end ``r <= r_tol * l``, ``|sum m R exp(i phi) + M eps| <=
  imbalance_tol * n m R`` and every ball rate in the late window is at most ``rate_tol * w_s``;
* ``"unbalanced"``: settled but not balanced;
* ``"other"``: still moving at t_end (not circulating);
* ``"failed"``: the run did not reach t_end (its error text is kept in ``error``).
"""

from __future__ import annotations

import math
import statistics
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Optional, Union

import numpy as _np
import numpy.typing as npt

from . import _abbsim, _checks, _value
from ._abbsim import ParameterError, Params, Spin, System

__all__ = ["OUTCOMES", "Ensemble", "BasinMap", "MonteCarlo", "ensemble", "basin_map", "monte_carlo"]

#: Outcome names in code order (``Ensemble.codes`` holds these indices).
OUTCOMES: tuple[str, ...] = ("balanced", "unbalanced", "circulating", "other", "failed")

_COLOURS = {
    "balanced": "#78be78",
    "unbalanced": "#e08a3c",
    "circulating": "#5a8fd0",
    "other": "#c8c8c8",
    "failed": "#dc3c3c",
}

_METHODS = ("generalized-alpha", "dop853")


def _frozen(a: _np.ndarray) -> _np.ndarray:
    a = _np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


def _code(outcome: str) -> int:
    if outcome not in OUTCOMES:
        raise ParameterError(f"invalid option `outcome` = {outcome!r}: must be one of {', '.join(OUTCOMES)}")
    return OUTCOMES.index(outcome)


Input = Union[Params, System]


def _dof_names(ndof: int, n_balls: int) -> tuple[str, ...]:
    rotor = ndof - n_balls
    names = ["x", "y", "alpha", "beta"] if rotor == 4 else ["x", "y"] + [f"q{i}" for i in range(2, rotor)]
    return tuple(names[:rotor]) + tuple(f"phi_{i + 1}" for i in range(n_balls))


@dataclass(frozen=True, repr=False)
class Ensemble(_value.Saved):
    """Summaries of ``k`` simulations. Arrays are read-only; member ``i`` is row ``i``.

    Attributes
    ----------
    codes : ndarray of uint8, shape (k,)
        Outcomes as indices into ``OUTCOMES`` (1 byte per member).
    final_q, final_qdot : ndarray, shape (k, ndof)
        State at ``t_end`` (m, rad; m/s, rad/s); NaN rows for failed members.
    peak_r : ndarray, shape (k,)
        Largest centroid displacement r over the summary samples, m (NaN if failed).
    late_peak_r : ndarray, shape (k,)
        Largest r over the late window, m.
    settle_time : ndarray, shape (k,)
        Settling time, s (NaN where the member has not settled).
    error_index : ndarray of int64
        Indices of the failed members; ``error_text`` holds their error messages.
    error_text : tuple of str
    store_times : ndarray, shape (s,)
        Times at which states were stored, s.
    stored : ndarray, shape (k, s, 2 ndof)
        States ``(q, qdot)`` at ``store_times``.
    sample_times : ndarray
        The summary sample times ``t_end * j / (samples - 1)``, s.
    method : str
        Integration method.
    dof_names : tuple of str
        Names of the ndof coordinates (``x, y, alpha, beta, phi_1 ..``).

    Equal to another ensemble when every field holds the same values; pickles to an equal one.
    """

    codes: _np.ndarray
    final_q: _np.ndarray
    final_qdot: _np.ndarray
    peak_r: _np.ndarray
    late_peak_r: _np.ndarray
    settle_time: _np.ndarray
    error_index: _np.ndarray
    error_text: tuple[str, ...]
    store_times: _np.ndarray
    stored: _np.ndarray
    sample_times: _np.ndarray
    method: str
    dof_names: tuple[str, ...]

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore

    def __len__(self) -> int:
        return int(self.codes.shape[0])

    @property
    def outcome(self) -> _np.ndarray:
        """Outcome names ``OUTCOMES[codes]``, shape (k,), read-only (built on access)."""
        return _frozen(_np.array(OUTCOMES)[self.codes])

    @property
    def error(self) -> list[Optional[str]]:
        """Per member: the error text of a failed member, else None."""
        out: list[Optional[str]] = [None] * len(self)
        for i, t in zip(self.error_index.tolist(), self.error_text):
            out[i] = t
        return out

    def counts(self) -> dict[str, int]:
        """Number of members with each outcome."""
        c = _np.bincount(self.codes, minlength=len(OUTCOMES))
        return {o: int(c[i]) for i, o in enumerate(OUTCOMES)}

    def fraction(self, outcome: str) -> float:
        """Fraction of members with this outcome (0 for an empty ensemble)."""
        k = len(self)
        return float((self.codes == _code(outcome)).sum()) / k if k else 0.0

    def __repr__(self) -> str:
        counts = ", ".join(f"{o}={c}" for o, c in self.counts().items() if c)
        t_end = float(self.sample_times[-1]) if self.sample_times.size else float("nan")
        return f"Ensemble(k={len(self)}, ndof={len(self.dof_names)}, t_end={t_end:g} s, method={self.method!r}, {counts})"

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` with dimensions ``member`` and ``dof`` (labelled by
        ``dof_names``) and, if states were stored, ``time``. Needs xarray (imported here)."""
        import xarray as xr

        k = len(self)
        coords: dict[str, Any] = {"member": _np.arange(k), "dof": list(self.dof_names)}
        data: dict[str, Any] = {
            "outcome": ("member", self.outcome),
            "final_q": (("member", "dof"), self.final_q),
            "final_qdot": (("member", "dof"), self.final_qdot),
            "peak_r": ("member", self.peak_r, {"units": "m"}),
            "late_peak_r": ("member", self.late_peak_r, {"units": "m"}),
            "settle_time": ("member", self.settle_time, {"units": "s"}),
        }
        if self.store_times.size:
            coords["time"] = self.store_times
            coords["state"] = [*self.dof_names, *(f"{n}_dot" for n in self.dof_names)]
            data["stored"] = (("member", "time", "state"), self.stored)
        return xr.Dataset(data, coords=coords, attrs={"method": self.method})


def _concat(parts: Sequence[Ensemble]) -> Ensemble:
    """Members of several ensembles (same options) in order: the assembly of distributed chunks."""
    first = parts[0]
    offsets = _np.cumsum([0] + [len(e) for e in parts[:-1]])
    return Ensemble(
        codes=_frozen(_np.concatenate([e.codes for e in parts])),
        final_q=_frozen(_np.concatenate([e.final_q for e in parts])),
        final_qdot=_frozen(_np.concatenate([e.final_qdot for e in parts])),
        peak_r=_frozen(_np.concatenate([e.peak_r for e in parts])),
        late_peak_r=_frozen(_np.concatenate([e.late_peak_r for e in parts])),
        settle_time=_frozen(_np.concatenate([e.settle_time for e in parts])),
        error_index=_frozen(
            _np.concatenate([e.error_index + off for e, off in zip(parts, offsets)]).astype(_np.int64)
        ),
        error_text=tuple(t for e in parts for t in e.error_text),
        store_times=first.store_times,
        stored=_frozen(_np.concatenate([e.stored for e in parts])),
        sample_times=first.sample_times,
        method=first.method,
        dof_names=first.dof_names,
    )


def _from_raw(r: _abbsim.RawEnsemble, names: tuple[str, ...]) -> Ensemble:
    """The ``Ensemble`` of the typed raw result of ``_abbsim._ensemble`` or ``_abbsim._basin``."""
    return Ensemble(
        codes=_frozen(r.codes),
        final_q=_frozen(r.final_q),
        final_qdot=_frozen(r.final_qdot),
        peak_r=_frozen(r.peak_r),
        late_peak_r=_frozen(r.late_peak_r),
        settle_time=_frozen(r.settle_time),
        error_index=_frozen(r.error_index),
        error_text=tuple(r.error_text),
        store_times=_frozen(r.store_times),
        stored=_frozen(r.stored),
        sample_times=_frozen(r.sample_times),
        method=r.method,
        dof_names=names,
    )


class _Bar:
    """A text progress bar on stderr (``progress=True``)."""

    def __init__(self, label: str) -> None:
        self.label = label

    def __call__(self, done: int, total: int) -> None:
        width = 30
        filled = width * done // max(total, 1)
        sys.stderr.write(f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def _progress(progress: object, label: str) -> Optional[Callable[[int, int], object]]:
    if progress is None or progress is False:
        return None
    if progress is True:
        return _Bar(label)
    if not callable(progress):
        raise ParameterError(f"invalid option `progress` = {progress!r}: must be None, a bool or a callable(done, total)")
    return progress  # type: ignore[return-value]


def _run_options(
    t_end: object,
    method: object,
    rtol: object,
    atol: object,
    rho_inf: object,
    first_step: object,
    max_step: object,
    max_steps: object,
    samples: object,
    criteria: dict[str, object],
    n_threads: object,
    chunk: object,
    spin: object = None,
    friction_law: object = "stick",
    friction_velocity: object = None,
) -> dict[str, Any]:
    """The checked keyword arguments shared by the ensemble bindings."""
    from ._simulate import _friction_law

    if spin is not None and not isinstance(spin, Spin):
        raise ParameterError(f"invalid option `spin` = {spin!r}: must be an abbsim.Spin or None")
    if not isinstance(method, str) or method.lower() not in _METHODS:
        raise ParameterError(f"invalid option `method` = {method!r}: must be \"generalized-alpha\" or \"dop853\"")

    def count(name: str, v: object, lo: int) -> int:
        i = _checks.integer(name, v)
        if i < lo:
            raise ParameterError(f"invalid option `{name}` = {v!r}: must be an integer >= {lo}")
        return min(i, 2**63 - 1)

    return {
        "t_end": _checks.real("t_end", t_end),
        "method": method.lower(),
        "rtol": _checks.real("rtol", rtol),
        "atol": _checks.real("atol", atol),
        "rho_inf": _checks.real("rho_inf", rho_inf),
        "first_step": None if first_step is None else _checks.real("first_step", first_step),
        "max_step": None if max_step is None else _checks.real("max_step", max_step),
        "max_steps": count("max_steps", max_steps, 1),
        "samples": count("samples", samples, 2),
        "criteria": tuple(
            _checks.real(k, criteria[k]) for k in ("r_tol", "imbalance_tol", "rate_tol", "circulating_tol", "late_fraction")
        ),
        "n_threads": None if n_threads is None else count("n_threads", n_threads, 1),
        "chunk": None if chunk is None else count("chunk", chunk, 1),
        "dynamics": {
            "spin": spin,
            "friction_law": _friction_law(friction_law),
            "friction_velocity": None if friction_velocity is None else _checks.real("friction_velocity", friction_velocity),
        },
    }


def _members(
    p: Optional[Input], y0: Optional[npt.ArrayLike], params: Optional[Sequence[Input]]
) -> tuple[list[Input], Optional[_np.ndarray], int]:
    """The input list (1 or k entries, all Params or all System), the starts (k, 2 ndof) or
    None, and k."""
    if (p is None) == (params is None):
        raise ParameterError("invalid option `params`: give either `p` (with `y0`) or `params`, not both or neither")
    if params is not None:
        if isinstance(params, (Params, System)) or not isinstance(params, Sequence):
            raise ParameterError(
                f"invalid option `params` of type {type(params).__name__}: must be a list of Params or of System"
            )
        plist = [_checks.system_or_params(q) for q in params]
        if not plist:
            raise ParameterError("invalid option `params` = []: needs at least one parameter set")
        if len({type(q) for q in plist}) > 1:
            raise ParameterError(
                "invalid option `params`: a list mixing Params and System (every member a Params, or every member a System)"
            )
    else:
        plist = [_checks.system_or_params(p)]
    ndof = plist[0].ndof
    if y0 is None:
        if params is None:
            raise ParameterError("invalid option `y0` = None: give the starts (k, 2 ndof) with `p`, or use `params`")
        return plist, None, len(plist)
    try:
        arr = _np.require(y0, dtype=_np.float64, requirements=["C", "A"])
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"invalid option `y0`: cannot be read as real numbers ({exc})") from None
    if arr.ndim == 1:
        arr = arr.reshape(1, -1)
    if arr.ndim != 2 or arr.shape[1] != 2 * ndof:
        raise ParameterError(f"invalid option `y0` of shape {arr.shape}: must be (k, 2 ndof) = (k, {2 * ndof})")
    k = arr.shape[0]
    if params is not None and len(plist) != k and len(plist) != 1:  # one set is shared by all rows
        if arr.shape[0] == 1:
            arr = _np.repeat(arr, len(plist), axis=0)
            k = len(plist)
        else:
            raise ParameterError(f"invalid option `y0` of shape {arr.shape}: must have one row per parameter set ({len(plist)})")
    return plist, arr, k


def ensemble(
    p: Optional[Input] = None,
    y0: Optional[npt.ArrayLike] = None,
    *,
    params: Optional[Sequence[Input]] = None,
    t_end: float,
    method: str = "dop853",
    rtol: float = 1e-8,
    atol: float = 1e-10,
    rho_inf: float = 0.8,
    first_step: Optional[float] = None,
    max_step: Optional[float] = None,
    max_steps: int = 50_000_000,
    samples: int = 1001,
    store_times: Optional[npt.ArrayLike] = None,
    r_tol: float = 0.1,
    imbalance_tol: float = 0.05,
    rate_tol: float = 1e-3,
    circulating_tol: float = 0.01,
    late_fraction: float = 0.25,
    n_threads: Optional[int] = None,
    chunk: Optional[int] = None,
    progress: Union[None, bool, Callable[[int, int], object]] = None,
    spin: Optional[Spin] = None,
    friction_law: str = "stick",
    friction_velocity: Optional[float] = None,
) -> Ensemble:
    """Many simulations in parallel, each reduced to a summary (see the module docs for the
    outcomes).

    Member ``i`` is ``abbsim.simulate(params[i] or p, t_end, y0[i], method=..., rtol=...,
    atol=...)``, bit for bit: its final state equals that run's last state. The outcome is
    judged at the first balancer's node of a System (its r, the misfit of every balancer's
    balls to the balanced state's resultants; module docs).

    Parameters
    ----------
    p : Params or System, optional
        Parameters (or a system of one's own) shared by every member; give the starts ``y0``.
    y0 : array_like, shape (k, 2 ndof) or (2 ndof,), optional
        Initial states ``(q, qdot)`` (see ``state_from_paper``). With ``params`` it may be
        omitted (each member's paper start; for a System the paper's start placed on its
        first balancer's node, the default start of ``simulate``) or one row shared by all.
        For a System the state is its model's, in the spinning frame: ``q = (rotor
        coordinates, ball angles)`` (m, rad), ``p.rotor_ndof`` rotor coordinates.
    params : sequence of Params, or of System, optional
        One parameter set (or system) per member (all with the same ndof, all of one type),
        or one shared by every row of ``y0``, instead of ``p``.
    t_end : float
        End time of every run, s.
    method, rtol, atol, rho_inf, first_step, max_step, max_steps
        As for ``abbsim.simulate``; the default method here is ``"dop853"``.
    samples : int
        Equally spaced sample times over [0, t_end] on which peaks and settling are judged
        (default 1001, at least 2).
    store_times : array_like, optional
        Times (s, strictly increasing within [0, t_end]) at which each member's state is kept
        in ``stored``. Default: none (summaries only).
    r_tol, imbalance_tol, rate_tol, circulating_tol, late_fraction : float
        Classification thresholds (module docs).
    n_threads : int, optional
        Worker threads (default all cores); the result does not depend on it.
    chunk : int, optional
        Largest number of members that may be finished ahead of the first unfinished one
        (default 4096; bounds what waits to be delivered in order). The threads take members
        one at a time, with no barrier between groups of members.
    progress : bool or callable(done, total), optional
        ``True``: a text progress bar on stderr; a callable is called as members complete and
        at least every 50 ms, with ``done`` never decreasing (an exception it raises stops the
        run).
    spin : Spin, optional
        The spin of every member, as for ``abbsim.simulate`` (a run-up, a table with a dwell, a
        motor); default: each member's constant ``omega``. The outcome is still judged with
        each member's parameters at their ``omega``: give them at the speed the spin ends at.
    friction_law, friction_velocity
        As for ``abbsim.simulate``: the law of balls with friction (``mu_static``,
        ``mu_kinetic`` of the parameters or balancers). A member whose balls friction holds
        away from the balanced state settles as ``"unbalanced"`` (or ``"balanced"`` where the
        residual is within the thresholds); ``final_q`` gives its residual whirl.

    Returns
    -------
    Ensemble

    Raises
    ------
    ParameterError
        Invalid options, shapes, or a request larger than the 1 GiB cap (the size is in the
        message). A member that fails is data (``"failed"``), not an exception.
    KeyboardInterrupt
        On Ctrl-C (checked at least every 50 ms; the running members stop within an
        integrator step; the GIL is released during the runs).

    Examples
    --------
    >>> import numpy as np, abbsim
    >>> p = abbsim.Params.paper().replace(omega_ratio=3.0)
    >>> Y0 = np.array([abbsim.state_from_paper(p, phi=[a, a + 0.5]) for a in (0.0, 1.0)])
    >>> e = abbsim.ensemble(p, Y0, t_end=5.0)
    >>> e.outcome.tolist(), e.final_q.shape, e.settle_time.round(1).tolist()
    (['balanced', 'balanced'], (2, 6), [3.3, 3.2])
    """
    plist, arr, k = _members(p, y0, params)
    o = _run_options(
        t_end, method, rtol, atol, rho_inf, first_step, max_step, max_steps, samples,
        {"r_tol": r_tol, "imbalance_tol": imbalance_tol, "rate_tol": rate_tol,
         "circulating_tol": circulating_tol, "late_fraction": late_fraction},
        n_threads, chunk, spin, friction_law, friction_velocity,
    )  # fmt: skip
    st = None if store_times is None else _checks.vector("store_times", store_times)
    flat = None if arr is None else arr.reshape(-1)
    r = _abbsim._ensemble(
        plist, flat, k, o["t_end"], o["method"], o["rtol"], o["atol"], o["rho_inf"], o["first_step"],
        o["max_step"], o["max_steps"], o["samples"], st, o["criteria"], o["n_threads"], o["chunk"],
        _progress(progress, "ensemble"), **o["dynamics"],
    )  # fmt: skip
    return _from_raw(r, _dof_names(plist[0].ndof, plist[0].n_balls))


def _checked_options(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> dict[str, Any]:
    """The arguments of a call ``fn(*args, **kwargs)`` of ``ensemble`` or ``basin_map`` with
    the defaults filled in and the run options checked by the one rule of ``_run_options``
    (``TypeError`` for an unknown keyword, as the call itself would raise), without running
    anything: the client side of ``abbsim.dask`` and ``monte_carlo`` use it to refuse a
    request before any parameter set is drawn or any task is submitted."""
    import inspect

    bound = inspect.signature(fn).bind(*args, **kwargs)
    bound.apply_defaults()
    a = dict(bound.arguments)
    a["options"] = _run_options(
        a["t_end"], a["method"], a["rtol"], a["atol"], a["rho_inf"], a["first_step"], a["max_step"],
        a["max_steps"], a["samples"],
        {k: a[k] for k in ("r_tol", "imbalance_tol", "rate_tol", "circulating_tol", "late_fraction")},
        a["n_threads"], a["chunk"], a["spin"], a["friction_law"], a["friction_velocity"],
    )  # fmt: skip
    _progress(a.get("progress"), "check")
    st = a.get("store_times")
    a["store"] = None if st is None else _checks.vector("store_times", st)
    return a


def _check_members(ndof: int, k: int, o: dict[str, Any], store: Optional[_np.ndarray]) -> None:
    """Refuse ``k`` members of ``ndof`` degrees of freedom with the options ``o`` exactly as
    the run would (the options of ``simulate``, the thresholds, the memory cap), before any runs."""
    _abbsim._ensemble_check(
        ndof, k, o["t_end"], o["method"], o["rtol"], o["atol"], o["rho_inf"], o["first_step"], o["max_step"],
        o["max_steps"], o["samples"], store, o["criteria"], o["n_threads"], o["chunk"], **o["dynamics"],
    )  # fmt: skip


def _check_basin(p: Input, a: dict[str, Any]) -> tuple[str, _np.ndarray, str, _np.ndarray, _np.ndarray]:
    """The checked axes and base start of a ``basin_map`` call bound by ``_checked_options``, the
    whole grid refused as the run would refuse it (spec, options, memory cap)."""
    xn, xs = _basin_axis("x", a["x"])
    yn, ys = _basin_axis("y", a["y"])
    y0 = a.get("y0")
    base = _np.asarray(_abbsim._paper_initial_state(p)) if y0 is None else _checks.vector("y0", y0)
    o = a["options"]
    _abbsim._basin_check(
        p, base, xn, xs, yn, ys, o["t_end"], o["method"], o["rtol"], o["atol"], o["rho_inf"], o["first_step"],
        o["max_step"], o["max_steps"], o["samples"], o["criteria"], o["n_threads"], o["chunk"], **o["dynamics"],
    )  # fmt: skip
    return xn, xs, yn, ys, base


@dataclass(frozen=True, repr=False)
class BasinMap(_value.Saved):
    """Outcomes over a grid of two initial coordinates. ``outcome[iy, ix]`` is the outcome of
    the start with ``y_name = y[iy]`` and ``x_name = x[ix]`` (the rest from ``y0``).

    Attributes
    ----------
    x_name, y_name : str
        The initial coordinates on the axes (e.g. ``"phi_1"``, ``"r0"``).
    x, y : ndarray
        Their values (m, rad, m/s or rad/s).
    y0 : ndarray, shape (2 ndof,)
        The base start.
    ensemble : Ensemble
        The members in row-major order (``iy * len(x) + ix``).

    Equal by value; pickles to an equal map.
    """

    x_name: str
    y_name: str
    x: _np.ndarray
    y: _np.ndarray
    y0: _np.ndarray
    ensemble: Ensemble

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore

    @property
    def shape(self) -> tuple[int, int]:
        """``(len(y), len(x))``."""
        return (len(self.y), len(self.x))

    @property
    def codes(self) -> _np.ndarray:
        """Outcome codes, shape ``(len(y), len(x))``."""
        return self.ensemble.codes.reshape(self.shape)

    @property
    def outcome(self) -> _np.ndarray:
        """Outcome names, shape ``(len(y), len(x))``."""
        return self.ensemble.outcome.reshape(self.shape)

    @property
    def peak_r(self) -> _np.ndarray:
        """Peak r over each run, m, shape ``(len(y), len(x))``."""
        return self.ensemble.peak_r.reshape(self.shape)

    @property
    def settle_time(self) -> _np.ndarray:
        """Settling time, s (NaN where not settled), shape ``(len(y), len(x))``."""
        return self.ensemble.settle_time.reshape(self.shape)

    def fraction(self, outcome: str) -> float:
        """Fraction of the grid with this outcome."""
        return self.ensemble.fraction(outcome)

    def __repr__(self) -> str:
        counts = ", ".join(f"{o}={c}" for o, c in self.ensemble.counts().items() if c)
        return (
            f"BasinMap({self.y_name} [{self.y[0]:g} .. {self.y[-1]:g}] x {self.x_name} "
            f"[{self.x[0]:g} .. {self.x[-1]:g}], shape={self.shape}, {counts})"
        )

    def plot(self, ax: Any = None, *, legend: bool = True, degrees: bool = True) -> Any:
        """Draw the outcomes in categorical colours on matplotlib axes (created if None) and
        return them. Angle axes (``phi_*``, ``psi0``, ``alpha``, ``beta``) are shown in degrees
        when ``degrees``. matplotlib is imported only here."""
        import matplotlib.pyplot as plt
        from matplotlib.colors import ListedColormap
        from matplotlib.patches import Patch

        if ax is None:
            _, ax = plt.subplots()

        def scaled(name: str, v: _np.ndarray) -> tuple[_np.ndarray, str]:
            angle = name.startswith(("phi_", "psi", "alpha", "beta")) and not name.endswith("_dot")
            return (_np.degrees(v), f"{name} (deg)") if (angle and degrees) else (v, name)

        xs, xl = scaled(self.x_name, self.x)
        ys, yl = scaled(self.y_name, self.y)
        cmap = ListedColormap([_COLOURS[o] for o in OUTCOMES])
        ax.pcolormesh(xs, ys, self.codes, cmap=cmap, vmin=-0.5, vmax=len(OUTCOMES) - 0.5, shading="nearest")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(f"basin of attraction ({self.fraction('balanced'):.0%} balanced)")
        if legend:
            present = [o for o, c in self.ensemble.counts().items() if c]
            ax.legend(handles=[Patch(color=_COLOURS[o], label=o) for o in present], loc="upper right", fontsize="small")
        return ax

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` with dimensions ``(y_name, x_name)`` (and ``dof``). Needs xarray."""
        import xarray as xr

        e = self.ensemble
        dims = (self.y_name, self.x_name)
        ny, nx = self.shape
        return xr.Dataset(
            {
                "outcome": (dims, self.outcome),
                "peak_r": (dims, self.peak_r, {"units": "m"}),
                "late_peak_r": (dims, e.late_peak_r.reshape(self.shape), {"units": "m"}),
                "settle_time": (dims, self.settle_time, {"units": "s"}),
                "final_q": ((*dims, "dof"), e.final_q.reshape(ny, nx, -1)),
            },
            coords={self.x_name: self.x, self.y_name: self.y, "dof": list(e.dof_names)},
            attrs={"method": e.method},
        )


def _basin_axis(which: str, spec: object) -> tuple[str, _np.ndarray]:
    if not isinstance(spec, (tuple, list)) or len(spec) != 2 or not isinstance(spec[0], str):
        raise ParameterError(f"invalid option `{which}` = {spec!r}: must be a pair (coordinate, values)")
    arr = _checks.vector(which, _np.atleast_1d(spec[1]))
    if arr.size == 0 or not _np.isfinite(arr).all():
        raise ParameterError(f"invalid option `{which}`: values must be a non-empty list of finite reals")
    return spec[0], arr


def basin_map(
    p: Input,
    x: tuple[str, npt.ArrayLike],
    y: tuple[str, npt.ArrayLike],
    *,
    t_end: float,
    y0: Optional[npt.ArrayLike] = None,
    method: str = "dop853",
    rtol: float = 1e-8,
    atol: float = 1e-10,
    rho_inf: float = 0.8,
    first_step: Optional[float] = None,
    max_step: Optional[float] = None,
    max_steps: int = 50_000_000,
    samples: int = 1001,
    r_tol: float = 0.1,
    imbalance_tol: float = 0.05,
    rate_tol: float = 1e-3,
    circulating_tol: float = 0.01,
    late_fraction: float = 0.25,
    n_threads: Optional[int] = None,
    chunk: Optional[int] = None,
    progress: Union[None, bool, Callable[[int, int], object]] = None,
    spin: Optional[Spin] = None,
    friction_law: str = "stick",
    friction_velocity: Optional[float] = None,
    _range: Optional[tuple[int, int]] = None,
) -> BasinMap:
    """Basin of attraction over two initial coordinates: an ensemble over a grid of starts.

    The start of cell ``(iy, ix)`` is ``y0`` with coordinate ``y[0]`` set to ``y[1][iy]`` and
    then ``x[0]`` to ``x[1][ix]``. The starts are generated in Rust one by one, so a grid of a
    million starts takes only its summaries in memory.

    Parameters
    ----------
    p : Params or System
        The system.
    x, y : (str, array_like)
        A coordinate and its values: ``"x"``, ``"y"``, ``"alpha"``, ``"beta"``, ``"phi_1"`` ..
        ``"phi_n"`` (m, rad), each also with ``_dot`` for its rate (``"phi_2_dot"``), or the
        polar ``"r0"`` (m), ``"psi0"`` (rad), ``"r_dot"``, ``"psi_dot"`` (which keep the other
        polar values, and may not be paired with x, y or their rates). For a System the
        names are those of its ``Ensemble.dof_names``, in its spinning frame: ``"x"``,
        ``"y"`` are rotor coordinates 0 and 1 (whatever node they belong to; see
        ``p.rotor.nodes``), ``"alpha"``, ``"beta"`` 2 and 3 where the rotor has 4
        coordinates, ``"q0"`` .. ``"q{rotor_ndof-1}"`` any rotor coordinate, ``"phi_1"`` ..
        the ball angles of all balancers in order; the polar names are of coordinates 0 and 1.
    t_end : float
        End time of every run, s.
    y0 : array_like, shape (2 ndof,), optional
        The base start; default ``state_from_paper(p)`` (r = 1 mm, alpha = beta = 18 deg,
        phi_i = i * 45 deg, zero rates); for a System the default start of ``simulate``.
    method, rtol, atol, ..., progress, spin, friction_law, friction_velocity
        As for ``abbsim.ensemble``.

    Returns
    -------
    BasinMap

    Examples
    --------
    >>> import numpy as np, abbsim
    >>> p = abbsim.Params.paper().replace(omega_ratio=3.0)
    >>> b = abbsim.basin_map(p, x=("phi_1", [0.0, 2.0]), y=("phi_2", [1.0, 3.0]), t_end=5.0)
    >>> b.shape, b.outcome[0].tolist(), b.fraction("balanced")
    ((2, 2), ['balanced', 'balanced'], 1.0)
    """
    p = _checks.system_or_params(p)
    xn, xs = _basin_axis("x", x)
    yn, ys = _basin_axis("y", y)
    base = _np.asarray(_abbsim._paper_initial_state(p)) if y0 is None else _checks.vector("y0", y0)
    o = _run_options(
        t_end, method, rtol, atol, rho_inf, first_step, max_step, max_steps, samples,
        {"r_tol": r_tol, "imbalance_tol": imbalance_tol, "rate_tol": rate_tol,
         "circulating_tol": circulating_tol, "late_fraction": late_fraction},
        n_threads, chunk, spin, friction_law, friction_velocity,
    )  # fmt: skip
    start, end = (0, len(xs) * len(ys)) if _range is None else _range
    r = _abbsim._basin(
        p, base, xn, xs, yn, ys, start, end, o["t_end"], o["method"], o["rtol"], o["atol"], o["rho_inf"],
        o["first_step"], o["max_step"], o["max_steps"], o["samples"], o["criteria"], o["n_threads"], o["chunk"],
        _progress(progress, "basin"), **o["dynamics"],
    )  # fmt: skip
    e = _from_raw(r, _dof_names(p.ndof, p.n_balls))
    return BasinMap(x_name=xn, y_name=yn, x=_frozen(xs), y=_frozen(ys), y0=_frozen(base), ensemble=e)


def basin_starts(p: Input, bm: BasinMap) -> _np.ndarray:
    """The initial states of every cell of ``bm``, shape ``(len(y) * len(x), 2 ndof)``, row-major."""
    n = len(bm.x) * len(bm.y)
    return _np.asarray(_abbsim._basin_starts(_checks.system_or_params(p), bm.y0, bm.x_name, bm.x, bm.y_name, bm.y, 0, n))


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion.

    Examples
    --------
    >>> [round(v, 4) for v in wilson_interval(50, 100)]
    [0.4038, 0.5962]
    """
    if n <= 0:
        return (0.0, 1.0)
    z = statistics.NormalDist().inv_cdf(0.5 + confidence / 2.0)
    ph = successes / n
    den = 1.0 + z * z / n
    centre = (ph + z * z / (2 * n)) / den
    half = z / den * math.sqrt(ph * (1.0 - ph) / n + z * z / (4.0 * n * n))
    return (max(0.0, centre - half), min(1.0, centre + half))


@dataclass(frozen=True, repr=False)
class MonteCarlo(_value.Saved):
    """A Monte Carlo study: parameter sets drawn from distributions, one simulation each.

    Attributes
    ----------
    names : tuple of str
        The drawn parameters (``Params`` field or ratio names), in draw order.
    draws : ndarray, shape (n, len(names))
        The drawn values; member ``i`` is ``p.replace(names[0]=draws[i, 0]).replace(...)``.
    seed : int
        The seed of ``numpy.random.default_rng`` that drew them.
    confidence : float
        Confidence level of the intervals.
    ensemble : Ensemble
        The summaries (a draw outside a parameter's domain is a ``"failed"`` member).

    Equal by value; pickles to an equal study.
    """

    names: tuple[str, ...]
    draws: _np.ndarray
    seed: int
    confidence: float
    ensemble: Ensemble

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore

    def probability(self, outcome: str) -> float:
        """Estimated probability of an outcome (its fraction of the draws)."""
        return self.ensemble.fraction(outcome)

    def interval(self, outcome: str) -> tuple[float, float]:
        """Wilson score interval of that probability at ``confidence``."""
        k = int((self.ensemble.codes == _code(outcome)).sum())
        return wilson_interval(k, len(self.ensemble), self.confidence)

    def summary(self) -> dict[str, tuple[float, float, float]]:
        """``{outcome: (probability, low, high)}`` for every outcome."""
        return {o: (self.probability(o), *self.interval(o)) for o in OUTCOMES}

    def __repr__(self) -> str:
        parts = ", ".join(
            f"{o}={pr:.3f} [{lo:.3f}, {hi:.3f}]" for o, (pr, lo, hi) in self.summary().items() if pr > 0
        )
        return f"MonteCarlo(n={len(self.ensemble)}, over {', '.join(self.names)}, seed={self.seed}, {parts})"


def _draw(dist: Any, rng: _np.random.Generator, n: int, name: str) -> _np.ndarray:
    if hasattr(dist, "rvs"):
        v = dist.rvs(size=n, random_state=rng)
    elif callable(dist):
        v = dist(rng, n)
    else:
        raise ParameterError(
            f"invalid option `distributions[{name!r}]` of type {type(dist).__name__}: must be a scipy.stats "
            "frozen distribution or a callable(rng, n)"
        )
    arr = _np.asarray(v, dtype=_np.float64).reshape(-1)
    if arr.shape != (n,):
        raise ParameterError(f"invalid option `distributions[{name!r}]`: drew {arr.shape[0]} values, needs n = {n}")
    return arr


def monte_carlo(
    p: Input,
    distributions: Mapping[str, Any],
    n: int,
    *,
    seed: int,
    t_end: float,
    y0: Optional[npt.ArrayLike] = None,
    confidence: float = 0.95,
    **options: Any,
) -> MonteCarlo:
    """Probability of each outcome when parameters are drawn from distributions.

    ``n`` parameter sets are drawn with ``numpy.random.default_rng(seed)``: for each name in
    the order of ``distributions``, ``n`` values at once (so the same seed gives the same
    draws). Member ``i`` runs from ``y0`` (default: its paper start) with
    ``p.replace(name=value)`` applied name by name; a draw outside a parameter's domain makes
    that member ``"failed"`` (with the ParameterError text). Drawn parameters must not change
    ``ndof`` (no ``n_balls``).

    Parameters
    ----------
    p : Params or System
        Base parameters, or a system of one's own (then member ``i`` is
        ``p.with_(name, value)`` applied name by name).
    distributions : mapping of str to distribution
        Keys: ``Params`` field or ratio names for a Params; for a System its quantity names
        (``p.quantities()``: ``"omega"`` in rad/s, ``"balancers[0].ball_mass"`` in kg,
        ``"balancers[0].drag"`` in N m s, ``"imbalances[0].me"`` in kg m, ``"rotor.K"`` a
        scale factor, ...; not ``.n_balls``, which changes ndof). Values: a ``scipy.stats``
        frozen distribution (anything with ``rvs(size=, random_state=)``) or a callable
        ``f(rng, n) -> array of n values``.
    n : int
        Number of draws (>= 1).
    seed : int
        Seed of the generator.
    t_end : float
        End time of every run, s.
    y0 : array_like, shape (2 ndof,), optional
        Start shared by every member.
    confidence : float
        Level of the Wilson intervals, in (0, 1).
    **options
        Passed to ``abbsim.ensemble`` (method, tolerances, thresholds, ``n_threads``,
        ``progress``).

    Returns
    -------
    MonteCarlo

    Raises
    ------
    ParameterError
        Before any parameter set is drawn: a name of ``distributions`` that is not a
        ``Params`` field or ratio (or ``n_balls``, ``rotor``) -- for a System, not one of its
        quantities (a Params name such as ``"mass_ratio"``, a balancer it does not have) or a
        ball count ``.n_balls`` --, an invalid option (the rules of
        ``abbsim.ensemble`` and ``simulate``), or ``n`` members larger than the 1 GiB cap of
        the summaries (the size is in the message).
    TypeError
        An unknown keyword in ``**options``.

    Examples
    --------
    >>> import abbsim
    >>> from scipy import stats
    >>> p = abbsim.Params.paper().replace(omega_ratio=3.0)
    >>> mc = abbsim.monte_carlo(p, {"mass_ratio": stats.uniform(0.008, 0.004)}, 4, seed=1,
    ...                         t_end=5.0)
    >>> mc.draws.shape, mc.probability("balanced"), [round(v, 3) for v in mc.interval("balanced")]
    ((4, 1), 1.0, [0.51, 1.0])
    """
    p = _checks.system_or_params(p)
    k = _checks.integer("n", n)
    if k < 1:
        raise ParameterError(f"invalid option `n` = {n!r}: must be an integer >= 1")
    s = _checks.integer("seed", seed)
    conf = _checks.real("confidence", confidence)
    if not 0.0 < conf < 1.0:
        raise ParameterError(f"invalid option `confidence` = {confidence!r}: must be in (0, 1)")
    if not isinstance(distributions, Mapping) or not distributions:
        raise ParameterError("invalid option `distributions`: must be a non-empty mapping {name: distribution}")
    if "n_balls" in distributions:
        raise ParameterError("invalid option `distributions`: `n_balls` changes ndof and cannot be drawn")
    if "rotor" in distributions:
        raise ParameterError("invalid option `distributions`: `rotor` is a name, not a number that can be drawn")
    names = tuple(distributions)
    if isinstance(p, System):
        _system_names(p, names)
    for nm in names if isinstance(p, Params) else ():
        if not isinstance(nm, str):
            raise ParameterError(
                f"invalid option `distributions`: key {nm!r} must be a parameter name (str), e.g. \"mass_ratio\""
            )
        try:  # an unknown name is the user's typo, not a failed member (the current value is valid)
            p.replace(**{nm: getattr(p, nm)})
        except (AttributeError, TypeError, ParameterError):
            raise ParameterError(
                f"invalid option `distributions`: unknown parameter {nm!r} (a Params field or ratio name, e.g. "
                "\"mass_ratio\", \"eccentricity_ratio\", \"omega_ratio\")"
            ) from None
    start = None if y0 is None else _checks.vector("y0", y0).reshape(1, -1)
    if start is not None and start.shape[1] != 2 * p.ndof:
        raise ParameterError(f"invalid option `y0` of length {start.shape[1]}: must have 2 ndof = {2 * p.ndof} entries")
    # every option and the memory of all k members refused before any parameter set is drawn
    a = _checked_options(ensemble, None, start, params=[p], t_end=t_end, **options)
    _check_members(p.ndof, k, a["options"], a["store"])
    rng = _np.random.default_rng(s)
    draws = _np.column_stack([_draw(distributions[nm], rng, k, nm) for nm in names])
    plist: list[Input] = []
    bad: dict[int, str] = {}
    for i in range(k):
        q = p
        try:
            for j, nm in enumerate(names):
                v = float(draws[i, j])
                q = q.with_(nm, v) if isinstance(q, System) else q.replace(**{nm: v})
        except ParameterError as exc:
            bad[i] = str(exc)
            q = p
        plist.append(q)
    good = [i for i in range(k) if i not in bad]
    if good:
        e = ensemble(params=[plist[i] for i in good], y0=start, t_end=t_end, **options)
    if bad:
        e = _with_failures(e if good else None, good, bad, k, p)
    return MonteCarlo(names=names, draws=_frozen(draws), seed=s, confidence=conf, ensemble=e)


def _system_names(p: System, names: tuple[str, ...]) -> None:
    """Refuse, before any draw, a name of ``distributions`` that is not a quantity of the
    system ``p`` or that changes its ndof (a ball count)."""
    for nm in names:
        if not isinstance(nm, str):
            raise ParameterError(
                f"invalid option `distributions`: key {nm!r} must be a quantity name (str), e.g. "
                "\"balancers[0].ball_mass\""
            )
        if nm.endswith(".n_balls"):
            raise ParameterError(f"invalid option `distributions`: `{nm}` changes ndof and cannot be drawn")
        try:
            p.get(nm)
        except ParameterError as exc:
            raise ParameterError(
                f"invalid option `distributions`: unknown quantity {nm!r} of this System ({exc})"
            ) from None


def _with_failures(e: Optional[Ensemble], good: list[int], bad: dict[int, str], k: int, p: Input) -> Ensemble:
    """The ensemble of ``good`` members widened to ``k`` members, ``bad`` ones failed."""
    d = p.ndof
    codes = _np.full(k, OUTCOMES.index("failed"), dtype=_np.uint8)
    fq = _np.full((k, d), _np.nan)
    fqd = _np.full((k, d), _np.nan)
    pr, lpr, stt = _np.full(k, _np.nan), _np.full(k, _np.nan), _np.full(k, _np.nan)
    errors: dict[int, str] = dict(bad)
    if e is not None:
        g = _np.array(good, dtype=_np.int64)
        codes[g], fq[g], fqd[g] = e.codes, e.final_q, e.final_qdot
        pr[g], lpr[g], stt[g] = e.peak_r, e.late_peak_r, e.settle_time
        for i, t in zip(e.error_index.tolist(), e.error_text):
            errors[good[i]] = t
    idx = sorted(errors)
    st = e.store_times if e is not None else _np.zeros(0)
    stored = _np.full((k, len(st), 2 * d), _np.nan)
    if e is not None:
        stored[_np.array(good, dtype=_np.int64)] = e.stored
    return Ensemble(
        codes=_frozen(codes),
        final_q=_frozen(fq),
        final_qdot=_frozen(fqd),
        peak_r=_frozen(pr),
        late_peak_r=_frozen(lpr),
        settle_time=_frozen(stt),
        error_index=_frozen(_np.array(idx, dtype=_np.int64)),
        error_text=tuple(errors[i] for i in idx),
        store_times=_frozen(st),
        stored=_frozen(stored),
        sample_times=e.sample_times if e is not None else _frozen(_np.zeros(0)),
        method=e.method if e is not None else "dop853",
        dof_names=_dof_names(d, p.n_balls),
    )
