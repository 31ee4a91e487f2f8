"""Two-parameter curves of Hopf points and folds: ``bifurcation_curve``, ``BifurcationCurve``
(issue 13, item 3; the ``contract`` of DESIGN.md, section "Bifurcation analysis"), for a
``Params`` or an ``abbsim.System`` (its quantities, SI units; issue 22 item 4)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as _np

from . import _abbsim, _checks, _value
from ._abbsim import Params, System, UnbalancedEquilibrium
from ._continuation import _input, _name, _pair, _state

__all__ = ["BifurcationCurve", "bifurcation_curve"]


@dataclass(frozen=True)
class BifurcationCurve(_value.Saved):
    """A curve of Hopf points or folds in a plane of two parameters (frozen; arrays read-only).

    Attributes
    ----------
    kind : str
        ``"hopf"`` or ``"fold"``.
    x_name, y_name : str
        The two parameters (``Params`` table names, or ``System`` quantities such as
        ``"omega"`` and ``"balancers[0].ball_mass"``); the curve was started along ``x`` and is
        continued in ``y``.
    x, y : ndarray, shape (k,)
        Points on the curve, in curve (arclength) order, in the parameters' units (for a
        ``System`` SI: ``System.unit(name)``).
    q : ndarray, shape (k, ndof)
        The equilibrium at each point, SI units (m, rad).
    frequency : ndarray, shape (k,)
        Hopf curves: the imaginary part of the critical pair, rad/s, in the frame spinning
        with the rotor (empty for folds).
    lyapunov : ndarray, shape (k,)
        Hopf curves: the first Lyapunov coefficient of the scaled system (as
        ``SpecialPoint.lyapunov``; negative: supercritical; NaN where it could not be
        computed). Empty for folds.
    lyapunov_error : ndarray, shape (k,)
        Hopf curves: the error estimate of ``lyapunov`` (the change of l1 when every
        finite-difference step of its second and third derivatives is doubled, plus the
        rounding of its sum); its sign is resolved where ``abs(lyapunov) > lyapunov_error``.
        Empty for folds.
    codim2 : tuple of (str, float, float)
        Codimension-2 points on a Hopf curve, ``(kind, x, y)``: ``"generalized_hopf"`` where the
        *resolved* sign of the Lyapunov coefficient changes (between two points where
        ``abs(lyapunov) > lyapunov_error``; a stretch where l1 is round-off gives none), at the
        linear interpolate between them (not located further); ``"zero_hopf"`` where a real
        eigenvalue reaches zero (the curve ends there, see ``stops``).
    stops : tuple of (str, float)
        Why each direction ended (backward first), in the parameters' units: ``("bound", y)``
        the range of ``y``, ``("x_bound", x)`` the bounds of ``x``, ``("equilibrium_fold", y)``
        the equilibrium meets a fold of equilibria there (a zero-Hopf point: for the balanced
        state the edge of existence n m R = M eps, where it meets its mirror image; the curve
        would continue on the other equilibrium, so it ends, its last point on the fold),
        ``("closed", nan)``, ``("max_points", nan)``.
    start : int
        Index of the starting point (the special point found along ``x``).
    structural_zeros : int
        Structural zero eigenvalues left out (ERRATA 9).

    Equal to another curve when every field holds the same values; it pickles and copies to an
    equal curve, and ``save``/``load`` write and read it in the abbsim result format.
    """

    kind: str
    x_name: str
    y_name: str
    x: _np.ndarray
    y: _np.ndarray
    q: _np.ndarray
    frequency: _np.ndarray
    lyapunov: _np.ndarray
    lyapunov_error: _np.ndarray
    codim2: Tuple[Tuple[str, float, float], ...]
    stops: Tuple[Tuple[str, float], ...]
    start: int
    structural_zeros: int

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore

    def __repr__(self) -> str:
        if len(self.x):
            xr = f"{self.x_name} in [{float(self.x.min()):.6g}, {float(self.x.max()):.6g}]"
            yr = f"{self.y_name} in [{float(self.y.min()):.6g}, {float(self.y.max()):.6g}]"
        else:
            xr, yr = self.x_name, self.y_name
        ends = ", ".join(s if s in ("closed", "max_points") else f"{s} {v:.6g}" for s, v in self.stops)
        c2 = "".join(f", {k} at ({x:.6g}, {y:.6g})" for k, x, y in self.codim2)
        return f"BifurcationCurve({self.kind}: {len(self.x)} points, {xr}, {yr}; ends: {ends}{c2})"

    def plot(self, ax: Any = None, **kwargs: Any) -> Any:
        """Draw the curve as y against x on ``ax`` (a new figure if ``None``); returns the axes.
        Keyword arguments go to ``ax.plot``. Needs matplotlib."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        kw = {"color": "k" if self.kind == "hopf" else "tab:blue", "lw": 1.5, "label": f"{self.kind} curve"}
        kw.update(kwargs)
        ax.plot(self.x, self.y, **kw)
        ax.set_xlabel(self.x_name)
        ax.set_ylabel(self.y_name)
        return ax


