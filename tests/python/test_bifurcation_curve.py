"""abbsim.bifurcation_curve (issue 13, item 3): Hopf curves against onset_speeds and against a
stability map's traced boundaries, a fold curve against one-parameter fold location, value
semantics, plotting, hostile input. (Closed-form curves: the Rust tests of
continuation::curves, Brusselator B = 1 + A^2 and the cusp 27 l1^2 = 4 l2^3.)"""

from __future__ import annotations

import copy
import dataclasses
import pickle

import numpy as np
import pytest

import abbsim


@pytest.fixture(scope="module")
def hopf() -> abbsim.BifurcationCurve:
    return abbsim.bifurcation_curve(
        abbsim.Params.paper(), "hopf", x=("omega_ratio", 1.08), y=("mass_ratio", (0.005, 0.03))
    )


def test_cross_method_hopf_curve_through_onset_speeds(hopf: abbsim.BifurcationCurve) -> None:
    p = abbsim.Params.paper()
    assert hopf.kind == "hopf" and len(hopf.x) > 30
    assert abs(hopf.x[hopf.start] - 1.0831542930) < 1e-8 and hopf.y[hopf.start] == 0.01
    # backward the curve ends at the edge of existence of the balanced state, m/M = eps/(2R)
    # = 0.005 (the balls collinear, a fold of equilibria); forward at the bound of mass_ratio
    assert hopf.stops == (("equilibrium_fold", 0.005), ("bound", 0.03))
    for i in np.linspace(0, len(hopf.x) - 1, 8).astype(int):
        x, y = float(hopf.x[i]), float(hopf.y[i])
        onsets = abbsim.onset_speeds(p.replace(mass_ratio=y), (0.8 * x, 1.2 * x))
        nearest = min(onsets, key=lambda w: abs(w - x))
        assert abs(nearest - x) <= 1e-9 * x, (i, x, y, nearest)
    assert (hopf.frequency > 0).all() and hopf.frequency.shape == hopf.x.shape
    assert hopf.q.shape == (len(hopf.x), p.ndof) and hopf.q.flags.writeable is False


def test_cross_method_hopf_curve_on_the_maps_boundaries(hopf: abbsim.BifurcationCurve) -> None:
    """The stable/unstable boundaries a map of figure 3a's plane traces (bisected along x to
    rel_tol 1e-6 of the x span) lie on the Hopf curve: each traced point is within the boundary
    tolerance of the curve's exact point at the same mass ratio."""
    p = abbsim.Params.paper()
    xs = np.linspace(0.9, 1.5, 25)
    m = abbsim.stability_map(p, ("omega_ratio", xs), ("mass_ratio", np.linspace(0.008, 0.028, 6)), rel_tol=1e-6)
    tol = 1e-6 * (xs[-1] - xs[0])
    checked = 0
    for c in m.boundary:
        if {c.from_verdict, c.to_verdict} != {"stable", "unstable"} or c.direction != "x":
            continue
        for xb, yb in zip(c.x, c.y):
            # the curve's segments that cross y = yb, linearly interpolated
            cand = []
            for i in range(len(hopf.y) - 1):
                y0, y1 = hopf.y[i], hopf.y[i + 1]
                if (y0 - yb) * (y1 - yb) <= 0 and y0 != y1:
                    cand.append(hopf.x[i] + (yb - y0) / (y1 - y0) * (hopf.x[i + 1] - hopf.x[i]))
            xi = min(cand, key=lambda v: abs(v - xb))
            assert abs(xi - xb) < 2e-3, (xb, yb, xi)
            # the exact curve point at y = yb, started from the interpolate
            exact = abbsim.bifurcation_curve(
                p.replace(mass_ratio=float(yb)),
                "hopf",
                x=("omega_ratio", float(xi)),
                y=("mass_ratio", (float(yb) * (1 - 1e-4), float(yb) * (1 + 1e-4))),
                x_window=(xi - 2e-3, xi + 2e-3),
            )
            assert exact.y[exact.start] == yb
            assert abs(exact.x[exact.start] - xb) <= tol, (xb, yb, exact.x[exact.start])
            checked += 1
    assert checked >= 4


