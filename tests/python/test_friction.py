"""Ball friction, the static part (issue 24): ``held_state``, ``stick_set``, ``dead_band``.

* analytic: the Jeffcott held whirl, torques and loads in closed form (computed here with
  numpy, independently of the core), the required friction coefficient on a whole grid, and the
  first-order worst residual whirl of the dead band ``mu R / min(|sin D/2|, |cos D/2|)``
  (``2 mu R`` at the paper's baseline), independent of speed and damping, with the residual
  imbalance equal to the whirl over the receptance;
* cross-method: a window grid's largest whirl just inside the exact corners; the same grid
  through ``Params`` and through ``System.from_params``; ``with_mu`` equal to a new grid;
* hostile input, pickling, Ctrl-C.
"""

from __future__ import annotations

import math
import os
import pickle
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import abbsim


def _jeffcott(w: float, zeta: float = 0.01) -> abbsim.Params:
    return abbsim.Params.paper().replace(rotor="jeffcott", omega_ratio=w, zeta_t=zeta)


def _closed_form(p: abbsim.Params, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Whirl z and the friction coefficient holding both balls, Jeffcott rotor, balls at (a, b)."""
    k = 12.0 * p.EI / p.L**3
    w = p.omega
    u = p.M * p.eps + p.m * p.R * (np.exp(1j * a) + np.exp(1j * b))  # imbalance along x (phase 0)
    z = w**2 * u / (k - (p.M + 2 * p.m) * w**2 + 1j * p.c_t * w)
    need = np.zeros(np.broadcast(a, b).shape)
    for f in (a, b):
        zz = z * np.exp(-1j * f)
        need = np.maximum(need, np.abs(zz.imag) / (p.R + zz.real))
    return z, need


def test_analytic_jeffcott_held_state_closed_form() -> None:
    p = _jeffcott(2.5)
    phi = np.array([2.0, -1.7])
    h = abbsim.held_state(p, phi)
    z, need = _closed_form(p, phi[0], phi[1])
    assert abs(complex(h.q[0], h.q[1]) - z) <= 1e-12 * abs(z)
    np.testing.assert_allclose(h.whirl, [abs(z)], rtol=1e-12)
    assert h.ratio.max() == pytest.approx(float(need), rel=1e-10)
    w2 = p.omega**2
    for f, tau, n in zip(phi, h.torque, h.normal):
        zz = z * np.exp(-1j * f)
        assert abs(tau) == pytest.approx(p.m * p.R * w2 * abs(zz.imag), rel=1e-10)
        assert n == pytest.approx(p.m * w2 * (p.R + zz.real), rel=1e-12)
    assert h.sticks(float(need) * 1.001) and not h.sticks(float(need) * 0.999)


@pytest.mark.parametrize("w,zeta", [(0.6, 0.01), (2.5, 0.01), (4.0, 0.2)])
def test_analytic_jeffcott_required_friction_on_the_whole_grid(w: float, zeta: float) -> None:
    p = _jeffcott(w, zeta)
    s = abbsim.stick_set(p, mu_static=1e-2, n=64)
    a, b = np.meshgrid(s.angles_a, s.angles_b)  # [i, j]: first ball angles_a[j], second angles_b[i]
    z, need = _closed_form(p, a, b)
    np.testing.assert_allclose(s.ratio, need, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(s.whirl, np.abs(z), rtol=1e-10, atol=1e-18)
    np.testing.assert_array_equal(s.mask, need <= 1e-2)
    assert s.periodic and s.angles_a[0] == -math.pi


@pytest.mark.parametrize("rotor", ["jeffcott", "stodola-green"])
@pytest.mark.parametrize("w,zeta", [(1.5, 0.01), (3.0, 0.01), (6.0, 0.01), (3.0, 0.1)])
def test_analytic_first_order_worst_whirl_independent_of_speed_and_damping(rotor: str, w: float, zeta: float) -> None:
    """eta = mu (M + 2m)/m = 1.02e-2: the exact corners differ from the first-order rhombus by
    0.1-0.45 eta, so 1 %."""
    mu = 1e-4
    p = abbsim.Params.paper().replace(rotor=rotor, omega_ratio=w, zeta_t=zeta)
    d = abbsim.dead_band(p, mu)
    assert d.worst_whirl == pytest.approx(2.0 * mu * p.R, rel=0.01)  # Delta = 240 deg
    assert d.whirl.min() == pytest.approx(mu * p.R / math.sin(math.radians(120.0)), rel=0.01)
    assert np.all(np.abs(d.phi - np.radians([120.0, -120.0])) < 0.05)
    if rotor == "jeffcott":
        k = 12.0 * p.EI / p.L**3
        g = p.omega**2 / abs(k - (p.M + 2 * p.m) * p.omega**2 + 1j * p.c_t * p.omega)
        np.testing.assert_allclose(d.imbalance, d.whirl / g, rtol=1e-9)


def test_cross_method_window_grid_inside_the_exact_corners() -> None:
    p = abbsim.Params.paper().replace(omega_ratio=3.0)
    mu = 1e-4
    d = abbsim.dead_band(p, mu)
    lo, hi = d.phi.min(axis=0), d.phi.max(axis=0)
    pad = 0.5 * (hi - lo)
    s = abbsim.stick_set(p, mu, n=201, window=((lo[0] - pad[0], hi[0] + pad[0]), (lo[1] - pad[1], hi[1] + pad[1])))
    st = s.statistics()
    assert not s.periodic and st["cells"] > 100
    band = np.argwhere(s.band)
    assert band.min() > 0 and band.max() < 200, "the band lies inside the window"
    assert 0.9 * d.worst_whirl <= st["whirl"]["worst"] <= d.worst_whirl * (1 + 1e-9)
    assert st["whirl"]["mean"] < st["whirl"]["worst"]
    # a band that is no longer small is refused, not passed off as the first-order rhombus
    with pytest.raises(abbsim.ConvergenceError, match="not small"):
        abbsim.dead_band(p.replace(omega_ratio=6.0), 5e-3)
    # nearly opposite balanced balls (race 1 of this two-plane rotor, 178.6 deg apart: the
    # rhombus is 80 times longer than wide) are refused saying why, at any friction
    r2 = abbsim.Params.rodrigues_2011(mass_ratio=0.01, eccentricity_ratio=0.005, couple=0.004, omega_ratio=3.0)
    with pytest.raises(abbsim.ConvergenceError, match="178.6 deg apart"):
        abbsim.dead_band(r2, 1e-5, race=1)
    assert abbsim.dead_band(r2, 1e-5, race=0).worst_whirl > 0
    q = st["whirl"]["quantiles"]
    assert q[0.5] <= q[0.9] <= q[0.99] <= st["whirl"]["worst"]


def test_cross_method_params_and_system_and_with_mu() -> None:
    p = abbsim.Params.paper().replace(omega_ratio=2.0)
    a = abbsim.stick_set(p, 1e-2, n=48)
    b = abbsim.stick_set(abbsim.System.from_params(p), 1e-2, n=48)
    np.testing.assert_allclose(b.ratio, a.ratio, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(b.whirl, a.whirl, rtol=1e-9, atol=1e-18)
    c = abbsim.stick_set(p, 3e-3, n=48)
    assert a.with_mu(3e-3) == c
    np.testing.assert_array_equal(a.with_mu(3e-3).labels, c.labels)
    assert a.balanced[0] == pytest.approx((math.radians(120.0), math.radians(-120.0)), abs=1e-12)
    # no friction: the dead band is the balanced points, smaller than a cell
    z = a.with_mu(0.0)
    assert z.statistics()["cells"] == 0 and math.isnan(z.statistics()["whirl"]["worst"])


def test_pickle_and_equality() -> None:
    p = abbsim.Params.paper().replace(omega_ratio=3.0)
    for obj in (abbsim.held_state(p, [2.0, -2.0]), abbsim.stick_set(p, 1e-2, n=16), abbsim.dead_band(p, 1e-4)):
        back = pickle.loads(pickle.dumps(obj))
        assert back == obj and type(back) is type(obj)
    s = abbsim.stick_set(p, 1e-2, n=16)
    assert s != s.with_mu(2e-2)
    assert "StickSet(" in repr(s)


def test_hostile_input_is_refused_by_name() -> None:
    p = abbsim.Params.paper().replace(omega_ratio=3.0)
    bad = [
        (lambda: abbsim.stick_set(p, -1e-3), "mu_static"),
        (lambda: abbsim.stick_set(p, 2.0), "mu_static"),
        (lambda: abbsim.stick_set(p, float("nan")), "mu_static"),
        (lambda: abbsim.stick_set(p, True), "mu_static"),
        (lambda: abbsim.stick_set(p, 1e-3, n=3), "`n`"),
        (lambda: abbsim.stick_set(p, 1e-3, n=-5), "`n`"),
        (lambda: abbsim.stick_set(p, 1e-3, n=10**6), "`n`"),
        (lambda: abbsim.stick_set(p, 1e-3, n=2.5), "`n`"),
        (lambda: abbsim.stick_set(p, 1e-3, race=1), "`race`"),
        (lambda: abbsim.stick_set(p, 1e-3, race=-1), "`race`"),
        (lambda: abbsim.stick_set(p, 1e-3, window=(0.0, 1.0)), "`window`"),
        (lambda: abbsim.stick_set(p, 1e-3, window=((0.0, 1.0), (1.0, 0.0))), "`window[1]`"),
        (lambda: abbsim.stick_set(p, 1e-3, window=((0.0, float("inf")), (0.0, 1.0))), "`window[0]`"),
        (lambda: abbsim.stick_set(p.replace(n_balls=3), 1e-3), "3 ball"),
        (lambda: abbsim.stick_set(p.replace(omega_ratio=0.0), 1e-3), "`omega`"),
        (lambda: abbsim.stick_set("paper", 1e-3), "`p`"),
        (lambda: abbsim.held_state(p, [1.0]), "`phi`"),
        (lambda: abbsim.held_state(p, [1.0, float("nan")]), "`phi[1]`"),
        (lambda: abbsim.dead_band(p, 0.0), "mu_static"),
        (lambda: abbsim.dead_band(p, 1e-3, race=2), "`race`"),
        (lambda: s.statistics((0.5, 1.5)), "quantiles"),
    ]
    s = abbsim.stick_set(p, 1e-2, n=8)
    for f, name in bad:
        with pytest.raises(abbsim.ParameterError, match=name.replace("[", r"\[").replace("]", r"\]")):
            f()
    # no balanced state: the stick set still exists, the dead band does not
    weak = p.replace(mass_ratio=0.001)
    assert abbsim.stick_set(weak, 1e-2, n=8).balanced == ()
    with pytest.raises(abbsim.NoEquilibriumError):
        abbsim.dead_band(weak, 1e-3)


def _fe_system() -> abbsim.System:
    with np.load(Path(__file__).resolve().parents[1] / "fixtures" / "ross_rotor.npz", allow_pickle=False) as z:
        fx = {k: z[k] for k in ("M", "K", "C", "G", "nodes", "layout")}
    nodes = [{"name": f"node {n}", "translation": row[:2].tolist(), "tilt": row[2:].tolist()} for n, row in zip(fx["nodes"], fx["layout"])]
    rotor = abbsim.Rotor.from_matrices(fx["M"], fx["K"], fx["C"], None, fx["G"], nodes=nodes)
    return abbsim.System(
        rotor,
        [abbsim.Balancer(node=3, n_balls=2, ball_mass=0.05, radius=0.1, drag=0.03)],
        [abbsim.Imbalance(node=3, me=0.004)],
        omega=900.0,
    )


def test_fe_rotor_dead_band_and_interrupt() -> None:
    """On the FE fixture rotor (28 coordinates) with a balancer at a disk the first-order worst
    whirl of the race centre is the same 2 mu R / ... rule (the balls at the balanced angles
    D apart), and a long grid ends with KeyboardInterrupt within 2.5 s of a SIGINT."""
    sysm = _fe_system()
    b = abbsim.Balancer(node=3, n_balls=2, ball_mass=0.05, radius=0.1, drag=0.03)
    mu = 1e-5
    d = abbsim.dead_band(sysm, mu)
    half = math.acos(-0.004 / (2 * 0.05 * 0.1))  # balanced balls at theta + pi -/+ ... : D = 2 half
    expect = mu * b.radius / min(abs(math.sin(half)), abs(math.cos(half)))
    assert d.worst_whirl == pytest.approx(expect, rel=0.02)

    sent: list[float] = []

    def interrupt() -> None:
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.3, interrupt)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            abbsim.stick_set(sysm, 1e-3, n=2048)
    finally:
        timer.cancel()
    assert len(sent) == 1 and time.monotonic() - sent[0] < 2.5


@pytest.mark.parametrize("mu,zeta", [(1e-3, 0.01), (1e-2, 0.2)])
def test_analytic_jeffcott_freeze_speed(mu: float, zeta: float) -> None:
    """The closed form of every configuration sticking (numpy root here) against the scan."""
    from scipy.optimize import brentq

    p = _jeffcott(1.0, zeta)
    k = 12.0 * p.EI / p.L**3

    def h(w: float) -> float:
        g = w**2 / (k - (p.M + 2 * p.m) * w**2 + 1j * p.c_t * w)
        return math.sqrt(1 + mu**2) * abs(g) * (p.M * p.eps + p.m * p.R) + p.m * p.R * (abs(g.imag) - mu * g.real) - mu * p.R

    exact = brentq(h, 1e-3 * p.omega0, p.omega0, xtol=1e-14, rtol=1e-14)
    got = abbsim.freeze_speed(p, mu, omega_ratio=(0.01, 2.0), n=45)
    assert got == pytest.approx(exact, rel=1e-7)
    # the configurations at a speed below it all stick, above it some do not
    assert abbsim.stick_set(p.replace(omega=0.99 * got), mu, n=45).mask.all()
    assert not abbsim.stick_set(p.replace(omega=1.05 * got), mu, n=45).mask.all()
    assert abbsim.freeze_speed(p, mu, omega_ratio=(0.01, 0.5 * got / p.omega0), n=16) == math.inf
    with pytest.raises(abbsim.ParameterError, match="already slips"):
        abbsim.freeze_speed(p, mu, omega_ratio=(1.5 * got / p.omega0, 3.0), n=16)
    with pytest.raises(abbsim.ParameterError, match="omega_ratio"):
        abbsim.freeze_speed(p, mu, omega_ratio=3.0)  # type: ignore[arg-type]
