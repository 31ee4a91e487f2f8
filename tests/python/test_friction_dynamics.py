"""Ball friction in time (issue 24): ``simulate`` with the true stick law, from Python.

* cross-method: the final state of a run lies in the stick set computed directly
  (``held_state``: every ball's required coefficient at most mu_s, the held whirl the simulated
  one); ``stick_set`` of the final speed holds the final configuration;
* the frictionless model bit for bit when mu = 0; friction through ``Params`` and through a
  ``System``'s balancers gives the same run;
* the statement of stability with friction (a clear refusal, not a frictionless answer);
* hostile input, pickling and save/load of a solution with events.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import abbsim

MU_S, MU_K = 0.01, 0.008


def _paper(w: float = 3.0, mu_s: float = MU_S, mu_k: float = MU_K) -> abbsim.Params:
    return abbsim.Params.paper().replace(omega_ratio=w, mu_static=mu_s, mu_kinetic=mu_k)


def test_params_carry_the_friction_pair_in_any_order() -> None:
    p = abbsim.Params.paper()
    assert (p.mu_static, p.mu_kinetic) == (0.0, 0.0)
    q = p.replace(mu_kinetic=0.008, mu_static=0.01)  # kinetic named first: applied as a pair
    assert (q.mu_static, q.mu_kinetic) == (0.01, 0.008)
    lower = q.replace(mu_static=0.004, mu_kinetic=0.002)  # lowering both at once
    assert (lower.mu_static, lower.mu_kinetic) == (0.004, 0.002)
    assert q.to_dict()["mu_static"] == 0.01 and "mu_static" not in p.to_dict()  # none: the old dict
    assert pickle.loads(pickle.dumps(q)) == q and q != p
    with pytest.raises(abbsim.ParameterError, match=r"mu_kinetic.*0\.02.*mu_static"):
        p.replace(mu_static=0.01, mu_kinetic=0.02)
    with pytest.raises(abbsim.ParameterError, match="mu_kinetic"):
        p.replace(mu_kinetic=0.01)  # above mu_static = 0
    for bad in (-1e-3, 1.5, float("nan"), float("inf")):
        with pytest.raises(abbsim.ParameterError, match="mu_static"):
            p.replace(mu_static=bad)


def test_final_state_lies_in_the_stick_set() -> None:
    p = _paper()
    sol = abbsim.simulate(p, 3.0, method="dop853", t_eval=np.linspace(0.0, 3.0, 301))
    assert sol.success
    assert sol.modes_at(3.0) == ("stuck", "stuck")
    assert sol.event_kind[:2] == ("start", "start") and "stick" in sol.event_kind
    assert len(sol.event_t) == len(sol.event_ball) == len(sol.event_kind) == len(sol.event_mode)
    assert np.all(np.diff(sol.event_t) >= 0.0)
    phi = sol.phi[:, -1]
    np.testing.assert_array_equal(sol.qdot[-1, 4:], 0.0)
    h = abbsim.held_state(p, phi)
    assert h.sticks(MU_S), h.ratio
    assert sol.r[-1] == pytest.approx(float(h.whirl[0]), rel=1e-3)
    # the direct stick set of that speed holds the final configuration too
    s = abbsim.stick_set(p, MU_S, n=181)
    i = int(np.argmin(np.abs(np.angle(np.exp(1j * (s.angles_b - phi[1]))))))
    j = int(np.argmin(np.abs(np.angle(np.exp(1j * (s.angles_a - phi[0]))))))
    assert s.ratio[i, j] <= MU_S * 1.2  # the nearest cell, within one cell's change of the ratio


def test_stuck_balls_do_not_move_between_events() -> None:
    sol = abbsim.simulate(_paper(), 1.0, method="generalized-alpha", t_eval=np.linspace(0.0, 1.0, 201))
    last_event = float(sol.event_t[-1])
    late = sol.t > last_event
    assert late.sum() > 10
    phi = sol.phi[:, late]
    assert np.all(phi == phi[:, :1]), "balls held by friction creep"


def test_mu_zero_is_the_frictionless_run_bit_for_bit() -> None:
    p = abbsim.Params.paper().replace(omega_ratio=3.0)
    t = [0.0, 0.02, 0.05]
    a = abbsim.simulate(p, 0.05, t_eval=t)
    b = abbsim.simulate(p.replace(mu_static=0.0, mu_kinetic=0.0), 0.05, t_eval=t)
    assert a == b and len(a.event_t) == 0 and a.modes_at(0.05) == ("free", "free")
    c = abbsim.simulate(p.replace(mu_static=MU_S, mu_kinetic=MU_K), 0.05, t_eval=t)
    assert not np.array_equal(a.q, c.q)


def test_params_and_system_balancers_give_the_same_run() -> None:
    p = _paper()
    sys_ = p.to_system()
    assert sys_.balancers[0].mu_static == MU_S and sys_.balancers[0].mu_kinetic == MU_K
    t = np.linspace(0.0, 0.3, 31)
    a = abbsim.simulate(p, 0.3, method="dop853", t_eval=t)
    b = abbsim.simulate(sys_, 0.3, method="dop853", t_eval=t)
    assert a.event_kind == b.event_kind and np.array_equal(a.event_ball, b.event_ball)
    np.testing.assert_allclose(a.event_t, b.event_t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.q, b.q, rtol=1e-6, atol=1e-9)


def test_balancer_friction_fields_are_checked_and_pickle() -> None:
    b = abbsim.Balancer(0, 2, 0.01, 0.1, 1e-4, mu_static=0.02, mu_kinetic=0.01)
    assert (b.mu_static, b.mu_kinetic) == (0.02, 0.01)
    assert pickle.loads(pickle.dumps(b)) == b
    assert "mu_static=0.02" in repr(b)
    assert b != abbsim.Balancer(0, 2, 0.01, 0.1, 1e-4)
    with pytest.raises(abbsim.ParameterError, match="Balancer.mu_kinetic"):
        abbsim.Balancer(0, 2, 0.01, 0.1, 1e-4, mu_static=0.01, mu_kinetic=0.02)
    with pytest.raises(abbsim.ParameterError, match="Balancer.mu_static"):
        abbsim.Balancer(0, 2, 0.01, 0.1, 1e-4, mu_static=-0.1)
    with pytest.raises(abbsim.ParameterError, match="Balancer.mu_static"):
        abbsim.Balancer(0, 2, 0.01, 0.1, 1e-4, mu_static=2.0)


def test_friction_law_options_are_checked() -> None:
    p = _paper()
    with pytest.raises(abbsim.ParameterError, match="friction_velocity"):
        abbsim.simulate(p, 0.01, friction_law="smooth")
    with pytest.raises(abbsim.ParameterError, match="friction_velocity"):
        abbsim.simulate(p, 0.01, friction_velocity=0.1)
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(abbsim.ParameterError, match="friction_velocity"):
            abbsim.simulate(p, 0.01, friction_law="smooth", friction_velocity=bad)
    with pytest.raises(abbsim.ParameterError, match="friction_law"):
        abbsim.simulate(p, 0.01, friction_law="coulomb")
    s = abbsim.simulate(p, 0.05, friction_law="smooth", friction_velocity=0.05, t_eval=[0.0, 0.05])
    assert s.success and set(s.event_kind) == {"start"}


def test_smooth_law_creeps_where_stick_holds() -> None:
    p = _paper()
    t = [0.0, 3.0, 4.0]
    stick = abbsim.simulate(p, 4.0, method="dop853", t_eval=t)
    smooth = abbsim.simulate(p, 4.0, method="dop853", t_eval=t, friction_law="smooth", friction_velocity=0.05)
    assert np.array_equal(stick.phi[:, 1], stick.phi[:, 2])
    assert np.abs(smooth.phi[:, 2] - smooth.phi[:, 1]).sum() > 1e-3
    assert smooth.r[2] < smooth.r[1]


def test_stability_with_friction_is_a_clear_statement() -> None:
    p = _paper()
    for call in (
        lambda: abbsim.stability(p),
        lambda: abbsim.stability_map(p, x=("omega_ratio", [2.0, 3.0]), y=("mass_ratio", [0.01, 0.02])),
        lambda: abbsim.continuation(p, "omega_ratio", (2.0, 3.0)),
        lambda: abbsim.onset_speeds(p, (1.0, 4.0)),
        lambda: abbsim.campbell(p, [1.0, 2.0], balancer=True),
        lambda: abbsim.continuation(p.replace(mu_static=0.0, mu_kinetic=0.0), "mu_static", (0.0, 0.01)),
    ):
        with pytest.raises(abbsim.ParameterError, match="dead band"):
            call()
    # the rotor's own modes (no balls) do not depend on the balls' friction
    ca, cb = abbsim.campbell(p, [1.0, 2.0]), abbsim.campbell(p.replace(mu_static=0.0, mu_kinetic=0.0), [1.0, 2.0])
    assert np.array_equal(ca.eigenvalue, cb.eigenvalue)
    # frictionless: answered as before
    assert abbsim.stability(p.replace(mu_static=0.0, mu_kinetic=0.0)).verdict == "stable"


def test_solution_with_events_pickles_and_saves(tmp_path) -> None:  # type: ignore[no-untyped-def]
    sol = abbsim.simulate(_paper(), 0.2, method="dop853", t_eval=np.linspace(0.0, 0.2, 5))
    assert len(sol.event_t) > 4
    back = pickle.loads(pickle.dumps(sol))
    assert back == sol and back.event_kind == sol.event_kind
    path = tmp_path / "run.npz"
    sol.save(path)
    assert abbsim.Solution.load(path) == sol


def test_events_agree_with_an_independent_scipy_stick_slip_integration() -> None:
    """benches/python/friction_reference.py: the Jeffcott rotor's equations transcribed from the
    physics in numpy, integrated by solve_ivp DOP853 with terminal events and restarts."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benches" / "python"))
    from friction_reference import Jeffcott

    p = abbsim.Params.paper().replace(rotor="jeffcott", omega_ratio=2.0, zeta_t=0.05, mu_static=MU_S, mu_kinetic=MU_K)
    y0 = np.array([1e-3, 0.0, 0.7, 2.9, 0.0, 0.0, 0.0, 0.0])
    t_end = 0.4
    y_ref, ev = Jeffcott.of(p).run(y0, t_end)
    sol = abbsim.simulate(p, t_end, y0, method="dop853", rtol=1e-10, atol=1e-12, t_eval=[0.0, t_end])
    kinds = {0: "stuck", 1: "forward", -1: "backward"}
    assert len(ev) == len(sol.event_t) > 4
    for (t, ball, kind, mode), ta, ba, ka, ma in zip(ev, sol.event_t, sol.event_ball, sol.event_kind, sol.event_mode):
        assert (ball, kind, kinds[mode]) == (ba, ka, ma)
        assert abs(t - ta) <= 1e-9, (t, ta)
    np.testing.assert_allclose(sol.q[-1, :2], y_ref[:2], rtol=0, atol=1e-11)
    np.testing.assert_allclose(sol.q[-1, 2:], y_ref[2:4], rtol=0, atol=1e-8)


