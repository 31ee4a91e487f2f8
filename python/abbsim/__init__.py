"""abbsim: dynamics and stability of automatic ball balancers on flexible rotors.

A Rust core (equations of motion, equilibria, stability, time integration, parallel stability
maps) with a Python API. Units are SI throughout (kg, m, s, rad); the generalized coordinates
are ``q = (x, y, alpha, beta, phi_1..phi_n)`` with ``x = r cos(psi)``, ``y = -r sin(psi)``, the
shaft centroid in the frame spinning with the rotor.

>>> import abbsim
>>> p = abbsim.Params.paper()
>>> round(p.omega0, 3)
346.41
>>> p.replace(omega_ratio=3.0).omega_ratio
3.0
"""

from __future__ import annotations

import numpy as _np

from . import _abbsim, _checks
from ._abbsim import (
    AbbError,
    ConvergenceError,
    NoEquilibriumError,
    PanicException,
    ParameterError,
    Params,
    Spin,
    Rotor,
    Balancer,
    Imbalance,
    System,
    __version__,
)
from ._continuation import Branch, SpecialPoint, continuation
from ._curves import BifurcationCurve, bifurcation_curve
from ._ensemble import OUTCOMES, BasinMap, Ensemble, MonteCarlo, basin_map, ensemble, monte_carlo
from ._maps import BoundaryCurve, StabilityMap, stability_map
from ._friction import DeadBand, HeldState, StickSet, dead_band, freeze_speed, held_state, stick_set
from ._modal import Campbell, campbell, critical_speeds, critical_speeds_per_direction
from ._orbits import CycleSpecialPoint, PeriodicOrbits, periodic_orbits
from ._response import UnbalanceResponse, unbalance_response
from ._simulate import Solution, simulate, state_from_paper
from ._system import BalancedState
from ._stability import (
    StabilityResult,
    UnbalancedEquilibrium,
    balanced_equilibrium,
    natural_frequencies,
    floquet_points,
    onset_speeds,
    onset_transitions,
    stability,
    unbalanced_equilibria,
)

__all__ = [
    "AbbError",
    "ConvergenceError",
    "NoEquilibriumError",
    "PanicException",
    "ParameterError",
    "Params",
    "Spin",
    "Rotor",
    "Balancer",
    "Imbalance",
    "System",
    "BalancedState",
    "__version__",
    "eom",
    "Branch",
    "SpecialPoint",
    "continuation",
    "CycleSpecialPoint",
    "PeriodicOrbits",
    "periodic_orbits",
    "BifurcationCurve",
    "bifurcation_curve",
    "BoundaryCurve",
    "StabilityMap",
    "stability_map",
    "Campbell",
    "DeadBand",
    "HeldState",
    "StickSet",
    "campbell",
    "critical_speeds",
    "critical_speeds_per_direction",
    "UnbalanceResponse",
    "unbalance_response",
    "dead_band",
    "freeze_speed",
    "held_state",
    "stick_set",
    "StabilityResult",
    "UnbalancedEquilibrium",
    "balanced_equilibrium",
    "natural_frequencies",
    "floquet_points",
    "onset_speeds",
    "onset_transitions",
    "stability",
    "unbalanced_equilibria",
    "Solution",
    "simulate",
    "state_from_paper",
    "OUTCOMES",
    "Ensemble",
    "BasinMap",
    "MonteCarlo",
    "ensemble",
    "basin_map",
    "monte_carlo",
]


def eom(p: Params, q: object, qdot: object, *, theta: float = 0.0) -> tuple[_np.ndarray, _np.ndarray]:
    """Mass matrix and force vector of the equations of motion at a state (spinning frame).

    Parameters
    ----------
    p : Params
        The system.
    q : array_like, shape (n_balls + 4,)
        Regular coordinates ``(x, y, alpha, beta, phi_1..phi_n)`` in m and rad.
    qdot : array_like, shape (n_balls + 4,)
        Their rates, m/s and rad/s.
    theta : float, optional (keyword)
        The spin angle, rad: the angle from the stationary frame's x axis to the spinning
        frame's (``omega t`` at a constant spin from ``t = 0``). Only anisotropic supports
        (``Params.anisotropy``) read it: their spinning-frame terms turn with ``2 theta``, so a
        script integrating these equations must pass ``theta = omega t``. Default 0.

    Returns
    -------
    M : ndarray, shape (n_balls + 4, n_balls + 4)
        Mass matrix ``M(q)`` (kg, kg m, kg m^2 by row and column).
    N : ndarray, shape (n_balls + 4,)
        Force vector ``N(q, qdot)``; the equations are ``M(q) qddot + N(q, qdot) = 0``.

    Raises
    ------
    ParameterError
        If a vector has the wrong length or a non-finite entry, or ``theta`` is not finite.

    Examples
    --------
    >>> import numpy as np, abbsim
    >>> p = abbsim.Params.paper()
    >>> a = 2 * np.pi / 3
    >>> M, N = abbsim.eom(p, [0, 0, 0, 0, a, -a], np.zeros(6))
    >>> M.shape, bool(np.abs(N).max() < 1e-9)
    ((6, 6), True)
    """
    return _abbsim._eom(
        _checks.params(p), _checks.vector("q", q), _checks.vector("qdot", qdot), _checks.real("theta", theta)
    )
