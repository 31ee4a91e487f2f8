"""An independent numpy/scipy transcription of the Jeffcott rotor with a two-ball balancer and
ball friction under the true stick law, integrated by ``scipy.integrate.solve_ivp`` with
terminal events (one run per mode, restarted at every stick and slip event).

Written from the physics, not from abbsim's code: the rotor centre z = X + iY in the frame
spinning at the constant speed w, the absolute acceleration of the race centre in that frame
``A = z'' + 2 i w z' - w^2 z``, and per ball (mass m at radius R, angle phi)

* rotor:  (M + n m) A - M eps w^2 + m R sum (i phi'' - (w + phi')^2) e^{i phi} + k z + c (z' + i w z) = 0
* ball:   m R^2 phi'' + m R Im(e^{-i phi} A) + D phi' + T_f = 0
* normal load times R:  N R = m R^2 (w + phi')^2 - m R Re(e^{-i phi} A)
* rolling:  T_f = mu_k N R sgn(phi');   stuck: phi'' = 0, held while |tau| <= mu_s N R, with tau
  the torque that holds the ball (minus the rest of its row).

(k = 12 EI / L^3 and c = c_t of the parameters, c acting on absolute velocities, as abbsim's
Jeffcott rotor.) At an event the modes are re-decided as the module docs of
``abbsim_core::friction::dynamics`` state the rule: balls whose rate reached 0 are held
tentatively, a held ball that slips or needs more than its limit is released (the worst first)
to roll in the direction of its holding torque, and a ball that is held has its rate set to 0.

Used by ``friction_ensemble.py`` (the benchmark) and ``tests/python/test_friction_dynamics.py``
(the cross-check of event times and final states).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

STUCK, FORWARD, BACKWARD = 0, 1, -1


@dataclass
class Jeffcott:
    """The Jeffcott rotor of ``abbsim.Params`` (``rotor="jeffcott"``), two balls."""

    M: float
    m: float
    R: float
    k: float
    c: float
    D: float
    eps: float
    w: float
    mu_s: float
    mu_k: float

    @classmethod
    def of(cls, p) -> "Jeffcott":  # type: ignore[no-untyped-def]
        return cls(p.M, p.m, p.R, 12.0 * p.EI / p.L**3, p.c_t, p.D, p.eps, p.omega, p.mu_static, p.mu_kinetic)

    def solve(self, y: np.ndarray, modes: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Accelerations (X'', Y'', phi1'', phi2'') in the modes, and per ball the holding
        torque tau and the limit mu_s N R (meaningful for the stuck ones)."""
        M, m, R, k, c, D, w = self.M, self.m, self.R, self.k, self.c, self.D, self.w
        X, Y, p1, p2, Xd, Yd, q1, q2 = y
        phi, phid = np.array([p1, p2]), np.array([q1, q2])
        z, zd = X + 1j * Y, Xd + 1j * Yd
        B = 2j * w * zd - w * w * z
        e = np.exp(1j * phi)
        A = np.zeros((4, 4))
        rhs = np.zeros(4)
        mt = M + 2 * m
        # rotor rows: (M + 2m)(z'' + B) - M eps w^2 + m R sum(i phi'' - (w + phi')^2) e + k z + c(z' + i w z) = 0
        rest = mt * B - M * self.eps * w * w - m * R * np.sum((w + phid) ** 2 * e) + k * z + c * (zd + 1j * w * z)
        A[0, 0] = mt
        A[1, 1] = mt
        for i in range(2):
            A[0, 2 + i] = -m * R * e[i].imag
            A[1, 2 + i] = m * R * e[i].real
        rhs[0], rhs[1] = -rest.real, -rest.imag
        rows = []
        for i in range(2):
            s, co = e[i].imag, e[i].real
            row = np.zeros(4)
            row[0], row[1], row[2 + i] = -m * R * s, m * R * co, m * R * R
            f = m * R * (np.conj(e[i]) * B).imag + D * phid[i]
            rows.append((row.copy(), f))
            if modes[i] == STUCK:
                A[2 + i] = 0.0
                A[2 + i, 2 + i] = 1.0
                rhs[2 + i] = 0.0
            else:
                sg = float(modes[i])
                # T_f = mu_k sg [m R^2 (w + phi')^2 - m R Re(conj(e) (z'' + B))]
                row[0] += -self.mu_k * sg * m * R * co
                row[1] += -self.mu_k * sg * m * R * s
                f += self.mu_k * sg * (m * R * R * (w + phid[i]) ** 2 - m * R * (np.conj(e[i]) * B).real)
                A[2 + i] = row
                rhs[2 + i] = -f
        acc = np.linalg.solve(A, rhs)
        zdd = acc[0] + 1j * acc[1]
        tau = np.array([-(rows[i][0] @ acc + rows[i][1]) for i in range(2)])
        nr = np.array([m * R * R * (w + phid[i]) ** 2 - m * R * (np.conj(e[i]) * (zdd + B)).real for i in range(2)])
        return acc, tau, self.mu_s * nr

    def settle(self, y: np.ndarray, modes: list[int], forced: list[bool]) -> list[int]:
        """Re-decide the modes at an event (module docs); projects held rates to 0 in y."""
        modes = list(modes)
        first = True
        for _ in range(3):
            _, tau, lim = self.solve(y, modes)
            if first:
                first = False
                hit = [i for i in range(2) if forced[i] and modes[i] == STUCK]
                for i in hit:
                    modes[i] = FORWARD if tau[i] >= 0 else BACKWARD
                if hit:
                    continue
            viol = [(abs(tau[i]) - lim[i], i) for i in range(2) if modes[i] == STUCK and abs(tau[i]) - lim[i] > 0]
            if not viol:
                break
            _, i = max(viol)
            modes[i] = FORWARD if tau[i] >= 0 else BACKWARD
        for i in range(2):
            if modes[i] == STUCK:
                y[6 + i] = 0.0
        return modes

    def run(self, y0: np.ndarray, t_end: float, rtol: float = 1e-10, atol: float = 1e-12, max_events: int = 100000):
        """Integrate over [0, t_end]: the final state and the events [(t, ball, kind, mode)]
        (kind "start", "stick", "slip", "reverse"; mode 0 stuck, +-1 rolling)."""
        y = np.array(y0, dtype=float)
        modes = [STUCK if y[6 + i] == 0.0 else (FORWARD if y[6 + i] > 0 else BACKWARD) for i in range(2)]
        modes = self.settle(y, modes, [False, False])
        events = [(0.0, i, "start", modes[i]) for i in range(2)]
        t = 0.0
        while t < t_end and len(events) < max_events:
            cur = list(modes)

            def rhs(_t: float, yy: np.ndarray) -> np.ndarray:
                acc, _, _ = self.solve(yy, cur)
                return np.concatenate([yy[4:], acc])

            def g(i: int):  # type: ignore[no-untyped-def]
                def f(_t: float, yy: np.ndarray) -> float:
                    if cur[i] == STUCK:
                        _, tau, lim = self.solve(yy, cur)
                        return float(lim[i] - abs(tau[i]))
                    return float(cur[i] * yy[6 + i])

                f.terminal = True  # type: ignore[attr-defined]
                f.direction = -1  # type: ignore[attr-defined]
                return f

            sol = solve_ivp(rhs, (t, t_end), y, method="DOP853", rtol=rtol, atol=atol, events=[g(0), g(1)])
            if sol.status == 1:
                hits = [i for i in range(2) if len(sol.t_events[i])]
                te = min(float(sol.t_events[i][0]) for i in hits)
                fired = [bool(len(sol.t_events[i])) and abs(float(sol.t_events[i][0]) - te) <= 1e-12 for i in range(2)]
                y = np.array(sol.y_events[hits[0] if fired[hits[0]] else hits[-1]][0], dtype=float)
                new = list(modes)
                forced = [False, False]
                for i in range(2):
                    if fired[i]:
                        if modes[i] == STUCK:
                            forced[i] = True
                        else:
                            new[i] = STUCK
                            y[6 + i] = 0.0
                new = self.settle(y, new, forced)
                for i in range(2):
                    if new[i] == modes[i] and not fired[i]:
                        continue
                    if new[i] == STUCK and modes[i] == STUCK:
                        continue
                    kind = "stick" if new[i] == STUCK else ("slip" if modes[i] == STUCK else "reverse")
                    if kind == "reverse":
                        y[6 + i] = 0.0
                    events.append((te, i, kind, new[i]))
                modes = new
                t = te
            else:
                y = sol.y[:, -1]
                t = t_end
        return y, events