def _rodrigues(w: float = 5.0) -> abbsim.Params:
    return abbsim.Params.rodrigues_2011(
        mass_ratio=0.01, eccentricity_ratio=0.005, couple=0.005, imbalance_phase=1.0, drag_ratio=0.01, omega_ratio=w
    )


def test_literature_dead_band_is_centred_on_the_balanced_state_and_proportional_to_friction() -> None:
    """Rodrigues et al. (JSV 2011, sections 6.2-6.3), on their rigid two-plane rotor at 5 omega0
    (its balanced state is stable there): the balanced state spreads into intervals centred on it,
    with errors proportional to the friction."""
    p = _rodrigues()
    phi_eq = abbsim.balanced_equilibrium(p)  # the four ball angles, race 0 first
    for race in (0, 1):
        centre = phi_eq[2 * race : 2 * race + 2]
        worst = []
        for mu in (1e-4, 2e-4):
            d = abbsim.dead_band(p, mu, race=race)
            corners = np.asarray(d.phi)
            spread = np.ptp(corners, axis=0)
            # centred: the corners' mean is the balanced state to a small fraction of the band
            assert np.all(np.abs(corners.mean(axis=0) - centre) <= 0.01 * spread), (race, mu)
            worst.append(d.worst_whirl)
        # proportional: twice the friction, twice the worst residual whirl (to first order)
        assert worst[1] / worst[0] == pytest.approx(2.0, rel=0.03), worst