def test_cross_method_unbalanced_fold_curve() -> None:
    """The fold curve of the unbalanced equilibria (balls together) in (omega_ratio, mass_ratio),
    started from the fold of the branch through unbalanced_equilibria at omega/omega0 = 0.5: at
    points along it, the one-parameter continuation started just beside the curve point locates
    its fold at the curve's x (to 1e-9; its location tolerance is 1e-10 relative), and the
    curve's equilibria are equilibria (eom residual) with a singular stiffness."""
    p = abbsim.Params.paper().replace(omega_ratio=0.5)
    eq = [e for e in abbsim.unbalanced_equilibria(p) if e.r > 0][1]
    br = abbsim.continuation(p, "omega_ratio", (0.05, 3.0), start=eq)
    fold = [s.parameter for s in br.special_points if s.kind == "fold"][0]
    cv = abbsim.bifurcation_curve(p, "fold", x=("omega_ratio", fold), y=("mass_ratio", (0.005, 0.03)), start=eq)
    assert cv.kind == "fold" and cv.frequency.size == 0 and cv.lyapunov.size == 0
    assert abs(cv.x[cv.start] - fold) <= 1e-10 and cv.y[cv.start] == 0.01
    assert cv.stops == (("bound", 0.03), ("bound", 0.03))
    for i in np.linspace(0, len(cv.x) - 1, 6).astype(int):
        x, y = float(cv.x[i]), float(cv.y[i])
        pp = abbsim.Params.paper().replace(mass_ratio=y).replace(omega_ratio=x)
        _, n = abbsim.eom(pp, cv.q[i], np.zeros(pp.ndof))
        assert np.abs(n).max() < 1e-9
        folds = []
        # equilibria exist on one side of a fold only: start on the side where Newton converges
        for side in (1e-6, -1e-6):
            try:
                b = abbsim.continuation(pp.replace(omega_ratio=x + side), "omega_ratio", (0.3, 1.2), start=cv.q[i])
            except abbsim.ParameterError:
                continue
            folds += [s.parameter for s in b.special_points if s.kind == "fold"]
        assert min(abs(f - x) for f in folds) <= 1e-9, (i, x, y, folds)


def test_balanced_fold_is_degenerate_and_reported() -> None:
    """The balanced state of two balls ends at n m R = M eps at a point that is a fold and a
    branch point at once (test_continuation.py): the fold system is singular there, and the
    curve reports it as a ConvergenceError rather than following a wrong curve."""
    p = abbsim.Params.paper()
    m_end = p.n_balls * p.m * p.R / p.eps
    with pytest.raises(abbsim.ConvergenceError):
        abbsim.bifurcation_curve(p, "fold", x=("M", 0.98 * m_end), y=("eps", (0.6 * p.eps, 1.5 * p.eps)))


