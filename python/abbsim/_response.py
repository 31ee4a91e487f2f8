"""The unbalance response of the rotor without its balls (issue 23, deliverable 5): the
steady synchronous whirl that the imbalance drives, amplitude and phase per node against spin
speed, as a Bode plot.

The model solved: the rotor and its imbalance with the balls removed (their mass too), at
constant spin. With isotropic supports the equations in the frame spinning with the shaft are
autonomous and the synchronous whirl is an equilibrium there, which the rotor's linear rows give
exactly (one linear solve per speed). The amplitude at a node is the distance of its centre from
the axis, the same in the stationary frame (a circular synchronous whirl). The phase is the angle
of the node's centre from the spinning frame's x axis (the direction of an imbalance of phase 0,
e.g. the paper's mass centre), positive ahead in the direction of spin: a response that lags the
imbalance has a negative phase (-90 deg at an undamped rotor's critical speed, -180 deg well
above it).

With anisotropic supports (stiffness or damping that differ in the two directions, or
cross-coupled) each node's centre moves on an ellipse, the sum of a forward circle (radius
``forward``) and a backward one (``backward``): in the spinning frame a constant plus a harmonic
at twice the spin angle, solved exactly by a harmonic balance (one linear solve of 3 x rotor_ndof
unknowns per speed). ``amplitude`` is then the ellipse's major semi-axis (the largest distance
from the axis), ``amplitude_x`` and ``amplitude_y`` the amplitudes of the stationary x and y
displacements (two probes: the per-direction Bode plot), ``phase_x`` and ``phase_y`` their phases
against the imbalance (its stationary x component, cos(omega t)), and ``phase`` the phase of the
forward component. The whirl is backward where ``backward > forward``: between the split
critical speeds. The stationary frame's x axis is the spinning frame's at t = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Union

import numpy as _np

from . import _abbsim, _checks, _value
from ._abbsim import ParameterError, Params, System

__all__ = ["UnbalanceResponse", "unbalance_response"]


def _frozen(a: Any) -> _np.ndarray:
    v = _np.ascontiguousarray(a)
    v.setflags(write=False)
    return v


@dataclass(frozen=True, eq=False)
class UnbalanceResponse(_value.Saved):
    """The unbalance response of a rotor without its balls (module docs). Arrays are read-only;
    ``k`` speeds.

    Attributes
    ----------
    omega : ndarray, shape (k,)
        Spin speeds, rad/s.
    omega0 : float
        The reference frequency of the system, rad/s (``omega / omega0`` for the plot).
    nodes : tuple of str
        The rotor's node names.
    amplitude : ndarray, shape (nodes, k)
        Whirl amplitude of each node's centre, m (stationary and spinning frame alike).
    phase : ndarray, shape (nodes, k)
        Phase of each node's centre from the imbalance direction of phase 0, rad, positive in the
        direction of spin (a lag is negative), unwrapped along the speeds; NaN where the amplitude
        is 0 (at omega = 0).
    q : ndarray, shape (k, rotor_ndof)
        The rotor coordinates of the steady whirl at each speed, spinning frame (m, rad); for
        anisotropic supports their mean over a revolution (the whirl also has a part at twice
        the spin angle).
    forward, backward : ndarray, shape (nodes, k)
        Radii of the forward and backward whirl circles of each node's centre, m (``backward``
        is 0 for isotropic supports).
    amplitude_x, amplitude_y : ndarray, shape (nodes, k)
        Amplitudes of each node's stationary-frame x and y displacements, m.
    phase_x, phase_y : ndarray, shape (nodes, k)
        Their phases against the imbalance's stationary x component (cos(omega t)), rad,
        unwrapped; NaN where the amplitude is 0.
    stationary : ndarray of complex, shape (k, rotor_ndof)
        Every rotor coordinate's complex amplitude X in the stationary frame,
        ``x_i(t) = Re(X_i exp(i omega t))`` (m, rad). A point of a tilting node's plane at axial
        distance z moves by (x + z*b, y - z*a), so its amplitudes are ``X_x + z X_b`` and
        ``X_y - z X_a`` (e.g. at a bearing).

    Two responses are equal when every field holds the same values; they pickle and save.
    """

    omega: _np.ndarray
    omega0: float
    nodes: tuple[str, ...]
    amplitude: _np.ndarray
    phase: _np.ndarray
    q: _np.ndarray
    forward: _np.ndarray
    backward: _np.ndarray
    amplitude_x: _np.ndarray
    amplitude_y: _np.ndarray
    phase_x: _np.ndarray
    phase_y: _np.ndarray
    stationary: _np.ndarray

    __eq__ = _value.equal
    __hash__ = _value.hash_of
    __setstate__ = _value.restore

    def at(self, node: Union[int, str]) -> tuple[_np.ndarray, _np.ndarray]:
        """``(amplitude, phase)`` of one node, by index or name."""
        i = self._node(node)
        return self.amplitude[i], self.phase[i]

    def _node(self, node: Union[int, str]) -> int:
        if isinstance(node, str):
            if node not in self.nodes:
                raise ParameterError(f"invalid option `node` = {node!r}: must be one of {', '.join(self.nodes)}")
            return self.nodes.index(node)
        i = _checks.integer("node", node)
        if not 0 <= i < len(self.nodes):
            raise ParameterError(f"invalid option `node` = {node!r}: must be in 0 .. {len(self.nodes) - 1}")
        return i

    def __repr__(self) -> str:
        k = len(self.omega)
        span = f"{self.omega[0]:.6g} .. {self.omega[-1]:.6g} rad/s" if k else "(empty)"
        peak = int(_np.argmax(self.amplitude[0])) if k else 0
        return (
            f"UnbalanceResponse(omega {span} x {k} speeds, nodes={self.nodes}, peak at node "
            f"{self.nodes[0]!r}: {self.amplitude[0][peak]:.4g} m at {self.omega[peak]:.6g} rad/s)"
        )

    def plot(self, fig: Any = None, *, nodes: Any = None, directions: bool = False) -> Any:
        """Bode plot: amplitude (log scale, m) and phase (deg) of the chosen nodes (default all)
        against omega/omega0, on a matplotlib figure (created if None); returns it. With
        ``directions=True`` the stationary x and y amplitudes and phases (two probes; the
        per-direction plot of anisotropic supports) instead of the whirl amplitude."""
        import matplotlib.pyplot as plt

        if fig is None:
            fig = plt.figure(figsize=(7, 5.5))
        ax0, ax1 = fig.subplots(2, 1, sharex=True)
        which = range(len(self.nodes)) if nodes is None else [self._node(n) for n in nodes]
        r = self.omega / self.omega0
        for i in which:
            if directions:
                for amp, ph, d in ((self.amplitude_x, self.phase_x, "x"), (self.amplitude_y, self.phase_y, "y")):
                    ax0.semilogy(r, amp[i], label=f"{self.nodes[i]} {d}")
                    ax1.plot(r, _np.degrees(ph[i]), label=f"{self.nodes[i]} {d}")
                continue
            ax0.semilogy(r, self.amplitude[i], label=self.nodes[i])
            ax1.plot(r, _np.degrees(self.phase[i]), label=self.nodes[i])
        ax0.set_ylabel("amplitude [m]")
        ax1.set_ylabel("phase [deg]")
        ax1.set_xlabel("omega / omega0")
        ax0.legend(fontsize=8)
        ax0.set_title("unbalance response, rotor without its balls")
        fig.tight_layout()
        return fig


def unbalance_response(
    p: Union[Params, System], omega_ratio: object = None, *, omega: object = None
) -> UnbalanceResponse:
    """The steady response of the rotor without its balls to its imbalance, against spin speed
    (module docs: the model, the frames and the phase convention).

    Parameters
    ----------
    p : Params or System
        The system: its rotor and imbalance (the balls and their mass are removed).
    omega_ratio : array_like, shape (k,), optional
        Spin speeds omega/omega0, finite, >= 0, strictly increasing. Default ``linspace(0, 3, 301)``.
    omega : array_like, shape (k,), optional (keyword)
        The speeds in rad/s instead of ``omega_ratio`` (not both).

    Returns
    -------
    UnbalanceResponse

    Raises
    ------
    ParameterError
        Bad speeds (named, with the value), both ``omega`` and ``omega_ratio``, or a speed at
        which the steady whirl is singular (an undamped critical speed).

    Examples
    --------
    >>> import abbsim, numpy as np
    >>> p = abbsim.Params.paper().replace(rotor="jeffcott", zeta_t=0.05)
    >>> u = abbsim.unbalance_response(p, omega_ratio=[0.5, 1.0, 3.0])
    >>> (u.amplitude[0] / p.eps).round(3).tolist()  # |z|/eps = r^2 / |1 - r^2 + 2 i zeta r|
    [0.333, 10.0, 1.124]
    >>> np.degrees(u.phase[0]).round(1).tolist()            # lag: 0 below, -90 at, -180 above
    [-3.8, -90.0, -177.9]
    """
    from ._modal import _speed_grid

    p = _checks.system_or_params(p)
    w0 = float(p.omega0)
    w, _ = _speed_grid(w0, omega_ratio, omega, 301)
    q, amp, ph, names, extra, stationary = _abbsim._unbalance_response(p, [float(x) for x in w])
    fwd, bwd, ax, ay, px, py = extra
    return UnbalanceResponse(
        omega=_frozen(_np.array(w, dtype=_np.float64)),
        omega0=w0,
        nodes=tuple(names),
        amplitude=_frozen(amp),
        phase=_frozen(ph),
        q=_frozen(q),
        forward=_frozen(fwd),
        backward=_frozen(bwd),
        amplitude_x=_frozen(ax),
        amplitude_y=_frozen(ay),
        phase_x=_frozen(px),
        phase_y=_frozen(py),
        stationary=_frozen(stationary),
    )
