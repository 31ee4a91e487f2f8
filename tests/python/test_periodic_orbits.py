"""abbsim.periodic_orbits (issue 13 item 4): branches of periodic orbits of the balancer born at
a Hopf point or through a given orbit, with Floquet multipliers and special points."""

from __future__ import annotations

import functools
import os
import pickle
import signal
import threading
import time

import numpy as np
import pytest

import abbsim

OMEGA_H_2011 = 3.3869558705


def _rodrigues(omega: float = 3.3) -> abbsim.Params:
    return abbsim.Params.rodrigues_2011(
        mass_ratio=0.01, eccentricity_ratio=0.005, couple=0.005, imbalance_phase=1.0, drag_ratio=0.01, omega_ratio=omega
    )


@functools.lru_cache(maxsize=None)
def _rodrigues_branch() -> abbsim.PeriodicOrbits:
    p = _rodrigues()
    h = [s for s in abbsim.continuation(p, "omega_ratio", (3.3, 3.45)).special_points if s.kind == "hopf"][0]
    return abbsim.periodic_orbits(p, h, "omega_ratio", (3.36, 3.45), max_points=11)


@functools.lru_cache(maxsize=None)
def _paper() -> tuple[abbsim.SpecialPoint, abbsim.PeriodicOrbits]:
    p = abbsim.Params.paper()
    h = abbsim.continuation(p, "omega_ratio", (0.9, 1.3)).special_points[0]
    return h, abbsim.periodic_orbits(p, h, "omega_ratio", (1.0, 1.1), max_points=10)


def _scale(p: abbsim.Params, n: int) -> np.ndarray:
    """Per state: R for translations, 1 for angles, times omega0 for the rates."""
    ndof = n // 2
    s = np.ones(ndof)
    s[:2] = p.R  # the paper rotor: (x, y, alpha, beta, phi_1, phi_2)
    return np.concatenate([s, s * p.omega0])


def test_literature_rodrigues_2011_cycle_period() -> None:
    """The two-plane rotor of Rodrigues et al. 2011 (fig. 14: eps = chi = 0.005, beta = 1,
    m = 0.01, cbar_b = 0.01): the cycles born at Omega_H = 3.38696 lie below it and are stable
    (supercritical, as published, 2011 p. 25); at Omega = 3.386 the period is 7.0782 by
    simulation (saturated, docs/rigid-two-plane-literature.md section 6.3; the paper prints a
    stable cycle of period 7.081 near 3.386). The branch turns at a fold of cycles near 3.3765,
    where the small cycles lose stability (the note: stability lost between 3.38 and 3.37)."""
    ob = _rodrigues_branch()
    assert ob.parameter[0] < OMEGA_H_2011 and abs(ob.parameter[0] - OMEGA_H_2011) < 1e-3
    folds = [s for s in ob.special_points if s.kind == "fold"]
    assert len(folds) == 1 and folds[0].located
    assert 3.37 < folds[0].parameter < 3.38
    k_fold = int(np.argmin(ob.parameter))
    assert ob.parameter[k_fold] >= folds[0].parameter - 1e-12
    assert folds[0].parameter > ob.parameter[k_fold] - 1e-3
    assert ob.stable[:k_fold].all() and not ob.stable[k_fold + 1 :].any()
    x, t = ob.parameter[:k_fold][::-1], ob.period[:k_fold][::-1]
    t_3386 = float(np.interp(3.386, x, t))
    assert abs(t_3386 - 7.0782) <= 2e-4, t_3386
    # amplitude/sqrt(distance) tends to a constant: the simulated x amplitude over sqrt is
    # 2.46e-3 .. 2.57e-3; here the amplitude is max r/R over both planes, so only its growth
    amp = ob.amplitude[:k_fold]
    assert np.all(np.diff(amp) > 0)


