"""Anisotropic and cross-coupled supports from Python (issue 23).

* analytic: the anisotropic Jeffcott rotor's split criticals sqrt(k(1 +- delta)/M) and its
  elliptic unbalance response against an independent numpy closed form of the stationary frame;
  parameters, errors, pickling;
* literature: the JSV 2011 rig's plain-rotor peaks (their simulated 1455, 1700, 1920, 2280 rpm;
  measured 1415, 1675, 1944, 2310 rpm) with the stiffness read as twice Table 3, and what the
  literal reading gives; the ENOC 2008 critical speeds as printed (per-direction formula) and
  exact; the ENOC 2008 / IJNLM 2011 statements on the balanced state's stability, point by point
  with the Floquet verdict; the rig paper's statements on the balancer's response (worse below
  the first resonance, better above 3000 rpm) by simulation beside the plain rotor.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import abbsim

RPM = 2 * np.pi / 60


def jeffcott(delta: float, zeta: float = 0.0) -> abbsim.Params:
    return abbsim.Params.paper().replace(rotor="jeffcott", zeta_t=zeta, anisotropy=delta)


def test_analytic_jeffcott_split_criticals_are_sqrt_k_one_plus_minus_delta_over_m():
    p = jeffcott(0.25)
    k = 12 * p.EI / p.L**3
    want = np.sqrt(np.array([k * 0.75, k * 1.25]) / p.M)
    w, whirl = abbsim.critical_speeds(p, omega_ratio=(0.0, 3.0), whirl=True)
    np.testing.assert_allclose(w, want, rtol=1e-9)
    # undamped, no gyroscopic coupling: the orbits are lines (x alone, y alone)
    assert whirl == ("mixed", "mixed")
    per = abbsim.critical_speeds_per_direction(p, omega_ratio=(0.0, 3.0))
    np.testing.assert_allclose(per["x"], want[1:], rtol=1e-9)
    np.testing.assert_allclose(per["y"], want[:1], rtol=1e-9)
    # isotropic: one forward critical, and the per-direction approximation is refused
    iso = jeffcott(0.0)
    assert len(abbsim.critical_speeds(iso, omega_ratio=(0.0, 3.0))) == 1
    with pytest.raises(abbsim.ParameterError, match="supports"):
        abbsim.critical_speeds_per_direction(iso)


def test_analytic_jeffcott_unbalance_response_equals_numpy_closed_form():
    p = jeffcott(0.3, zeta=0.03)
    r = np.linspace(0.0, 2.0, 81)
    u = abbsim.unbalance_response(p, omega_ratio=r)
    k = 12 * p.EI / p.L**3
    kk = np.diag([k * 1.3, k * 0.7])
    cc = np.diag([p.c_t, p.c_t])
    me = p.M * p.eps
    for i, w in enumerate(r * p.omega0):
        a = kk - w * w * p.M * np.eye(2) + 1j * w * cc
        x = np.linalg.solve(a, me * w * w * np.array([1.0, -1.0j]))
        fwd, bwd = abs((x[0] + 1j * x[1]) / 2), abs((np.conj(x[0]) + 1j * np.conj(x[1])) / 2)
        scale = max(abs(x).max(), 1e-300)
        assert abs(u.amplitude_x[0, i] - abs(x[0])) <= 1e-10 * scale
        assert abs(u.amplitude_y[0, i] - abs(x[1])) <= 1e-10 * scale
        assert abs(u.forward[0, i] - fwd) <= 1e-10 * scale
        assert abs(u.backward[0, i] - bwd) <= 1e-10 * scale
        np.testing.assert_allclose(u.stationary[i], x, atol=1e-10 * scale)
    # backward whirl only between the split criticals
    back = r[u.backward[0] > u.forward[0]]
    assert back.size > 0 and back.min() > np.sqrt(0.7) and back.max() < np.sqrt(1.3)
    # isotropic: the new fields are the circular whirl's
    iso = abbsim.unbalance_response(jeffcott(0.0, zeta=0.03), omega_ratio=r)
    np.testing.assert_array_equal(iso.forward, iso.amplitude)
    assert not iso.backward.any()
    np.testing.assert_array_equal(iso.amplitude_x, iso.amplitude)


def test_anisotropy_parameter_rules_dict_and_pickle():
    p = abbsim.Params.paper()
    assert "anisotropy" not in p.to_dict()
    q = p.replace(anisotropy=0.2)
    assert q.anisotropy == 0.2 and q.to_dict()["anisotropy"] == 0.2
    assert pickle.loads(pickle.dumps(q)) == q
    for bad in (1.0, -1.0, float("nan"), float("inf"), 3.0):
        with pytest.raises(abbsim.ParameterError, match="anisotropy"):
            p.replace(anisotropy=bad)
    # every built-in rotor takes it; its balanced state gets a Floquet analysis
    for rotor in ("stodola-green", "jeffcott", "rigid-two-plane"):
        base = p if rotor == "stodola-green" else p.replace(rotor=rotor)
        if rotor == "rigid-two-plane":
            base = abbsim.Params.rodrigues_2011(mass_ratio=0.01, eccentricity_ratio=0.005, omega_ratio=3.0)
        st = abbsim.stability(base.replace(anisotropy=0.1))
        assert st.period is not None and len(st.multipliers) > 0, rotor
        assert abbsim.stability(base).period is None
        assert pickle.loads(pickle.dumps(st)) == st
        assert "Floquet" in repr(st)


def test_matrices_accept_anisotropic_supports_and_refuse_a_rotor_that_is_not_round():
    m = np.diag([2.0, 2.0])
    r = abbsim.Rotor.from_matrices(M=m, K=np.diag([1.3e5, 0.8e5]), C=np.diag([40.0, 30.0]), nodes={"disk": (0, 1)})
    s = abbsim.System(r, balancers=[abbsim.Balancer(node=0, n_balls=2, ball_mass=0.02, radius=0.05, drag=1e-3)],
                      imbalances=[abbsim.Imbalance(node=0, me=2e-4)], omega=400.0)
    st = abbsim.stability(s)
    assert st.verdict in ("stable", "unstable") and abs(st.period - np.pi / 400.0) < 1e-15
    # cross-coupled (non-symmetric) stiffness, as fluid-film bearings have it, is accepted
    abbsim.Rotor.from_matrices(M=m, K=np.array([[1.0e5, 2e3], [-3e3, 1.1e5]]), nodes={"disk": (0, 1)})
    with pytest.raises(abbsim.ParameterError, match="M"):
        abbsim.Rotor.from_matrices(M=np.diag([2.0, 2.2]), K=np.diag([1e5, 1e5]), nodes={"disk": (0, 1)})
    # analyses that need autonomous equations say so, naming the supports
    with pytest.raises(abbsim.ParameterError, match="supports"):
        abbsim.unbalanced_equilibria(s)
    with pytest.raises(abbsim.ParameterError, match="supports"):
        abbsim.stick_set(s, 0.01, n=8)
    with pytest.raises(abbsim.ParameterError, match="supports"):
        abbsim.continuation(s, "omega", (300.0, 500.0))
    with pytest.raises(abbsim.ParameterError, match="supports"):
        abbsim.campbell(s, omega_ratio=[0.5, 1.0], balancer=True)


def rig_peaks(system: abbsim.System) -> np.ndarray:
    """The rig paper's measure, the mean of the largest displacements at the two bearings
    (their eq. (3)), of the plain rotor against speed; its peaks, rpm."""
    from scipy.signal import find_peaks

    rpm = np.arange(800.0, 3000.0, 1.0)
    u = abbsim.unbalance_response(system, omega=rpm * RPM)
    x = u.stationary
    amax = 0.0
    for z in (0.110, -0.150):
        xx, yy = x[:, 0] + z * x[:, 3], x[:, 1] - z * x[:, 2]
        amax = amax + 0.5 * (abs((xx + 1j * yy) / 2) + abs((np.conj(xx) + 1j * np.conj(yy)) / 2))
    return rpm[find_peaks(amax)[0]]


def test_literature_jsv2011_rig_plain_rotor_peaks():
    simulated, measured = [1455, 1700, 1920, 2280], [1415, 1675, 1944, 2310]
    peaks = rig_peaks(abbsim.System.jsv2011_rig())
    assert len(peaks) == 4, peaks
    # the paper's own model, within 5 rpm; the measurement within 3 %
    assert np.abs(peaks - simulated).max() <= 5, peaks
    assert (np.abs(peaks - measured) / measured).max() <= 0.035, peaks
    # Table 3 read literally (each bearing 10,750 / 7,900 N/m): every peak about 30 % low
    literal = rig_peaks(abbsim.System.jsv2011_rig(printed_stiffness=True))
    assert len(literal) == 4 and (literal < 0.75 * np.array(simulated)).all(), literal
    with pytest.raises(abbsim.ParameterError, match="washers"):
        abbsim.System.jsv2011_rig(washers=5)


def test_literature_jsv2011_balancer_worse_below_the_first_resonance_better_above_3000_rpm():
    """Sec. 6.1 (3 washers): "for speeds below the first resonance the vibration amplitude for
    the rotor with the balls is increased, whereas, for speeds higher than this resonance the
    vibration level is reduced"; Sec. 6.3 and 7: above 3000 rpm consistently reduced, the balls
    near their balanced positions."""

    def amax_abb(rpm: float) -> float:
        w = rpm * RPM
        s = abbsim.System.jsv2011_rig(omega=w)
        t = 2 * np.pi / w
        sol = abbsim.simulate(s, t_end=8.0, method="dop853", t_eval=np.linspace(8.0 - 2 * t, 8.0, 200))
        th = w * sol.t
        c, sn = np.cos(th), np.sin(th)
        q = sol.q
        x, y = c * q[:, 0] - sn * q[:, 1], sn * q[:, 0] + c * q[:, 1]
        a, b = c * q[:, 2] - sn * q[:, 3], sn * q[:, 2] + c * q[:, 3]
        return sum(0.5 * np.hypot(x + z * b, y - z * a).max() for z in (0.110, -0.150))

    def amax_plain(rpm: float) -> float:
        x = abbsim.unbalance_response(abbsim.System.jsv2011_rig(), omega=[rpm * RPM]).stationary[0]
        out = 0.0
        for z in (0.110, -0.150):
            xx, yy = x[0] + z * x[3], x[1] - z * x[2]
            out += 0.5 * (abs((xx + 1j * yy) / 2) + abs((np.conj(xx) + 1j * np.conj(yy)) / 2))
        return out

    for rpm in (900.0, 1200.0):
        assert amax_abb(rpm) > 1.5 * amax_plain(rpm), rpm
    for rpm in (3200.0, 4000.0, 5000.0):
        assert amax_abb(rpm) < 0.5 * amax_plain(rpm), rpm


def enoc2008(omega: float, m: float = 1e-4, eps: float = 1e-4, anisotropic: bool = True) -> abbsim.System:
    """ENOC 2008 eq. (4) with the anisotropic supports of eq. (7) (non-dimensional): M = R = 1,
    Jt = 3.25, Jp = 0.5, Kx = [[1, 0], [0, 9]], Ky = [[5, 0], [0, 45]] (eq. (5) in both
    directions if not anisotropic), C = 0.02 K, two balls per race at z = +-2, c_b/m = 0.01,
    static imbalance eps (Fig. 3(b): m = eps = 1e-4)."""
    x, y, a, b = 0, 1, 2, 3
    k = np.zeros((4, 4))
    k[x, x], k[b, b] = 1.0, 9.0
    k[y, y], k[a, a] = (5.0, 45.0) if anisotropic else (1.0, 9.0)
    g = np.zeros((4, 4))
    g[a, b], g[b, a] = 0.5, -0.5
    rotor = abbsim.Rotor.from_matrices(
        M=np.diag([1.0, 1.0, 3.25, 3.25]), K=k, C=0.02 * k, G=g, nodes={"rotor": (0, 1, 2, 3)}, polar_inertia=0.5
    )
    balancers = [
        abbsim.Balancer(node=0, n_balls=2, ball_mass=m, radius=1.0, drag=0.01 * m, offset=z, tilt_terms=False)
        for z in (2.0, -2.0)
    ]
    return abbsim.System(rotor, balancers=balancers, imbalances=[abbsim.Imbalance(node=0, me=eps)], omega=omega)


def test_literature_enoc2008_critical_speeds_printed_and_exact():
    s = enoc2008(1.0)
    # as printed (eq. (7): the per-direction formula): 1, 1.81, 2.24, 4.05
    per = abbsim.critical_speeds_per_direction(s, omega_ratio=(0.0, 5.0))
    np.testing.assert_allclose(np.sort(np.r_[per["x"], per["y"]]), [1.0, 1.81, 2.24, 4.05], atol=0.005)
    # exact, of the spinning rotor: the conical ones lower (IJNLM 2011 prints 1.65 and 3.79 from
    # the response peaks)
    w, whirl = abbsim.critical_speeds(s, omega_ratio=(0.0, 5.0), whirl=True)
    np.testing.assert_allclose(w, [1.0, 1.659, 2.236, 3.774], atol=0.002)
    assert abs(w[1] - 1.65) <= 0.015 and abs(w[3] - 3.79) <= 0.02
    # the first conical mode whirls backward at its critical, the last forward
    assert whirl[1] == "backward" and whirl[3] == "forward"


def test_literature_enoc2008_floquet_statements_point_by_point():
    """ENOC 2008 on case (7): stable balancing for supercritical speeds and at intervals between
    the resonances, not near them; the bifurcation curves tend to the critical speeds as the
    ball mass and eccentricity tend to zero; none of it in the subcritical regime."""
    crit = abbsim.critical_speeds(enoc2008(1.0), omega_ratio=(0.0, 5.0))
    verdict = {w: abbsim.stability(enoc2008(w)).verdict for w in np.round(np.arange(0.2, 6.01, 0.1), 10)}
    # subcritical: unstable
    assert all(v == "unstable" for w, v in verdict.items() if w < crit[0])
    # near every resonance: unstable
    for c in crit:
        for w in (c - 0.05, c + 0.05):
            assert abbsim.stability(enoc2008(w)).verdict == "unstable", w
    # supercritical: stable from an onset above the highest critical speed on
    onset = abbsim.onset_speeds(enoc2008(4.0), omega_ratio=(3.0, 6.0))
    assert len(onset) == 1 and crit[-1] < onset[0] < 1.25 * crit[-1], onset
    assert all(v == "stable" for w, v in verdict.items() if w > onset[0] + 0.05)
    # an interval of stable balancing between the resonances
    between = [w for w, v in verdict.items() if v == "stable" and crit[2] < w < crit[3]]
    assert between, verdict
    # the onset tends to the highest critical speed as m = eps -> 0
    small = abbsim.onset_speeds(enoc2008(4.0, m=1e-6, eps=1e-6), omega_ratio=(3.0, 6.0))
    assert len(small) == 1 and 0 < small[0] - crit[-1] < 0.1 * (onset[0] - crit[-1]) + 0.06, small
    # with isotropic supports (eq. (5)) the autonomous analysis gives the same kind of answer
    iso = abbsim.stability(enoc2008(3.0, anisotropic=False))
    assert iso.period is None and iso.verdict == "stable"


def test_cross_method_multipliers_equal_scipy_monodromy_and_maps_take_floquet():
    """The multipliers equal those of an independent integration of the same periodic linear
    system by scipy (DOP853, rtol 1e-11); a stability map of anisotropic parameters gives every
    cell the verdict of ``stability``."""
    from scipy.integrate import solve_ivp

    p = abbsim.Params.paper().replace(anisotropy=0.2, omega_ratio=2.5)
    a0, ac, as_, t = abbsim._abbsim._floquet_matrices(p)
    n, w = a0.shape[0], np.pi / t

    def rhs(s: float, y: np.ndarray) -> np.ndarray:
        return ((a0 + np.cos(2 * w * s) * ac + np.sin(2 * w * s) * as_) @ y.reshape(n, n)).ravel()

    sol = solve_ivp(rhs, (0.0, t), np.eye(n).ravel(), method="DOP853", rtol=1e-11, atol=1e-13)
    ref = np.linalg.eigvals(sol.y[:, -1].reshape(n, n))
    got = abbsim.stability(p).multipliers
    for z in got:
        assert np.abs(ref - z).min() <= 1e-8, z
    x = ("omega_ratio", [0.8, 1.5, 2.5, 4.0])
    y = ("mass_ratio", [0.05, 0.1])
    m = abbsim.stability_map(p, x, y, method="full")
    for iy, yv in enumerate(y[1]):
        for ix, xv in enumerate(x[1]):
            st = abbsim.stability(p.replace(mass_ratio=yv).replace(omega_ratio=xv))
            assert m.verdict[iy][ix] == st.verdict
            assert m.abscissa[iy, ix] == pytest.approx(st.abscissa, rel=1e-12, abs=1e-12)


def test_floquet_points_of_enoc2008_and_hostile_speeds():
    """The special points of the ENOC 2008 rotor's balanced state between its highest critical
    speed and 6: one change to stable, where a multiplier crosses the unit circle; isotropic
    supports are refused; a speed too low for a bounded monodromy is refused, naming omega."""
    pts = abbsim.floquet_points(enoc2008(4.0), omega_ratio=(3.9, 6.0))
    assert len(pts) == 1, pts
    w, below, above, kind, rho, freq = pts[0]
    assert (below, above) == ("unstable", "stable") and kind in ("fold", "period_doubling", "neimark_sacker")
    assert abs(abs(rho) - 1.0) <= 1e-5 and 0.0 <= freq <= w * enoc2008(w).omega0 + 1e-9
    with pytest.raises(abbsim.ParameterError, match="supports"):
        abbsim.floquet_points(abbsim.Params.paper())
    with pytest.raises(abbsim.ParameterError, match="omega"):
        abbsim.stability(abbsim.Params.paper().replace(anisotropy=0.2, omega_ratio=1e-7))
    # omega = 0: the frames coincide, the autonomous analysis (supports at theta = 0)
    st0 = abbsim.stability(abbsim.Params.paper().replace(anisotropy=0.2, omega_ratio=0.0))
    assert st0.period is None


def test_every_spin_and_the_ensembles_take_anisotropic_supports():
    p = abbsim.Params.paper().replace(anisotropy=0.2, omega_ratio=3.0)
    w0 = p.omega0
    # a run-up and a motor: the supports turn with the integrated spin angle
    ramp = abbsim.simulate(p, t_end=0.3, spin=abbsim.Spin.ramp(2.0 * w0, 3.0 * w0, 0.2))
    assert ramp.success and np.isfinite(ramp.q).all()
    motor = abbsim.simulate(p, t_end=0.3, spin=abbsim.Spin.motor(stall_torque=2.0, omega_no_load=4.0 * w0, omega_start=2.0 * w0, inertia=1e-4))
    assert motor.success and np.isfinite(motor.q).all() and motor.omega[-1] != 2.0 * w0
    # an ensemble member equals simulate
    e = abbsim.ensemble(params=[p], t_end=0.3)
    s = abbsim.simulate(p, t_end=0.3, method="dop853")
    np.testing.assert_array_equal(e.final_q[0], s.q[-1])
    # isotropic supports at delta = 0 are today's, bit for bit
    a = abbsim.simulate(abbsim.Params.paper(), t_end=0.05)
    b = abbsim.simulate(abbsim.Params.paper().replace(anisotropy=0.0), t_end=0.05)
    assert a == b


def test_floquet_points_in_any_parameter_equal_the_speed_scan():
    """The continuation of the balanced state in a parameter: along the System quantity
    ``omega`` (rad/s; this rotor's omega0 is 1) the special point is the speed scan's, to the
    bisections' resolution; along ``mass_ratio`` of a Params set the change at the critical ball
    mass (collinear balls: marginal) and a Neimark-Sacker point are found."""
    s = enoc2008(4.0)
    a = abbsim.floquet_points(s, omega_ratio=(3.9, 6.0))
    b = abbsim.floquet_points(s, parameter="omega", range=(3.9, 6.0))
    assert len(a) == len(b) == 1
    assert abs(a[0][0] - b[0][0]) <= 1e-7 and a[0][1:4] == b[0][1:4]
    assert abs(a[0][4] - b[0][4]) <= 1e-6
    p = abbsim.Params.paper().replace(anisotropy=0.2, omega_ratio=2.0)
    pts = abbsim.floquet_points(p, parameter="mass_ratio", range=(0.004, 0.2))
    kinds = [k for _, _, _, k, _, _ in pts]
    assert "neimark_sacker" in kinds, pts
    for value, below, above, kind, rho, freq in pts:
        assert below != above and 0.004 < value < 0.2
    with pytest.raises(abbsim.ParameterError, match="range"):
        abbsim.floquet_points(p, parameter="mass_ratio")
    with pytest.raises(abbsim.ParameterError):
        abbsim.floquet_points(p, parameter="no_such_parameter", range=(0.0, 1.0))
    with pytest.raises(abbsim.ParameterError, match="floquet_points"):
        abbsim.continuation(s, "omega", (3.9, 6.0))


def tilted(omega: float, ky: float = 1.5, drag: float = 0.3) -> abbsim.System:
    """The ENOC 2008 rotor (M = 1, Jt = 3.25, Jp = 0.5, C = 0.02 K) with one two-ball balancer
    off the imbalance's plane (z = 1, m = 0.01, c_b = 0.3 m) and a static plus couple imbalance
    (0.005, 0.003): the balls cannot cancel the couple, so the balanced state has a residual
    whirl. Supports Kx = diag(1, 9), Ky = ky diag(1, 9) (isotropic at ky = 1)."""
    x, y, a, b = 0, 1, 2, 3
    k = np.zeros((4, 4))
    k[x, x], k[b, b] = 1.0, 9.0
    k[y, y], k[a, a] = ky, 9.0 * ky
    g = np.zeros((4, 4))
    g[a, b], g[b, a] = 0.5, -0.5
    rotor = abbsim.Rotor.from_matrices(
        M=np.diag([1.0, 1.0, 3.25, 3.25]), K=k, C=0.02 * k, G=g, nodes={"rotor": (0, 1, 2, 3)}, polar_inertia=0.5
    )
    m = 0.01
    bal = [abbsim.Balancer(node=0, n_balls=2, ball_mass=m, radius=1.0, drag=drag * m, offset=1.0, tilt_terms=False)]
    return abbsim.System(rotor, balancers=bal, imbalances=[abbsim.Imbalance(node=0, me=0.005, couple=0.003)], omega=omega)


def synchronous(s: abbsim.System, **kw: object) -> tuple[np.ndarray, float, np.ndarray, bool]:
    w = s.omega
    ob = abbsim.periodic_orbits(s, None, "omega", (w - 1e-3, w + 1e-3), start="balanced", max_points=2, **kw)
    i = int(np.argmin(np.abs(ob.parameter - w)))
    assert ob.parameter[i] == w
    return ob.y0[i], float(ob.period[i]), ob.floquet[i], bool(ob.stable[i])


def test_balanced_state_with_a_residual_whirl_is_a_periodic_motion_with_floquet_stability():
    """With anisotropic supports a balanced state with a residual whirl is a motion of the
    supports' period pi/omega, followed by ``periodic_orbits(..., start="balanced")``:

    * analytic limit: at an anisotropy of 1e-8 the motion is the isotropic equilibrium (to
      1e-9) and its multipliers are exp(lambda pi/omega) of the autonomous eigenvalues (to 1e-7;
      measured 4.4e-9 there, 4.4e-7 at 1e-6: the anisotropy's own effect, RK4 adds < 1e-9);
    * cross-method at a strong anisotropy (Ky = 1.5 Kx): the orbit closes under DOP853 at rtol
      1e-12, its multipliers equal those of central differences of the simulated flow over one
      period, and long simulations from near it grow at 1.5 (unstable: the balls leave) and
      decay at 3.0 (stable), as the multipliers say."""
    iso = tilted(3.0, ky=1.0)
    st = abbsim.stability(iso)
    assert st.verdict == "stable" and np.abs(st.equilibrium[:4]).max() > 1e-4  # a residual whirl
    y0, period, rho, _ = synchronous(tilted(3.0, ky=1.0 + 1e-8), steps_per_segment=400)
    assert abs(period - np.pi / 3.0) <= 1e-12 * period
    assert np.abs(y0[:6] - st.equilibrium).max() <= 1e-9 and np.abs(y0[6:]).max() <= 1e-9
    ref = np.exp(np.asarray(st.eigenvalues) * period)
    assert len(rho) == len(ref) == 12
    assert max(np.abs(ref - z).min() for z in rho) <= 1e-7

    with pytest.raises(abbsim.ParameterError, match='start="balanced"'):
        abbsim.stability(tilted(3.0))
    with pytest.raises(abbsim.ParameterError, match="equilibrium"):
        abbsim.periodic_orbits(iso, None, "omega", (2.9, 3.1), start="balanced")

    for w, unstable in ((1.5, True), (3.0, False)):
        s = tilted(w)
        y0, period, rho, stable = synchronous(s)
        assert abs(period - np.pi / w) <= 1e-12 * period and stable is not unstable
        c = abbsim.simulate(s, period, y0, method="dop853", rtol=1e-12, atol=1e-15, t_eval=[0.0, period])
        assert np.abs(np.r_[c.q[-1], c.qdot[-1]] - y0).max() <= 1e-9
        n, h = len(y0), 1e-6
        mono = np.zeros((n, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = h
            a, b = (
                abbsim.simulate(s, period, y0 + sgn * e, method="dop853", rtol=1e-12, atol=1e-15, t_eval=[0.0, period])
                for sgn in (1.0, -1.0)
            )
            mono[:, j] = (np.r_[a.q[-1], a.qdot[-1]] - np.r_[b.q[-1], b.qdot[-1]]) / (2 * h)
        fd = np.linalg.eigvals(mono)
        assert max(np.abs(fd - z).min() for z in rho) <= 1e-5, (fd, rho)
        k = 300 if unstable else 400
        sim = abbsim.simulate(
            s, k * period, y0 + 1e-5, method="dop853", rtol=1e-12, atol=1e-15, t_eval=np.arange(k + 1) * period
        )
        dev = np.array([np.abs(np.r_[sim.q[j], sim.qdot[j]] - y0).max() for j in range(k + 1)])
        if unstable:
            assert np.abs(rho).max() > 1.05 and dev[-1] > 1e3 * dev[0], dev[::20]
        else:
            assert np.abs(rho).max() < 0.99 and dev[-20:].max() < 0.05 * dev[:20].max(), dev[::20]


def test_periodic_orbits_on_anisotropic_supports_refuse_what_does_not_apply():
    """A Hopf point, a torus point, a period that is not a multiple of pi/omega, a period
    doubling that is not one, and a period doubling of the balanced state on isotropic supports
    are refused with typed errors naming what is wrong."""
    s = tilted(3.0)
    y0, period, _, _ = synchronous(s)
    with pytest.raises(abbsim.ParameterError, match="period"):
        abbsim.periodic_orbits(s, None, "omega", (2.9, 3.1), start=(y0, 1.5 * period))
    # the same orbit from its own state and period, followed both ways, holds its period
    ob = abbsim.periodic_orbits(s, None, "omega", (2.99, 3.01), start=(y0, period), max_points=3)
    np.testing.assert_allclose(ob.period, np.pi / ob.parameter, rtol=1e-12)
    assert pickle.loads(pickle.dumps(ob)) == ob
    # (the system's own speed far from the point: the supports' period is the point's)
    p = abbsim.Params.paper().replace(anisotropy=0.2, omega_ratio=3.0)
    ns = [v for v, _, _, kind, _, _ in abbsim.floquet_points(p, omega_ratio=(1.0, 1.1)) if kind == "neimark_sacker"]
    assert ns
    with pytest.raises(abbsim.ParameterError, match="not a period doubling"):
        abbsim.periodic_orbits(p, None, "omega_ratio", (1.0, 1.1), doubling=ns[0])
    with pytest.raises(abbsim.ParameterError, match="isotropic"):
        abbsim.periodic_orbits(abbsim.Params.paper(), None, "omega_ratio", (1.0, 1.2), doubling=1.1)
    hopf = abbsim.continuation(abbsim.Params.paper(), "omega_ratio", (0.9, 1.3)).special_points[0]
    with pytest.raises(abbsim.ParameterError, match="Floquet points"):
        abbsim.periodic_orbits(p, hopf, "omega_ratio", (0.9, 1.3))
    torus = abbsim.CycleSpecialPoint("torus", 3.0, period, np.ones(12, complex), y0, True)
    with pytest.raises(abbsim.ParameterError, match="not periodic"):
        abbsim.periodic_orbits(s, torus, "omega", (2.9, 3.1))
    with pytest.raises(abbsim.ParameterError, match="exactly one"):
        abbsim.periodic_orbits(s, None, "omega", (2.9, 3.1), start="balanced", doubling=3.0)
    with pytest.raises(abbsim.ParameterError, match="`doubling`"):
        abbsim.periodic_orbits(s, None, "omega", (2.9, 3.1), doubling=float("nan"))
    # a speed so low that the supports' period exceeds what the fixed-step shooting follows
    with pytest.raises(abbsim.ParameterError, match="`omega`.*too low"):
        abbsim.periodic_orbits(tilted(1e-6), None, "omega", (0.0, 1e-5), start="balanced")
    # another parameter than the speed: the supports' period stays pi/omega
    ob = abbsim.periodic_orbits(s, None, "balancers[0].drag", (0.002, 0.004), start="balanced", max_points=3)
    np.testing.assert_allclose(ob.period, np.pi / 3.0, rtol=1e-12)


def test_eom_at_a_spin_angle_integrates_to_simulate_and_averages_to_isotropic():
    """``abbsim.eom(..., theta=)``: a scipy script integrating M q'' + N(q, q'; omega t) = 0
    follows ``simulate`` on anisotropic supports (both DOP853, tight tolerances); the supports'
    terms are pi-periodic in theta and their mean over theta is the isotropic model's (the mean
    of R(theta)^T K R(theta) is the mean stiffness); theta = 0 is today's call, bit for bit."""
    from scipy.integrate import solve_ivp

    p = abbsim.Params.paper().replace(anisotropy=0.3, omega_ratio=1.5)
    iso = p.replace(anisotropy=0.0)
    rng = np.random.default_rng(7)
    q = np.r_[rng.normal(0, 1e-3, 4), 0.3, 2.0]
    qd = rng.normal(0, 1e-2, 6)
    m0, n0 = abbsim.eom(p, q, qd)
    m1, n1 = abbsim.eom(p, q, qd, theta=0.0)
    assert np.array_equal(m0, m1) and np.array_equal(n0, n1)
    thetas = np.linspace(0.0, np.pi, 64, endpoint=False)
    forces = np.array([abbsim.eom(p, q, qd, theta=t)[1] for t in thetas])
    np.testing.assert_allclose(abbsim.eom(p, q, qd, theta=0.7 + np.pi)[1], abbsim.eom(p, q, qd, theta=0.7)[1], rtol=1e-12, atol=1e-12)
    scale = np.abs(forces).max()
    np.testing.assert_allclose(forces.mean(axis=0), abbsim.eom(iso, q, qd)[1], rtol=0, atol=1e-12 * scale)
    assert np.abs(forces - forces[0]).max() > 1e-3 * scale  # the supports' terms do turn
    for t in (0.1, 1.0):
        assert np.array_equal(abbsim.eom(p, q, qd, theta=t)[0], m0)  # M does not depend on theta
    with pytest.raises(abbsim.ParameterError, match="theta"):
        abbsim.eom(p, q, qd, theta=float("nan"))

    w = p.omega
    y0 = np.r_[q, qd]

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        m, n = abbsim.eom(p, y[:6], y[6:], theta=w * t)
        return np.r_[y[6:], np.linalg.solve(m, -n)]

    t_end = 0.02
    ref = solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=1e-11, atol=1e-13)
    sim = abbsim.simulate(p, t_end, y0, method="dop853", rtol=1e-11, atol=1e-13, t_eval=[0.0, t_end])
    got = np.r_[sim.q[-1], sim.qdot[-1]]
    np.testing.assert_allclose(got, ref.y[:, -1], rtol=1e-8, atol=1e-10 * np.abs(ref.y[:, -1]).max())