def test_value_semantics_pickle_repr_and_plot(hopf: abbsim.BifurcationCurve, tmp_path: object) -> None:
    assert pickle.loads(pickle.dumps(hopf)) == hopf
    assert copy.deepcopy(hopf) == hopf
    r = repr(hopf)
    assert r.startswith("BifurcationCurve(hopf:") and "omega_ratio" in r and "bound 0.03" in r
    with pytest.raises(Exception):
        hopf.x[0] = 0.0  # type: ignore[index]
    import matplotlib

    matplotlib.use("Agg")
    m = abbsim.stability_map(
        abbsim.Params.paper(), ("omega_ratio", np.linspace(0.9, 1.5, 7)), ("mass_ratio", np.linspace(0.008, 0.028, 4))
    )
    ax = m.plot(curves=[hopf])
    assert any(line.get_label() == "hopf curve" for line in ax.get_lines())
    with pytest.raises(abbsim.ParameterError, match="curves"):
        m.plot(curves=[dataclasses.replace(hopf, y_name="zeta_t")])


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(kind="hopf", x=("no_such", 1.08), y=("mass_ratio", (0.005, 0.02))), "no_such"),
        (dict(kind="hopf", x=("omega_ratio", 1.08), y=("nope", (0.005, 0.02))), "nope"),
        (dict(kind="cusp", x=("omega_ratio", 1.08), y=("mass_ratio", (0.005, 0.02))), "kind"),
        (dict(kind="hopf", x=("omega_ratio", 1.08), y=("mass_ratio", (0.02, 0.005))), "range"),
        (dict(kind="hopf", x=("omega_ratio", 1.08), y=("mass_ratio", (0.01, 0.01))), "range"),
        (dict(kind="hopf", x=("omega_ratio", 1.08), y=("omega_ratio", (0.5, 2.0))), "differ"),
        (dict(kind="hopf", x=("omega_ratio", 1.08), y=("n_balls", (1.0, 3.0))), "n_balls"),
        # no Hopf point near omega/omega0 = 3 (only the one at 1.083)
        (dict(kind="hopf", x=("omega_ratio", 3.0), y=("mass_ratio", (0.005, 0.02))), "no hopf point"),
        (dict(kind="fold", x=("omega_ratio", 1.08), y=("mass_ratio", (0.005, 0.02))), "no fold point"),
        (dict(kind="hopf", x=("omega_ratio", 1.08), y=("mass_ratio", "wide")), "two numbers"),
    ],
)
def test_hostile_input_typed_errors(kwargs: dict, match: str) -> None:
    with pytest.raises(abbsim.ParameterError, match=match):
        abbsim.bifurcation_curve(abbsim.Params.paper(), **kwargs)


def test_hostile_input_not_params() -> None:
    with pytest.raises(TypeError):
        abbsim.bifurcation_curve("paper", "hopf", x=("omega_ratio", 1.08), y=("mass_ratio", (0.005, 0.02)))  # type: ignore[arg-type]


def test_branch_plot_stable_solid_unstable_dashed() -> None:
    import matplotlib

    matplotlib.use("Agg")
    p = abbsim.Params.paper()
    br = abbsim.continuation(p, "omega_ratio", (0.5, 2.0))
    ax = br.plot(R=p.R, label="balanced")
    lines = [ln for ln in ax.get_lines() if ln.get_linestyle() in ("-", "--")]
    # unstable below the Hopf point, stable above: one dashed run, then one solid run
    assert [ln.get_linestyle() for ln in lines] == ["--", "-"]
    assert max(float(np.max(ln.get_xdata())) for ln in lines) == 2.0
    assert [t.get_text() for t in ax.texts] == ["H"]
    assert ax.get_ylabel() == "r / R"


def test_reproduce_bifurcation_figure(tmp_path: object) -> None:
    """The bifurcation figure of reproduce: its Hopf point is the onset speed and its fold the
    fold of the unbalanced branch (test_continuation.py), and the PNG is written."""
    from pathlib import Path

    from abbsim import _reproduce

    p = abbsim.Params.paper()
    path = Path(str(tmp_path)) / "bifurcation.png"
    s = _reproduce._bifurcation(p, path)
    assert path.stat().st_size > 10_000
    onsets = abbsim.onset_speeds(p, (0.2, 3.0))
    assert [h["omega_ratio"] for h in s["hopf_omega_ratio"]] == pytest.approx(onsets, abs=1e-9)
    assert all(h["lyapunov"] < 0 for h in s["hopf_omega_ratio"])
    assert len(s["folds_omega_ratio"]) == 1 and abs(s["folds_omega_ratio"][0] - 0.6365266828) < 1e-9
    assert s["unbalanced_branches"] >= 1


