"""Time responses (the Python face of ``abbsim_core::integrate``).

The state is integrated in the regular rotor-fixed coordinates
``q = (x, y, alpha, beta, phi_1..phi_n)`` (m, m, rad, rad, rad) with ``x = r cos(psi)``,
``y = -r sin(psi)``; the paper's ``r`` and ``psi`` are derived outputs. Time in s, angles in rad,
never wrapped (``psi`` is unwrapped along the output).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Optional, Union

import numpy as _np
import numpy.typing as npt

from . import _abbsim, _value
from . import _checks
from ._abbsim import ParameterError, Params, Spin, System

__all__ = ["Solution", "simulate", "state_from_paper"]

_DEG = math.pi / 180.0


_params = _checks.params


_real = _checks.real


def _opt_real(name: str, value: object) -> Optional[float]:
    return None if value is None else _real(name, value)


_vec = _checks.vector


def _frozen(a: _np.ndarray) -> _np.ndarray:
    a = _np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, repr=False)
class Solution(_value.Saved):
    """A time response. Arrays are read-only; ``k = len(t)`` output times.

    Attributes
    ----------
    t : ndarray, shape (k,)
        Output times, s (``t_eval``, or the initial time and every accepted step).
    q, qdot : ndarray, shape (k, ndof)
        Regular coordinates ``(x, y, alpha, beta, phi_1..phi_n)`` (m, rad) and their rates
        (m/s, rad/s), one row per output time; ``(x, y, phi_1..phi_n)`` for the Jeffcott rotor.
    x, y : ndarray, shape (k,)
        Centroid in the rotor-fixed frame, m (``x = r cos psi``, ``y = -r sin psi``).
    r : ndarray, shape (k,)
        Radial displacement of the centroid, m.
    psi : ndarray, shape (k,)
        Angle psi = atan2(-y, x), rad, unwrapped along the output.
    alpha, beta : ndarray, shape (k,)
        Disk rotations, rad (zero for the Jeffcott rotor, whose disk stays parallel).
    phi : ndarray, shape (n_balls, k)
        Ball angles, rad, as integrated (unwrapped).
    success : bool
        True if the run reached ``t_end``; otherwise ``message`` says why (e.g. ``max_steps``).
    message : str
        What happened.
    method : str
        ``"generalized-alpha"`` or ``"dop853"``.
    nfev, njev, nlu : int
        Evaluations of M and N, of the tangents, and LU factorizations (scipy's names).
    steps, rejected, newton_iterations, newton_failures : int
        Accepted and rejected steps, Newton iterations and failures (generalized-alpha).
    omega : ndarray, shape (k,)
        Spin speed at each output time, rad/s (``p.omega`` unless a ``spin`` was given).
    torque : ndarray, shape (k,)
        Drive torque about the spin axis at each output time, N m: the torque that imposes a
        prescribed spin (the rotor angle's Lagrange equation), or the motor's torque
        ``tau(omega)`` for ``Spin.motor``. At a kink of a ramp or table it is the left limit
        (the right limit at t = 0).
    radius : float
        The ball race radius R of the parameters, m (for ``r / R``).
    omega_ratio : float
        omega/omega0 of the parameters (the spin speed of a constant-spin run).
    omega0 : float
        The reference frequency omega0 of the parameters, rad/s.
    spin : Spin or None
        The spin given to ``simulate`` (None: constant ``p.omega``).
    rotor_ndof : int
        Number of rotor coordinates before the ball angles (4 for ``"stodola-green"``, 2 for
        ``"jeffcott"``).
    event_t, event_ball, event_kind, event_mode : ndarray, ndarray, tuple of str, tuple of str
        The balls' stick and slip events (empty without friction), in time order: the time (s),
        the ball (0-based), what happened (``"start"``: the initial mode of each ball with
        friction, at t = 0; ``"stick"``: it came to rest and is held; ``"slip"``: it was held
        and starts to roll; ``"reverse"``: it came to rest but cannot be held and rolls back)
        and its mode from then on (``"stuck"``, ``"forward"``: phi_dot > 0, ``"backward"``).
        :meth:`modes_at` gives every ball's mode at a time.

    Two solutions are equal when every field holds the same values (arrays element-wise, NaN
    equal to NaN); a solution pickles and copies to an equal one, with read-only arrays.
    """

    t: _np.ndarray
    q: _np.ndarray
    qdot: _np.ndarray
    success: bool
    message: str
    method: str
    nfev: int
    njev: int
    nlu: int
    steps: int
    rejected: int
    newton_iterations: int
    newton_failures: int
    omega: _np.ndarray
    torque: _np.ndarray
    radius: float
    omega_ratio: float
    omega0: float
    spin: Optional[Spin]
    rotor_ndof: int = 4
    event_t: _np.ndarray = field(default_factory=lambda: _frozen(_np.zeros(0)))
    event_ball: _np.ndarray = field(default_factory=lambda: _frozen(_np.zeros(0, dtype=_np.int64)))
    event_kind: tuple[str, ...] = ()
    event_mode: tuple[str, ...] = ()
    x: _np.ndarray = field(init=False)
    y: _np.ndarray = field(init=False)
    r: _np.ndarray = field(init=False)
    psi: _np.ndarray = field(init=False)
    alpha: _np.ndarray = field(init=False)
    beta: _np.ndarray = field(init=False)
    phi: _np.ndarray = field(init=False)

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore

    def __post_init__(self) -> None:
        q = self.q
        x, y = q[:, 0], q[:, 1]
        nr = self.rotor_ndof
        raw = _np.where((x == 0.0) & (y == 0.0), 0.0, _np.arctan2(-y, x))
        derived = {
            "x": x,
            "y": y,
            "r": _np.hypot(x, y),
            "psi": _np.unwrap(raw) if raw.size else raw,
            "alpha": q[:, 2] if nr >= 4 else _np.zeros(q.shape[0]),
            "beta": q[:, 3] if nr >= 4 else _np.zeros(q.shape[0]),
            "phi": q[:, nr:].T,
        }
        for k, v in derived.items():
            object.__setattr__(self, k, _frozen(_np.array(v, dtype=_np.float64)))

    @property
    def n_balls(self) -> int:
        """Number of balls."""
        return int(self.q.shape[1]) - self.rotor_ndof

    @property
    def y_end(self) -> _np.ndarray:
        """The last output state ``(q, qdot)`` stacked, shape (2 (n_balls + 4),)."""
        return _np.concatenate([self.q[-1], self.qdot[-1]])

    def __repr__(self) -> str:
        k = len(self.t)
        span = f"t = {self.t[0]:.6g} .. {self.t[-1]:.6g} s" if k else "t = (empty)"
        end = ""
        if k:
            phis = ", ".join(f"{v / _DEG:.4g}" for v in self.phi[:, -1])
            end = (
                f", end: r/R = {self.r[-1] / self.radius:.4g}, alpha = {self.alpha[-1]:.4g} rad, "
                f"beta = {self.beta[-1]:.4g} rad, phi = [{phis}] deg"
            )
        spin = f"omega_ratio={self.omega_ratio:.6g}" if self.spin is None else f"spin={self.spin!r}"
        if len(self.event_t):
            changes = sum(k != "start" for k in self.event_kind)
            end += f", {changes} stick/slip events, end modes {self.modes_at(float(self.t[-1])) if k else ()}"
        return (
            f"Solution(method={self.method!r}, success={self.success}, message={self.message!r}, "
            f"{span} ({k} points), n_balls={self.n_balls}, {spin}, "
            f"nfev={self.nfev}, njev={self.njev}, nlu={self.nlu}, steps={self.steps}, "
            f"rejected={self.rejected}{end})"
        )

    def modes_at(self, t: float) -> tuple[str, ...]:
        """Each ball's friction mode at time ``t`` (s): ``"stuck"``, ``"forward"`` or
        ``"backward"`` after the last event at or before ``t``; ``"free"`` for a ball without
        friction (or every ball of a run without friction).

        Examples
        --------
        >>> import abbsim
        >>> p = abbsim.Params.paper().replace(omega_ratio=3.0, mu_static=0.01, mu_kinetic=0.008)
        >>> sol = abbsim.simulate(p, 3.0, method="dop853", t_eval=[0.0, 3.0])
        >>> sol.modes_at(3.0)
        ('stuck', 'stuck')
        """
        t = float(t)
        modes = ["free"] * self.n_balls
        for te, b, m in zip(self.event_t, self.event_ball, self.event_mode):
            if te > t:
                break
            modes[int(b)] = m
        return tuple(modes)

    @property
    def dof_names(self) -> tuple[str, ...]:
        """Names of the coordinates q: ``x, y, alpha, beta`` (4 rotor coordinates), ``x, y``
        (the Jeffcott rotor), then ``phi_1 .. phi_n``."""
        rotor = self.rotor_ndof
        names = ["x", "y", "alpha", "beta"] if rotor == 4 else ["x", "y"] + [f"q{i}" for i in range(2, rotor)]
        return tuple(names[:rotor]) + tuple(f"phi_{i + 1}" for i in range(self.n_balls))

    def to_dataframe(self) -> Any:
        """The response as a ``pandas.DataFrame``, one row per output time. Needs pandas
        (imported here; ``ImportError`` with the install hint if missing).

        Columns, in order: ``t`` (s); each coordinate by name (:attr:`dof_names`: ``x``, ``y``
        in m; ``alpha``, ``beta``, ``phi_1`` .. ``phi_n`` in rad, unwrapped); each rate with
        ``_dot`` (``x_dot`` m/s, ``phi_1_dot`` rad/s, ...); ``omega`` (spin speed, rad/s) and
        ``torque`` (drive torque, N m). ``df.attrs["units"]`` maps every column to its unit.

        Examples
        --------
        >>> import abbsim
        >>> sol = abbsim.simulate(abbsim.Params.paper(), 0.01, t_eval=[0.0, 0.005, 0.01])
        >>> df = sol.to_dataframe()
        >>> list(df.columns)[:6], len(df)
        (['t', 'x', 'y', 'alpha', 'beta', 'phi_1'], 3)
        """
        try:
            import pandas as pd
        except ImportError as exc:
            raise ImportError(
                "Solution.to_dataframe needs pandas, which is not installed: pip install pandas"
            ) from exc
        names = self.dof_names
        cols: dict[str, Any] = {"t": self.t}
        units = {"t": "s"}
        for j, n in enumerate(names):
            cols[n] = self.q[:, j]
            units[n] = "m" if n in ("x", "y") else "rad"
        for j, n in enumerate(names):
            cols[f"{n}_dot"] = self.qdot[:, j]
            units[f"{n}_dot"] = "m/s" if n in ("x", "y") else "rad/s"
        cols["omega"] = self.omega
        units["omega"] = "rad/s"
        cols["torque"] = self.torque
        units["torque"] = "N m"
        df = pd.DataFrame({k: _np.array(v) for k, v in cols.items()})
        df.attrs["units"] = units
        return df

    def plot(self, fig: Any = None, *, wrap: bool = False) -> Any:
        """Draw the four panels of the paper's figures 5-7 (r/R, alpha, beta, phi in degrees
        against t in s) on a matplotlib figure (created if None) and return it. ``wrap=True``
        shows the ball angles in (-180, 180] deg instead of as integrated. When the spin
        varies (a ramp, table or motor), a fifth panel shows omega/omega0 against t.

        matplotlib is imported only here.
        """
        from .plotting import plot_solution

        return plot_solution(self, fig=fig, wrap=wrap)


def state_from_paper(
    p: Params,
    r: float = 1e-3,
    psi: float = 0.0,
    alpha: float = 18.0 * _DEG,
    beta: float = 18.0 * _DEG,
    phi: Optional[Sequence[float]] = None,
    *,
    r_dot: float = 0.0,
    psi_dot: float = 0.0,
    alpha_dot: float = 0.0,
    beta_dot: float = 0.0,
    phi_dot: Optional[Sequence[float]] = None,
) -> _np.ndarray:
    """A regular state ``(q, qdot)`` from the paper's polar coordinates.

    Parameters
    ----------
    p : Params
        The system (gives n_balls).
    r : float
        Radial displacement of the centroid, m (>= 0). Default 1 mm (section 5).
    psi : float
        Angle psi, rad. Default 0.
    alpha, beta : float
        Disk rotations, rad. Default 18 deg each (section 5).
    phi : array_like, shape (n_balls,), optional
        Ball angles, rad. Default ``phi_i = i * 45 deg`` (45 and 90 deg for two balls).
    r_dot, psi_dot, alpha_dot, beta_dot : float
        Rates, m/s and rad/s (default 0, ERRATA 10).
    phi_dot : array_like, shape (n_balls,), optional
        Ball rates, rad/s (default zeros).

    Returns
    -------
    ndarray, shape (2 (n_balls + 4),)
        ``(x, y, alpha, beta, phi_1..phi_n, x_dot, y_dot, alpha_dot, beta_dot, phi_1_dot..)`` with
        ``x = r cos psi``, ``y = -r sin psi``. With ``n_balls = 0`` (the rotor without its
        balancer, the baseline of a comparison) the rotor's state alone, 8 values (4 for the
        Jeffcott rotor).

    Raises
    ------
    ParameterError
        If a value is not a finite real, ``r < 0``, or ``phi``/``phi_dot`` has the wrong length.

    Examples
    --------
    >>> import numpy as np, abbsim
    >>> p = abbsim.Params.paper()
    >>> y0 = abbsim.state_from_paper(p, r=1e-3, psi=0.0, alpha=0.1, beta=0.1, phi=[0.8, 1.6])
    >>> y0.shape, float(y0[0]), float(y0[4])
    ((12,), 0.001, 0.8)
    >>> np.degrees(abbsim.state_from_paper(p)[2:6]).round(6).tolist()  # the paper's defaults
    [18.0, 18.0, 45.0, 90.0]
    """
    p = _params(p)
    n = p.n_balls
    phi_a = _np.array([_DEG * 45.0 * (i + 1) for i in range(n)]) if phi is None else _vec("phi", phi)
    phid_a = _np.zeros(n) if phi_dot is None else _vec("phi_dot", phi_dot)
    if len(phid_a) != n:
        raise ParameterError(f"invalid option `phi_dot` of length {len(phid_a)}: must have n_balls = {n} entries")
    return _abbsim._state_from_paper(
        p,
        _real("r", r),
        _real("psi", psi),
        _real("alpha", alpha),
        _real("beta", beta),
        phi_a,
        _real("r_dot", r_dot),
        _real("psi_dot", psi_dot),
        _real("alpha_dot", alpha_dot),
        _real("beta_dot", beta_dot),
        phid_a,
    )


_METHODS = ("generalized-alpha", "dop853")


def simulate(
    p: Union[Params, System],
    t_end: float,
    y0: Optional[npt.ArrayLike] = None,
    *,
    t_eval: Optional[npt.ArrayLike] = None,
    method: str = "generalized-alpha",
    rtol: float = 1e-8,
    atol: float = 1e-10,
    dt: Optional[float] = None,
    rho_inf: float = 0.8,
    first_step: Optional[float] = None,
    max_step: Optional[float] = None,
    max_steps: int = 50_000_000,
    spin: Optional[Spin] = None,
    friction_law: str = "stick",
    friction_velocity: Optional[float] = None,
) -> Solution:
    """Integrate the nonlinear equations of motion (18)-(22) from t = 0 to ``t_end``.

    Parameters
    ----------
    p : Params or System
        The system (constant spin speed ``p.omega``). For a System the state is its model's
        ``q = (rotor coordinates, ball angles)`` in the spinning frame (``p.rotor_ndof`` rotor
        coordinates); the default start is the paper's placed on the first balancer's node
        (x = 1 mm there, its tilts 18 deg where it tilts, phi_i = i * 45 deg); the Solution's
        ``x``, ``y``, ``r``, ``psi`` are of coordinates 0 and 1, ``alpha``, ``beta`` of 2 and 3,
        whatever node those belong to (use ``q`` and ``p.rotor.nodes``), and ``radius`` is the
        first balancer's.
    t_end : float
        End time, s (> 0).
    y0 : array_like, shape (2 (n_balls + 4),), optional
        Initial regular state ``(q, qdot)`` (see ``state_from_paper``). Default: the paper's
        initial state, r = 1 mm, psi = 0, alpha = beta = 18 deg, phi_i = i * 45 deg, zero rates.
    t_eval : array_like, optional
        Output times, s: strictly increasing within [0, t_end], filled by each method's dense
        output (the run stops at the last one). Default: the initial time and every accepted
        step (about 1e6 points for 20 s of generalized-alpha at the default rtol; give
        ``t_eval`` for long runs).
    method : {"generalized-alpha", "dop853"}
        Implicit generalized-alpha (Chung & Hulbert 1993, second order, numerical dissipation
        ``rho_inf``) or the explicit Dormand-Prince 8(5,3) pair (Hairer's DOP853, with 7th-order
        dense output). The system is not stiff; for precise transients prefer ``"dop853"``.
    rtol, atol : float
        Tolerances of the local error estimate as in scipy: a step is accepted when the RMS of
        ``err_i / (atol + rtol * max(|y_i|, |y_new_i|))`` over all components is <= 1.
        ``atol`` applies to every component (m, rad, m/s, rad/s).
    dt : float, optional
        Fixed step size, s (no error control). generalized-alpha still halves a step whose
        Newton iteration fails.
    rho_inf : float
        Spectral radius at infinite frequency of generalized-alpha, in [0, 1].
    first_step, max_step : float, optional
        First and largest step size of adaptive stepping, s.
    max_steps : int
        Cap on attempted steps; reaching it returns the solution so far with ``success=False``.
    spin : Spin, optional
        The spin, replacing ``p.omega``: ``Spin.constant``, ``Spin.ramp``, ``Spin.table`` (a
        prescribed omega(t); the equations carry its Euler terms in the spin acceleration, and
        both methods end a step exactly on every kink of the schedule) or ``Spin.motor`` (the
        spin a degree of freedom driven by the motor's torque curve). Default: constant
        ``p.omega``. A ramp or table whose acceleration is zero gives the constant-spin run
        bit for bit.
    friction_law : {"stick", "smooth"}
        For balls with friction (``mu_static``, ``mu_kinetic`` of the parameters or
        balancers): ``"stick"`` (default), the true stick law: a ball at rest stays at rest
        while the torque holding it is at most ``mu_s N R`` and rolls against ``mu_k N R``
        otherwise; both methods locate every stick and slip event on their dense output, end
        the step there and restart (``Solution.event_*``). ``"smooth"``: the approximation
        ``mu_k N R tanh(phi_dot / friction_velocity)`` without events. It cannot hold a ball,
        so balls creep towards the frictionless balanced state over long times: an artefact.
        Ignored without friction.
    friction_velocity : float, optional
        The smooth law's rate scale, rad/s (> 0); required for ``"smooth"``, refused for
        ``"stick"``.

    Returns
    -------
    Solution
        Frozen result with ``t``, ``r``, ``psi``, ``alpha``, ``beta``, ``phi``, ``x``, ``y``,
        ``q``, ``qdot`` and the statistics.

    Raises
    ------
    ParameterError
        For an invalid option (named in the message, with the value received).
    ConvergenceError
        When a step fails below the smallest step size (attributes ``t``, ``h``,
        ``iterations``, ``residual``).
    KeyboardInterrupt
        On Ctrl-C: the GIL is released during the run and signals are checked every 50 ms.

    Examples
    --------
    >>> import numpy as np, abbsim
    >>> p = abbsim.Params.paper().replace(omega_ratio=3.0)
    >>> sol = abbsim.simulate(p, 0.01, method="dop853", t_eval=np.linspace(0.0, 0.01, 5))
    >>> sol.success, sol.t.shape, sol.phi.shape
    (True, (5,), (2, 5))
    >>> round(float(sol.r[0]), 6), round(float(np.degrees(sol.phi[1, 0])), 6)
    (0.001, 90.0)

    A run-up from 0.2 to 2.5 omega0 in 50 ms:

    >>> w0 = p.omega0
    >>> run = abbsim.simulate(p, 0.05, spin=abbsim.Spin.ramp(0.2 * w0, 2.5 * w0, 0.05),
    ...                       t_eval=[0.0, 0.025, 0.05])
    >>> (run.omega / w0).round(6).tolist()
    [0.2, 1.35, 2.5]
    """
    p = _checks.system_or_params(p)
    if spin is not None and not isinstance(spin, Spin):
        raise ParameterError(f"invalid option `spin` = {spin!r}: must be an abbsim.Spin or None")
    if not isinstance(method, str) or method.lower() not in _METHODS:
        raise ParameterError(f"invalid option `method` = {method!r}: must be \"generalized-alpha\" or \"dop853\"")
    if _checks.integer("max_steps", max_steps) < 1:
        raise ParameterError(f"invalid option `max_steps` = {max_steps!r}: must be an integer >= 1")
    raw = _abbsim._simulate(
        p,
        _real("t_end", t_end),
        None if y0 is None else _vec("y0", y0),
        None if t_eval is None else _vec("t_eval", t_eval),
        method.lower(),
        _real("rtol", rtol),
        _real("atol", atol),
        _opt_real("dt", dt),
        _real("rho_inf", rho_inf),
        _opt_real("first_step", first_step),
        _opt_real("max_step", max_step),
        min(int(max_steps), 2**63 - 1),
        spin,
        _friction_law(friction_law),
        _opt_real("friction_velocity", friction_velocity),
    )
    return _solution(raw, p, spin)


def _friction_law(law: object) -> str:
    if not isinstance(law, str) or law.lower() not in ("stick", "smooth"):
        raise ParameterError(f"invalid option `friction_law` = {law!r}: must be \"stick\" or \"smooth\"")
    return law.lower()


def _events(raw: _abbsim.RawSolution) -> dict[str, Any]:
    return {
        "event_t": _frozen(raw.event_t),
        "event_ball": _frozen(raw.event_ball),
        "event_kind": tuple(raw.event_kind),
        "event_mode": tuple(raw.event_mode),
    }


def _solution(raw: _abbsim.RawSolution, p: Union[Params, System], spin: Optional[Spin]) -> Solution:
    """The ``Solution`` of the typed raw result of ``_abbsim._simulate`` for ``p``."""
    if isinstance(p, System):
        radius = next((b.radius for b in p.balancers), math.nan)
        w0 = float(p.omega0)
        return Solution(
            t=_frozen(raw.t),
            q=_frozen(raw.q),
            qdot=_frozen(raw.qdot),
            success=raw.success,
            message=raw.message,
            method=raw.method,
            nfev=raw.nfev,
            njev=raw.njev,
            nlu=raw.nlu,
            steps=raw.steps,
            rejected=raw.rejected,
            newton_iterations=raw.newton_iterations,
            newton_failures=raw.newton_failures,
            omega=_frozen(raw.omega),
            torque=_frozen(raw.torque),
            radius=float(radius),
            omega_ratio=float(p.omega) / w0,
            omega0=w0,
            spin=spin,
            rotor_ndof=int(p.rotor_ndof),
            **_events(raw),
        )
    return Solution(
        t=_frozen(raw.t),
        q=_frozen(raw.q),
        qdot=_frozen(raw.qdot),
        success=raw.success,
        message=raw.message,
        method=raw.method,
        nfev=raw.nfev,
        njev=raw.njev,
        nlu=raw.nlu,
        steps=raw.steps,
        rejected=raw.rejected,
        newton_iterations=raw.newton_iterations,
        newton_failures=raw.newton_failures,
        omega=_frozen(raw.omega),
        torque=_frozen(raw.torque),
        radius=float(p.R),
        omega_ratio=float(p.omega_ratio),
        omega0=float(p.omega0),
        spin=spin,
        rotor_ndof=int(p.ndof - p.n_balls),
        **_events(raw),
    )
