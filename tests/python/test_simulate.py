"""abbsim.simulate and abbsim.state_from_paper from Python: the contract, shapes, layouts,
hostile inputs, failures, Ctrl-C and plotting.

The extension is a debug build in the test command, so runs here are kept short (a few
hundredths of a second of simulated time, mostly with DOP853)."""

from __future__ import annotations

import _thread
import dataclasses
import math
import threading
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import abbsim


@pytest.fixture
def fast() -> abbsim.Params:
    return abbsim.Params.paper().replace(omega_ratio=3.0)


def test_contract_fields_and_shapes(fast: abbsim.Params) -> None:
    ts = np.linspace(0.0, 0.02, 11)
    sol = abbsim.simulate(fast, 0.02, t_eval=ts, method="dop853", rtol=1e-9, atol=1e-12)
    assert sol.success and sol.message
    np.testing.assert_array_equal(sol.t, ts)
    for name in ("t", "r", "psi", "alpha", "beta", "x", "y"):
        arr = getattr(sol, name)
        assert arr.shape == (11,) and arr.dtype == np.float64, name
        assert not arr.flags.writeable, name
    assert sol.phi.shape == (2, 11)
    assert sol.q.shape == (11, 6) and sol.qdot.shape == (11, 6)
    np.testing.assert_allclose(sol.r, np.hypot(sol.x, sol.y), rtol=0, atol=1e-18)
    np.testing.assert_allclose(sol.x, sol.r * np.cos(sol.psi), rtol=0, atol=1e-15)
    np.testing.assert_allclose(sol.y, -sol.r * np.sin(sol.psi), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(sol.phi, sol.q[:, 4:].T)
    np.testing.assert_array_equal(sol.alpha, sol.q[:, 2])
    assert sol.nfev > 0 and sol.nlu == sol.nfev and sol.njev == 0
    assert sol.steps > 0 and sol.rejected >= 0 and sol.newton_iterations == 0
    assert sol.method == "dop853" and sol.n_balls == 2
    with pytest.raises(dataclasses.FrozenInstanceError):
        sol.success = False  # type: ignore[misc]
    text = repr(sol)
    assert text.startswith("Solution(method='dop853', success=True") and "r/R" in text


def test_default_initial_state_is_the_papers(fast: abbsim.Params) -> None:
    sol = abbsim.simulate(fast, 1e-3)
    assert sol.method == "generalized-alpha"
    assert sol.t[0] == 0.0 and sol.t[-1] == pytest.approx(1e-3, abs=0)
    assert sol.r[0] == pytest.approx(1e-3, rel=1e-15) and sol.psi[0] == 0.0
    np.testing.assert_allclose(np.degrees([sol.alpha[0], sol.beta[0]]), [18.0, 18.0], rtol=1e-14)
    np.testing.assert_allclose(np.degrees(sol.phi[:, 0]), [45.0, 90.0], rtol=1e-14)
    np.testing.assert_array_equal(sol.qdot[0], np.zeros(6))
    assert sol.njev > 0 and sol.newton_iterations > 0


def test_state_from_paper_round_trip(fast: abbsim.Params) -> None:
    y0 = abbsim.state_from_paper(fast, r=2e-3, psi=0.7, alpha=0.1, beta=-0.2, phi=[0.8, 1.6], psi_dot=3.0)
    assert y0.shape == (12,)
    sol = abbsim.simulate(fast, 1e-3, y0, method="dop853", t_eval=[0.0, 1e-3])
    assert sol.r[0] == pytest.approx(2e-3, rel=1e-14)
    assert sol.psi[0] == pytest.approx(0.7, rel=1e-14)
    np.testing.assert_allclose(sol.q[0, 2:], [0.1, -0.2, 0.8, 1.6], rtol=1e-15)
    # psi_dot = 3 rad/s at r = 2 mm is a transverse speed r psi_dot
    assert math.hypot(*sol.qdot[0, :2]) == pytest.approx(2e-3 * 3.0, rel=1e-14)
    np.testing.assert_allclose(abbsim.state_from_paper(fast)[:6], [1e-3, 0, math.radians(18), math.radians(18), math.radians(45), math.radians(90)], rtol=1e-15)


def test_any_layout_and_dtype_of_inputs(fast: abbsim.Params) -> None:
    y0 = abbsim.state_from_paper(fast)
    strided = np.zeros(24)
    strided[::2] = y0
    ts = np.linspace(0, 5e-3, 6)
    ts_strided = np.repeat(ts, 2)[::2]
    a = abbsim.simulate(fast, 5e-3, strided[::2], t_eval=ts_strided, method="dop853")
    b = abbsim.simulate(fast, 5e-3, list(y0), t_eval=list(ts), method="dop853")
    c = abbsim.simulate(fast, np.float64(5e-3), tuple(y0), t_eval=ts[::-1][::-1], method="DOP853")
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(b.q, c.q)


def test_other_ball_counts(fast: abbsim.Params) -> None:
    for n in (1, 3):
        p = fast.replace(n_balls=n)
        sol = abbsim.simulate(p, 2e-3, method="dop853")
        assert sol.phi.shape[0] == n and sol.q.shape[1] == n + 4
        np.testing.assert_allclose(np.degrees(sol.phi[:, 0]), 45.0 * np.arange(1, n + 1), rtol=1e-14)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"t_end": 0.0}, "t_end"),
        ({"t_end": -1.0}, "t_end"),
        ({"t_end": float("nan")}, "t_end"),
        ({"t_end": float("inf")}, "t_end"),
        ({"t_end": "1"}, "t_end"),
        ({"t_end": True}, "t_end"),
        ({"method": "rk45"}, "method"),
        ({"method": 3}, "method"),
        ({"rtol": 0.0}, "rtol"),
        ({"rtol": 1.5}, "rtol"),
        ({"atol": -1.0}, "atol"),
        ({"atol": 0.0}, "atol"),
        ({"dt": 0.0}, "dt"),
        ({"dt": -1e-3}, "dt"),
        ({"dt": 1.0}, "dt"),
        ({"dt": 1e-15}, "dt"),
        ({"rho_inf": -0.1}, "rho_inf"),
        ({"rho_inf": 1.01}, "rho_inf"),
        ({"rho_inf": float("nan")}, "rho_inf"),
        ({"y0": np.zeros(11)}, "y0"),
        ({"y0": np.zeros((2, 6))}, "y0"),
        ({"y0": [0.0] * 11 + [float("nan")]}, r"y0\[11\]"),
        ({"y0": np.zeros(12, dtype=complex)}, "y0"),
        ({"y0": ["a"] * 12}, "y0"),
        ({"t_eval": []}, "t_eval"),
        ({"t_eval": [0.005, 0.001]}, "t_eval"),
        ({"t_eval": [0.0, 0.02]}, "t_eval"),
        ({"t_eval": [-0.001]}, "t_eval"),
        ({"t_eval": [0.001, 0.001]}, "t_eval"),
        ({"t_eval": np.zeros((2, 2))}, "t_eval"),
        ({"max_steps": 0}, "max_steps"),
        ({"max_steps": 1.5}, "max_steps"),
        ({"first_step": -1.0}, "first_step"),
        ({"max_step": 0.0}, "max_step"),
    ],
)
def test_hostile_options_are_parameter_errors(fast: abbsim.Params, kwargs: dict, match: str) -> None:
    args = {"t_end": 0.01, **kwargs}
    t_end = args.pop("t_end")
    with pytest.raises(abbsim.ParameterError, match=match):
        abbsim.simulate(fast, t_end, **args)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"phi": [1.0]}, "phi"),
        ({"phi": [1.0, 2.0, 3.0]}, "phi"),
        ({"phi_dot": [0.0]}, "phi_dot"),
        ({"r": -1e-3}, "r"),
        ({"r": "x"}, "r"),
        ({"alpha": float("nan")}, "finite"),
        ({"beta": float("inf")}, "finite"),
    ],
)
def test_hostile_paper_states(fast: abbsim.Params, kwargs: dict, match: str) -> None:
    with pytest.raises(abbsim.ParameterError, match=match):
        abbsim.state_from_paper(fast, **kwargs)