def test_literature_repeated_runs_stop_elsewhere_and_run_down_beats_run_up() -> None:
    """Rodrigues et al. (JSV 2011, section 6.3) on the rigid two-plane rotor with friction: the
    balls do not return to the same place on repeated runs, and the residual vibration is lower
    after a run-down to the operating speed than after a run-up to it. 12 random starts, mu_s =
    1e-3, 4 -> 5 omega0 against 6 -> 5 omega0 in 100 s, then 500 s at 5 omega0."""
    mu = 1e-3
    p = _rodrigues().replace(mu_static=mu, mu_kinetic=0.8 * mu)
    w0 = p.omega0
    rng = np.random.default_rng(2)
    y0 = np.zeros((12, 16))
    y0[:, 4:8] = rng.uniform(0.0, 2 * np.pi, (12, 4))
    r = {}
    for name, w_start in (("up", 4.0), ("down", 6.0)):
        spin = abbsim.Spin.table([0.0, 100.0, 600.0], [w_start * w0, 5 * w0, 5 * w0])
        e = abbsim.ensemble(p, y0, t_end=600.0, spin=spin)
        settled = np.all(e.final_qdot[:, 4:] == 0.0, axis=1)  # every ball held by friction
        r[name] = np.hypot(e.final_q[:, 0], e.final_q[:, 1])
        if name == "down":
            assert settled.all()
            # every final state is in the stick set, and no two runs stopped at the same place
            for q in e.final_q:
                assert abbsim.held_state(p, q[4:]).sticks(mu)
            phi = np.angle(np.exp(1j * e.final_q[:, 4:]))
            gaps = [np.abs(np.angle(np.exp(1j * (phi[i] - phi[j])))).max() for i in range(12) for j in range(i)]
            assert min(gaps) > 1e-3, min(gaps)
    assert np.median(r["down"]) < 0.5 * np.median(r["up"]), (np.median(r["down"]), np.median(r["up"]))


