"""Time-varying spin from Python (issue 12, items 5-6): ``abbsim.Spin`` and ``simulate(spin=)``.

* analytic: the energy balance of the truncated Stodola-Green equations over a run-up, with the
  energies, the dissipation and the truncation defect derived by sympy
  (``test_sympy_spin.py``): work of ``sol.torque`` = ΔE + dissipated energy − defect energy,
  to the integration tolerance; ``sol.torque`` equals the sympy torque pointwise; a ramp with
  zero acceleration is the constant-spin run bit for bit;
* the Python surface: constructors, repr, pickling, equality, hostile input (typed errors
  naming the argument), the plot's ω panel.
"""

from __future__ import annotations

import importlib.util
import math
import pickle
import re
import sys
from pathlib import Path
from types import ModuleType
from typing import Any, Callable, cast

import numpy as np
import pytest
import sympy as sp

import abbsim


def _load(name: str, file: str) -> ModuleType:
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, Path(__file__).with_name(file))
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def _simpson(h: float, f: np.ndarray) -> float:
    assert f.size % 2 == 1
    return float(h / 3.0 * (f[0] + f[-1] + 4.0 * f[1:-1:2].sum() + 2.0 * f[2:-1:2].sum()))


PARAM_NAMES = ("M", "m", "R", "L", "EI", "J", "Jz", "eps", "D", "c_t", "c_r", "omega")


class _SympyStodolaGreen:
    """The sympy results of ``test_sympy_spin`` as numpy functions of one ball's arguments
    ``(*params[:11], omega_dot, theta, x, y, α, β, φ, rates..., accelerations...)``."""

    def __init__(self) -> None:
        S = _load("_sympy_spin_for_test_spin", "test_sympy_spin.py")
        sg = S.stodola_green()
        args = [*S._P, S.WD, S.TH, *sg.q, *sg.qd, *sg.qdd]

        def fn(e: sp.Expr) -> Callable[..., Any]:
            return cast(Callable[..., Any], sp.lambdify(args, e, modules="numpy", cse=True))

        terms = S.euler_terms()
        self.energy_rotor = fn(sg.energy_rotor)
        self.energy_ball = fn(sg.energy_ball)
        self.power_rotor = fn(sg.power_rotor)
        self.power_ball = fn(sg.power_ball)
        self.defect = fn(sg.defect)
        self.torque_rotor = fn(sg.torque_rotor)
        self.torque_ball = fn(sg.torque_ball)
        self.g_rotor = [fn(e) for e in terms["rotor"]]
        self.g_ball = [fn(e) for e in terms["ball"]]


def _bcast(v: Any, n: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(v, dtype=float), (n,))


def _energy_terms(p: abbsim.Params, sol: abbsim.Solution, spin: abbsim.Spin) -> dict[str, np.ndarray]:
    """E, P, the defect power Σ φ̇ c₂_φ and the sympy torque at every output of ``sol``, with q̈
    from ``abbsim.eom`` at ω(t) plus the sympy Euler terms ω̇ g(q)."""
    sy = _SympyStodolaGreen()
    k, n = sol.t.size, p.n_balls
    w = sol.omega
    wd = np.array([spin.omega_dot(t) for t in sol.t])
    wd[-1] = wd[-2]  # left limit at the end of the ramp
    pv = [np.full(k, getattr(p, name)) for name in PARAM_NAMES[:11]]
    q, qd = sol.q, sol.qdot
    rot = [q[:, i] for i in range(4)]
    rotd = [qd[:, i] for i in range(4)]

    def ball_args(i: int, qdd: np.ndarray) -> list[np.ndarray]:
        return [*pv, w, wd, w * sol.t, *rot, q[:, 4 + i], *rotd, qd[:, 4 + i], *[qdd[:, j] for j in range(4)], qdd[:, 4 + i]]

    # accelerations: M q̈ = −(N(ω) + ω̇ g)
    zero = np.zeros((k, p.ndof))
    g = np.zeros((k, p.ndof))
    for r in range(4):
        g[:, r] = _bcast(sy.g_rotor[r](*ball_args(0, zero)), k)
    for i in range(n):
        a = ball_args(i, zero)
        for r in range(4):
            g[:, r] += _bcast(sy.g_ball[r](*a), k)
        g[:, 4 + i] = _bcast(sy.g_ball[4](*a), k)
    qdd = np.zeros((k, p.ndof))
    for j in range(k):
        mass, force = abbsim.eom(p.replace(omega=float(w[j])), q[j], qd[j])
        qdd[j] = np.linalg.solve(mass, -(force + wd[j] * g[j]))
    a0 = ball_args(0, qdd)
    energy = _bcast(sy.energy_rotor(*a0), k).copy()
    power = _bcast(sy.power_rotor(*a0), k).copy()
    torque = _bcast(sy.torque_rotor(*a0), k).copy()
    defect = np.zeros(k)
    for i in range(n):
        a = ball_args(i, qdd)
        energy += _bcast(sy.energy_ball(*a), k)
        power += _bcast(sy.power_ball(*a), k)
        torque += _bcast(sy.torque_ball(*a), k)
        defect += qd[:, 4 + i] * _bcast(sy.defect(*a), k)
    return {"energy": energy, "power": power, "defect": defect, "torque": torque}


