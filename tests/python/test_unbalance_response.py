"""``abbsim.unbalance_response`` (issue 23, deliverable 5, for today's isotropic supports): the
steady whirl of the rotor without its balls driven by its imbalance.

* analytic: the Jeffcott rotor's closed form ``z = w^2 M eps / (k - M w^2 + i c w)`` over a
  grid of speeds (amplitude and phase, 1e-12);
* cross-method: the steady state of a long simulation of the rotor without balls (the paper's
  rotor, below and above its critical speed); Params and System.from_params agree;
* hostile input, pickling, save/load and the Bode plot.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import abbsim


def test_analytic_jeffcott_closed_form() -> None:
    p = abbsim.Params.paper().replace(rotor="jeffcott", zeta_t=0.03)
    r = np.linspace(0.0, 4.0, 81)
    u = abbsim.unbalance_response(p, r)
    w = r * p.omega0
    k = 12.0 * p.EI / p.L**3
    z = w**2 * p.M * p.eps / (k - p.M * w**2 + 1j * p.c_t * w)
    np.testing.assert_allclose(u.amplitude[0], np.abs(z), rtol=1e-12, atol=0.0)
    ph = np.unwrap(np.angle(z))
    np.testing.assert_allclose(u.phase[0][1:], ph[1:], rtol=0.0, atol=1e-12)
    assert u.nodes == ("disk",) and u.q.shape == (81, 2)


def test_cross_method_steady_state_of_a_simulation_without_balls() -> None:
    base = abbsim.Params.paper().replace(n_balls=0, zeta_t=0.05, zeta_r=0.05)
    for ratio in (0.6, 2.0):
        p = base.replace(omega_ratio=ratio)
        u = abbsim.unbalance_response(p, [ratio])
        sol = abbsim.simulate(p, 3.0, np.zeros(8), method="dop853", rtol=1e-11, atol=1e-14, t_eval=[0.0, 3.0])
        q = sol.q[-1]
        np.testing.assert_allclose(q, u.q[0], rtol=1e-6, atol=1e-12 * np.abs(u.q[0]).max())
        assert sol.r[-1] == pytest.approx(float(u.amplitude[0, 0]), rel=1e-6)
    # a System of the same rotor: the same response (to rounding)
    p = abbsim.Params.paper()
    a = abbsim.unbalance_response(p, [0.5, 1.5, 2.5])
    b = abbsim.unbalance_response(p.to_system(), omega=a.omega)
    np.testing.assert_allclose(b.amplitude, a.amplitude, rtol=1e-10)


def test_balls_and_friction_do_not_change_it() -> None:
    p = abbsim.Params.paper()
    a = abbsim.unbalance_response(p, [0.5, 2.0])
    b = abbsim.unbalance_response(p.replace(n_balls=0), [0.5, 2.0])
    c = abbsim.unbalance_response(p.replace(mu_static=0.01, mu_kinetic=0.008), [0.5, 2.0])
    assert np.array_equal(a.amplitude, b.amplitude) and np.array_equal(a.amplitude, c.amplitude)


def test_hostile_input_pickling_and_plot(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = abbsim.Params.paper()
    for bad in ([], [1.0, 0.5], [-1.0], [float("nan")]):
        with pytest.raises(abbsim.ParameterError, match="omega_ratio"):
            abbsim.unbalance_response(p, bad)
    with pytest.raises(abbsim.ParameterError, match="not both"):
        abbsim.unbalance_response(p, [1.0], omega=[100.0])
    with pytest.raises(abbsim.ParameterError, match="omega"):
        abbsim.unbalance_response(p, omega=[-5.0])
    undamped = p.replace(rotor="jeffcott", zeta_t=0.0)
    with pytest.raises(abbsim.ParameterError, match="singular"):
        abbsim.unbalance_response(undamped, [1.0])
    u = abbsim.unbalance_response(p, [0.5, 1.0, 2.0])
    amp, ph = u.at("disk")
    assert np.array_equal(amp, u.at(0)[0]) and ph.shape == (3,)
    with pytest.raises(abbsim.ParameterError, match="node"):
        u.at("shaft")
    with pytest.raises(abbsim.ParameterError, match="node"):
        u.at(3)
    assert pickle.loads(pickle.dumps(u)) == u
    path = tmp_path / "u.npz"
    u.save(path)
    assert abbsim.UnbalanceResponse.load(path) == u
    import matplotlib

    matplotlib.use("Agg")
    fig = u.plot()
    assert len(fig.axes) == 2
