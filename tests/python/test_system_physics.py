"""Physics of a balancer on a finite-element rotor of one's own (issue 22, "What it must show").

The rotor: a steel shaft (Ø 20 mm) of two Euler-Bernoulli elements (2 x 0.3 m) on two bearings
(2e6 N/m, 1500 N s/m on x and y) with a 5 kg disk at mid-span (J_p = 0.025, J_t = 0.0125 kg m^2),
lumped masses, 12 DOFs, built here from its stationary-frame matrices with
``abbsim.Rotor.from_matrices``. (The same beam as tests/own_rotor_continuation.rs, whose bearings
damp ten times less; here the bearing damping is raised so that the slowest mode of the balanced
state decays in about half a second and a simulation of a few seconds shows the settling.) A
balancer of two 30 g balls on a 0.08 m race (drag 0.03 N m s) sits at the disk, which carries
the imbalance (1e-3 kg m).

Shown:

* at a speed in the stable window (900 rad/s, above the first critical speed, 241.8 rad/s) a
  simulation from an off-balance start (rotor at rest, balls at 0.3 and 2.0 rad) balances: the
  disk's displacement goes to 0 (every rotor coordinate does: the imbalance is in the
  balancer's plane), the balls come to rest at the balancing angles of
  ``abbsim.balanced_equilibrium``, and the late decay rate of the disk's displacement equals
  minus the spectral abscissa of ``abbsim.stability`` (cross-method: eigenvalues against the
  nonlinear time response);
* at an unstable speed (200 rad/s, below the first critical speed) the same start does not
  balance: the balls gather on one side and the disk keeps whirling.
"""

from __future__ import annotations

import numpy as np

import abbsim


def fe_rotor(omega: float) -> abbsim.System:
    e, d, le, rho = 2.1e11, 0.02, 0.3, 7800.0
    ei = e * np.pi * d**4 / 64.0
    me = rho * np.pi * d * d / 4.0 * le
    m_disk, jp, jt = 5.0, 0.025, 0.0125
    kb, cb = 2.0e6, 1500.0
    n = 12
    K, M, C, G = (np.zeros((n, n)) for _ in range(4))
    ke = np.array(
        [
            [12.0, 6.0 * le, -12.0, 6.0 * le],
            [6.0 * le, 4.0 * le * le, -6.0 * le, 2.0 * le * le],
            [-12.0, -6.0 * le, 12.0, -6.0 * le],
            [6.0 * le, 2.0 * le * le, -6.0 * le, 4.0 * le * le],
        ]
    ) * (ei / le**3)
    sign = np.array([1.0, -1.0, 1.0, -1.0])
    for i in range(2):  # element i joins nodes i and i + 1; per node (x, y, a, b), b = dx/dz, a = -dy/dz
        xz = [4 * i, 4 * i + 3, 4 * i + 4, 4 * i + 7]
        yz = [4 * i + 1, 4 * i + 2, 4 * i + 5, 4 * i + 6]
        K[np.ix_(xz, xz)] += ke
        K[np.ix_(yz, yz)] += np.outer(sign, sign) * ke
    for node, (mass, tilt) in enumerate([(me / 2, 1e-4), (me + m_disk, jt + 1e-4), (me / 2, 1e-4)]):
        for t in range(2):
            M[4 * node + t, 4 * node + t] = mass
            M[4 * node + 2 + t, 4 * node + 2 + t] = tilt
    for node in (0, 2):
        for t in range(2):
            K[4 * node + t, 4 * node + t] += kb
            C[4 * node + t, 4 * node + t] += cb
    G[6, 7], G[7, 6] = jp, -jp
    nodes = [
        {"name": "disk" if k == 1 else f"bearing {k}", "translation": [4 * k, 4 * k + 1], "tilt": [4 * k + 2, 4 * k + 3]}
        for k in range(3)
    ]
    rotor = abbsim.Rotor.from_matrices(M, K, C, None, G, nodes=nodes)
    return abbsim.System(rotor, [abbsim.Balancer(1, 2, 0.03, 0.08, 0.03)], [abbsim.Imbalance(1, 1e-3)], omega)


def _run(s: abbsim.System) -> tuple[np.ndarray, np.ndarray]:
    """8 s of DOP853 from the rotor at rest with the balls at 0.3 and 2.0 rad; (t, q)."""
    y0 = np.zeros(2 * s.ndof)
    y0[12:14] = [0.3, 2.0]
    sol = abbsim.simulate(s, 8.0, y0, method="dop853", t_eval=np.linspace(0.0, 8.0, 8001))
    return np.asarray(sol.t), np.asarray(sol.q)


def _angle_gap(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance on the circle between the sorted ball angles of a and b."""
    wrap = lambda x: np.sort(np.mod(x, 2 * np.pi))  # noqa: E731
    d = np.abs(wrap(a) - wrap(b))
    return float(np.max(np.minimum(d, 2 * np.pi - d)))


def test_physics_fe_rotor_balances_at_a_stable_speed() -> None:
    s = fe_rotor(900.0)
    assert s.omega0 < 900.0  # above the first critical speed
    rep = abbsim.stability(s)
    assert rep.verdict == "stable"
    phi = abbsim.balanced_equilibrium(s).phi
    t, q = _run(s)
    r = np.hypot(q[:, 4], q[:, 5])  # the disk (node 1: x, y = coordinates 4, 5), m
    # found: peak 3.0e-3 m, final 1.3e-9 m; every rotor coordinate final <= 5.9e-9
    assert r[-1] <= 1e-5 * r.max()
    assert np.abs(q[-1, :12]).max() <= 1e-5 * r.max()
    assert _angle_gap(q[-1, 12:14], phi) <= 1e-6  # found 1e-8 rad
    # the late decay of the disk's whirl is the slowest mode of the linearization
    late_a = r[(t >= 4.0) & (t < 5.0)].max()
    late_b = r[(t >= 7.0) & (t <= 8.0)].max()
    rate = np.log(late_a / late_b) / 3.0
    assert abs(rate + rep.abscissa) <= 0.03 * abs(rep.abscissa), (rate, rep.abscissa)  # found 0.6 %


def test_physics_fe_rotor_does_not_balance_at_an_unstable_speed() -> None:
    s = fe_rotor(200.0)
    assert s.omega0 > 200.0  # below the first critical speed
    assert abbsim.stability(s).verdict == "unstable"
    phi = abbsim.balanced_equilibrium(s).phi
    t, q = _run(s)
    r = np.hypot(q[:, 4], q[:, 5])
    # found: the balls gather at 6.05 rad, the disk whirls at 2.22e-3 m to the end
    assert r[-1] >= 0.5 * r.max()
    assert r[t >= 7.0].min() >= 0.5 * r.max()
    assert _angle_gap(q[-1, 12:14], phi) >= 0.5
