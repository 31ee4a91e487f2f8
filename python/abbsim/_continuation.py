"""Continuation of the balancer's equilibria: ``continuation``, ``Branch``, ``SpecialPoint``
(issue 13; the ``contract`` of DESIGN.md, section "Bifurcation analysis"), for a ``Params``
(a parameter by its table name) or an ``abbsim.System`` (a parameter by one of its quantities,
SI units; issue 22 item 4)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as _np

from . import _abbsim, _checks, _value
from ._abbsim import Params, System, UnbalancedEquilibrium

__all__ = ["Branch", "SpecialPoint", "continuation"]


def _name(option: str, value: object) -> str:
    """A parameter or kind name: a ``str``, else ParameterError naming the option."""
    if not isinstance(value, str):
        raise _abbsim.ParameterError(f"invalid option `{option}` = {value!r}: must be a string (a name)")
    return value


def _pair(option: str, value: object) -> Tuple[float, float]:
    """``(lo, hi)`` as two floats by the one scalar rule (``_checks.real``: no strings, no bools),
    else ParameterError naming the option."""
    if isinstance(value, (str, bytes)):
        raise _abbsim.ParameterError(f"invalid option `{option}` = {value!r}: must be two numbers (lo, hi)")
    a: object
    b: object
    try:
        a, b = value  # type: ignore[misc]
    except (TypeError, ValueError) as exc:
        raise _abbsim.ParameterError(f"invalid option `{option}` = {value!r}: must be two numbers (lo, hi)") from exc
    return _checks.real(f"{option}[0]", a), _checks.real(f"{option}[1]", b)


def _count(option: str, value: object, least: int) -> int:
    """An integer option by the one rule (``_checks.integer``) that is at least ``least`` and
    fits the native counters (< 2**63), else ParameterError naming it."""
    v = _checks.integer(option, value)
    if v < least:
        raise _abbsim.ParameterError(f"invalid option `{option}` = {v}: must be at least {least}")
    if v >= 2**63:
        raise _abbsim.ParameterError(f"invalid option `{option}` = {v}: must be below 2**63")
    return v


def _input(p: object) -> None:
    """``p`` must be a ``Params`` or a ``System`` (TypeError otherwise)."""
    if not isinstance(p, (Params, System)):
        raise TypeError(f"p must be a Params or a System, not {type(p).__name__}")


def _state(option: str, value: object) -> list[float]:
    """An equilibrium or state given as an ``UnbalancedEquilibrium`` or an array of reals."""
    if isinstance(value, UnbalancedEquilibrium):
        value = value.q
    return [float(v) for v in _checks.vector(option, value)]


@dataclass(frozen=True)
class SpecialPoint:
    """A located special point of an equilibrium branch (frozen).

    Attributes
    ----------
    kind : str
        ``"hopf"``, ``"fold"`` or ``"branch_point"``.
    parameter : float
        The continued parameter's value there (its own units; 1 for ratios; for a ``System``
        the quantity's SI unit, e.g. rad/s for ``omega``).
    q : ndarray, shape (ndof,)
        The equilibrium there, SI units (m, rad): the rotor's coordinates, then the ball
        angles.
    frequency : float or None
        Hopf points: the imaginary part of the critical eigenvalue pair, rad/s, in the frame
        spinning with the rotor; ``None`` otherwise.
    lyapunov : float or None
        Hopf points: the first Lyapunov coefficient of the scaled system (lengths in units of
        R, time in 1/omega0; Kuznetsov's normalisation). Negative: supercritical. ``None``
        otherwise.
    located : bool
        Whether the location converged (to 1e-10 relative in the parameter).

    Equal to another point when every field holds the same value; it pickles and copies to an
    equal point.
    """

    kind: str
    parameter: float
    q: _np.ndarray
    frequency: Optional[float]
    lyapunov: Optional[float]
    located: bool

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore

    def __repr__(self) -> str:
        extra = ""
        if self.kind == "hopf":
            extra = f", frequency={self.frequency:.6g} rad/s, lyapunov={self.lyapunov:.4g}"
        loc = "" if self.located else ", not located"
        return f"SpecialPoint({self.kind!r} at {self.parameter:.10g}{extra}{loc})"


@dataclass(frozen=True)
class Branch(_value.Saved):
    """An equilibrium branch along one parameter (frozen; arrays read-only).

    Attributes
    ----------
    name : str
        The continued parameter (a ``Params`` table name, e.g. ``"omega_ratio"``, or a
        ``System`` quantity, e.g. ``"omega"``, ``"balancers[0].drag"``).
    parameter : ndarray, shape (k,)
        Its values along the branch, in branch (arclength) order, in its units (for a
        ``System`` SI: ``System.unit(name)``).
    q : ndarray, shape (k, ndof)
        The equilibria, SI units (m, rad).
    stable : ndarray of bool, shape (k,)
        Asymptotic stability from the eigenvalues of the full first-order state matrix (the
        structural zeros of a ball family left out).
    special_points : tuple of SpecialPoint
        Located folds, Hopf points and branch points, in branch order. A tuple, not the list
        of DESIGN.md's sketch: the class is frozen and hashable, and a list field would make
        it mutable through ``br.special_points.append`` (it indexes and iterates as a list).
    structural_zeros : int
        Structural zero eigenvalues left out of the stability count (ERRATA 9).
    stops : tuple of (str, float)
        Why each direction ended, backward (the first point) first, with the parameter at that
        direction's last point: ``"parameter_bound"`` (an end of ``range``), ``"degenerate_end"``
        (the range ends at a degenerate value, omega = 0, eps = 0, or D = 0 with a family of
        balanced states, where the equilibria are not isolated, ERRATA 9: the branch stops 1e-6
        of the range before it), ``"closed"``, ``"max_points"`` (the point cap, 2000 per
        direction), or a failure part way: ``"no_convergence"`` (the corrector kept failing),
        ``"non_finite"``, ``"singular"``, ``"eigenvalues"``, ``"failed"``; the branch then holds
        the points computed before it.

    Equal to another branch when every field holds the same values; it pickles and copies to
    an equal branch, and ``save``/``load`` write and read it in the abbsim result format.
    """

    name: str
    parameter: _np.ndarray
    q: _np.ndarray
    stable: _np.ndarray
    special_points: Tuple[SpecialPoint, ...]
    structural_zeros: int
    stops: Tuple[Tuple[str, float], ...]

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore

    def plot(self, ax: Any = None, *, R: Optional[float] = None, color: str = "k", label: Optional[str] = None) -> Any:
        """Bifurcation diagram: the parameter against the amplitude r = hypot(x, y) of the
        shaft centroid (divided by ``R``, e.g. ``p.R``, if given), stable parts solid,
        unstable parts dashed, special points marked and labelled (``H`` Hopf, ``LP`` fold,
        ``BP`` branch point). Draws on ``ax`` (a new figure if ``None``); returns the axes.
        Needs matplotlib."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        scale = 1.0 if R is None else float(R)
        amp = _np.hypot(self.q[:, 0], self.q[:, 1]) / scale if len(self.parameter) else _np.zeros(0)
        k = len(self.parameter)
        i = 0
        first = True
        while i < k:
            j = i
            while j + 1 < k and self.stable[j + 1] == self.stable[i]:
                j += 1
            hi = min(j + 2, k)  # join to the next run
            ax.plot(
                self.parameter[i:hi],
                amp[i:hi],
                "-" if self.stable[i] else "--",
                color=color,
                lw=1.5,
                label=label if first else None,
            )
            first = False
            i = j + 1
        tags = {"hopf": ("H", "o"), "fold": ("LP", "s"), "branch_point": ("BP", "^")}
        for sp in self.special_points:
            tag, marker = tags.get(sp.kind, (sp.kind, "x"))
            a = float(_np.hypot(sp.q[0], sp.q[1]) / scale)
            ax.plot([sp.parameter], [a], marker, color="tab:red", ms=6, mfc="none")
            ax.annotate(tag, (sp.parameter, a), textcoords="offset points", xytext=(4, 4), fontsize=8)
        ax.set_xlabel(self.name)
        ax.set_ylabel("r / R" if R is not None else "r (m)")
        return ax

    def __repr__(self) -> str:
        lo, hi = (float(self.parameter.min()), float(self.parameter.max())) if len(self.parameter) else (0.0, 0.0)
        kinds = ", ".join(f"{s.kind} {s.parameter:.6g}" for s in self.special_points) or "none"
        ends = ", ".join(f"{s} at {v:.6g}" for s, v in self.stops) or "none"
        return (
            f"Branch({self.name} in [{lo:.6g}, {hi:.6g}], {len(self.parameter)} points, "
            f"{int(self.stable.sum())} stable; special points: {kinds}; ends: {ends})"
        )


def continuation(
    p: Union[Params, System],
    name: str,
    range: Tuple[float, float],
    start: Union[None, UnbalancedEquilibrium, Sequence[float], _np.ndarray] = None,
) -> Branch:
    """Follow a branch of equilibria in one parameter, with its stability and special points.

    The equations are seen as the first-order system in (q, qdot), so stability and the Hopf
    test use the full state matrix; the branch is followed both ways from its start until it
    leaves ``range`` or closes. Hopf points are located by Newton on the Hopf system, with
    their frequency and first Lyapunov coefficient. The call releases the GIL and honours
    Ctrl-C.

    A range may start at 0 for a non-negative parameter (``omega_ratio``, ``zeta_t``,
    ``drag_ratio``, ``eccentricity_ratio``, ...). Where 0 is degenerate (omega = 0: every ball
    angle is an equilibrium; eps = 0: a circle of equilibria; D = 0 with a family of balanced
    states) the branch stops 1e-6 of the range before it, with the stop reason
    ``"degenerate_end"``. A direction that fails part way keeps its points and says why in
    ``Branch.stops`` (as AUTO keeps a branch up to its last converged point).

    Parameters
    ----------
    p : Params or System
        The system; the start lies at ``p``'s value of the parameter (for the balanced state:
        that value clamped into ``range``). For a ``System`` the balanced state is its
        spinning-frame equilibrium with the balls at rest relative to the rotor (its residual
        whirl included), and the scaled system's units are its own (lengths in the pitch
        radius of its first race with balls, time in 1/``p.omega0``).
    name : str
        The parameter. For a ``Params``: its table name (``"omega_ratio"``,
        ``"mass_ratio"``, ...). For a ``System``: one of its quantities (``p.quantities()``),
        in SI units: ``"omega"`` (rad/s), ``"balancers[k].ball_mass"`` (kg), ``.radius`` (m),
        ``.drag`` (N m s), ``.offset`` (m), ``"imbalances[k].me"`` (kg m), ``.phase`` (rad),
        ``.couple`` (kg m^2), ``.couple_phase`` (rad), or a matrix scale factor ``"rotor.M"``,
        ``"rotor.K"``, ``"rotor.C"``, ``"rotor.C_rot"``, ``"rotor.G"`` (1 as given). A ball count
        (``"balancers[k].n_balls"``) is not continuous and is refused.
    range : (float, float)
        ``(lo, hi)``, ``lo < hi``, in the parameter's units, inside its domain (real numbers by
        the rule of ``Params``: no strings, no booleans).
    start : None, UnbalancedEquilibrium or array_like, shape (ndof,)
        ``None``: the balanced state; otherwise an equilibrium of ``p`` (SI units).

    Returns
    -------
    Branch

    Raises
    ------
    TypeError
        ``p`` is neither a ``Params`` nor a ``System``.
    ParameterError
        Unknown parameter (for a ``System``: an unknown quantity, a ``Params`` table name such
        as ``"omega_ratio"``, an index beyond its balancers or imbalances); an empty, reversed,
        non-finite range or one outside the parameter's domain (or a value the system refuses
        at its ends); a start of the wrong length, at a degenerate value or that is not an
        equilibrium; a ball count; an option that is not a number (a string, a boolean).
    NoEquilibriumError
        No balanced state at the start.
    ConvergenceError
        The corrector fails at the start itself.

    Examples
    --------
    >>> import abbsim
    >>> br = abbsim.continuation(abbsim.Params.paper(), "omega_ratio", (0.9, 1.3))
    >>> [(s.kind, round(s.parameter, 9)) for s in br.special_points]
    [('hopf', 1.083154293)]
    >>> bool(br.stable[-1]), bool(br.stable[0])
    (True, False)
    >>> br.stops
    (('parameter_bound', 0.9), ('parameter_bound', 1.3))

    The same rotor as a ``System``, continued in its spin speed (rad/s):

    >>> s = abbsim.System.paper()
    >>> bs = abbsim.continuation(s, "omega", (300.0, 450.0))
    >>> [(h.kind, round(h.parameter / abbsim.Params.paper().omega0, 9)) for h in bs.special_points]
    [('hopf', 1.083154293)]
    """
    _input(p)
    pname = _name("name", name)
    lo, hi = _pair("range", range)
    q0 = None if start is None else _state("start", start)
    raw = _abbsim._continuation(p, pname, lo, hi, q0)
    points = tuple(
        SpecialPoint(s.kind, s.parameter, s.q, s.frequency, s.lyapunov, s.located) for s in raw.special_points
    )
    return Branch(
        name=pname,
        parameter=raw.parameter,
        q=raw.q,
        stable=raw.stable,
        special_points=points,
        structural_zeros=raw.structural_zeros,
        stops=tuple(raw.stops),
    )
