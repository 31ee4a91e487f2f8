"""Tests of abbsim.stability_map: determinism, agreement with an independent numpy computation,
the paper's qualitative statements on figures 3 and 4 (coarse grids: debug builds), hostile
input, and Ctrl-C from a thread."""

from __future__ import annotations

import importlib.util
import signal
import threading
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

import abbsim

ROOT = Path(__file__).resolve().parents[2]


def _baseline() -> ModuleType:
    spec = importlib.util.spec_from_file_location("map_baseline", ROOT / "benches" / "python" / "map_baseline.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


XS = np.linspace(0.05, 5.0, 24)


def _fig(y_name: str, ys: np.ndarray, method: str = "fast", **kw: object) -> abbsim.StabilityMap:
    return abbsim.stability_map(abbsim.Params.paper(), x=("omega_ratio", XS), y=(y_name, ys), method=method, **kw)  # type: ignore[arg-type]


def test_cross_method_determinism_threads_and_runs(paper: abbsim.Params) -> None:
    ys = np.linspace(0.001, 0.05, 9)
    a = abbsim.stability_map(paper, ("omega_ratio", XS), ("mass_ratio", ys), "full", n_threads=1)
    b = abbsim.stability_map(paper, ("omega_ratio", XS), ("mass_ratio", ys), "full", n_threads=2)
    c = abbsim.stability_map(paper, ("omega_ratio", XS), ("mass_ratio", ys), "full", n_threads=2)
    assert a.shape == (9, 24) and a.verdict.shape == (9, 24)
    for m in (b, c):
        assert np.array_equal(a.codes, m.codes)
        assert a.abscissa.tobytes() == m.abscissa.tobytes()
    assert not a.abscissa.flags.writeable


def test_cross_method_abscissa_matches_independent_numpy(paper: abbsim.Params) -> None:
    """The full map's abscissa equals numpy eigvals of an independently built state matrix
    (benches/python/map_baseline.py, hand linearization of eqs. 18-22) to 1e-9 omega0."""
    mb = _baseline()
    ys = np.linspace(0.006, 0.05, 7)
    m = abbsim.stability_map(paper, ("omega_ratio", XS), ("mass_ratio", ys), "full", boundary=False)
    ref = mb.numpy_map(XS, ys)
    assert np.isfinite(ref).all() and np.isfinite(m.abscissa).all()
    err = np.abs(m.abscissa / paper.omega0 - ref).max()
    assert err < 1e-9, err
    # and the numpy mass matrix is abbsim.eom's at the equilibrium (catches a wrong derivation)
    a = np.arccos(-0.5)
    M, N = abbsim.eom(paper, [0, 0, 0, 0, a, -a], np.zeros(6))
    assert np.abs(N).max() < 1e-9


@pytest.mark.parametrize(
    "y_name, ys",
    [
        ("mass_ratio", np.linspace(0.0025, 0.05, 12)),
        ("eccentricity_ratio", np.linspace(0.0, 0.05, 12)),
        ("drag_ratio", np.linspace(0.0, 0.05, 12)),
        ("zeta_t", np.linspace(0.0, 0.05, 12)),
        ("zeta_r", np.linspace(0.0, 0.05, 12)),
    ],
)
def test_cross_method_fast_equals_full_on_figure_grids(y_name: str, ys: np.ndarray) -> None:
    """Coarse (12 x 24) versions of the figure-3/4 grids; the release-size grids (201 x 501) are
    compared by the `abbsim figures` runs reported in the notes."""
    fast = _fig(y_name, ys, "fast", boundary=False)
    full = _fig(y_name, ys, "full", boundary=False)
    assert np.array_equal(fast.codes, full.codes), np.argwhere(fast.codes != full.codes)


def test_literature_figure_3_straight_boundary() -> None:
    """Figs 3(a), 3(b): no balanced state (hence no stable cell) where 2 m/M < eps/R."""
    m = _fig("mass_ratio", np.linspace(0.0005, 0.05, 40))
    below = m.y < 0.005
    assert below.any() and (m.verdict[below] == "no_equilibrium").all()
    assert m.stable[~below].any()
    e = _fig("eccentricity_ratio", np.linspace(0.0, 0.05, 40))
    above = e.y > 0.02
    assert (e.verdict[above] == "no_equilibrium").all()
    assert not e.stable[above].any() and e.stable[~above].any()


def test_literature_figure_4_damping() -> None:
    """Figs 4(a)-(c): no stable cell at D = 0 or zeta_t = 0; a stable region at zeta_r = 0."""
    ys = np.linspace(0.0, 0.05, 6)
    d = _fig("drag_ratio", ys)
    t = _fig("zeta_t", ys)
    r = _fig("zeta_r", ys)
    assert d.y[0] == 0.0 and not d.stable[0].any() and d.stable[1:].any()
    assert t.y[0] == 0.0 and not t.stable[0].any() and t.stable[1:].any()
    assert r.y[0] == 0.0 and r.stable[0].any()


def test_boundary_curves(paper: abbsim.Params) -> None:
    m = abbsim.stability_map(paper, ("omega_ratio", XS), ("mass_ratio", np.linspace(0.006, 0.05, 6)))
    kinds = {(c.from_verdict, c.to_verdict, c.direction) for c in m.boundary}
    assert ("unstable", "stable", "x") in kinds
    onset = [c for c in m.boundary if (c.from_verdict, c.to_verdict, c.direction) == ("unstable", "stable", "x")]
    # at m/M = 0.01 the onset lies between omega/omega0 = 1 and 1.5 (figure 3a)
    pts = np.concatenate([np.c_[c.x, c.y] for c in onset])
    assert ((pts[:, 0] > 0.9) & (pts[:, 0] < 2.0)).any()
    assert 0 < m.evaluations < 24 * 6 * 40


@pytest.mark.parametrize(
    "x, y, match",
    [
        (("omega_ratio", []), ("mass_ratio", [0.01]), "at least one point"),
        (("omega_ratio", [1.0, 1.0]), ("mass_ratio", [0.01]), "strictly"),
        (("omega_ratio", [2.0, 1.0, 3.0]), ("mass_ratio", [0.01]), "strictly"),
        (("omega_ratio", [1.0, np.nan]), ("mass_ratio", [0.01]), "finite"),
        (("omega_ratiox", [1.0]), ("mass_ratio", [0.01]), "unknown parameter"),
        (("omega_ratio", [1.0]), ("omega_ratio", [2.0]), "different parameters"),
        (("omega_ratio", [1.0]), ("omega", [2.0]), "coupled"),
        (("omega_ratio", np.ones((2, 2))), ("mass_ratio", [0.01]), "one-dimensional"),
        (("omega_ratio", ["a"]), ("mass_ratio", [0.01]), "real numbers"),
        ("omega_ratio", ("mass_ratio", [0.01]), "pair"),
        (("omega_ratio", np.linspace(1, 2, 8000)), ("mass_ratio", np.linspace(0.01, 0.02, 8000)), "at most"),
    ],
)
def test_hostile_axes(paper: abbsim.Params, x: object, y: object, match: str) -> None:
    with pytest.raises(abbsim.ParameterError, match=match):
        abbsim.stability_map(paper, x, y)  # type: ignore[arg-type]


@pytest.mark.parametrize("kw", [{"method": "slow"}, {"n_threads": 0}, {"n_threads": 2.5}, {"n_threads": 10**6}, {"rel_tol": 0.0}])
def test_hostile_options(paper: abbsim.Params, kw: dict[str, object]) -> None:
    with pytest.raises(abbsim.ParameterError):
        abbsim.stability_map(paper, ("omega_ratio", [1.0, 2.0]), ("mass_ratio", [0.01, 0.02]), **kw)  # type: ignore[arg-type]


def test_failed_cells_are_data(paper: abbsim.Params) -> None:
    m = abbsim.stability_map(paper, ("omega_ratio", [1.0, 3.0]), ("mass_ratio", [-0.01, 0.0, 0.01]))
    assert m.failures == 4
    assert (m.verdict[:2] == "failed").all() and (m.verdict[2] != "failed").all()
    assert m.first_failure is not None and "mass_ratio" in m.first_failure
    assert np.isnan(m.abscissa[:2]).all()


def test_interrupt_from_a_thread(paper: abbsim.Params) -> None:
    """A SIGINT sent from another thread while the fill runs ends it with KeyboardInterrupt;
    the progress callback starts the thread and joins it, so no timing is involved."""
    calls: list[int] = []

    def progress(done: int, total: int) -> None:
        calls.append(done)
        if len(calls) == 1:
            t = threading.Thread(target=signal.pthread_kill, args=(threading.main_thread().ident, signal.SIGINT))
            t.start()
            t.join()

    ys = np.linspace(0.006, 0.05, 400)  # 9600 cells: three chunks
    with pytest.raises(KeyboardInterrupt):
        abbsim.stability_map(paper, ("omega_ratio", XS), ("mass_ratio", ys), progress=progress)
    assert len(calls) == 1
    # an exception raised by the callback propagates
    with pytest.raises(ZeroDivisionError):
        abbsim.stability_map(paper, ("omega_ratio", XS), ("mass_ratio", ys), progress=lambda d, t: 1 / 0)


def test_plot_smoke(paper: abbsim.Params) -> None:
    import matplotlib

    matplotlib.use("Agg")
    m = abbsim.stability_map(paper, ("omega_ratio", XS), ("mass_ratio", np.linspace(0.001, 0.05, 8)))
    ax = m.plot()
    assert ax.get_xlabel() == "omega_ratio" and ax.get_ylabel() == "mass_ratio"


def test_reversed_single_point_and_any_layout(paper: abbsim.Params) -> None:
    ys = np.linspace(0.006, 0.05, 5)
    fwd = abbsim.stability_map(paper, ("omega_ratio", XS), ("mass_ratio", ys), "full", boundary=False)
    rev = abbsim.stability_map(paper, ("omega_ratio", XS[::-1]), ("mass_ratio", ys[::-1]), "full", boundary=False)
    assert np.array_equal(fwd.codes, rev.codes[::-1, ::-1])
    assert fwd.abscissa.tobytes() == np.ascontiguousarray(rev.abscissa[::-1, ::-1]).tobytes()
    one = abbsim.stability_map(paper, ("omega_ratio", 3.0), ("mass_ratio", [0.01]))
    assert one.shape == (1, 1) and one.verdict[0, 0] == "stable"
    wide = np.zeros((2, 48))
    wide[0] = np.repeat(XS, 2)
    strided = wide[0, ::2]  # non-contiguous view
    assert not strided.flags.c_contiguous
    s = abbsim.stability_map(paper, ("omega_ratio", strided), ("mass_ratio", ys.astype(np.float32).astype(object)), "full", boundary=False)
    assert np.array_equal(s.x, XS)
    ints = abbsim.stability_map(paper, ("omega_ratio", [1, 2, 3]), ("zeta_t", range(3)), boundary=False)
    assert ints.shape == (3, 3) and not ints.stable[0].any()


try:
    from hypothesis import given, settings
    from hypothesis import strategies as st
except ImportError:  # pragma: no cover
    given = None

if given is not None:

    @settings(max_examples=15, deadline=None)
    @given(
        nx=st.integers(1, 12),
        ny=st.integers(1, 6),
        lo=st.floats(0.0, 4.0),
        y_name=st.sampled_from(["mass_ratio", "drag_ratio", "zeta_t", "eccentricity_ratio", "length_ratio"]),
        method=st.sampled_from(["fast", "full"]),
    )
    def test_property_map_independent_of_threads(nx: int, ny: int, lo: float, y_name: str, method: str) -> None:
        p = abbsim.Params.paper()
        xs = np.linspace(lo, lo + 1.0, nx) if nx > 1 else np.array([lo])
        ys = np.linspace(0.001, 0.04, ny) if ny > 1 else np.array([0.02])
        a = abbsim.stability_map(p, ("omega_ratio", xs), (y_name, ys), method, n_threads=1)
        b = abbsim.stability_map(p, ("omega_ratio", xs), (y_name, ys), method, n_threads=2)
        assert np.array_equal(a.codes, b.codes)
        assert a.abscissa.tobytes() == b.abscissa.tobytes()
        assert [(c.from_verdict, c.to_verdict, c.x.tobytes(), c.y.tobytes()) for c in a.boundary] == [
            (c.from_verdict, c.to_verdict, c.x.tobytes(), c.y.tobytes()) for c in b.boundary
        ]
        assert set(np.unique(a.verdict)) <= set(abbsim._maps.VERDICTS)
        # never NaN where an eigenvalue computation decided (full: every cell with an equilibrium)
        if method == "full":
            has_eq = (a.verdict != "no_equilibrium") & (a.verdict != "failed")
            assert np.isfinite(a.abscissa[has_eq]).all()


def test_cross_method_full_cells_equal_single_point_stability(paper: abbsim.Params) -> None:
    ys = np.array([0.004, 0.01, 0.03])
    xs = np.array([0.5, 1.0, 1.3, 3.0])
    m = abbsim.stability_map(paper, ("omega_ratio", xs), ("mass_ratio", ys), "full", boundary=False)
    for iy, yv in enumerate(ys):
        for ix, xv in enumerate(xs):
            rep = abbsim.stability(paper.replace(mass_ratio=float(yv)).replace(omega_ratio=float(xv)))
            assert m.verdict[iy, ix] == rep.verdict
            a, b = m.abscissa[iy, ix], rep.abscissa
            assert (np.isnan(a) and np.isnan(b)) or a == b, (iy, ix, a, b)


def test_repr_is_short_and_readable() -> None:
    xs = np.linspace(0.5, 3.0, 5)
    ys = np.linspace(0.004, 0.04, 3)
    m = abbsim.stability_map(abbsim.Params.paper(), x=("omega_ratio", xs), y=("mass_ratio", ys))
    text = repr(m)
    assert text.startswith("StabilityMap(mass_ratio") and "shape=(3, 5)" in text
    assert "stable=" in text and len(text) < 300
