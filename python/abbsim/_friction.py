"""Ball friction, the static part: the steady state with the balls held, the stick set of a
two-ball race and its dead band about the balanced state (the Python face of
``abbsim_core::friction``).

The model solved (exact for abbsim's equations at constant spin, no small-whirl approximation):
every ball at rest relative to the rotor at given angles, the rotor at rest in the spinning
frame (a synchronous whirl in the stationary frame). Ball i then needs the torque ``tau_i``
about the shaft to stay where it is, and presses on its race with the normal load
``N_i = m omega^2 (R + X cos(phi_i) + Y sin(phi_i))``, (X, Y) the race centre. Rolling
resistance with static coefficient ``mu_static`` (dimensionless: the resisting tangential force
is ``mu_static * N``, its torque about the shaft ``mu_static * N * R``) holds the ball while
``|tau_i| <= mu_static * N_i * R``; ``ratio = |tau_i| / (N_i R)`` is the smallest coefficient
that does. The models have no gravity, so at ``omega = 0`` nothing loads the balls and the
question is refused.

To first order in ``eta = mu_static (M + n m) / m`` the dead band of a two-ball balanced state
is, in the whirl plane of the race centre, the rhombus ``|Im(z exp(-i phi_j*))| <= mu_static R``,
so the worst residual whirl is ``mu_static R / min(|sin(D/2)|, |cos(D/2)|)`` (D the angle between
the balanced balls; ``2 mu_static R`` at the paper's baseline): independent of speed, support
stiffness and damping. The residual imbalance is that whirl over the receptance, so it does
depend on speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, Optional, Sequence, Union

import numpy as _np

from . import _abbsim, _checks
from ._abbsim import ParameterError, Params, System

__all__ = ["DeadBand", "HeldState", "StickSet", "dead_band", "freeze_speed", "held_state", "stick_set"]


def _frozen(a: Any) -> _np.ndarray:
    a = _np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


def _arrays_equal(a: Any, b: Any) -> bool:
    for f in fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, _np.ndarray):
            if not isinstance(y, _np.ndarray) or x.shape != y.shape or not _np.array_equal(x, y, equal_nan=True):
                return False
        elif x != y:
            return False
    return True


@dataclass(frozen=True, eq=False)
class HeldState:
    """The steady state with every ball held at rest relative to the rotor (module docs).

    Attributes
    ----------
    q : ndarray
        The state (rotor coordinates solved, SI, spinning frame; then the ball angles as given),
        with ``qdot = 0``.
    torque : ndarray, shape (n_balls,)
        Torque about the shaft that must act on each ball to hold it, N*m.
    normal : ndarray, shape (n_balls,)
        Each ball's normal load on its race, N.
    ratio : ndarray, shape (n_balls,)
        ``|torque| / (normal * R)``: the smallest static friction coefficient that holds the ball
        (``inf`` where the normal load is not positive).
    whirl : ndarray, shape (races,)
        Distance of each race's centre (races with balls) from the axis, m.
    """

    q: _np.ndarray
    torque: _np.ndarray
    normal: _np.ndarray
    ratio: _np.ndarray
    whirl: _np.ndarray

    def sticks(self, mu_static: float) -> bool:
        """Whether every ball stays at rest for the static coefficient ``mu_static``."""
        mu = _checks.real("mu_static", mu_static)
        return bool(_np.all(self.ratio <= mu))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, HeldState):
            return NotImplemented
        return _arrays_equal(self, other)

    __hash__ = None  # type: ignore[assignment]


def held_state(p: Union[Params, System], phi: Sequence[float]) -> HeldState:
    """The steady state of ``p`` at its spin speed with every ball held at the angles ``phi``.

    Parameters
    ----------
    p : Params or System
        The system; its spin speed ``omega`` (rad/s) must be > 0.
    phi : array_like, shape (n_balls,)
        Ball angles, rad, in the frame spinning with the rotor (every ball, race by race).

    Returns
    -------
    HeldState

    Raises
    ------
    ParameterError
        ``phi`` of the wrong length or not finite; ``omega <= 0``; a speed where the held whirl
        is singular (an undamped critical speed of the rotor with its balls).
    ConvergenceError
        The rotor's equations did not converge.

    Examples
    --------
    >>> import abbsim, numpy as np
    >>> p = abbsim.Params.paper().replace(omega_ratio=3.0)
    >>> h = abbsim.held_state(p, np.radians([120.0, -120.0]))   # the balanced state
    >>> bool(h.ratio.max() < 1e-12)
    True
    >>> h = abbsim.held_state(p, np.radians([125.0, -120.0]))   # one ball 5 degrees off
    >>> h.sticks(1e-4), h.sticks(1e-2)
    (False, True)
    """
    p = _checks.system_or_params(p)
    q, torque, normal, ratio, whirl = _abbsim._held_state(p, _checks.vector("phi", phi).tolist())
    return HeldState(q=q, torque=torque, normal=normal, ratio=ratio, whirl=whirl)


@dataclass(frozen=True, eq=False)
class StickSet:
    """The stick set of a two-ball race over a grid of its ball-angle plane, for one static
    friction coefficient (module docs). Cell ``[i, j]`` has the first ball at ``angles_a[j]``
    and the second at ``angles_b[i]``; the balls of other races are held at their balanced
    angles.

    Attributes
    ----------
    params : Params or System
        The system (at its own spin speed).
    race : int
        The race (for a System the index into its balancers).
    mu_static : float
        The static friction coefficient of ``mask``, ``labels``, ``band`` and the statistics.
    omega : float
        Spin speed, rad/s.
    angles_a, angles_b : ndarray, shape (n,)
        Grid angles of the first and second ball, rad, spinning frame.
    periodic : bool
        The grid is the whole torus (-pi + 2 pi j / n); else a window with its ends included.
    ratio : ndarray, shape (n, n)
        The smallest static friction coefficient that holds every ball of the system at rest.
    whirl : ndarray, shape (n, n)
        Distance of the race's centre from the axis, m (the residual whirl there).
    imbalance : ndarray, shape (n, n)
        Residual imbalance at the race's node, kg*m: the static imbalance of that node plus the
        race's balls (for a balancer in the plane of the imbalance, the rotor's residual imbalance).
    balanced : tuple of (float, float)
        The balanced state's two ball angles, and the same with the balls exchanged (empty if
        the balanced state does not exist).
    labels : ndarray of int32, shape (n, n)
        Connected components of the stick set (4-neighbours, periodic on the torus), -1 outside.
    band : ndarray of bool, shape (n, n)
        The dead band: the components holding a balanced state's cell.
    """

    params: Union[Params, System]
    race: int
    mu_static: float
    omega: float
    angles_a: _np.ndarray
    angles_b: _np.ndarray
    periodic: bool
    ratio: _np.ndarray
    whirl: _np.ndarray
    imbalance: _np.ndarray
    balanced: tuple[tuple[float, float], ...]
    labels: _np.ndarray = field(init=False)
    band: _np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        n = len(self.angles_a)
        labels = _abbsim._stick_labels(self.ratio.ravel(), n, self.mu_static, self.periodic)
        object.__setattr__(self, "labels", labels)
        ids = {int(labels[c]) for c in self._balanced_cells() if labels[c] >= 0}
        band = _np.isin(labels, sorted(ids)) if ids else _np.zeros((n, n), dtype=bool)
        object.__setattr__(self, "band", _frozen(band))

    def _balanced_cells(self) -> list[tuple[int, int]]:
        """The grid cells nearest each balanced point inside the grid."""

        def nearest(grid: _np.ndarray, x: float) -> Optional[int]:
            if self.periodic:
                d = _np.abs((grid - x + math.pi) % (2 * math.pi) - math.pi)
            else:
                step = grid[1] - grid[0]
                if not (grid[0] - 0.5 * step <= x <= grid[-1] + 0.5 * step):
                    return None
                d = _np.abs(grid - x)
            return int(_np.argmin(d))

        out = []
        for a, b in self.balanced:
            j, i = nearest(self.angles_a, a), nearest(self.angles_b, b)
            if i is not None and j is not None:
                out.append((i, j))
        return out

    @property
    def mask(self) -> _np.ndarray:
        """The stick set: ``ratio <= mu_static``, shape (n, n)."""
        return self.ratio <= self.mu_static

    def with_mu(self, mu_static: float) -> "StickSet":
        """The same grid for another static friction coefficient (no new solves)."""
        mu = _check_mu(mu_static)
        return StickSet(
            params=self.params,
            race=self.race,
            mu_static=mu,
            omega=self.omega,
            angles_a=self.angles_a,
            angles_b=self.angles_b,
            periodic=self.periodic,
            ratio=self.ratio,
            whirl=self.whirl,
            imbalance=self.imbalance,
            balanced=self.balanced,
        )

    def statistics(self, quantiles: Sequence[float] = (0.5, 0.9, 0.99)) -> dict[str, Any]:
        """The residual whirl (m) and residual imbalance (kg*m) over the dead band, for balls at
        rest uniformly over it (each cell counts alike): ``worst``, ``mean`` and the given
        ``quantiles`` of each, and ``cells`` (the band's size; 0 when the band is smaller than
        a cell, e.g. without friction). A grid misses the band's sharp corners by up to a few
        cells: :func:`dead_band` gives the worst case exactly."""
        qs = _checks.vector("quantiles", quantiles)
        if qs.size and (qs.min() < 0.0 or qs.max() > 1.0):
            raise ParameterError(f"invalid option `quantiles` = {list(quantiles)!r}: must lie in [0, 1]")
        out: dict[str, Any] = {"cells": int(self.band.sum())}
        for name, a in (("whirl", self.whirl), ("imbalance", self.imbalance)):
            v = a[self.band]
            if v.size == 0:
                out[name] = {"worst": math.nan, "mean": math.nan, "quantiles": {float(q): math.nan for q in qs}}
            else:
                out[name] = {
                    "worst": float(v.max()),
                    "mean": float(v.mean()),
                    "quantiles": {float(q): float(x) for q, x in zip(qs, _np.quantile(v, qs))},
                }
        return out

    def plot(self, ax: Any = None) -> Any:
        """The stick set in the ball-angle plane (degrees): the required friction coefficient
        shaded (log scale), the stick set for ``mu_static`` outlined, the dead band filled, the
        balanced states marked. Needs matplotlib (imported here). Returns the axes."""
        import matplotlib.pyplot as plt
        from matplotlib.colors import LogNorm

        if ax is None:
            _, ax = plt.subplots(figsize=(5.6, 4.8))
        a, b = _np.degrees(self.angles_a), _np.degrees(self.angles_b)
        r = _np.clip(self.ratio, 1e-12, None)
        mesh = ax.pcolormesh(a, b, r, shading="nearest", norm=LogNorm(vmin=r.min(), vmax=r.max()), cmap="Greys")
        ax.figure.colorbar(mesh, ax=ax, label="friction coefficient needed to hold the balls")
        ax.contour(a, b, self.mask.astype(float), levels=[0.5], colors="tab:blue", linewidths=1.0)
        if self.band.any():
            ax.contourf(a, b, self.band.astype(float), levels=[0.5, 1.5], colors=["tab:orange"], alpha=0.6)
        for pa, pb in self.balanced:
            ax.plot(_np.degrees(pa), _np.degrees(pb), "k+", ms=10)
        ax.set_xlabel(r"$\varphi_a$ (deg)")
        ax.set_ylabel(r"$\varphi_b$ (deg)")
        ax.set_title(f"stick set, mu_static = {self.mu_static:g}, omega = {self.omega:.4g} rad/s")
        return ax

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, StickSet):
            return NotImplemented
        return _arrays_equal(self, other)

    __hash__ = None  # type: ignore[assignment]

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        state = {f.name: getattr(self, f.name) for f in fields(self) if f.init}
        return (_stick_set_from_state, (state,))

    def __repr__(self) -> str:
        n = len(self.angles_a)
        s = self.statistics(())
        return (
            f"StickSet(race={self.race}, omega={self.omega:.6g} rad/s, mu_static={self.mu_static:g}, "
            f"grid {n}x{n}{' torus' if self.periodic else ' window'}, stick cells {int(self.mask.sum())}, "
            f"dead band {s['cells']} cells, worst whirl {s['whirl']['worst']:.3e} m)"
        )


def _stick_set_from_state(state: dict[str, Any]) -> StickSet:
    return StickSet(**state)


def _check_mu(mu_static: object) -> float:
    mu = _checks.real("mu_static", mu_static)
    if not (math.isfinite(mu) and 0.0 <= mu <= 1.0):
        raise ParameterError(
            f"invalid option `mu_static` = {mu!r}: must be in [0, 1] (rolling-resistance lever arm / ball radius)"
        )
    return mu


def _race(p: Union[Params, System], race: object) -> int:
    k = _checks.integer("race", race)
    if k < 0:
        raise ParameterError(f"invalid option `race` = {k}: must be >= 0")
    return k


def stick_set(
    p: Union[Params, System],
    mu_static: float,
    n: int = 361,
    race: int = 0,
    window: Optional[tuple[tuple[float, float], tuple[float, float]]] = None,
) -> StickSet:
    """The stick set of a two-ball race of ``p`` at its spin speed: over an ``n x n`` grid of
    the two balls' angles, the friction coefficient each configuration needs to stay at rest,
    the residual whirl and the residual imbalance, with the stick set and the dead band about
    the balanced state for ``mu_static`` (module docs).

    Parameters
    ----------
    p : Params or System
        The system; its spin speed ``omega`` (rad/s) must be > 0.
    mu_static : float
        Static rolling-resistance coefficient, in [0, 1] (dimensionless: lever arm / ball radius).
        ``with_mu`` re-thresholds the same grid.
    n : int, optional
        Grid angles per ball, 4 to 2048 (n**2 held-state solves, each O(d**2) for d coordinates).
    race : int, optional
        The race (a System's balancer index); it must have exactly two balls.
    window : ((lo_a, hi_a), (lo_b, hi_b)), optional
        A window of the angles, rad, ends included (to resolve a small dead band); default the
        whole torus.

    Returns
    -------
    StickSet

    Raises
    ------
    ParameterError
        A race without two balls, ``n`` or ``window`` out of range, ``mu_static`` outside [0, 1],
        ``omega <= 0``.

    Examples
    --------
    >>> import abbsim
    >>> p = abbsim.Params.paper().replace(omega_ratio=3.0)
    >>> s = abbsim.stick_set(p, mu_static=0.01, n=90)
    >>> s.ratio.shape, bool(s.band.any())
    ((90, 90), True)
    >>> st = s.statistics()
    >>> bool(0 < st["whirl"]["worst"] < 0.1 * p.R)
    True
    """
    p = _checks.system_or_params(p)
    mu = _check_mu(mu_static)
    nn = _checks.integer("n", n)
    k = _race(p, race)
    win = None
    if window is not None:
        try:
            (a0, a1), (b0, b1) = window
        except (TypeError, ValueError):
            raise ParameterError(
                f"invalid option `window` = {window!r}: must be ((lo_a, hi_a), (lo_b, hi_b)) in rad"
            ) from None
        win = [
            [_checks.real("window[0][0]", a0), _checks.real("window[0][1]", a1)],
            [_checks.real("window[1][0]", b0), _checks.real("window[1][1]", b1)],
        ]
    if nn < 0:
        raise ParameterError(f"invalid option `n` = {nn}: must be 4 to 2048 grid angles per ball")
    a, b, ratio, whirl, imbalance, bal = _abbsim._stick_grid(p, k, nn, win)
    balanced: tuple[tuple[float, float], ...] = ()
    if bal is not None:
        balanced = ((float(bal[0]), float(bal[1])), (float(bal[1]), float(bal[0])))
    return StickSet(
        params=p,
        race=k,
        mu_static=mu,
        omega=float(p.omega),
        angles_a=a,
        angles_b=b,
        periodic=win is None,
        ratio=ratio,
        whirl=whirl,
        imbalance=imbalance,
        balanced=balanced,
    )


@dataclass(frozen=True)
class DeadBand:
    """The dead band of a two-ball race about its balanced state, by its four corners (both
    balls exactly at the friction limit), found by Newton's method: exact for the held-state
    model, unlike a grid. To first order the band is the rhombus of these corners in the whirl
    plane, so ``worst_whirl`` is the largest residual whirl of the band.

    Attributes
    ----------
    mu_static : float
        The static friction coefficient.
    omega : float
        Spin speed, rad/s.
    phi : ndarray, shape (4, 2)
        The two ball angles at each corner, rad.
    signs : ndarray of int8, shape (4, 2)
        Signs of the limit torques at each corner.
    whirl : ndarray, shape (4,)
        Residual whirl of the race centre at each corner, m.
    imbalance : ndarray, shape (4,)
        Residual imbalance at the race's node at each corner, kg*m.
    others : ndarray, shape (4,)
        The largest friction coefficient any other ball needs there (0 without other races).
    """

    mu_static: float
    omega: float
    phi: _np.ndarray
    signs: _np.ndarray
    whirl: _np.ndarray
    imbalance: _np.ndarray
    others: _np.ndarray

    @property
    def worst_whirl(self) -> float:
        """The largest residual whirl of the band, m."""
        return float(self.whirl.max())

    @property
    def worst_imbalance(self) -> float:
        """The largest residual imbalance at the band's corners, kg*m."""
        return float(self.imbalance.max())

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, DeadBand):
            return NotImplemented
        return _arrays_equal(self, other)

    __hash__ = None  # type: ignore[assignment]