def test_cross_method_paper_rotor_sqrt_amplitude_on_the_predicted_side() -> None:
    """The paper rotor's Hopf point is supercritical (l1 < 0): the cycles lie below Omega_H,
    where the balanced state is unstable, they are stable, and max r/R / sqrt(Omega_H - Omega)
    is constant to 0.5 % along the branch (the normal form's sqrt law)."""
    h, ob = _paper()
    assert h.lyapunov is not None and h.lyapunov < 0
    d = h.parameter - ob.parameter
    assert (d > 0).all() and ob.stable.all()
    ratio = ob.amplitude / np.sqrt(d)
    assert np.ptp(ratio) <= 5e-3 * ratio.mean(), ratio
    # the trivial multiplier 1 is there
    assert np.all(np.min(np.abs(ob.floquet - 1.0), axis=1) < 1e-8)


def _flow(p: abbsim.Params, y0: np.ndarray, t: float) -> np.ndarray:
    s = abbsim.simulate(p, t, y0, method="dop853", rtol=1e-12, atol=1e-14, t_eval=[t])
    assert s.success
    return np.concatenate([s.q[-1], s.qdot[-1]])


def test_cross_method_floquet_multipliers_equal_the_monodromy_of_dop853() -> None:
    """An orbit's Floquet multipliers equal the eigenvalues of the monodromy matrix obtained by
    central differences of abbsim.simulate's DOP853 flow map (rtol 1e-12) over one period, to
    1e-6; and the orbit re-simulated over 10 periods closes to 1e-8 (scaled state: lengths / R,
    rates / (R omega0), angles in rad). With 4 x 600 RK4 steps: the default 4 x 150 leaves
    7e-5 in the multipliers of the rotor's fast damped modes (RK4's phase error, fourth order),
    not in the period."""
    h, _ = _paper()
    ob = abbsim.periodic_orbits(abbsim.Params.paper(), h, "omega_ratio", (1.0, 1.1), max_points=4, steps_per_segment=600)
    j = len(ob.parameter) - 1
    p = abbsim.Params.paper().replace(omega_ratio=float(ob.parameter[j]))
    y0, t = np.array(ob.y0[j]), float(ob.period[j])
    sc = _scale(p, len(y0))
    end = _flow(p, y0, 10 * t)
    gap = np.max(np.abs((end - y0) / sc))
    assert gap <= 1e-8, gap
    n = len(y0)
    mono = np.zeros((n, n))
    for c in range(n):
        e = np.zeros(n)
        e[c] = 1e-6 * sc[c]
        mono[:, c] = (_flow(p, y0 + e, t) - _flow(p, y0 - e, t)) / (2e-6) / sc
    ev = np.linalg.eigvals(mono)
    ev = ev[np.argsort(-np.abs(ev))]
    mine = np.asarray(ob.floquet[j])
    for mu in mine:
        assert np.min(np.abs(ev - mu)) <= 1e-6, (mu, ev)


def test_start_from_a_state_near_the_cycle() -> None:
    """A branch through a state near a cycle (an orbit of the Hopf branch, perturbed by 1e-6 and
    with its period off by 1e-4) contains that cycle: same period at the same parameter."""
    _, ob = _paper()
    j = 5
    p = abbsim.Params.paper().replace(omega_ratio=float(ob.parameter[j]))
    y0 = np.array(ob.y0[j]) * (1 + 1e-6)
    ob2 = abbsim.periodic_orbits(p, None, "omega_ratio", (1.08, 1.0832), start=(y0, ob.period[j] * (1 + 1e-4)), max_points=3)
    k = int(np.argmin(np.abs(ob2.parameter - ob.parameter[j])))
    assert ob2.parameter[k] == pytest.approx(ob.parameter[j], abs=0)
    assert abs(ob2.period[k] - ob.period[j]) <= 1e-9 * ob.period[j]
    assert ob2.stable[k]


def test_value_semantics_pickle_save_plot(tmp_path: object) -> None:
    ob = _rodrigues_branch()
    assert pickle.loads(pickle.dumps(ob)) == ob
    sp = ob.special_points[0]
    assert pickle.loads(pickle.dumps(sp)) == sp
    assert "PeriodicOrbits(omega_ratio" in repr(ob) and "fold" in repr(ob)
    assert "CycleSpecialPoint('fold'" in repr(sp)
    path = os.path.join(str(tmp_path), "ob.npz")
    ob.save(path)
    assert abbsim.PeriodicOrbits.load(path) == ob
    with pytest.raises(ValueError):
        ob.parameter[0] = 0.0
    import matplotlib

    matplotlib.use("Agg")
    ax = ob.plot()
    assert ax.get_ylabel() == "max r/R on the orbit"
    assert any(line.get_linestyle() == "--" for line in ax.lines)
    assert any(line.get_linestyle() == "-" for line in ax.lines)


