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
    assert q.to_dict()["mu_static"] == 0.01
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
    ):
        with pytest.raises(abbsim.ParameterError, match="dead band"):
            call()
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