def test_hundred_balls_branch_has_its_stability() -> None:
    """With 100 balls (state matrix 208 x 208, 98 structural zeros) the crate's QR does not
    converge; the engine falls back to faer's eigen solver, and the branch's stability agrees
    with abbsim.stability (which treats the family by its own rule)."""
    p = abbsim.Params.paper().replace(n_balls=100)
    br = abbsim.continuation(p, "omega_ratio", (1.0, 1.01))
    assert br.structural_zeros == 98 and len(br.parameter) >= 2
    for w, st in zip(br.parameter, br.stable):
        assert bool(st) == abbsim.stability(p.replace(omega_ratio=float(w))).stable


# -- issue 25 ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(x_window=(1.2, 1.0)), "x_window"),
        (dict(x_window=(1.0, 1.0)), "x_window"),
        (dict(x_window=(float("nan"), 1.2)), "x_window"),
        (dict(x_window=(float("-inf"), 1.2)), "x_window"),
        (dict(x_window=(-1.0, 1.2)), "x_window"),
        (dict(x_bounds=(2.0, 1.0)), "x_bounds"),
        (dict(x_bounds=(float("nan"), 2.0)), "x_bounds"),
        (dict(x_bounds=(1.2, 2.0)), "x_bounds"),
        (dict(max_step=0.0), "max_step"),
        (dict(max_step=float("nan")), "max_step"),
    ],
)
def test_windows_and_bounds_are_typed_errors(kwargs: dict, name: str) -> None:
    """Issue 25 item 2: a reversed window was a Rust panic (f64::clamp) escaping `except
    Exception`; every bad window, bound and step is a ParameterError naming it."""
    with pytest.raises(abbsim.ParameterError, match=f"`{name}`"):
        abbsim.bifurcation_curve(
            abbsim.Params.paper(), "hopf", x=("omega_ratio", 1.08), y=("mass_ratio", (0.008, 0.012)), **kwargs
        )


def test_window_from_zero_and_stops_in_user_units() -> None:
    """Issue 25 items 6, 12: a search window from 0 finds the Hopf point (it was a
    ConvergenceError), and the stops are in the user's units: y = m in kg ends on the bounds as
    given (they were reported as 0.8 and 1.2, the engine's scaled units)."""
    p = abbsim.Params.paper()
    cv = abbsim.bifurcation_curve(p, "hopf", x=("omega_ratio", 1.08), y=("mass_ratio", (0.008, 0.012)), x_window=(0, 1.2))
    assert abs(cv.x[cv.start] - 1.0831542930) < 1e-8
    m = p.m
    cv = abbsim.bifurcation_curve(p, "hopf", x=("omega_ratio", 1.08), y=("m", (0.8 * m, 1.2 * m)))
    assert cv.stops == (("bound", 0.8 * m), ("bound", 1.2 * m))
    assert cv.y.min() == 0.8 * m and cv.y.max() == 1.2 * m


def test_generalized_hopf_only_where_the_sign_of_l1_is_resolved() -> None:
    """Issue 25 item 13: along the Hopf curve over zeta_t in (0, 0.05) the backward part runs
    to omega/omega0 = 70 where l1 is round-off (|l1| ~ 1e-9, its error estimate as large), which
    gave 944 "generalized_hopf" points. Now a sign counts only where |l1| > 3 times its error
    estimate: the three sign changes left are between resolved values of opposite signs next to
    each other (at omega/omega0 = 2.40, 1.73, 1.15), none in the round-off stretch."""
    cv = abbsim.bifurcation_curve(abbsim.Params.paper(), "hopf", x=("omega_ratio", 1.08), y=("zeta_t", (0.0, 0.05)))
    gh = [c for c in cv.codim2 if c[0] == "generalized_hopf"]
    assert [round(c[1], 2) for c in gh] == [2.40, 1.73, 1.15], gh
    l, e = cv.lyapunov, cv.lyapunov_error
    assert np.all(e[np.isfinite(l)] >= 0)
    resolved = np.abs(l) > 3 * e
    idx = np.flatnonzero(resolved)
    signs = np.sign(l[idx])
    changes = np.flatnonzero(signs[1:] != signs[:-1])
    assert len(changes) == len(gh)
    for k, c in zip(changes, gh):
        i, j = idx[k], idx[k + 1]
        assert min(cv.x[i], cv.x[j]) <= c[1] <= max(cv.x[i], cv.x[j])
    # the round-off stretch beyond omega/omega0 = 3: mostly unresolved, no sign claimed
    far = cv.x > 3.0
    assert far.sum() > 1500 and resolved[far].mean() < 0.1
    assert not any(c[1] > 3.0 for c in gh)


