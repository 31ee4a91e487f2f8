"""Continuation, two-parameter curves and periodic orbits of an ``abbsim.System`` (issue 22 items
4 and 5): ``abbsim.continuation``, ``abbsim.bifurcation_curve`` and ``abbsim.periodic_orbits``
take a System with the parameter named by one of its quantities (SI units), and
``abbsim continue --system FILE`` writes the same branch.

* cross-method: the paper's preset as a System continued in ``omega`` (rad/s) has the Hopf
  points of the Params continued in ``omega_ratio`` times ``omega0`` (1e-9); its Hopf curve in
  (omega, ball mass) consists of onset speeds of the Params with that ball mass (1e-9); its
  cycles born at the Hopf point are the Params' cycles (period 1e-8 at the same speed);
* physics: on the ROSS fixture rotor with a balancer at a disk, the onset speeds of
  ``abbsim.onset_speeds`` are the Hopf points of the continuation in ``omega`` (1e-8), and the
  verdict of ``abbsim.stability`` changes across each special point;
* hostile: unknown quantities, Params-only names, absent balancers, the ball count, ranges
  leaving the domain, oversized cycle discretisations, Ctrl-C: each typed, no panic;
* value semantics: the results pickle and save/load to equal results;
* the command line: ``continue --system`` writes the Python branch.
"""

from __future__ import annotations

import json
import os
import pickle
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import abbsim

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "fixtures" / "ross_rotor.npz"
EXAMPLE = ROOT / "examples" / "system" / "paper.toml"
P = abbsim.Params.paper()
W0 = P.omega0


def _ross_system(imbalance_at: int, omega: float = 300.0) -> abbsim.System:
    """The ROSS fixture's rotor (28 DOF, disks at nodes 2 and 4) with a balancer at disk 2 (3
    balls of 20 g at 0.1 m) and 1e-4 kg m of imbalance at ``imbalance_at``: the system of
    tests/python/test_system.py (`_ross_system`, repeated: that module is not importable from
    here)."""
    with np.load(FIXTURE, allow_pickle=False) as z:
        fx = {k: z[k] for k in z.files}
    nodes = [{"name": f"node {n}", "translation": row[:2].tolist(), "tilt": row[2:].tolist()} for n, row in zip(fx["nodes"], fx["layout"])]
    rotor = abbsim.Rotor.from_matrices(fx["M"], fx["K"], fx["C"], None, fx["G"], nodes=nodes)
    b = abbsim.Balancer(2, 3, 0.02, 0.1, 1e-3)
    return abbsim.System(rotor, [b], [abbsim.Imbalance(imbalance_at, 1e-4, phase=0.4)], omega)


def _hopf(br: abbsim.Branch) -> list[abbsim.SpecialPoint]:
    return sorted((s for s in br.special_points if s.kind == "hopf"), key=lambda s: s.parameter)


def _rel(a: float, b: float) -> float:
    return abs(a - b) / abs(b)


# ---------------------------------------------------------------------------------------------
# cross-method: the paper's preset as a System
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("n_balls", [2, 3])
def test_cross_method_hopf_points_of_the_preset_as_a_system(n_balls: int) -> None:
    """The paper's rotor (two and three balls) as a System continued in omega (rad/s) over the
    range of the Params' continuation in omega_ratio times omega0: the same Hopf points (1e-9
    relative), frequencies (1e-8), structural zeros and stop reasons."""
    p = P.replace(n_balls=n_balls)
    s = p.to_system()
    lo, hi = 0.5, 1.5
    a = abbsim.continuation(p, "omega_ratio", (lo, hi))
    b = abbsim.continuation(s, "omega", (lo * W0, hi * W0))
    assert b.name == "omega"
    ha, hb = _hopf(a), _hopf(b)
    assert len(ha) == len(hb) >= 1, (a, b)
    for x, y in zip(ha, hb):
        assert _rel(y.parameter, x.parameter * W0) <= 1e-9, (x, y)
        assert x.frequency is not None and y.frequency is not None
        assert _rel(y.frequency, x.frequency) <= 1e-8, (x, y)
        assert y.located and y.q.shape == (s.ndof,)
    assert a.structural_zeros == b.structural_zeros
    assert [k for k, _ in a.stops] == [k for k, _ in b.stops] == ["parameter_bound"] * 2
    assert b.stops[0][1] == pytest.approx(lo * W0, rel=1e-12) and b.stops[1][1] == pytest.approx(hi * W0, rel=1e-12)
    assert b.q.shape == (len(b.parameter), s.ndof)


