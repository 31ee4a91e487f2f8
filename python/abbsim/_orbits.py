"""Branches of periodic orbits of the balancer: ``periodic_orbits``, ``PeriodicOrbits``,
``CycleSpecialPoint`` (issue 13 item 4; the ``contract`` of DESIGN.md, section "Bifurcation
analysis"), for a ``Params`` or an ``abbsim.System`` (its quantities, SI units; issue 22 item 4)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as _np

from . import _abbsim, _checks, _value
from ._abbsim import Params, System
from ._continuation import SpecialPoint, _count, _input, _name, _pair

__all__ = ["CycleSpecialPoint", "PeriodicOrbits", "periodic_orbits"]


@dataclass(frozen=True)
class CycleSpecialPoint:
    """A located special point of a branch of periodic orbits (frozen).

    Attributes
    ----------
    kind : str
        ``"period_doubling"`` (a real multiplier through -1), ``"torus"`` (a complex pair
        through the unit circle, Neimark-Sacker) or ``"fold"`` (fold of cycles).
    parameter : float
        The continued parameter's value there.
    period : float
        The orbit's period there, s.
    floquet : ndarray of complex, shape (2 ndof,)
        Its Floquet multipliers, by decreasing modulus (the trivial one included).
    y0 : ndarray, shape (2 ndof,)
        The state (q, qdot) at phase 0 of the orbit there, SI units.
    located : bool
        Whether the location converged (to 1e-10 relative in the parameter).
    """

    kind: str
    parameter: float
    period: float
    floquet: _np.ndarray
    y0: _np.ndarray
    located: bool

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore

    def __repr__(self) -> str:
        loc = "" if self.located else ", not located"
        return f"CycleSpecialPoint({self.kind!r} at {self.parameter:.10g}, period={self.period:.8g} s{loc})"


@dataclass(frozen=True)
class PeriodicOrbits(_value.Saved):
    """A branch of periodic orbits along one parameter (frozen; arrays read-only).

    Attributes
    ----------
    name : str
        The continued parameter (a ``Params`` table name).
    parameter : ndarray, shape (k,)
        Its values along the branch, in arclength order.
    period : ndarray, shape (k,)
        The periods, s.
    floquet : ndarray of complex, shape (k, 2 ndof)
        The Floquet multipliers of every orbit, by decreasing modulus (the trivial multiplier 1
        and the structural ones included). On anisotropic supports the 2 ndof multipliers of
        the time-periodic equations over the orbit's period (there is no trivial one: the
        supports' phase fixes the time origin).
    stable : ndarray of bool, shape (k,)
        Orbital stability: every multiplier but the trivial (and structural) ones inside the unit
        circle.
    amplitude : ndarray, shape (k,)
        max over the orbit and the rotor's nodes of r/R (r the node's radial displacement in
        the frame spinning with the rotor, R the race radius).
    y0 : ndarray, shape (k, 2 ndof)
        The state (q, qdot) at phase 0 of every orbit, SI units, spinning frame (on
        anisotropic supports phase 0 is theta = 0, where the spinning frame's x axis is the
        stationary one's).
    special_points : tuple of CycleSpecialPoint
        Located period doublings, tori and folds of cycles, in branch order.
    structural_zeros : int
        Structural multipliers at 1 besides the trivial one left out of the stability count:
        0. A family of balanced states (n >= 3 balls, ERRATA 9) is not a family of cycles: on a
        cycle of amplitude a its n - 2 zero eigenvalues become multipliers 1 + O(a^2), genuine
        ones (whether the balls drift back to the cycle's arrangement or away from it), counted
        in ``stable``.
    stops : tuple of str
        Why each direction ended: ``"parameter_bound"``, ``"max_points"``, ``"period_bound"``
        or ``"collapsed"`` (the family ends at an equilibrium).

    Equal to another branch when every field holds the same values; it pickles and copies to
    an equal branch.
    """

    name: str
    parameter: _np.ndarray
    period: _np.ndarray
    floquet: _np.ndarray
    stable: _np.ndarray
    amplitude: _np.ndarray
    y0: _np.ndarray
    special_points: Tuple[CycleSpecialPoint, ...]
    structural_zeros: int
    stops: Tuple[str, ...]

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore

    def __repr__(self) -> str:
        k = len(self.parameter)
        lo, hi = (float(self.parameter.min()), float(self.parameter.max())) if k else (0.0, 0.0)
        tl, th = (float(self.period.min()), float(self.period.max())) if k else (0.0, 0.0)
        kinds = ", ".join(f"{s.kind} {s.parameter:.6g}" for s in self.special_points) or "none"
        return (
            f"PeriodicOrbits({self.name} in [{lo:.6g}, {hi:.6g}], {k} orbits, {int(self.stable.sum())} stable, "
            f"period {tl:.6g}..{th:.6g} s; special points: {kinds})"
        )

    def plot(self, ax: Any = None) -> Any:
        """Bifurcation diagram: parameter against the amplitude max r/R, stable orbits solid,
        unstable dashed, special points marked and labelled. matplotlib is imported only here;
        returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        x, a, s = self.parameter, self.amplitude, self.stable
        for i in range(len(x) - 1):
            both = bool(s[i] and s[i + 1])
            ax.plot(x[i : i + 2], a[i : i + 2], "-" if both else "--", color="C1", lw=1.5)
        marks = {"period_doubling": ("s", "PD"), "torus": ("D", "NS"), "fold": ("o", "LPC")}
        for sp in self.special_points:
            j = int(_np.argmin(_np.abs(x - sp.parameter) + _np.abs(self.period - sp.period)))
            m, label = marks.get(sp.kind, ("x", sp.kind))
            ax.plot([sp.parameter], [a[j]], m, color="k", ms=5)
            ax.annotate(label, (sp.parameter, a[j]), textcoords="offset points", xytext=(4, 4), fontsize=8)
        ax.set_xlabel(self.name)
        ax.set_ylabel("max r/R on the orbit")
        return ax


def periodic_orbits(
    p: Union[Params, System],
    sp: Optional[Union[SpecialPoint, CycleSpecialPoint]],
    name: str,
    range: Tuple[float, float],
    *,
    start: Optional[Union[str, Tuple[Union[Sequence[float], _np.ndarray], float]]] = None,
    doubling: Optional[float] = None,
    rotation: Optional[Sequence[int]] = None,
    max_points: int = 200,
    segments: int = 4,
    steps_per_segment: int = 150,
    step: float = 0.01,
    max_step: float = 0.1,
) -> PeriodicOrbits:
    """Follow a branch of periodic orbits in one parameter, with Floquet multipliers, stability
    and the located period doublings, tori and folds of cycles.

    Multiple shooting (``segments`` segments of ``steps_per_segment`` fixed RK4 steps with the
    variational equations) with pseudo-arclength continuation in (orbit, period, parameter),
    in the scaled state of ``abbsim.continuation`` (lengths / R, time * omega0). From a Hopf
    point the first orbit is the normal form's prediction (amplitude from the first Lyapunov
    coefficient, on the side it predicts) and the branch is followed away from the Hopf point;
    from ``start`` it is followed both ways. From a period doubling (a ``CycleSpecialPoint`` of
    kind ``"period_doubling"`` as ``sp``, or ``doubling`` for the balanced state on anisotropic
    supports) the first orbit of twice the period is the base orbit plus a small multiple
    (max-norm 1e-3 of the scaled state) of the multiplier -1's Floquet solution, and the branch
    is followed away from the period doubling. A branch ends at the ends of ``range``, after
    ``max_points`` orbits, when the period exceeds 1e4/omega0, or when the orbit collapses onto
    an equilibrium. The call releases the GIL and honours Ctrl-C (checked at most every 20 ms
    during the integration).

    **Anisotropic supports** (issue 23): the spinning-frame equations are periodic in the spin
    angle with the supports' period pi/omega, and are followed as autonomous ones with the
    supports' phase 2 theta as an extra coordinate that turns once per period pi/omega: the
    orbits have the periods k pi/omega (k = 1: synchronous with the supports, e.g. a balanced
    state with a residual whirl; k = 2: born at a period doubling of the balanced state), with
    the phase condition theta(0) = 0, so ``y0`` is the state where the spinning frame's x axis
    is the stationary one's. Their ``floquet`` are the 2 ndof Floquet multipliers of the
    periodic equations over the orbit's period (no trivial multiplier: the phase's is left
    out), and ``stable`` counts them all. The quasi-periodic motions born at a Neimark-Sacker
    point of the balanced state are not periodic and cannot be followed here (simulate them).

    With n >= 3 balls the balanced states form an (n - 2)-dimensional family (ERRATA 9), and a
    small cycle drifts along it: cycles are born only at the Hopf point of the member of the
    family on which that drift vanishes, which is first located (Newton from ``sp``; generally
    at another parameter value than ``sp.parameter``, e.g. 1.13908 instead of 1.13756 for three
    balls on the paper's rotor). If there is none near ``sp`` no cycles are born there and the
    call raises ConvergenceError saying so (four balls on the paper's rotor: a simulation shows
    the small whirl dying out while the balls drift to another, stable member of the family).

    Parameters
    ----------
    p : Params or System
        The system (for ``start``: the start lies at ``p``'s value of the parameter). For a
        ``System`` the scaled state's units are its own (lengths in the pitch radius of its
        first race with balls, time in 1/``p.omega0``).
    sp : SpecialPoint, CycleSpecialPoint or None
        A Hopf point of a ``Branch`` of the same ``p`` and parameter (``kind == "hopf"``), or
        a period doubling of a ``PeriodicOrbits`` branch of them (``kind ==
        "period_doubling"``: the branch of twice the period born there, with ``rotation`` that
        of the base orbit); ``None`` with ``start`` or ``doubling``.
    name : str
        The parameter: for a ``Params`` its table name (``"omega_ratio"``, ...); for a
        ``System`` one of its continuous quantities in SI units (``"omega"`` in rad/s,
        ``"balancers[k].drag"`` in N m s, ``"imbalances[k].me"`` in kg m, a matrix scale
        ``"rotor.K"``, ...; see ``continuation``; not a ball count).
    range : (float, float)
        ``(lo, hi)``, ``lo < hi``, in the parameter's units.
    start : ((q, qdot), period), "balanced" or None
        ``"balanced"``: on anisotropic supports, the balanced state with a residual whirl (a
        balancer off the imbalance's plane), which is not an equilibrium there but a motion of
        the supports' period pi/omega: found by shooting from the balanced state of the
        supports' mean and followed both ways, its ``stable`` and ``floquet`` the stability
        ``stability`` cannot give it. Otherwise a state (2 ndof values, SI units) near a cycle
        of ``p`` and a guess of its period, s
        (e.g. read off a simulation). On anisotropic supports the state at theta = 0 (e.g. at
        t = 0 of a simulation) and a period within 10 % of k pi/omega.
    doubling : float or None (keyword)
        Anisotropic supports: the parameter's value at a period doubling of the balanced state
        (a ``floquet_points`` point of kind ``"period_doubling"``, in this parameter's units:
        ``floquet_points(p, omega_ratio=...)`` gives omega/omega0, ``parameter="omega"`` rad/s):
        the branch of motions of period 2 pi/omega born there.
    rotation : sequence of int or None
        Per ball: the turns its angle makes per period relative to the rotor (lagging or
        circulating balls); ``None`` for none.
    max_points, segments, steps_per_segment, step, max_step
        Continuation and discretisation options (defaults: 200, 4, 150, 0.01, 0.1); the
        integers by the one integer rule (no booleans), the steps real. At most 10**6 RK4 steps
        per period (``segments * steps_per_segment``); the dense shooting Jacobians (of size
        ``segments * 2 ndof + 2``) and the stored orbits must fit 1 GiB.

    Returns
    -------
    PeriodicOrbits

    Raises
    ------
    TypeError
        ``p`` is neither a ``Params`` nor a ``System``, or ``sp`` not a ``SpecialPoint``.
    ParameterError
        Unknown parameter (for a ``System``: not one of its quantities, or a ``Params`` table
        name such as ``"omega_ratio"``), a ball count; empty, reversed or non-finite range; ``sp`` not a Hopf point
        or period doubling (or not exactly one of ``sp``, ``start`` and ``doubling``); a Hopf
        point on anisotropic supports, ``doubling`` on isotropic ones, a point that is not a
        period doubling (no real multiplier within 0.05 of -1), a period on anisotropic
        supports that is not near a multiple of pi/omega; a start of the wrong length or non-finite; the
        normal form putting the cycles outside ``range``; an option that is not a number of its
        kind or out of its domain; a request that would not fit the memory cap (the size in
        the message).
    ConvergenceError
        Newton does not converge to a cycle, the continuation keeps failing, or (n >= 3) no
        member of the family near ``sp`` gives birth to cycles.

    Examples
    --------
    >>> import abbsim
    >>> p = abbsim.Params.paper()
    >>> h = abbsim.continuation(p, "omega_ratio", (0.9, 1.3)).special_points[0]
    >>> ob = abbsim.periodic_orbits(p, h, "omega_ratio", (1.07, 1.1), max_points=5)
    >>> bool(ob.parameter.max() < h.parameter), bool(ob.stable.all())   # supercritical
    (True, True)
    """
    _input(p)
    pname = _name("name", name)
    lo, hi = _pair("range", range)
    hopf = None
    st = None
    dbl: Optional[Tuple[float, Optional[Tuple[list, float]]]] = None
    if sp is not None:
        if isinstance(sp, CycleSpecialPoint):
            if sp.kind != "period_doubling":
                raise _abbsim.ParameterError(
                    f"invalid option `sp` = {sp!r}: a special point of periodic orbits must be a period "
                    "doubling (kind 'period_doubling'); the motions born at a torus point are not periodic"
                )
            dbl = (
                _checks.real("sp.parameter", sp.parameter),
                ([float(v) for v in _checks.vector("sp.y0", sp.y0)], _checks.real("sp.period", sp.period)),
            )
        elif not isinstance(sp, SpecialPoint):
            raise TypeError(f"sp must be a SpecialPoint, a CycleSpecialPoint or None, not {type(sp).__name__}")
        elif sp.kind != "hopf":
            raise _abbsim.ParameterError(f"invalid option `sp` = {sp!r}: must be a Hopf point (kind 'hopf')")
        else:
            hopf = (_checks.real("sp.parameter", sp.parameter), [float(v) for v in _checks.vector("sp.q", sp.q)])
    if doubling is not None:
        if dbl is not None:
            raise _abbsim.ParameterError(
                "invalid option `doubling`: give exactly one of a Hopf point, a period doubling and a start"
            )
        value = _checks.real("doubling", doubling)
        if not _np.isfinite(value):
            raise _abbsim.ParameterError(f"invalid option `doubling` = {doubling!r}: must be finite")
        dbl = (value, None)
    balanced = False
    if isinstance(start, str) and start == "balanced":
        balanced, start = True, None
    if start is not None:
        if isinstance(start, (str, bytes)):
            raise _abbsim.ParameterError(f"invalid option `start` = {start!r}: must be ((q, qdot), period guess) or 'balanced'")
        try:
            y, period = start
        except (TypeError, ValueError) as exc:
            raise _abbsim.ParameterError(
                f"invalid option `start` = {start!r}: must be ((q, qdot), period guess)"
            ) from exc
        st = ([float(v) for v in _checks.vector("start[0]", y)], _checks.real("start[1]", period))
    rot = None
    if rotation is not None:
        if isinstance(rotation, (str, bytes)):
            raise _abbsim.ParameterError(f"invalid option `rotation` = {rotation!r}: must be a sequence of integers")
        try:
            items = list(rotation)
        except TypeError as exc:
            raise _abbsim.ParameterError(
                f"invalid option `rotation` = {rotation!r}: must be a sequence of integers"
            ) from exc
        rot = [_checks.integer(f"rotation[{i}]", k) for i, k in enumerate(items)]
        for i, k in enumerate(rot):
            if not -(2**31) <= k < 2**31:
                raise _abbsim.ParameterError(f"invalid option `rotation[{i}]` = {k}: must be within +-2**31")
    raw = _abbsim._periodic_orbits(
        p,
        pname,
        lo,
        hi,
        hopf,
        st,
        rot,
        _count("max_points", max_points, 0),
        _count("segments", segments, 0),
        _count("steps_per_segment", steps_per_segment, 0),
        _checks.real("step", step),
        _checks.real("max_step", max_step),
        dbl,
        balanced,
    )
    points = tuple(
        CycleSpecialPoint(s.kind, s.parameter, s.period, s.floquet, s.y0, s.located) for s in raw.special_points
    )
    return PeriodicOrbits(
        name=pname,
        parameter=raw.parameter,
        period=raw.period,
        floquet=raw.floquet,
        stable=raw.stable,
        amplitude=raw.amplitude,
        y0=raw.y0,
        special_points=points,
        structural_zeros=raw.structural_zeros,
        stops=tuple(raw.stops),
    )