def test_analytic_stodola_green_energy_balance_over_a_run_up_with_the_truncation_defect() -> None:
    """∫ τ ω dt = ΔE + ∫ P dt − ∫ Σ φ̇ c₂_φ dt along the truncated equations (exact identity,
    test_sympy_spin), through both natural frequencies, with J_z ≠ 2J (form (B) of the Euler
    terms). Measured (DOP853, rtol 1e-12, 16000 Simpson intervals): work 1331.47 J, ΔE 1310.20 J,
    dissipated 21.472 J, defect 0.2114 J, residual −1.4e-10 J (quadrature-limited: −3.5e-8 J with
    4000 intervals, as h⁴); the torque equals the sympy torque to 2.5e-15. The three-term balance
    alone misses by the defect: 1.6e-4 of the work, 1 % of the dissipated energy. (Form (A),
    before issue 21: work 1329.81 J, ΔE 1308.53 J, dissipated 21.496 J, defect 0.2188 J.)"""
    p = abbsim.Params.paper().replace(polar_inertia_ratio=0.35)
    w0, t_end, n = p.omega0, 0.2, 16000
    spin = abbsim.Spin.ramp(0.2 * w0, 2.5 * w0, t_end)
    y0 = abbsim.state_from_paper(p, r=1e-3, alpha=0.05, beta=0.05)
    ts = np.linspace(0.0, t_end, n + 1)
    sol = abbsim.simulate(p, t_end, y0, spin=spin, method="dop853", rtol=1e-12, atol=1e-15, t_eval=ts)
    assert sol.success
    e = _energy_terms(p, sol, spin)
    h = t_end / n
    # the Rust torque (dual numbers) equals the sympy torque
    scale = np.abs(e["torque"]).max()
    assert np.abs(sol.torque - e["torque"]).max() <= 1e-9 * scale
    work = _simpson(h, sol.torque * sol.omega)
    dissipated = _simpson(h, e["power"])
    defect = _simpson(h, e["defect"])
    de = float(e["energy"][-1] - e["energy"][0])
    residual = work - de - dissipated + defect
    assert dissipated > 0.0
    assert abs(residual) <= 1e-11 * abs(work), (work, de, dissipated, defect, residual)
    # the defect is what the three-term balance misses: far above the integration error
    assert abs(defect) > 1e6 * abs(residual), (defect, residual)


def test_analytic_zero_acceleration_ramp_equals_constant_spin_bit_for_bit() -> None:
    p = abbsim.Params.paper().replace(omega_ratio=3.0)
    base = abbsim.simulate(p, 0.05)
    for spin in (abbsim.Spin.ramp(p.omega, p.omega, 0.02, 0.01), abbsim.Spin.table([0.0, 0.03], [p.omega, p.omega])):
        s = abbsim.simulate(p, 0.05, spin=spin)
        assert np.array_equal(s.t, base.t) and np.array_equal(s.q, base.q) and np.array_equal(s.qdot, base.qdot)
        assert np.array_equal(s.omega, base.omega) and np.array_equal(s.torque, base.torque)