def test_hopf_curve_ends_at_the_edge_of_existence() -> None:
    """Issue 25 item 22: the Hopf curve that reaches m/M = eps/(2R) = 0.005 (the balls collinear,
    the edge of existence of the balanced state) came back on the mirror-image balanced state,
    every point and generalized Hopf point twice. Now it ends there, located (y = 0.005 to
    1e-12, a zero-Hopf point), every point on one balanced state (the two balls on the same sides
    throughout) and each generalized Hopf point once."""
    p = abbsim.Params.paper()
    cv = abbsim.bifurcation_curve(p, "hopf", x=("omega_ratio", 1.08), y=("mass_ratio", (0.0025, 0.03)))
    assert cv.stops[0][0] == "equilibrium_fold" and abs(cv.stops[0][1] - 0.005) <= 1e-12
    assert cv.stops[1] == ("bound", 0.03)
    assert cv.y.min() >= 0.005 - 1e-12 and abs(cv.y[0] - 0.005) <= 1e-12
    zh = [c for c in cv.codim2 if c[0] == "zero_hopf"]
    assert len(zh) == 1 and abs(zh[0][2] - 0.005) <= 1e-12
    gh = sorted(c[1] for c in cv.codim2 if c[0] == "generalized_hopf")
    assert len(gh) == 2 and gh[1] - gh[0] > 0.01, gh
    dphi = np.angle(np.exp(1j * (cv.q[1:, 4] - cv.q[1:, 5])))
    assert np.all(dphi > 0) or np.all(dphi < 0)


def test_curve_save_load_roundtrip(hopf: abbsim.BifurcationCurve, tmp_path: object) -> None:
    """Issue 25 item 23: BifurcationCurve has save/load in the abbsim result format; the loaded
    curve equals the original (its codimension-2 points and stops, tuples of tuples, too)."""
    from pathlib import Path

    path = Path(str(tmp_path)) / "c.npz"
    hopf.save(path)
    back = abbsim.BifurcationCurve.load(path)
    assert back == hopf and back.codim2 == hopf.codim2 and back.stops == hopf.stops
    assert isinstance(back.stops[0], tuple) and not back.lyapunov_error.flags.writeable


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(kind=5),
        dict(x=("omega_ratio", "1.08")),
        dict(x=(3, 1.08)),
        dict(x="omega_ratio"),
        dict(y=("mass_ratio", ("0.005", "0.02"))),
        dict(y=("mass_ratio", (True, 0.02))),
        dict(x_window=(True, 1.2)),
        dict(x_bounds=("0", "5")),
        dict(max_step="0.1"),
        dict(start=["0"] * 6),
        dict(x=("omega_ratio", -1.0)),
    ],
)
def test_options_follow_the_one_rule(kwargs: dict) -> None:
    """Issue 25 item 23: every option of bifurcation_curve through the one scalar rule (and an
    x0 outside x's domain, whose default window was a reversed clamp: a panic)."""
    args: dict = dict(kind="hopf", x=("omega_ratio", 1.08), y=("mass_ratio", (0.008, 0.012)))
    args.update(kwargs)
    with pytest.raises(abbsim.ParameterError):
        abbsim.bifurcation_curve(abbsim.Params.paper(), **args)