def test_hostile_friction_runs() -> None:
    # no spin: nothing loads the balls (N = m R phi_dot^2 only), the run still works
    s0 = abbsim.simulate(_paper(0.0), 0.05, method="dop853", t_eval=[0.0, 0.05])
    assert s0.success
    # the largest coefficient: the balls never move, exactly
    s1 = abbsim.simulate(_paper(3.0, 1.0, 1.0), 0.2, method="dop853", t_eval=[0.0, 0.1, 0.2])
    assert s1.success and s1.modes_at(0.2) == ("stuck", "stuck") and set(s1.event_kind) == {"start"}
    assert np.all(s1.phi == s1.phi[:, :1]) and np.all(s1.qdot[:, 4:] == 0.0)
    # a run cut short by max_steps says so, with the events so far
    s2 = abbsim.simulate(_paper(), 1.0, method="dop853", max_steps=200)
    assert not s2.success and "max_steps" in s2.message and len(s2.event_t) >= 2
    # tiny tolerances: still located, still stuck at the end
    s3 = abbsim.simulate(_paper(), 0.05, method="dop853", rtol=1e-13, atol=1e-16, t_eval=[0.0, 0.05])
    assert s3.success and len(s3.event_t) > 2


def test_friction_ensemble_does_not_depend_on_threads() -> None:
    p = _paper()
    rng = np.random.default_rng(5)
    y0 = np.array([abbsim.state_from_paper(p, phi=rng.uniform(0, 2 * np.pi, 2)) for _ in range(4)])
    spin = abbsim.Spin.ramp(2.0 * p.omega0, 3.0 * p.omega0, 0.2)
    a = abbsim.ensemble(p, y0, t_end=0.5, spin=spin, n_threads=1)
    b = abbsim.ensemble(p, y0, t_end=0.5, spin=spin, n_threads=2)
    assert np.array_equal(a.final_q, b.final_q) and np.array_equal(a.outcome, b.outcome)
    # each member is simulate bit for bit
    s = abbsim.simulate(p, 0.5, y0[2], method="dop853", spin=spin, t_eval=[0.0, 0.5])
    assert np.array_equal(a.final_q[2], s.q[-1])
    with pytest.raises(abbsim.ParameterError, match="friction_law"):
        abbsim.ensemble(p, y0, t_end=0.5, friction_law="viscous")
    with pytest.raises(abbsim.ParameterError, match="spin"):
        abbsim.ensemble(p, y0, t_end=0.5, spin="ramp")


