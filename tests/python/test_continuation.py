"""abbsim.continuation (issue 13): cross-method against onset_speeds, value semantics,
pickling, hostile input."""

from __future__ import annotations

import copy
import os
import pickle
import signal
import threading
import time

import numpy as np
import pytest

import abbsim


def _branch() -> abbsim.Branch:
    return abbsim.continuation(abbsim.Params.paper(), "omega_ratio", (0.5, 2.0))


def test_cross_method_hopf_equals_onset_speed() -> None:
    p = abbsim.Params.paper()
    br = _branch()
    onsets = abbsim.onset_speeds(p, (0.5, 2.0))
    hopf = [s for s in br.special_points if s.kind == "hopf"]
    assert len(hopf) == len(onsets) == 1
    assert abs(hopf[0].parameter - onsets[0]) <= 1e-9
    assert hopf[0].located and hopf[0].frequency is not None and hopf[0].frequency > 0
    assert hopf[0].lyapunov is not None
    # stability flips at the Hopf point, as stability() says on either side
    for w, st in zip(br.parameter[::40], br.stable[::40]):
        assert bool(st) == abbsim.stability(p.replace(omega_ratio=float(w))).stable
    assert br.q.shape == (len(br.parameter), p.ndof)
    assert br.q.flags.writeable is False


def test_cross_method_unbalanced_branch_fold() -> None:
    """The stable and the unstable unbalanced equilibrium at omega/omega0 = 0.5 lie on one branch
    that turns at a fold; unbalanced_equilibria finds them just below the fold and not above."""
    p = abbsim.Params.paper().replace(omega_ratio=0.5)
    eqs = [e for e in abbsim.unbalanced_equilibria(p) if e.r > 0]
    folds = []
    for eq in eqs:
        br = abbsim.continuation(p, "omega_ratio", (0.05, 3.0), start=eq)
        i = int(np.argmin(np.abs(br.parameter - 0.5)))
        assert br.parameter[i] == 0.5 and np.abs(br.q[i] - eq.q).max() < 1e-12
        assert bool(br.stable[i]) == eq.stable
        folds += [s.parameter for s in br.special_points if s.kind == "fold"]
    assert folds, "no fold found"
    wf = folds[0]

    def count(w: float) -> int:
        return len([e for e in abbsim.unbalanced_equilibria(p.replace(omega_ratio=w)) if e.r > 0])

    assert count(wf * (1 - 1e-6)) > count(wf * (1 + 1e-6))


def test_value_semantics_and_pickling() -> None:
    a, b = _branch(), _branch()
    assert a == b and hash(a) == hash(b)
    for obj in (a, a.special_points[0]):
        for proto in range(pickle.HIGHEST_PROTOCOL + 1):
            c = pickle.loads(pickle.dumps(obj, protocol=proto))
            assert c == obj
        assert copy.deepcopy(obj) == obj
    assert "hopf" in repr(a) and "SpecialPoint('hopf'" in repr(a.special_points[0])


@pytest.mark.parametrize("rng", [(1.0, 1.0), (2.0, 1.0), (0.0, float("nan")), (float("-inf"), 1.0)])
def test_hostile_range(rng: tuple[float, float]) -> None:
    with pytest.raises(abbsim.ParameterError):
        abbsim.continuation(abbsim.Params.paper(), "omega_ratio", rng)


def test_hostile_other_input() -> None:
    p = abbsim.Params.paper()
    with pytest.raises(abbsim.ParameterError):
        abbsim.continuation(p, "no_such_parameter", (0.5, 1.0))
    with pytest.raises(abbsim.ParameterError):
        abbsim.continuation(p, "n_balls", (1.0, 3.0))
    with pytest.raises(abbsim.ParameterError):
        abbsim.continuation(p, "omega_ratio", (0.5, 1.0), start=[0.0, 0.0])
    with pytest.raises(abbsim.ParameterError):
        abbsim.continuation(p, "omega_ratio", (0.5, 5.0), start=[0.0, 0.0, 0.0, 0.0, 1.0, -2.0])
    with pytest.raises(abbsim.ParameterError):
        abbsim.continuation(p, "omega_ratio", "ab")  # type: ignore[arg-type]