def test_hostile_input() -> None:
    p = abbsim.Params.paper()
    h, _ = _paper()
    for rng in [(1.1, 1.0), (1.0, 1.0), (float("nan"), 1.1)]:
        with pytest.raises(abbsim.ParameterError):
            abbsim.periodic_orbits(p, h, "omega_ratio", rng)
    # not a Hopf point: another kind, or a balanced state far from the Hopf point
    fake_fold = abbsim.SpecialPoint("fold", h.parameter, h.q, None, None, True)
    with pytest.raises(abbsim.ParameterError):
        abbsim.periodic_orbits(p, fake_fold, "omega_ratio", (1.0, 1.1))
    br = abbsim.continuation(p, "omega_ratio", (0.9, 1.3))
    i = int(np.argmin(np.abs(br.parameter - 0.95)))
    fake = abbsim.SpecialPoint("hopf", float(br.parameter[i]), br.q[i], 70.0, -0.1, True)
    with pytest.raises(abbsim.ParameterError, match="not a Hopf point"):
        abbsim.periodic_orbits(p, fake, "omega_ratio", (0.9, 1.1))
    # the cycles are born below Omega_H: a range above it is refused
    with pytest.raises(abbsim.ParameterError, match="other side"):
        abbsim.periodic_orbits(p, h, "omega_ratio", (h.parameter - 1e-9, 1.2))
    # starts
    y = np.zeros(2 * 6)
    with pytest.raises(abbsim.ParameterError):
        abbsim.periodic_orbits(p, None, "omega_ratio", (0.9, 1.1))
    with pytest.raises(abbsim.ParameterError):
        abbsim.periodic_orbits(p, h, "omega_ratio", (0.9, 1.1), start=(y, 0.08))
    bad = y.copy()
    bad[0] = np.nan
    with pytest.raises(abbsim.ParameterError):
        abbsim.periodic_orbits(p, None, "omega_ratio", (0.9, 1.1), start=(bad, 0.08))
    with pytest.raises(abbsim.ParameterError):
        abbsim.periodic_orbits(p, None, "omega_ratio", (0.9, 1.1), start=(y[:3], 0.08))
    with pytest.raises(abbsim.ParameterError):
        abbsim.periodic_orbits(p, None, "omega_ratio", (0.9, 1.1), start=(y, float("inf")))
    with pytest.raises(abbsim.ParameterError):
        abbsim.periodic_orbits(p, h, "no_such_parameter", (0.9, 1.1))
    with pytest.raises(TypeError):
        abbsim.periodic_orbits("paper", h, "omega_ratio", (0.9, 1.1))  # type: ignore[arg-type]


@pytest.mark.parametrize("delay", [0.5, 2.0, 4.5])
def test_ctrl_c_interrupts_periodic_orbits(delay: float) -> None:
    """Issue 25 item 4: a SIGINT while a long cycle branch runs (4 x 5000 RK4 steps per orbit:
    seconds per Newton iteration; the signal at a few moments: during the first orbit's Newton,
    the steps, the amplitudes) ends it with KeyboardInterrupt within 0.5 s, the poll interval of
    every other long call. The hook was checked between continuation steps only, and one step
    (or the first orbit, or a location) runs many Newton iterations: seconds to minutes."""
    sent: list[float] = []

    def interrupt() -> None:
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    p = abbsim.Params.paper()
    h, _ = _paper()
    timer = threading.Timer(delay, interrupt)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            abbsim.periodic_orbits(p, h, "omega_ratio", (1.0, 1.1), max_points=10_000, steps_per_segment=5000)
    finally:
        timer.cancel()
    assert len(sent) == 1 and time.monotonic() - sent[0] < 0.5


