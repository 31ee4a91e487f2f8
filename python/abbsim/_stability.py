"""Equilibria and linear stability of the balanced state (the Python face of
``abbsim_core::{equilibrium, stability}``).

All quantities are SI (rad/s for eigenvalues and abscissae, m and rad for states). Stability is
computed on the non-dimensional problem (mass M, length R, time 1/omega0) and reported in SI.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Optional, Union, overload

import numpy as _np

from . import _abbsim
from . import _checks
from ._abbsim import ParameterError, Params, StabilityResult, System, UnbalancedEquilibrium
from ._system import BalancedState, balanced_state

__all__ = [
    "StabilityResult",
    "UnbalancedEquilibrium",
    "balanced_equilibrium",
    "natural_frequencies",
    "onset_speeds",
    "onset_transitions",
    "stability",
    "unbalanced_equilibria",
]


_params = _checks.params
_input = _checks.system_or_params


def stability(p: Union[Params, System]) -> StabilityResult:
    """Linear stability of the balanced equilibrium (r = alpha = beta = 0, eq. 24).

    Eigenvalues of the (2n+8)-dimensional state matrix of the equations linearized about the
    balanced state (ball angles from :func:`balanced_equilibrium`) and a Routh-Hurwitz test on
    its characteristic polynomial. Structural zero eigenvalues (ERRATA 9: omega = 0, eps = 0
    with two balls, n m R = M eps, and the n - 2 of the family for n >= 3) are recognised from
    the parameters and set to exactly 0; the verdict is judged on the other eigenvalues.

    Parameters
    ----------
    p : Params or System
        The system, at its spin speed ``p.omega``. For a :class:`System` the balanced state is
        :func:`balanced_equilibrium`'s (with its residual whirl where there is one) and the
        state matrix has ``2 ndof`` rows (``ndof = rotor_ndof + n_balls``).

    Returns
    -------
    StabilityResult
        Frozen; ``.verdict`` is ``"stable"``, ``"unstable"``, ``"marginal"`` or
        ``"no_equilibrium"``, ``.stable`` a bool, ``.abscissa`` the largest real part of the
        non-structural eigenvalues (rad/s, NaN without an equilibrium), ``.eigenvalues`` a
        complex array of shape (2n+8,) in rad/s, ``.routh_hurwitz`` the verdict of the
        Routh-Hurwitz test or None where it is undecided within rounding, ``.char_poly`` the
        monic characteristic polynomial of the non-dimensional problem (ascending, shape
        (2n+9,)), ``.equilibrium`` the balanced state q* and ``.structural_zeros``. Two
        results are equal (``==``) when every field holds the same value (NaN equals NaN);
        a result pickles and copies to an equal one.

    Raises
    ------
    ConvergenceError
        If the eigenvalue iteration does not converge (a bounded number of sweeps).

    Examples
    --------
    >>> import abbsim
    >>> rep = abbsim.stability(abbsim.Params.paper().replace(omega_ratio=3.0))
    >>> rep.verdict, rep.stable, rep.routh_hurwitz
    ('stable', True, 'stable')
    >>> rep.eigenvalues.shape, bool(rep.abscissa < 0)
    ((12,), True)
    >>> abbsim.stability(abbsim.Params.paper().replace(omega_ratio=0.5)).verdict
    'unstable'
    >>> abbsim.stability(abbsim.Params.paper().replace(eccentricity_ratio=0.03)).verdict
    'no_equilibrium'
    """
    return _abbsim._stability(_input(p))


@overload
def balanced_equilibrium(p: Params) -> _np.ndarray: ...
@overload
def balanced_equilibrium(p: System) -> BalancedState: ...
def balanced_equilibrium(p: Union[Params, System]) -> Union[_np.ndarray, BalancedState]:
    """Ball angles of the balanced equilibrium, rad, shape (n_balls,); for a :class:`System`
    its :class:`BalancedState` (ball angles and the residual whirl at every node).

    From eq. (24): for two balls ``phi_1 = -phi_2 = arccos(-M eps / (2 m R))`` (ERRATA 2); for
    n >= 3 balls the symmetric fan of the (n-2)-parameter family (balls evenly spaced about
    the direction opposite the mass centre); for one ball ``pi`` when ``m R = M eps``.

    For a :class:`System` (any placement of balancers and imbalances): the spinning-frame
    equilibrium with the balls at rest relative to the rotor and every race centre on the axis.
    Where the balls cannot cancel the imbalance in every rotor row (a balancer off the
    imbalance's plane, imbalance at several nodes of a flexible rotor), the rest of the rotor
    keeps a residual synchronous whirl, reported per node.

    Parameters
    ----------
    p : Params or System
        The system.

    Returns
    -------
    ndarray, shape (n_balls,), or BalancedState
        For a Params: ball angles in (-pi, pi], rad, in the rotor-fixed frame from the
        direction of the mass centre. For a System: a :class:`BalancedState` (``phi``, ``q``,
        ``rotor``, per node ``whirl`` (m) and ``tilt`` (rad), ``loads``).

    Raises
    ------
    NoEquilibriumError
        If the balls cannot cancel the imbalance: ``n m R < M eps``.

    Examples
    --------
    >>> import numpy as np, abbsim
    >>> np.degrees(abbsim.balanced_equilibrium(abbsim.Params.paper())).round(6)
    array([ 120., -120.])
    >>> abbsim.balanced_equilibrium(abbsim.Params.paper().replace(eccentricity_ratio=0.05))
    ... # doctest: +IGNORE_EXCEPTION_DETAIL
    Traceback (most recent call last):
    ...
    abbsim.NoEquilibriumError: no balanced equilibrium: ...
    """
    if isinstance(p, System):
        return balanced_state(p)
    return _abbsim._balanced_equilibrium(_params(p))


def unbalanced_equilibria(p: Union[Params, System]) -> list[UnbalancedEquilibrium]:
    """The unbalanced equilibria (r != 0, constant in the rotor-fixed frame), with stability.

    Found by damped Newton on the non-linear equations from a fixed set of starting points
    (centroid angle on a grid, balls together or in the turned balanced configuration),
    each converged until every equation's residual is below 1e-12 of the magnitude of its terms,
    then deduplicated and ordered by r. Each carries the stability of its own linearization.

    Parameters
    ----------
    p : Params or System
        The system, at its spin speed; at most 50 balls.

    Returns
    -------
    list of UnbalancedEquilibrium
        Frozen objects with ``r`` (m), ``psi``, ``alpha``, ``beta`` (rad), ``phi`` (rad, shape
        (n,), decreasing), ``q`` (the regular state, shape (n+4,)), ``stable`` (bool) and
        ``abscissa`` (rad/s). May be empty. Equal (``==``) when every field is equal; they
        pickle and copy to equal objects.

    Raises
    ------
    ParameterError
        For more than 50 balls.

    Examples
    --------
    >>> import abbsim
    >>> eqs = abbsim.unbalanced_equilibria(abbsim.Params.paper().replace(omega_ratio=0.5))
    >>> [e.stable for e in eqs].count(True)
    1
    >>> s = [e for e in eqs if e.stable][0]
    >>> round(s.r / 0.1, 4), bool(abs(s.phi[0] - s.phi[1]) < 1e-9)
    (0.0612, True)
    """
    return list(_abbsim._unbalanced_equilibria(_input(p)))


@overload
def natural_frequencies(p: Params) -> tuple[float, float]: ...
@overload
def natural_frequencies(p: System) -> _np.ndarray: ...
def natural_frequencies(p: Union[Params, System]) -> Union[tuple[float, float], _np.ndarray]:
    """Natural frequencies (omega_1, omega_2), rad/s, of the rotor without balls; for a
    :class:`System` every one of its rotor's, each whirl pair once (ndarray, ascending).

    For a System: the undamped rotor without balls at rest (``K phi = omega^2 M phi`` with the
    rotor's own matrices, scales applied), each frequency of an axisymmetric rotor's pair of
    directions once (``rotor_ndof / 2`` values).

    Eq. (37) with the stiffness matrix corrected by ERRATA 3:
    ``[[M, 0], [0, J]] (r'', alpha'') + [[12EI/L^3, -6EI/L^2], [-6EI/L^2, 4EI/L]] (r, alpha) = 0``.

    Parameters
    ----------
    p : Params
        The system (only M, J, L, EI are used).

    Returns
    -------
    (float, float)
        ``omega_1 <= omega_2`` in rad/s.

    Examples
    --------
    >>> import abbsim
    >>> p = abbsim.Params.paper()
    >>> w1, w2 = abbsim.natural_frequencies(p)
    >>> round(w1 / p.omega0, 6), round(w2 / p.omega0, 6)
    (0.39099, 1.476638)
    """
    if isinstance(p, System):
        return _abbsim._natural_frequencies_all(p)
    return _abbsim._natural_frequencies(_params(p))


def _range(omega_ratio: Sequence[float]) -> tuple[float, float]:
    bad = ParameterError(f"invalid option `omega_ratio` = {omega_ratio!r}: must be a pair (lo, hi) of reals")
    if isinstance(omega_ratio, (str, bytes)):
        raise bad  # '05' is not the pair (0, 5)
    try:
        lo, hi = omega_ratio
        return _checks.real("omega_ratio", lo), _checks.real("omega_ratio", hi)
    except (TypeError, ValueError, ParameterError):
        raise bad from None


def onset_transitions(
    p: Union[Params, System], omega_ratio: Sequence[float] = (0.0, 5.0)
) -> list[tuple[float, str, str]]:
    """Every change of the stability verdict along omega/omega0, with its direction.

    Parameters
    ----------
    p : Params or System
        The system; every parameter but the speed is kept (ratios held, as in the paper's maps).
        For a System, omega0 is ``p.omega0`` (its lowest undamped natural frequency without
        balls at rest): multiply the results by it for rad/s.
    omega_ratio : (float, float), optional
        The range ``(lo, hi)`` of omega/omega0, ``0 <= lo < hi <= 1e4``. Default (0, 5).

    Returns
    -------
    list of (float, str, str)
        ``(omega_ratio, verdict_below, verdict_above)`` in increasing order. The range is
        scanned at a spacing of at most 0.005 in omega/omega0 up to 5 and of at most 0.1 % of
        omega above (changes closer together can be missed; the point omega = 0 is skipped)
        and each change is bisected to 1e-9 relative. Ctrl-C interrupts the scan.

    Raises
    ------
    ParameterError
        For an invalid range.
    KeyboardInterrupt
        On Ctrl-C (checked every 0.01 s).

    Examples
    --------
    >>> import abbsim
    >>> [(round(w, 6), a, b) for w, a, b in abbsim.onset_transitions(abbsim.Params.paper())]
    [(1.083154, 'unstable', 'stable')]
    """
    lo, hi = _range(omega_ratio)
    return list(_abbsim._onset_speeds(_input(p), lo, hi))


def floquet_points(
    p: Union[Params, System],
    omega_ratio: Sequence[float] = (0.0, 5.0),
    *,
    parameter: Optional[str] = None,
    range: Optional[Sequence[float]] = None,
) -> list[tuple[float, str, str, str, complex, float]]:
    """The Floquet special points of the balanced state on anisotropic supports: every change
    of its verdict along omega/omega0 (as :func:`onset_transitions`), or along any other
    parameter, with the multiplier that crosses the unit circle there and its kind. The balanced
    state is known in closed form at every parameter value (rotor at rest, balls at their
    balancing angles), so this is its continuation.

    Parameters
    ----------
    p : Params or System
        A system with anisotropic supports (``Params.replace(anisotropy=...)``, or matrices).
    omega_ratio : (float, float), optional
        The range ``(lo, hi)`` of omega/omega0, as :func:`onset_transitions` (when no
        ``parameter`` is given).
    parameter : str, optional (keyword)
        Any parameter :func:`continuation` takes instead of the speed (a ``Params`` table name,
        a ``System`` quantity), scanned over ``range`` at 401 equally spaced values, each change
        bisected to 1e-9 of the range; values the system refuses or without a balanced state
        are skipped.
    range : (float, float), optional (keyword)
        The parameter's range (with ``parameter``).

    Returns
    -------
    list of (float, str, str, str, complex, float)
        ``(value, verdict_below, verdict_above, kind, multiplier, frequency)``: ``value`` the
        omega_ratio (or the parameter's value); ``kind`` ``"fold"`` (a real multiplier through
        +1), ``"period_doubling"`` (through -1: a motion once per revolution in the spinning
        frame) or ``"neimark_sacker"`` (a complex pair: a quasi-periodic motion);
        ``multiplier`` the critical one (Im >= 0); ``frequency`` its ``|arg| / T`` in rad/s
        (spinning frame, modulo 2 omega).

    Raises
    ------
    ParameterError
        For isotropic supports (named ``supports``: their special points are Hopf points), an
        invalid range or parameter.
    """
    if parameter is None:
        if range is not None:
            raise ParameterError("invalid option `range`: give it with `parameter` (or use omega_ratio)")
        lo, hi = _range(omega_ratio)
        raw = _abbsim._floquet_points(_input(p), lo, hi)
    else:
        if range is None:
            raise ParameterError(f"invalid option `range` = None: `parameter` = {parameter!r} needs a range (lo, hi)")
        try:
            a, b = range
        except (TypeError, ValueError):
            raise ParameterError(f"invalid option `range` = {range!r}: must be a pair (lo, hi)") from None
        lo, hi = _checks.real("range[0]", a), _checks.real("range[1]", b)
        raw = _abbsim._floquet_points_in(_input(p), str(parameter), lo, hi)
    return [(w, a_, b_, k, complex(*rho), f) for w, a_, b_, k, rho, f in raw]


def onset_speeds(p: Union[Params, System], omega_ratio: Sequence[float] = (0.0, 5.0)) -> list[float]:
    """Every unstable/stable transition along omega/omega0, as omega_ratio values.

    The speeds of :func:`onset_transitions` (which also gives the direction of each change).

    Parameters
    ----------
    p : Params or System
        The system (for a System omega0 is ``p.omega0``).
    omega_ratio : (float, float), optional
        The range ``(lo, hi)`` of omega/omega0; default (0, 5).

    Returns
    -------
    list of float
        omega/omega0 of each change of verdict, increasing, located to 1e-9 relative.

    Examples
    --------
    >>> import abbsim
    >>> [round(w, 6) for w in abbsim.onset_speeds(abbsim.Params.paper())]
    [1.083154]
    """
    return [w for w, _, _ in onset_transitions(p, omega_ratio)]