def bifurcation_curve(
    p: Union[Params, System],
    kind: str,
    x: Tuple[str, float],
    y: Tuple[str, Tuple[float, float]],
    start: Union[None, UnbalancedEquilibrium, Sequence[float], _np.ndarray] = None,
    x_window: Optional[Tuple[float, float]] = None,
    x_bounds: Optional[Tuple[float, float]] = None,
    max_step: Optional[float] = None,
) -> BifurcationCurve:
    """Follow a curve of Hopf points or folds of an equilibrium in two parameters.

    The special point of ``kind`` nearest ``x0`` is found on the equilibrium branch in ``x``
    (one-parameter continuation over ``x_window``, default ``x0 +- 0.1 |x0|`` within the
    parameter's domain), at ``p``'s
    value of ``y`` (for the balanced state: clamped into the range), and the curve through it
    is followed both ways until ``y`` leaves its range, ``x`` leaves ``x_bounds`` (default: the
    parameter's domain), the curve closes, or (Hopf curves) its equilibrium meets a fold of
    equilibria (a zero-Hopf point, e.g. the edge of existence of the balanced state). The defining system is the Hopf (or fold) Newton
    system of the one-parameter engine with ``x`` among the unknowns and ``y`` as the
    continuation parameter (see ``abbsim_core::continuation`` in the Rust docs); points are
    solutions to the corrector tolerance (1e-11 relative), so they are exact Hopf points and
    folds, not sampled boundaries. The call releases the GIL and honours Ctrl-C.

    Parameters
    ----------
    p : Params or System
        The system.
    kind : str
        ``"hopf"`` or ``"fold"``.
    x : (str, float)
        The first parameter and a value near the special point to start from. For a
        ``Params`` a table name; for a ``System`` one of its continuous quantities in SI units
        (``"omega"`` in rad/s, ``"balancers[k].ball_mass"`` in kg, ``"balancers[k].drag"`` in
        N m s, ``"imbalances[k].me"`` in kg m, a matrix scale ``"rotor.K"``, ...; see
        ``continuation``; not a ball count).
    y : (str, (float, float))
        The second parameter (named as ``x``) and its range ``(lo, hi)``, ``lo < hi``.
    start : None, UnbalancedEquilibrium or array_like, shape (ndof,)
        ``None``: the balanced state; otherwise an equilibrium of ``p`` (SI units), e.g. from
        ``unbalanced_equilibria`` (its branch carries the folds).
    x_window : (float, float), optional
        The window of the search along ``x``.
    x_bounds : (float, float), optional
        Bounds of ``x`` along the curve.
    max_step : float, optional
        Largest step of the continuation (scaled arclength; default 0.05).

    Returns
    -------
    BifurcationCurve

    Raises
    ------
    TypeError
        ``p`` is neither a ``Params`` nor a ``System``.
    ParameterError
        Unknown kind or parameter names (for a ``System``: not one of its quantities, or a
        ``Params`` table name such as ``"omega_ratio"``), a ball count, equal parameters, an empty, reversed or non-finite
        range or window (``y``, ``x_window``), a range outside the parameter's domain, bounds
        ``x_bounds`` not increasing or not containing the start, no special point of ``kind``
        in the window, a bad start, an option that is not a number (a string, a boolean).
    ConvergenceError
        The location or the corrector fails.

    Examples
    --------
    >>> import abbsim
    >>> cv = abbsim.bifurcation_curve(abbsim.Params.paper(), "hopf", x=("omega_ratio", 1.08),
    ...                               y=("mass_ratio", (0.008, 0.012)))
    >>> round(float(cv.x[cv.start]), 9), float(cv.y[cv.start])
    (1.083154293, 0.01)
    """
    _input(p)
    kname = _name("kind", kind)
    try:
        if isinstance(x, (str, bytes)) or isinstance(y, (str, bytes)):
            raise TypeError("a string")
        xname, x0 = x
        yname, yrange = y
    except (TypeError, ValueError) as exc:
        raise _abbsim.ParameterError(
            f"invalid option `x`/`y` = {x!r}, {y!r}: must be (name, x0) and (name, (lo, hi))"
        ) from exc
    xn = _name("x[0]", xname)
    yn = _name("y[0]", yname)
    lo, hi = _pair("y", yrange)
    win = None if x_window is None else _pair("x_window", x_window)
    bnd = None if x_bounds is None else _pair("x_bounds", x_bounds)
    q0 = None if start is None else _state("start", start)
    raw = _abbsim._bifurcation_curve(
        p,
        kname,
        xn,
        _checks.real("x0", x0),
        yn,
        lo,
        hi,
        q0,
        win,
        bnd,
        None if max_step is None else _checks.real("max_step", max_step),
    )
    return BifurcationCurve(
        kind=kname,
        x_name=xn,
        y_name=yn,
        x=raw.x,
        y=raw.y,
        q=raw.q,
        frequency=raw.frequency,
        lyapunov=raw.lyapunov,
        lyapunov_error=raw.lyapunov_error,
        codim2=tuple(raw.codim2),
        stops=tuple(raw.stops),
        start=raw.start,
        structural_zeros=raw.structural_zeros,
    )