def dead_band(p: Union[Params, System], mu_static: float, race: int = 0) -> DeadBand:
    """The four corners of the dead band of a two-ball race of ``p`` about its balanced state
    for the static friction coefficient ``mu_static`` (in (0, 1]), at the spin speed of ``p``.

    Parameters
    ----------
    p : Params or System
        The system; its spin speed ``omega`` (rad/s) must be > 0 and its balanced state exist.
    mu_static : float
        Static rolling-resistance coefficient, in (0, 1] (dimensionless).
    race : int, optional
        The race (a System's balancer index); it must have exactly two balls.

    Returns
    -------
    DeadBand
        The corners (angles, rad; residual whirl, m; residual imbalance, kg*m).

    Raises
    ------
    ParameterError
        ``mu_static`` outside (0, 1]; a race without two balls; collinear balanced balls (the band
        is not bounded to first order); ``omega <= 0``.
    NoEquilibriumError
        The balanced state does not exist.
    ConvergenceError
        A corner did not converge from the first-order guess (the band is not small: use
        :func:`stick_set`).

    Examples
    --------
    >>> import abbsim
    >>> p = abbsim.Params.paper().replace(omega_ratio=3.0)
    >>> d = abbsim.dead_band(p, mu_static=1e-4)
    >>> round(d.worst_whirl / (1e-4 * p.R), 2)      # 2 mu R to first order
    2.0
    """
    p = _checks.system_or_params(p)
    mu = _checks.real("mu_static", mu_static)
    c = _abbsim._dead_band_corners(p, _race(p, race), mu)
    return DeadBand(
        mu_static=mu,
        omega=float(p.omega),
        phi=_frozen(_np.array([[x[0], x[1]] for x in c], dtype=_np.float64)),
        signs=_frozen(_np.array([[x[2], x[3]] for x in c], dtype=_np.int8)),
        whirl=_frozen(_np.array([x[4] for x in c], dtype=_np.float64)),
        imbalance=_frozen(_np.array([x[5] for x in c], dtype=_np.float64)),
        others=_frozen(_np.array([x[6] for x in c], dtype=_np.float64)),
    )


