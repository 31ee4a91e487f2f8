"""abbsim.campbell / abbsim.critical_speeds from Python (issue 14).

* analytic: at rest the frequencies are ``natural_frequencies``; the Stodola-Green stationary
  eigenvalues are the roots of the closed-form whirl equation (derived in tests/modal.rs:
  ``(M s^2 + c_t s + k)(J s^2 + (c_r - i w Jz) s + k_r - i w c_r) - k_c^2 = 0``), here solved by
  ``numpy.roots``; the undamped forward critical speed solves ``(k - M w^2)(k_r + (Jz - J) w^2)
  = k_c^2``;
* cross-method: with the balancer, the rotating-frame eigenvalues (and their conjugates) are
  ``abbsim.stability(p).eigenvalues``;
* the result class: save/load, pickling, equality, repr, plot;
* hostile input: typed errors.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import abbsim


def _undamped(p: abbsim.Params) -> abbsim.Params:
    """Both dampings of the rotor zeroed (the rigid two-plane rotor has no c_r: refused)."""
    p = p.replace(c_t=0.0)
    return p if p.rotor == "rigid-two-plane" else p.replace(c_r=0.0)


def _matched(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    b = list(b)
    scale = max(1.0, max(abs(x) for x in b))
    for x in a:
        j = int(np.argmin([abs(x - y) for y in b]))
        if abs(x - b[j]) > tol * scale:
            return False
        b.pop(j)
    return not b


def test_analytic_at_rest_equals_natural_frequencies(paper: abbsim.Params) -> None:
    p = _undamped(paper)
    c = abbsim.campbell(p, omega_ratio=[0.0, 1.0])
    w1, w2 = abbsim.natural_frequencies(p)
    np.testing.assert_allclose(c.frequency[0], [w1, w1, w2, w2], rtol=1e-12)
    assert sorted(c.whirl[0]) == ["backward", "backward", "forward", "forward"]


def test_analytic_whirl_equation_roots(paper: abbsim.Params) -> None:
    for p in (paper, _undamped(paper), paper.replace(Jz=1.3 * paper.J)):
        L, EI = p.L, p.EI
        k, kc, kr = 12 * EI / L**3, 6 * EI / L**2, 4 * EI / L
        ratios = np.linspace(0.0, 3.0, 13)
        c = abbsim.campbell(p, omega_ratio=ratios)
        for i, w in enumerate(c.omega):
            a = np.polymul([p.M, p.c_t, k], [p.J, p.c_r - 1j * w * p.Jz, kr - 1j * w * p.c_r])
            a[-1] -= kc**2
            assert _matched(c.eigenvalue[i], np.roots(a), 1e-9), (w, c.eigenvalue[i], np.roots(a))
            fwd = c.eigenvalue[i].imag > 0
            assert list(c.whirl[i][fwd]) == ["forward"] * int(fwd.sum())
            assert list(c.whirl[i][~fwd]) == ["backward"] * int((~fwd).sum())
            assert np.all(np.diff(c.frequency[i]) >= 0)
        np.testing.assert_allclose(c.damping_ratio, -c.eigenvalue.real / abs(c.eigenvalue), rtol=1e-12, atol=1e-15)


def test_analytic_undamped_critical_speed(paper: abbsim.Params) -> None:
    p = _undamped(paper)
    L, EI = p.L, p.EI
    k, kc, kr = 12 * EI / L**3, 6 * EI / L**2, 4 * EI / L
    x = np.roots([-p.M * (p.Jz - p.J), k * (p.Jz - p.J) - p.M * kr, k * kr - kc**2])
    want = np.sort(np.sqrt(x[(x.imag == 0) & (x.real > 0)].real))
    got = abbsim.critical_speeds(p, omega_ratio=(0.0, 5.0))
    np.testing.assert_allclose(got, want, rtol=1e-10)
    c = abbsim.campbell(p, omega_ratio=np.linspace(0, 5, 11))
    np.testing.assert_allclose(c.critical, want, rtol=1e-10)


def test_literature_rodrigues_2011_critical_speeds() -> None:
    """Literature: Rodrigues et al. 2011 eq. (11) p. 8 (2008 eq. (19)): the symmetric two-plane
    rotor's critical speeds Omega_cyl = sqrt(2k/M) = 1 and Omega_con = sqrt(2 k l^2 / (J_t - J_p))
    ~ 1.81 at the printed precision (with the papers' bearing damping), and undamped to 1e-10
    against the closed forms (k = 0.5 N/m, l = 3 m, J_t - J_p = 2.75 kg m^2). The coupled
    bearings of their sec. 4.1.2 (0.89, 4.07) are not expressible (symmetric bearings only)."""
    p = abbsim.Params.rodrigues_2011(mass_ratio=0.01, eccentricity_ratio=0.005, couple=0.005)
    got = abbsim.critical_speeds(p, omega_ratio=(0.0, 3.0))
    assert [f"{w:.2f}" for w in got] == ["1.00", "1.81"]
    # undamped: the bearings' damping is c_t's (c_r is not a parameter of this rotor, and
    # replace(c_r=...) is refused)
    with pytest.raises(abbsim.ParameterError, match="c_r.*not a parameter of the rigid-two-plane"):
        p.replace(c_r=0.0)
    got = abbsim.critical_speeds(p.replace(c_t=0.0), omega_ratio=(0.0, 3.0))
    want = np.array([np.sqrt(2 * 0.5 / 1.0), np.sqrt(2 * 0.5 * 3.0**2 / (3.25 - 0.5))])
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=0)
    # and the Campbell diagram of that rotor: the forward lines cross 1x there
    cb = abbsim.campbell(p.replace(c_t=0.0), omega_ratio=np.linspace(0.0, 3.0, 31))
    np.testing.assert_allclose(cb.critical, want, rtol=1e-10, atol=0)


@pytest.mark.parametrize("n_balls", [2, 3])
def test_cross_method_balancer_vs_stability(paper: abbsim.Params, n_balls: int) -> None:
    ratios = [0.5, 1.5, 3.0]
    c = abbsim.campbell(paper.replace(n_balls=n_balls), omega_ratio=ratios, balancer=True)
    for i, r in enumerate(ratios):
        ev = c.eigenvalue_rotating[i]
        ev = ev[np.isfinite(ev)]
        full = np.concatenate([ev, ev[ev.imag != 0].conj()])
        want = abbsim.stability(paper.replace(n_balls=n_balls, omega_ratio=r)).eigenvalues
        assert _matched(full, want, 1e-9)
        ok = np.isfinite(c.rotor_share[i])
        np.testing.assert_allclose(c.rotor_share[i][ok] + c.ball_share[i][ok], 1.0, rtol=1e-12)


def test_result_save_load_pickle_eq_repr(paper: abbsim.Params, tmp_path) -> None:  # type: ignore[no-untyped-def]
    c = abbsim.campbell(paper, omega_ratio=np.linspace(0, 3, 7), balancer=True)
    path = tmp_path / "c.npz"
    c.save(path)
    back = abbsim.Campbell.load(path)
    assert back == c and back.params == c.params
    z = np.load(path, allow_pickle=False)
    assert "__abbsim__" in z.files and "frequency" in z.files
    assert pickle.loads(pickle.dumps(c)) == c
    other = abbsim.campbell(paper, omega_ratio=np.linspace(0, 3, 7))
    assert other != c
    assert "Campbell(rotor with balancer" in repr(c) and "7 speeds" in repr(c)
    with pytest.raises(AttributeError):
        c.omega = None  # type: ignore[misc]
    with pytest.raises(ValueError):
        c.frequency[0, 0] = 1.0


def test_plot(paper: abbsim.Params) -> None:
    import matplotlib

    matplotlib.use("Agg")
    c = abbsim.campbell(paper, omega_ratio=np.linspace(0, 3, 31))
    ax = c.plot()
    assert ax.get_xlabel().startswith("spin speed")
    ax, ax2 = c.plot(damping_panel=True)
    assert ax2.get_ylabel() == "damping ratio"


def test_tracking_keeps_whirl_per_line(paper: abbsim.Params) -> None:
    c = abbsim.campbell(paper, omega_ratio=np.linspace(0, 3, 61))
    for j in np.unique(c.line):
        w = c.whirl[c.line == j]
        assert len(set(w)) == 1, (j, set(w))
        assert (c.line == j).sum() == len(c.omega)


def test_hostile_input(paper: abbsim.Params) -> None:
    for bad in ([], [0.0, float("nan")], [-1.0], [2.0, 1.0], [[1.0, 2.0]], "x"):
        with pytest.raises(abbsim.ParameterError, match="omega_ratio"):
            abbsim.campbell(paper, omega_ratio=bad)
    # the value in the message is a plain float, not numpy's repr
    with pytest.raises(abbsim.ParameterError, match=r"`omega_ratio\[1\]` = nan: must be finite") as e:
        abbsim.campbell(paper, omega_ratio=np.array([0.0, np.nan]))
    assert "np.float64" not in str(e.value)
    with pytest.raises(abbsim.ParameterError, match=r"`omega_ratio\[1\]` = 1.0: must be greater than omega_ratio\[0\] = 2.0"):
        abbsim.campbell(paper, omega_ratio=np.array([2.0, 1.0]))
    with pytest.raises(abbsim.ParameterError, match="balancer"):
        abbsim.campbell(paper.replace(n_balls=0), omega_ratio=[1.0], balancer=True)
    with pytest.raises(abbsim.ParameterError, match="balancer"):
        abbsim.campbell(paper, omega_ratio=[1.0], balancer="yes")  # type: ignore[arg-type]
    for rng in ((2.0, 1.0), (float("nan"), 1.0), (0.0,), "ab", (False, True), ("0", "3")):
        with pytest.raises(abbsim.ParameterError, match="omega_ratio"):
            abbsim.critical_speeds(paper, omega_ratio=rng)  # type: ignore[arg-type]
    # numpy scalars are reals
    w = abbsim.critical_speeds(paper, omega_ratio=(np.float64(0.0), np.int64(3)))
    assert np.array_equal(w, abbsim.critical_speeds(paper, omega_ratio=(0.0, 3.0)))
    with pytest.raises(abbsim.ParameterError):
        abbsim.campbell(1.0, omega_ratio=[1.0])  # type: ignore[arg-type]


def test_ctrl_c_interrupts_a_long_campbell(paper: abbsim.Params) -> None:
    """A SIGINT from a threading.Timer while a Campbell diagram of 40,000 speeds with the balancer
    runs (seconds of work) ends it with KeyboardInterrupt: the speeds loop polls for signals
    every 50 ms. Generous bound: the exception within 2.5 s of the signal (before, it came only
    when every speed was done, about 6 s after the start)."""
    import os
    import signal
    import threading
    import time

    sent: list[float] = []

    def interrupt() -> None:
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    w = np.linspace(0.0, 3.0, 40_001)[1:]
    timer = threading.Timer(0.3, interrupt)
    t0 = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            abbsim.campbell(paper, omega_ratio=w, balancer=True)
    finally:
        timer.cancel()
    caught = time.monotonic()
    assert len(sent) == 1 and caught - sent[0] < 2.5, (caught - t0, sent)
    # and the same call runs to the end when nobody interrupts it (a short one)
    assert abbsim.campbell(paper, omega_ratio=w[:50], balancer=True).omega.shape == (50,)


def _fe_fixture_rotor() -> tuple[abbsim.Rotor, dict[str, np.ndarray]]:
    """The ROSS fixture rotor (tests/fixtures/ross_rotor.npz, 28 lateral DOFs) from its matrices."""
    from pathlib import Path

    with np.load(Path(__file__).resolve().parents[1] / "fixtures" / "ross_rotor.npz", allow_pickle=False) as z:
        fx = {k: z[k] for k in ("M", "K", "C", "G", "nodes", "layout")}
    nodes = [{"name": f"node {n}", "translation": row[:2].tolist(), "tilt": row[2:].tolist()} for n, row in zip(fx["nodes"], fx["layout"])]
    return abbsim.Rotor.from_matrices(fx["M"], fx["K"], fx["C"], None, fx["G"], nodes=nodes), fx


def test_cross_method_fe_rotor_campbell_vs_real_first_order_eigenvalues() -> None:
    """Cross-method: the Campbell eigenvalues of the ROSS fixture rotor (28 DOFs; abbsim's complex
    stationary pencil, eigenvalues only) are, with their conjugates, numpy's eigenvalues of the
    real 56 x 56 stationary first-order matrix ``[[0, I], [-M^-1 K, -M^-1 (C + w G)]]`` to 1e-10
    of its spectral radius, at rest and at five speeds; every line keeps one whirl over the
    speeds and no line starts or ends inside the range."""
    rotor, fx = _fe_fixture_rotor()
    system = abbsim.System(rotor, [], [])
    speeds = np.array([0.0, 50.0, 200.0, 400.0, 700.0, 1000.0])
    c = abbsim.campbell(system, omega=speeds)
    M, K, C, G = fx["M"], fx["K"], fx["C"], fx["G"]
    n = M.shape[0]
    for i, w in enumerate(speeds):
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -np.linalg.solve(M, K)
        a[n:, n:] = -np.linalg.solve(M, C + w * G)
        ref = np.linalg.eigvals(a)
        s = np.asarray(c.eigenvalue[i])
        assert s.shape == (n,)
        radius = float(np.max(np.abs(ref)))
        got = np.concatenate([s, np.conj(s)])
        assert _matched(got, ref, 1e-10 * radius / max(1.0, radius)), w
    lines = np.asarray(abbsim.campbell(system, omega=np.linspace(0.0, 1000.0, 101)).line)
    c = abbsim.campbell(system, omega=np.linspace(0.0, 1000.0, 101))
    for j in np.unique(c.line):
        assert (c.line == j).sum() == len(c.omega), j
        assert len(set(c.whirl[c.line == j])) == 1, j
    assert np.array_equal(lines, c.line)