def test_cross_method_lyapunov_sign_against_simulation() -> None:
    """The paper rotor's Hopf point has l1 < 0 (supercritical): below it, where the balanced
    state is unstable, a simulation settles on a small stable cycle whose amplitude grows like
    sqrt(distance) (ratio sqrt 2 for distances 0.001 and 0.002, to 3 %); above it the
    perturbation decays."""
    p0 = abbsim.Params.paper()
    h = abbsim.continuation(p0, "omega_ratio", (0.9, 1.3)).special_points[0]
    assert h.kind == "hopf" and h.lyapunov is not None and h.lyapunov < 0
    assert h.frequency is not None
    period = 2 * np.pi / h.frequency
    y0 = np.concatenate([h.q, np.zeros_like(h.q)])
    y0[0] += 1e-6

    def amplitude(d: float) -> tuple[float, float]:
        t_end = (50 / abs(d)) * period
        te = np.concatenate(
            [np.linspace(0.8 * t_end - 5 * period, 0.8 * t_end, 400), np.linspace(t_end - 5 * period, t_end, 400)]
        )
        s = abbsim.simulate(p0.replace(omega_ratio=h.parameter * (1 - d)), t_end, y0, method="dop853", t_eval=te)
        assert s.success
        r = np.hypot(s.q[:, 0], s.q[:, 1])
        return float(r[:400].max()), float(r[400:].max())

    a1, a2 = amplitude(0.001), amplitude(0.002)
    for a in (a1, a2):
        assert abs(a[1] - a[0]) <= 1e-3 * a[1], a  # settled: a cycle, not a transient
        assert 0 < a[1] < 0.01 * p0.R  # small
    assert abs(a2[1] / a1[1] - np.sqrt(2)) <= 0.03 * np.sqrt(2), (a1, a2)
    above = amplitude(-0.002)
    assert above[1] < 1e-9


def test_ctrl_c_interrupts_continuation() -> None:
    """A SIGINT from a threading.Timer while a branch of 60 balls runs (seconds of work) ends it
    with KeyboardInterrupt: the cancel hook checks signals before every step (the only bound on
    time is a generous one, the exception within 5 s of the signal)."""
    sent: list[float] = []

    def interrupt() -> None:
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.3, interrupt)
    p = abbsim.Params.paper().replace(n_balls=60)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            abbsim.continuation(p, "omega_ratio", (0.05, 5.0))
    finally:
        timer.cancel()
    caught = time.monotonic()
    assert len(sent) == 1 and caught - sent[0] < 5.0


def test_analytic_fold_where_the_balanced_state_ends() -> None:
    """Along the rotor mass M (a dimensional parameter) the balanced state of two balls exists
    while n m R >= M eps; at M = n m R / eps the balls are collinear and the branch turns back
    (a fold, with the branch point of the mirror-image balanced state) onto the mirror image."""
    p = abbsim.Params.paper()
    m_end = p.n_balls * p.m * p.R / p.eps
    br = abbsim.continuation(p, "M", (0.5 * p.M, 1.25 * m_end))
    folds = [s.parameter for s in br.special_points if s.kind == "fold"]
    assert len(folds) == 1
    assert abs(folds[0] - m_end) <= 1e-8 * m_end
    assert br.parameter.max() < m_end * (1 + 1e-8)


# -- issue 25 ---------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["omega_ratio", "zeta_t", "drag_ratio", "eccentricity_ratio"])
def test_range_starting_at_zero_gives_the_branch(name: str) -> None:
    """Issue 25 item 6: 0 is a legal end of these parameters. Where 0 is degenerate (omega = 0:
    every ball angle an equilibrium; eps = 0: a circle of equilibria, ERRATA 9) the branch stops
    1e-6 of the range before it and says so; elsewhere its last point lies on 0. The stability
    there is what abbsim.stability says at that parameter."""
    p = abbsim.Params.paper()
    hi = 1.3 if name == "omega_ratio" else 1.5 * getattr(p, name)
    br = abbsim.continuation(p, name, (0, hi))
    assert br.parameter.min() >= 0 and br.parameter.max() == hi
    reason, last = br.stops[0]
    if name in ("omega_ratio", "eccentricity_ratio"):
        assert reason == "degenerate_end" and last == pytest.approx(1e-6 * hi, rel=1e-12)
    else:
        assert br.stops[0] == ("parameter_bound", 0.0) and br.parameter[0] == 0.0
    i = int(np.argmin(br.parameter))
    w = float(br.parameter[i])
    assert bool(br.stable[i]) == abbsim.stability(p.replace(**{name: w})).stable