def test_not_params_is_a_parameter_error() -> None:
    with pytest.raises(abbsim.ParameterError, match="Params"):
        abbsim.simulate("paper", 1.0)  # type: ignore[arg-type]
    with pytest.raises(abbsim.ParameterError, match="Params"):
        abbsim.state_from_paper(None)  # type: ignore[arg-type]


def test_numerical_failure_is_a_convergence_error(fast: abbsim.Params) -> None:
    y0 = abbsim.state_from_paper(fast)
    y0[10] = 1e200  # phi_1 dot: the centrifugal force (omega + phidot)^2 overflows
    for method in ("generalized-alpha", "dop853"):
        with pytest.raises(abbsim.ConvergenceError) as info:
            abbsim.simulate(fast, 0.01, y0, method=method)
        err = info.value
        assert isinstance(err, abbsim.AbbError)
        assert err.t == 0.0 and err.iterations == 0  # type: ignore[attr-defined]
        assert "non-finite" in str(err)


def test_max_steps_gives_success_false(fast: abbsim.Params) -> None:
    sol = abbsim.simulate(fast, 1.0, method="dop853", max_steps=5)
    assert not sol.success and "max_steps" in sol.message
    assert 2 <= len(sol.t) <= 6 and sol.t[-1] < 1.0
    assert np.isfinite(sol.q).all()