def freeze_speed(
    p: Union[Params, System],
    mu_static: float,
    omega_ratio: tuple[float, float] = (0.01, 3.0),
    race: int = 0,
    n: int = 91,
) -> float:
    """The freeze speed of a two-ball race: the spin speed (rad/s) below which every ball
    configuration sticks for the static friction coefficient ``mu_static`` (the low-speed band,
    where the balls stay wherever they are), on the range ``omega_ratio`` of omega/omega0.

    The largest friction coefficient any configuration needs (an ``n x n`` torus grid refined
    from its best cell to 1e-10 rad) is evaluated at 32 equally spaced speeds, then the first
    crossing of ``mu_static`` is bisected to 1e-9 of the speed. For the Jeffcott rotor this
    equals the closed form ``sqrt(1 + mu^2) |G| (|f2| + m R) + m R (|Im G| - mu Re G) = mu R``,
    ``G = omega^2 / (k - (M + 2m) omega^2 + i c omega)`` (tested to 1e-7).

    Parameters
    ----------
    p : Params or System
        The system (its own spin speed is not used).
    mu_static : float
        Static rolling-resistance coefficient, in (0, 1] (dimensionless).
    omega_ratio : (float, float), optional
        The range ``(lo, hi)`` of omega/omega0 searched, ``0 < lo < hi``.
    race : int, optional
        The race (a System's balancer index); it must have exactly two balls.
    n : int, optional
        Grid angles per ball of each speed's maximum, 4 to 2048.

    Returns
    -------
    float
        The freeze speed, rad/s; ``inf`` if every configuration sticks on the whole range.

    Raises
    ------
    ParameterError
        ``mu_static`` outside (0, 1]; a range that is not ``0 < lo < hi``; some configuration
        slips already at ``lo`` (the freeze speed is below the range); a race without two balls.

    Examples
    --------
    >>> import abbsim
    >>> p = abbsim.Params.paper().replace(rotor="jeffcott")
    >>> w = abbsim.freeze_speed(p, 1e-2, n=31)
    >>> round(w / p.omega0, 2)
    0.57
    """
    p = _checks.system_or_params(p)
    mu = _checks.real("mu_static", mu_static)
    try:
        lo, hi = omega_ratio
    except (TypeError, ValueError):
        raise ParameterError(f"invalid option `omega_ratio` = {omega_ratio!r}: must be a range (lo, hi)") from None
    lo_r, hi_r = _checks.real("omega_ratio[0]", lo), _checks.real("omega_ratio[1]", hi)
    w0 = float(p.omega0)
    w = _abbsim._freeze_speed(p, _race(p, race), mu, lo_r * w0, hi_r * w0, _checks.integer("n", n))
    return math.inf if w is None else float(w)