def test_monte_carlo_and_basins_with_friction() -> None:
    p = _paper()
    spin = abbsim.Spin.ramp(2.0 * p.omega0, 3.0 * p.omega0, 0.1)
    mc = abbsim.monte_carlo(
        p, {"mu_static": lambda rng, n: rng.uniform(0.01, 0.02, n)}, 4, seed=3, t_end=0.3, spin=spin
    )
    assert mc.ensemble.codes.size == 4
    b = abbsim.basin_map(p, x=("phi_1", [0.0, 2.0]), y=("phi_2", [1.0, 3.0]), t_end=0.3, spin=spin)
    # every cell is simulate bit for bit, with the friction and the spin
    s = abbsim.simulate(p, 0.3, abbsim.state_from_paper(p, phi=[0.0, 1.0]), method="dop853", spin=spin, t_eval=[0.0, 0.3])
    assert np.array_equal(b.ensemble.final_q[0], s.q[-1])


def test_friction_on_one_balancer_of_a_system() -> None:
    """Only the balls of a balancer with friction get events; the others roll freely. A pair
    lowered together through System.replace is checked as a whole."""
    p = _rodrigues()
    s = p.to_system().replace(**{"balancers[1].mu_static": 1e-3, "balancers[1].mu_kinetic": 8e-4})
    rng = np.random.default_rng(0)
    y0 = np.zeros(16)
    y0[4:8] = rng.uniform(0, 2 * np.pi, 4)
    sol = abbsim.simulate(s, 300.0, y0, method="dop853", t_eval=[0.0, 300.0])
    assert sol.success and set(sol.event_ball.tolist()) == {2, 3}
    assert sol.modes_at(300.0) == ("free", "free", "stuck", "stuck")
    assert "stick/slip events" in repr(sol)
    lower = s.replace(**{"balancers[1].mu_static": 5e-4, "balancers[1].mu_kinetic": 4e-4})
    assert (lower.balancers[1].mu_static, lower.balancers[1].mu_kinetic) == (5e-4, 4e-4)
    with pytest.raises(abbsim.ParameterError, match=r"balancers\[1\]\.mu_kinetic"):
        s.replace(**{"balancers[1].mu_kinetic": 2e-3})
    with pytest.raises(abbsim.ParameterError, match=r"balancers\[0\]\.mu_static"):
        s.replace(**{"balancers[0].mu_static": -1.0})