def test_cross_method_hopf_curve_of_the_preset_as_a_system() -> None:
    """The Hopf curve of the System in (omega, balancers[0].ball_mass) starts at the Params'
    Hopf point (omega_ratio * omega0, 1e-9) and every sampled point (omega, m) is an onset speed
    of the Params with ball mass m (1e-9 relative): the same curve in SI units."""
    s = P.to_system()
    m0 = s.get("balancers[0].ball_mass")
    assert m0 == P.m
    cv = abbsim.bifurcation_curve(s, "hopf", x=("omega", 1.08 * W0), y=("balancers[0].ball_mass", (0.8 * m0, 1.5 * m0)))
    assert (cv.x_name, cv.y_name) == ("omega", "balancers[0].ball_mass")
    cp = abbsim.bifurcation_curve(P, "hopf", x=("omega_ratio", 1.08), y=("mass_ratio", (0.008, 0.012)))
    assert _rel(cv.x[cv.start], cp.x[cp.start] * W0) <= 1e-9
    assert cv.y[cv.start] == m0
    assert len(cv.x) >= 10 and [k for k, _ in cv.stops] == ["bound", "bound"]
    checked = 0
    for i in range(0, len(cv.x), max(1, len(cv.x) // 6)):
        x = cv.x[i] / W0
        on = abbsim.onset_speeds(P.replace(m=float(cv.y[i])), (0.8 * x, 1.2 * x))
        near = min(on, key=lambda w: abs(w - x))
        assert _rel(x, near) <= 1e-9, (i, x, near)
        checked += 1
    assert checked >= 4


def test_cross_method_periodic_orbits_of_the_preset_as_a_system() -> None:
    """Cycles born at the System's Hopf point in omega: the first period is 2 pi / frequency of
    the critical pair (1e-3, as for the Params), the cycles lie on the side of the Params'
    cycles (below the Hopf point, supercritical, stable), and each orbit, given as a start to
    the Params' periodic_orbits at that omega_ratio, is found again with the same period (1e-8)
    and amplitude r/R (1e-6)."""
    s = P.to_system()
    hs = _hopf(abbsim.continuation(s, "omega", (0.9 * W0, 1.3 * W0)))[0]
    hp = _hopf(abbsim.continuation(P, "omega_ratio", (0.9, 1.3)))[0]
    obs = abbsim.periodic_orbits(s, hs, "omega", (1.07 * W0, 1.1 * W0), max_points=5)
    obp = abbsim.periodic_orbits(P, hp, "omega_ratio", (1.07, 1.1), max_points=5)
    assert obs.name == "omega" and len(obs.parameter) >= 3
    assert obs.y0.shape == (len(obs.parameter), 2 * s.ndof)
    assert hs.frequency is not None and hp.frequency is not None
    assert _rel(obs.period[0], 2 * np.pi / hs.frequency) <= 1e-3
    assert _rel(obp.period[0], 2 * np.pi / hp.frequency) <= 1e-3
    assert bool((obs.parameter < hs.parameter).all()) and bool((obp.parameter < hp.parameter).all())
    assert bool(obs.stable.all()) and bool(obp.stable.all())
    for k in (1, len(obs.parameter) - 1):
        v = float(obs.parameter[k] / W0)
        pk = P.replace(omega_ratio=v)
        ob = abbsim.periodic_orbits(pk, None, "omega_ratio", (1.07, 1.1), start=(obs.y0[k], float(obs.period[k])), max_points=2)
        i = int(np.argmin(np.abs(ob.parameter - v)))
        assert _rel(ob.parameter[i], v) <= 1e-12
        assert _rel(ob.period[i], obs.period[k]) <= 1e-8, (ob.period[i], obs.period[k])
        assert _rel(ob.amplitude[i], obs.amplitude[k]) <= 1e-6
        assert bool(ob.stable[i]) == bool(obs.stable[k])


# ---------------------------------------------------------------------------------------------
# physics: the ROSS fixture rotor
# ---------------------------------------------------------------------------------------------


def _verdict(s: abbsim.System, name: str, v: float) -> str:
    return abbsim.stability(s.with_(name, v)).verdict


def test_physics_ross_rotor_onset_speeds_are_hopf_points() -> None:
    """The ROSS fixture (28 DOF) with a balancer of three balls at disk 2 and the imbalance
    there: the onset speeds of abbsim.onset_speeds (ratios of s.omega0) times s.omega0 are the
    Hopf points of abbsim.continuation(s, "omega", ...), one for one (1e-8 relative: the scan's
    bisection is 1e-9, the Hopf location 1e-10), and abbsim.stability's verdict changes across
    every special point (+-1e-6 relative) in the direction the scan reports."""
    s = _ross_system(imbalance_at=2)
    w0 = s.omega0
    lo, hi = 0.3, 3.0
    on = abbsim.onset_transitions(s, (lo, hi))
    assert len(on) >= 1, on
    br = abbsim.continuation(s, "omega", (lo * w0, hi * w0))
    h = _hopf(br)
    assert [sp.kind for sp in br.special_points] == ["hopf"] * len(h)
    assert len(h) == len(on), (h, on)
    for sp, (w, frm, to) in zip(h, on):
        assert sp.located
        assert _rel(sp.parameter, w * w0) <= 1e-8, (sp.parameter, w * w0)
        below, above = _verdict(s, "omega", sp.parameter * (1 - 1e-6)), _verdict(s, "omega", sp.parameter * (1 + 1e-6))
        assert below != above
        assert (below, above) == (frm, to)


def test_physics_ross_rotor_continuation_in_stiffness_scale_changes_the_verdict() -> None:
    """The same system at 170 rad/s (inside its stable window) continued in the stiffness scale
    ``rotor.K`` (softer bearings and shaft lower the critical speeds towards 170 rad/s): a Hopf
    point near 0.52; abbsim.stability's verdict changes across every special point (+-1e-4
    relative) and equals the branch's stability flag at sampled points away from them."""
    s = _ross_system(imbalance_at=2, omega=170.0)
    br = abbsim.continuation(s, "rotor.K", (0.5, 2.0))
    assert br.name == "rotor.K"
    assert [k for k, _ in br.stops] == ["parameter_bound", "parameter_bound"]
    assert len(br.special_points) >= 1, br
    for sp in br.special_points:
        assert sp.located
        v = sp.parameter
        assert _verdict(s, br.name, v * (1 - 1e-4)) != _verdict(s, br.name, v * (1 + 1e-4)), sp
    checked = 0
    for i in range(0, len(br.parameter), max(1, len(br.parameter) // 8)):
        v = float(br.parameter[i])
        if any(_rel(v, sp.parameter) <= 1e-3 for sp in br.special_points):
            continue
        assert (_verdict(s, br.name, v) == "stable") == bool(br.stable[i]), v
        checked += 1
    assert checked >= 5 and bool(br.stable.any()) and not bool(br.stable.all())


# ---------------------------------------------------------------------------------------------
# value semantics
# ---------------------------------------------------------------------------------------------


def test_system_results_pickle_and_save_load(tmp_path: Path) -> None:
    s = P.to_system()
    br = abbsim.continuation(s, "omega", (0.9 * W0, 1.3 * W0))
    cv = abbsim.bifurcation_curve(s, "hopf", x=("omega", 1.08 * W0), y=("imbalances[0].me", (0.8e-3, 1.2e-3)))
    ob = abbsim.periodic_orbits(s, _hopf(br)[0], "omega", (1.07 * W0, 1.1 * W0), max_points=3)
    for r, cls in ((br, abbsim.Branch), (cv, abbsim.BifurcationCurve), (ob, abbsim.PeriodicOrbits)):
        assert pickle.loads(pickle.dumps(r)) == r
        path = tmp_path / f"{cls.__name__}.npz"
        r.save(path)
        back = cls.load(path)
        assert back == r and type(back) is cls
    assert cv.y_name == "imbalances[0].me" and cv.y[cv.start] == s.get("imbalances[0].me")


# ---------------------------------------------------------------------------------------------
# hostile input
# ---------------------------------------------------------------------------------------------


def _refused(match: str, f, *args, **kwargs) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(abbsim.ParameterError, match=match):
        f(*args, **kwargs)


def test_hostile_quantity_names() -> None:
    """Unknown quantities, Params-only names, an absent balancer or imbalance and the ball count:
    ParameterError naming them (never a panic), for each of the three analyses."""
    s = P.to_system()
    h = _hopf(abbsim.continuation(s, "omega", (0.9 * W0, 1.3 * W0)))[0]
    y0 = np.zeros(2 * s.ndof)
    for name, match in [
        ("no_such", r"`quantity` = no_such.*unknown quantity.*omega"),
        ("omega_ratio", r"omega_ratio.*Params table name.*omega in rad/s"),
        ("mass_ratio", r"mass_ratio.*Params table name"),
        ("balancers[1].drag", r"balancers\[1\]\.drag.*unknown quantity"),
        ("balancers[0].stiffness", r"balancers\[0\]\.stiffness.*unknown quantity"),
        ("imbalances[3].me", r"imbalances\[3\]\.me.*unknown quantity"),
        ("balancers[0].n_balls", r"balancers\[0\]\.n_balls.*not a continuous quantity"),
    ]:
        _refused(match, abbsim.continuation, s, name, (1.0, 2.0))
        _refused(match.replace("`quantity`", "`y`"), abbsim.bifurcation_curve, s, "hopf", ("omega", 375.0), (name, (1.0, 2.0)))
        _refused(match.replace("`quantity`", "`x`"), abbsim.bifurcation_curve, s, "hopf", (name, 1.0), ("omega", (300.0, 400.0)))
        _refused(match, abbsim.periodic_orbits, s, None, name, (1.0, 2.0), start=(y0, 0.02))
        _refused(match, abbsim.periodic_orbits, s, h, name, (1.0, 2.0))
    # a System quantity given for a Params is refused by the table
    _refused(r"omega\b|unknown parameter", abbsim.continuation, P, "balancers[0].drag", (1e-4, 1e-3))
    with pytest.raises(TypeError, match="Params or a System"):
        abbsim.continuation("paper", "omega", (1.0, 2.0))  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="Params or a System"):
        abbsim.periodic_orbits(s.rotor, h, "omega", (1.0, 2.0))  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="Params or a System"):
        abbsim.bifurcation_curve(None, "hopf", ("omega", 1.0), ("rotor.K", (0.5, 2.0)))  # type: ignore[arg-type]


def test_hostile_ranges() -> None:
    """Ranges leaving the quantity's domain (a negative ball mass, drag, spin; a zero stiffness
    scale), reversed and non-finite ranges: ParameterError naming `range` (`y` for a curve)."""
    s = P.to_system()
    y0 = np.zeros(2 * s.ndof)
    for name, r in [
        ("balancers[0].ball_mass", (-0.01, 0.05)),
        ("balancers[0].drag", (-1e-3, 1e-2)),
        ("rotor.K", (0.0, 2.0)),
        ("omega", (-10.0, 500.0)),
        ("omega", (500.0, 300.0)),
        ("omega", (300.0, float("nan"))),
    ]:
        _refused(r"`range`", abbsim.continuation, s, name, r)
        _refused(r"`range`", abbsim.periodic_orbits, s, None, name, r, start=(y0, 0.02))
        _refused(r"`y`", abbsim.bifurcation_curve, s, "hopf", ("imbalances[0].me", 1e-3), (name, r))
    # the same quantity for x and y
    _refused(r"`y` = omega", abbsim.bifurcation_curve, s, "hopf", ("omega", 375.0), ("omega", (300.0, 400.0)))
    # a start of the wrong length
    _refused(r"`start`", abbsim.continuation, s, "omega", (300.0, 400.0), start=np.zeros(3))


def test_hostile_huge_cycle_discretisation_refused_up_front() -> None:
    """Segments whose dense shooting Jacobians would not fit the memory cap: ParameterError
    naming `segments` and the size, before any work (well under a second)."""
    s = P.to_system()
    h = _hopf(abbsim.continuation(s, "omega", (0.9 * W0, 1.3 * W0)))[0]
    t = time.perf_counter()
    with pytest.raises(abbsim.ParameterError, match=r"`segments`.*(GiB|bytes|memory)"):
        abbsim.periodic_orbits(s, h, "omega", (1.07 * W0, 1.1 * W0), segments=10**6, steps_per_segment=1)
    with pytest.raises(abbsim.ParameterError, match=r"`segments`"):
        abbsim.periodic_orbits(s, h, "omega", (1.07 * W0, 1.1 * W0), segments=2**62, steps_per_segment=1)
    assert time.perf_counter() - t < 1.0


def _interrupted_within(delay: float, f, *args, **kwargs) -> float:  # type: ignore[no-untyped-def]
    """Run f with a SIGINT after `delay` s; KeyboardInterrupt must follow; returns the lag."""
    sent: list[float] = []

    def interrupt() -> None:
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(delay, interrupt)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            f(*args, **kwargs)
        return time.perf_counter() - sent[0]
    finally:
        timer.cancel()


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT delivery to the own process")
def test_ctrl_c_honoured_on_a_system() -> None:
    """A SIGINT during a continuation of the ROSS system over a wide range (seconds of work) and
    during a long cycle branch of the paper's System (5000 RK4 steps per segment) ends each with
    KeyboardInterrupt within 0.5 s."""
    s = _ross_system(imbalance_at=2)
    w0 = s.omega0
    lag = _interrupted_within(0.3, abbsim.continuation, s, "omega", (0.05 * w0, 20.0 * w0))
    assert lag < 0.5, lag
    sp = P.to_system()
    h = _hopf(abbsim.continuation(sp, "omega", (0.9 * W0, 1.3 * W0)))[0]
    lag = _interrupted_within(
        0.3, abbsim.periodic_orbits, sp, h, "omega", (0.5 * W0, 1.1 * W0), max_points=10**4, steps_per_segment=5000
    )
    assert lag < 0.5, lag


# ---------------------------------------------------------------------------------------------
# the command line
# ---------------------------------------------------------------------------------------------


def _cli(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "abbsim", *args], cwd=cwd, capture_output=True, text=True, timeout=600)


def test_cli_continue_with_a_system_writes_the_python_branch(tmp_path: Path) -> None:
    """``abbsim continue --system examples/system/paper.toml --param omega`` (with a --set of a
    quantity) writes the branch abbsim.continuation gives for the same System: the same points
    (the CSV's parameter, stability and coordinates to the last digit printed, 17 significant),
    the same special points and stops in the JSON."""
    s = abbsim.System.load(EXAMPLE).with_("balancers[0].drag", 5e-4)
    br = abbsim.continuation(s, "omega", (300.0, 450.0))
    res = _cli(
        ["continue", "--system", str(EXAMPLE), "--set", "balancers[0].drag=5e-4", "--param", "omega", "--from", "300", "--to", "450", "--out", "k"],
        tmp_path,
    )
    assert res.returncode == 0, res.stderr
    assert "hopf at omega = " in res.stdout
    with open(tmp_path / "k" / "branch.csv") as f:
        header = f.readline().strip().split(",")
        rows = np.loadtxt(f, delimiter=",", ndmin=2)
    assert header == ["omega", "stable", "r", *s.rotor.coords, "phi_1", "phi_2"]
    np.testing.assert_array_equal(rows[:, 0], br.parameter)
    np.testing.assert_array_equal(rows[:, 1].astype(bool), br.stable)
    np.testing.assert_array_equal(rows[:, 3:], br.q)
    meta = json.loads((tmp_path / "k" / "branch.json").read_text())
    assert meta["param"] == "omega" and meta["unit"] == "rad/s"
    assert meta["quantities"]["balancers[0].drag"] == 5e-4 and meta["system"] == str(EXAMPLE)
    assert len(meta["special_points"]) == len(br.special_points) >= 1
    for a, b in zip(meta["special_points"], br.special_points):
        assert a["kind"] == b.kind and a["parameter"] == b.parameter and a["frequency"] == b.frequency
        np.testing.assert_array_equal(a["q"], b.q)
    assert [t.split()[0] for t in meta["stops"]] == [k for k, _ in br.stops]
    assert meta["structural_zeros"] == br.structural_zeros


def test_cli_continue_with_a_system_refuses_params_names_and_ball_counts(tmp_path: Path) -> None:
    for param, match in [
        ("omega_ratio", "parameter-table name"),
        ("balancers[0].n_balls", "not a continuous quantity"),
        ("balancers[2].drag", "unknown quantity"),
    ]:
        res = _cli(["continue", "--system", str(EXAMPLE), "--param", param, "--from", "1", "--to", "2", "--out", "k"], tmp_path)
        assert res.returncode == 2, (param, res.stdout, res.stderr)
        assert match in res.stderr and "panic" not in res.stderr.lower(), res.stderr