# -- issue 25 ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(segments=10**9), "segments"),
        (dict(segments=10**6, steps_per_segment=1), "segments"),
        (dict(max_points=10**12), "max_points"),
        (dict(steps_per_segment=10**9), "steps_per_segment"),
        (dict(segments=2**62, steps_per_segment=2**62), "segments"),
    ],
)
def test_huge_discretisations_are_refused_up_front(kwargs: dict, name: str) -> None:
    """Issue 25 item 1: a request whose dense shooting system or stored orbits would not fit
    the memory cap (1 GiB, as for an ensemble) is a ParameterError naming the option with the
    size, before any work; so is more than 10**6 RK4 steps per period. Run in a child process:
    on the old code these aborted the interpreter (a 96 GB allocation)."""
    import subprocess
    import sys

    code = (
        "import abbsim\n"
        "p = abbsim.Params.paper()\n"
        "h = abbsim.continuation(p, 'omega_ratio', (0.9, 1.3)).special_points[0]\n"
        "try:\n"
        f"    abbsim.periodic_orbits(p, h, 'omega_ratio', (1.0, 1.1), **{kwargs!r})\n"
        "except abbsim.ParameterError as e:\n"
        "    print('REFUSED', e)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.startswith("REFUSED"), res.stdout
    assert f"`{name}`" in res.stdout
    if name != "steps_per_segment":
        assert "GB, more than the cap of 1.074 GB" in res.stdout


def _family_branch(n: int) -> tuple[abbsim.Params, abbsim.SpecialPoint]:
    p = abbsim.Params.paper().replace(n_balls=n)
    br = abbsim.continuation(p, "omega_ratio", (0.5, 2.5))
    return p, [s for s in br.special_points if s.kind == "hopf"][0]


def test_cycles_of_a_family_of_balanced_states_three_balls() -> None:
    """Issue 25 item 3: with three balls (a one-parameter family of balanced states, ERRATA 9)
    the cycle family is found from the located Hopf point (it failed with a NaN correction: the
    family's zero eigenvalue was treated as a structural multiplier of the cycles and the
    least-squares Newton dropped a genuine direction). A small cycle drifts along the family, so
    the cycles are born at the member where the drift vanishes, 1.13908 here against 1.13756 for
    the branch's member. Checks: the orbit re-simulated with DOP853 over 10 periods closes to
    1e-8 (so it is a cycle of the model), no multiplier is declared structural, and the one
    inherited from the family's zero eigenvalue is 1 - c a^2 (c constant to 2 % along the first
    orbits): a genuine multiplier, inside the unit circle (the balls drift back)."""
    p, h = _family_branch(3)
    assert abs(h.parameter - 1.1375581396) < 1e-8
    ob = abbsim.periodic_orbits(p, h, "omega_ratio", (0.5, 2.5), max_points=4, steps_per_segment=600)
    assert ob.structural_zeros == 0
    assert abs(ob.parameter[0] - 1.13908) < 1e-4
    j = len(ob.parameter) - 1
    pj = p.replace(omega_ratio=float(ob.parameter[j]))
    y0, t = np.array(ob.y0[j]), float(ob.period[j])
    ndof = len(y0) // 2
    sc = np.ones(ndof)
    sc[:2] = p.R
    sc = np.concatenate([sc, sc * p.omega0])
    end = _flow(pj, y0, 10 * t)
    assert np.max(np.abs((end - y0) / sc)) <= 1e-8
    c = []
    for fl, a in zip(ob.floquet, ob.amplitude):
        d = np.sort(np.abs(fl - 1.0))
        assert d[0] < 1e-9  # the trivial multiplier
        m2 = fl[np.argsort(np.abs(fl - 1.0))[1]]
        assert abs(m2.imag) < 1e-12 and m2.real < 1.0
        c.append((1.0 - m2.real) / a**2)
    assert np.ptp(c) <= 0.02 * np.mean(c), c
    assert ob.stable.all()


def test_cycles_of_a_family_of_balanced_states_six_balls() -> None:
    """Issue 25 item 3: six balls (a four-parameter family): the cycles are born at the member
    without drift (1.2623 here, the branch's member has its Hopf point at 1.2391); they are
    unstable along the family (a multiplier 1 + O(a^2) outside the unit circle)."""
    p, h = _family_branch(6)
    ob = abbsim.periodic_orbits(p, h, "omega_ratio", (0.5, 2.5), max_points=3)
    assert ob.structural_zeros == 0 and len(ob.parameter) == 3
    assert abs(ob.parameter[0] - 1.26227) < 1e-4
    assert np.all(np.min(np.abs(ob.floquet - 1.0), axis=1) < 1e-9)
    assert not ob.stable.any()


@pytest.mark.parametrize("n", [4, 30])
def test_no_cycles_where_every_small_cycle_drifts(n: int) -> None:
    """Issue 25 item 3: with four and thirty balls no member of the family near the branch's
    Hopf point lets a small cycle close (the component of B(q, conj q) along the family is
    99 % of it at the branch's member and Newton on the drift-free Hopf system stalls): a
    ConvergenceError that says so, not a NaN correction. (Measured; that no such member exists
    anywhere on the family is not shown.)"""
    p, h = _family_branch(n)
    with pytest.raises(abbsim.ConvergenceError, match="no cycles are born") as info:
        abbsim.periodic_orbits(p, h, "omega_ratio", (0.5, 2.5), max_points=3)
    assert "drifts along it" in str(info.value) and "NaN" not in str(info.value)


def test_four_balls_drift_to_a_stable_member_instead_of_whirling() -> None:
    """Cross-method for the four-ball case above: just past the branch member's Hopf point
    (omega/omega0 = H - 0.005, where that member is unstable) a simulation from it, slightly
    disturbed, whirls up to r ~ 5e-5 R while the balls drift along the family, then the whirl
    dies out: the balls settle on another balanced state of the family, stable there, and no
    small cycle is reached (r < 1e-10 R after 3000 periods)."""
    p, h = _family_branch(4)
    assert h.frequency is not None
    w = h.parameter - 0.005
    pw = p.replace(omega_ratio=w)
    assert not abbsim.stability(pw).stable  # the member the branch followed
    y0 = np.concatenate([h.q, np.zeros_like(h.q)])
    y0[0] += 1e-5 * p.R
    t_end = 3000 * 2 * np.pi / h.frequency
    s = abbsim.simulate(pw, t_end, y0, method="dop853", t_eval=np.linspace(0, t_end, 3001))
    assert s.success
    r = np.hypot(s.q[:, 0], s.q[:, 1]) / p.R
    assert r.max() > 1e-5 and r[-100:].max() < 1e-10
    moved = np.degrees(np.abs(np.angle(np.exp(1j * (s.q[-1, 4:] - h.q[4:])))))
    assert moved.max() > 1.0  # drifted along the family
    # the member reached is a balanced state of the family (the balls' resultant unchanged) and
    # stable: the branch through it is stable at w
    res = lambda q: np.exp(1j * q[4:]).sum()  # noqa: E731
    assert abs(res(s.q[-1]) - res(h.q)) < 1e-8
    br = abbsim.continuation(pw, "omega_ratio", (w - 0.01, w + 0.01), start=s.q[-1])
    assert br.stable[int(np.argmin(np.abs(br.parameter - w)))]


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(range=("1.0", "1.1")),
        dict(range=(True, 1.1)),
        dict(range="ab"),
        dict(name=3),
        dict(max_points=True),
        dict(max_points=5.0),
        dict(max_points=-1),
        dict(max_points=2**70),
        dict(segments="4"),
        dict(steps_per_segment=np.float64(150)),
        dict(step="0.01"),
        dict(max_step=True),
        dict(rotation=[1.5, 0]),
        dict(rotation=[2**40, 0]),
        dict(rotation="ab"),
        dict(rotation=5),
        dict(start=(np.zeros(12), "0.08")),
        dict(start=(["a"] * 12, 0.08)),
        dict(start="state"),
    ],
)
def test_options_follow_the_one_rule(kwargs: dict) -> None:
    """Issue 25 item 23 / issue 21 item 6: every option of periodic_orbits through the one
    scalar/integer rule: a ParameterError naming it, never a silent conversion, an
    OverflowError or a PanicException."""
    h, _ = _paper()
    args: dict = dict(name="omega_ratio", range=(1.0, 1.1), max_points=3)
    args.update(kwargs)
    sp = None if "start" in kwargs else h
    with pytest.raises(abbsim.ParameterError):
        abbsim.periodic_orbits(abbsim.Params.paper(), sp, args.pop("name"), args.pop("range"), **args)