def test_range_from_zero_with_a_ball_family_and_from_the_cli(tmp_path: object) -> None:
    """Issue 25 item 6: with three balls (a family of balanced states) too, and through the
    command line (`abbsim continue --from 0`): exit 0, the JSON says where and why it ended."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    p3 = abbsim.Params.paper().replace(n_balls=3)
    br = abbsim.continuation(p3, "omega_ratio", (0.0, 2.0))
    assert br.stops[0][0] == "degenerate_end" and br.structural_zeros == 1
    out = Path(str(tmp_path)) / "k"
    res = subprocess.run(
        [sys.executable, "-m", "abbsim", "continue", "--param", "omega_ratio", "--from", "0", "--to", "1.3", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert res.returncode == 0, res.stderr
    meta = json.loads((out / "branch.json").read_text())
    assert meta["stops"][0].startswith("degenerate_end 0.0") and "omega = 0" in meta["stops"][0]
    assert [s["kind"] for s in meta["special_points"]] == ["hopf"]


def test_branch_stops_at_the_point_cap() -> None:
    """Issue 25 item 20: a branch cut at the point cap says so: (0.9, 1e6) ends at 20.99 after
    2000 points going up, at the bound 0.9 going down."""
    br = abbsim.continuation(abbsim.Params.paper(), "omega_ratio", (0.9, 1e6))
    assert br.stops[0] == ("parameter_bound", 0.9)
    assert br.stops[1][0] == "max_points" and br.stops[1][1] == pytest.approx(20.99, abs=1e-9)
    assert br.stops[1][1] == br.parameter[-1]
    assert "max_points at 20.99" in repr(br)


def test_branch_save_load_roundtrip(tmp_path: object) -> None:
    """Issue 25 item 23: Branch has save/load in the abbsim result format (a plain .npz, no
    pickles), and the loaded branch equals the original, its special points and stops too."""
    import json
    from pathlib import Path

    br = _branch()
    path = Path(str(tmp_path)) / "b.npz"
    br.save(path)
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["__abbsim__"][()]))
    assert meta["class"] == "Branch"
    back = abbsim.Branch.load(path)
    assert back == br and back.stops == br.stops and back.special_points == br.special_points
    assert not back.q.flags.writeable
    with pytest.raises(abbsim.ParameterError, match="not a 'PeriodicOrbits'"):
        abbsim.PeriodicOrbits.load(path)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(range=("0.5", "2")),
        dict(range=(True, 2)),
        dict(range=(0.5, np.bool_(True))),
        dict(range="ab"),
        dict(range=(0.5, 1.0, 2.0)),
        dict(range=(0.5, 1j)),
        dict(name=5),
        dict(name=b"omega_ratio"),
        dict(start=["0", "0", "0", "0", "0", "0"]),
        dict(start=np.zeros((2, 3))),
    ],
)
def test_options_follow_the_one_scalar_rule(kwargs: dict) -> None:
    """Issue 25 item 23 / issue 21 item 6: every option of continuation goes through the one
    rule (_checks.real): strings, booleans, complex numbers, arrays of the wrong shape are
    ParameterErrors naming the option, never read as numbers (('0.5', '2') was (0.5, 2.0),
    (True, 2) was (1.0, 2.0))."""
    args = dict(name="omega_ratio", range=(0.5, 2.0))
    args.update(kwargs)
    with pytest.raises(abbsim.ParameterError):
        abbsim.continuation(abbsim.Params.paper(), args.pop("name"), args.pop("range"), **args)