def test_spin_constructors_repr_pickle_and_equality() -> None:
    spins = [
        abbsim.Spin.constant(100.0),
        abbsim.Spin.ramp(10.0, 200.0, 1.5, start=0.25),
        abbsim.Spin.table([0.0, 1.0, 3.0], [0.0, 50.0, 50.0]),
        abbsim.Spin.motor(0.5, 900.0, omega_start=20.0, inertia=1e-3),
    ]
    kinds = ["constant", "ramp", "table", "motor"]
    for s, kind in zip(spins, kinds):
        assert s.kind == kind
        assert repr(s).startswith(f"Spin.{kind}(")
        assert eval(repr(s), {"Spin": abbsim.Spin}) == s  # the repr is the constructor call
        assert pickle.loads(pickle.dumps(s)) == s
    assert spins[1].kinks == [0.25, 1.75]
    assert spins[2].kinks == [1.0]
    assert spins[1].omega(1.0) == pytest.approx(10.0 + 190.0 / 1.5 * 0.75)
    assert spins[1].omega_dot(1.0) == pytest.approx(190.0 / 1.5)
    assert spins[0] != spins[1]
    assert math.isnan(spins[3].omega_dot(0.0))


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: abbsim.Spin.constant(float("nan")), "omega"),
        (lambda: abbsim.Spin.ramp(1.0, 2.0, -1.0), "duration"),
        (lambda: abbsim.Spin.ramp(1.0, 2.0, 0.0), "duration"),
        (lambda: abbsim.Spin.ramp(-1.0, 2.0, 1.0), "omega_from"),
        (lambda: abbsim.Spin.ramp(1.0, 2.0, 1.0, start=float("inf")), "start"),
        (lambda: abbsim.Spin.table([0.0, 2.0, 1.0], [1.0, 2.0, 3.0]), "t[2]"),
        (lambda: abbsim.Spin.table([], []), "t"),
        (lambda: abbsim.Spin.table([0.0, 1.0], [1.0]), "omega"),
        (lambda: abbsim.Spin.table([0.0, 1.0], [1.0, float("nan")]), "omega[1]"),
        (lambda: abbsim.Spin.motor(0.0, 100.0), "stall_torque"),
        (lambda: abbsim.Spin.motor(1.0, 0.0), "omega_no_load"),
        (lambda: abbsim.Spin.motor(1.0, 100.0, omega_start=150.0), "omega_start"),
        (lambda: abbsim.Spin.motor(1.0, 100.0, inertia=-1.0), "inertia"),
        (lambda: abbsim.Spin("spiral", [1.0]), "kind"),
        (lambda: abbsim.simulate(abbsim.Params.paper(), 0.01, spin="ramp:0:1:1"), "spin"),  # type: ignore[arg-type]
    ],
)
def test_hostile_spin_input_is_a_parameter_error_naming_the_argument(make: Callable[[], object], name: str) -> None:
    with pytest.raises(abbsim.ParameterError, match=re.escape(f"`{name}`")):
        make()


def test_solution_plot_shows_the_spin_of_a_run_up() -> None:
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    p = abbsim.Params.paper()
    w0 = p.omega0
    sol = abbsim.simulate(p, 0.02, spin=abbsim.Spin.ramp(0.2 * w0, 0.4 * w0, 0.02), t_eval=np.linspace(0, 0.02, 11))
    fig = sol.plot()
    axes = fig.get_axes()
    assert len(axes) == 5 and axes[4].get_ylabel() == "omega/omega0 (-)"
    np.testing.assert_allclose(axes[4].get_lines()[0].get_ydata(), sol.omega / w0)
    assert len(abbsim.simulate(p, 0.01).plot().get_axes()) == 4  # a constant spin: the paper's panels
    assert "spin=Spin.ramp(" in repr(sol)


def test_analytic_motor_run_reports_its_torque_curve_and_spins_up() -> None:
    """A motor-driven run: sol.omega is the integrated spin, sol.torque = tau0 (1 - omega/omega_nl);
    from a nearly centred rotor the spin rises at about tau / I_theta."""
    p = abbsim.Params.paper()
    w0 = p.omega0
    motor = abbsim.Spin.motor(2.0, 3.0 * w0, omega_start=0.2 * w0)
    y0 = abbsim.state_from_paper(p, r=1e-5, alpha=0.0, beta=0.0)  # (the paper's 18 deg tilt
    # trades angular momentum with the spin: p_theta holds J_z (1 - alpha^2 - beta^2) omega)
    sol = abbsim.simulate(p, 0.2, y0, spin=motor, method="dop853", t_eval=np.linspace(0.0, 0.2, 21))
    assert sol.success and sol.q.shape == (21, p.ndof)
    assert sol.omega[0] == 0.2 * w0 and np.all(np.diff(sol.omega) > 0)
    np.testing.assert_allclose(sol.torque, 2.0 * (1.0 - sol.omega / (3.0 * w0)), rtol=1e-15)
    # about I_theta domega/dt = tau at the start (the vibration is small): I_theta ~ J_z + n m R^2
    i_theta = p.Jz + p.n_balls * p.m * p.R**2 + p.M * p.eps**2
    slope = (sol.omega[1] - sol.omega[0]) / (sol.t[1] - sol.t[0])
    assert slope == pytest.approx(sol.torque[0] / i_theta, rel=0.1)


def test_jeffcott_run_up_from_python() -> None:
    p = abbsim.Params.paper().replace(rotor="jeffcott")
    w0 = p.omega0
    spin = abbsim.Spin.ramp(0.2 * w0, 2.5 * w0, 0.1)
    sol = abbsim.simulate(p, 0.1, spin=spin, method="dop853", t_eval=np.linspace(0.0, 0.1, 11))
    assert sol.success and sol.q.shape == (11, p.ndof) and p.ndof == p.n_balls + 2
    np.testing.assert_allclose(sol.omega / w0, np.linspace(0.2, 2.5, 11), rtol=1e-12)
    assert np.all(np.isfinite(sol.torque))