def test_fixed_steps(fast: abbsim.Params) -> None:
    sol = abbsim.simulate(fast, 1e-3, dt=1e-5)
    assert len(sol.t) == 101 and sol.steps == 100
    np.testing.assert_allclose(np.diff(sol.t), 1e-5, rtol=1e-9)


def test_ctrl_c_interrupts_a_long_run(fast: abbsim.Params) -> None:
    """A KeyboardInterrupt from another thread stops a run that would take minutes.

    The only sleep is the delay that lets the run start; nothing is timed. The helper thread
    can only run while the main thread is inside simulate because the GIL is released."""
    started = threading.Event()

    def interrupt() -> None:
        started.set()
        time.sleep(0.3)
        _thread.interrupt_main()

    th = threading.Thread(target=interrupt)
    with pytest.raises(KeyboardInterrupt):
        th.start()
        abbsim.simulate(fast, 1000.0, method="generalized-alpha", t_eval=[1000.0])
    th.join()
    assert started.is_set()


def test_gil_is_released_during_a_run(fast: abbsim.Params) -> None:
    """The main thread makes progress while simulate runs in a worker thread.

    The worker reads the main thread's counter just before and just after the call. Were the
    GIL held for the whole call, the main thread could not run in between and the difference
    would be zero; released, it counts for the whole run (about 0.1 s here). No sleeps, no
    timing: only the ordering of the two reads around the call matters.
    """
    counter = [0]
    around: list[int] = []
    stop = threading.Event()

    def worker() -> None:
        around.append(counter[0])
        abbsim.simulate(fast, 0.3, method="generalized-alpha", t_eval=[0.3])
        around.append(counter[0])
        stop.set()

    th = threading.Thread(target=worker)
    th.start()
    while not stop.is_set():
        counter[0] += 1
    th.join()
    assert len(around) == 2
    assert around[1] - around[0] > 1000


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    omega_ratio=st.floats(0.05, 6.0),
    mass_ratio=st.floats(1e-3, 0.1),
    method=st.sampled_from(["generalized-alpha", "dop853"]),
    rtol=st.floats(1e-9, 1e-3),
    n=st.integers(1, 4),
)
def test_property_result_or_typed_error(omega_ratio: float, mass_ratio: float, method: str, rtol: float, n: int) -> None:
    p = abbsim.Params.from_ratios(omega_ratio=omega_ratio, mass_ratio=mass_ratio, n_balls=n)
    try:
        sol = abbsim.simulate(p, 2e-3, method=method, rtol=rtol, max_steps=20000)
    except abbsim.AbbError:
        return
    if sol.success:
        assert np.isfinite(sol.q).all() and np.isfinite(sol.qdot).all()
        assert sol.t[-1] == 2e-3


def test_plot_draws_four_labelled_panels(fast: abbsim.Params) -> None:
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    sol = abbsim.simulate(fast, 0.01, method="dop853", t_eval=np.linspace(0, 0.01, 21))
    fig = sol.plot()
    axes = fig.axes
    assert len(axes) == 4
    labels = [ax.get_ylabel() for ax in axes]
    assert labels == ["r/R (-)", "alpha (deg)", "beta (deg)", "phi (deg)"]
    assert axes[3].get_xlabel() == "t (s)"
    np.testing.assert_allclose(axes[0].lines[0].get_ydata(), sol.r / fast.R)
    np.testing.assert_allclose(axes[3].lines[1].get_ydata(), np.degrees(sol.phi[1]))
    fig2 = sol.plot(wrap=True)
    wrapped = fig2.axes[3].lines[1].get_ydata()
    ok = np.isfinite(wrapped)
    assert ((wrapped[ok] > -180.0) & (wrapped[ok] <= 180.0)).all()
    for fn in (np.cos, np.sin):
        np.testing.assert_allclose(fn(np.radians(wrapped[ok])), fn(sol.phi[1][ok]), atol=1e-12)
    import matplotlib.pyplot as plt

    plt.close(fig)
    plt.close(fig2)
