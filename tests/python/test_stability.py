"""abbsim.stability and the equilibria from Python (issue 5).

The eigenvalue check is cross-method: the non-dimensional M, C, K are built here in numpy from
``abbsim.eom`` alone (mass matrix directly; C and K by central differences, exact for the
polynomial dependence on x, y, alpha, beta and the rates, a 6th-order stencil in the ball
angles) and ``numpy.linalg.eigvals`` is compared with the Rust eigenvalues to 1e-10 omega0.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import abbsim


def nondimensional(p: abbsim.Params) -> abbsim.Params:
    """The same system in units M, R, 1/omega0 (its omega0 is 1)."""
    w0, M, R = p.omega0, p.M, p.R
    lr = p.L / R
    return abbsim.Params(
        M=1.0,
        m=p.m / M,
        R=1.0,
        L=lr,
        EI=lr**3 / 12.0,
        J=p.J / (M * R * R),
        Jz=p.Jz / (M * R * R),
        eps=p.eps / R,
        D=p.D / (M * R * R * w0),
        c_t=p.c_t / (M * w0),
        c_r=p.c_r / (M * R * R * w0),
        omega=p.omega / w0,
        n_balls=p.n_balls,
    )


def numpy_state_matrix(nd: abbsim.Params) -> np.ndarray:
    q0 = np.zeros(nd.ndof)
    q0[4:] = abbsim.balanced_equilibrium(nd)
    d = nd.ndof
    z = np.zeros(d)
    M, _ = abbsim.eom(nd, q0, z)

    def force(q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return abbsim.eom(nd, q, qd)[1]

    K = np.zeros((d, d))
    C = np.zeros((d, d))
    for j in range(d):
        e = np.zeros(d)
        e[j] = 1.0
        if j < 4:
            h = 1e-3
            K[:, j] = (force(q0 + h * e, z) - force(q0 - h * e, z)) / (2 * h)
        else:
            h = 1e-2
            f = [force(q0 + k * h * e, z) for k in (-3, -2, -1, 1, 2, 3)]
            K[:, j] = (-f[0] + 9 * f[1] - 45 * f[2] + 45 * f[3] - 9 * f[4] + f[5]) / (60 * h)
        h = 1e-3
        C[:, j] = (force(q0, h * e) - force(q0, -h * e)) / (2 * h)
    Minv = np.linalg.inv(M)
    return np.block([[np.zeros((d, d)), np.eye(d)], [-Minv @ K, -Minv @ C]])


def match_error(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance in an optimal-ish greedy matching of two eigenvalue sets."""
    rest = list(b)
    worst = 0.0
    for z in sorted(a, key=lambda v: (v.real, v.imag)):
        k = int(np.argmin([abs(z - w) for w in rest]))
        worst = max(worst, abs(z - rest.pop(k)))
    return worst


# -- cross-method -----------------------------------------------------------------------------


@pytest.mark.parametrize("w", [1.0, 3.0, 0.5])
@pytest.mark.parametrize("n", [2, 3])
def test_cross_eigenvalues_vs_numpy(paper: abbsim.Params, w: float, n: int) -> None:
    p = paper.replace(omega_ratio=w, n_balls=n)
    rep = abbsim.stability(p)
    assert rep.eigenvalues.dtype == np.complex128 and rep.eigenvalues.shape == (2 * n + 8,)
    ev_np = np.linalg.eigvals(numpy_state_matrix(nondimensional(p)))
    err = match_error(rep.eigenvalues / p.omega0, ev_np)
    assert err < 1e-10, err
    # the abscissa is the largest real part once the structural zeros are set aside
    nonzero = [z for z in rep.eigenvalues if z != 0]
    assert rep.abscissa == pytest.approx(max(z.real for z in nonzero), abs=1e-10 * p.omega0)


def test_cross_char_poly_roots_vs_numpy(paper: abbsim.Params) -> None:
    p = paper.replace(omega_ratio=3.0)
    rep = abbsim.stability(p)
    roots = np.roots(rep.char_poly[::-1])
    assert match_error(roots, rep.eigenvalues / p.omega0) < 1e-8


def test_cross_natural_frequencies_vs_numpy(paper: abbsim.Params) -> None:
    for p in (paper, paper.replace(length_ratio=2.0, inertia_ratio=0.1)):
        EI, L = p.EI, p.L
        K = 2 * EI / L**3 * np.array([[6, -3 * L], [-3 * L, 2 * L**2]])
        Mm = np.diag([p.M, p.J])
        w2 = np.sort(np.linalg.eigvals(np.linalg.solve(Mm, K)).real)
        w1, w2b = abbsim.natural_frequencies(p)
        assert w1 == pytest.approx(math.sqrt(w2[0]), rel=1e-12)
        assert w2b == pytest.approx(math.sqrt(w2[1]), rel=1e-12)


# -- literature -------------------------------------------------------------------------------


@pytest.mark.parametrize("w, verdict", [(0.5, "unstable"), (1.0, "unstable"), (3.0, "stable")])
def test_literature_paper_speeds(paper: abbsim.Params, w: float, verdict: str) -> None:
    rep = abbsim.stability(paper.replace(omega_ratio=w))
    assert rep.verdict == verdict and rep.routh_hurwitz == verdict
    assert rep.stable is (verdict == "stable")
    assert abbsim._abbsim._verdict_fast(paper.replace(omega_ratio=w))[0] == verdict


def test_literature_balanced_angles(paper: abbsim.Params) -> None:
    np.testing.assert_allclose(np.degrees(abbsim.balanced_equilibrium(paper)), [120, -120], rtol=1e-13)


def test_literature_no_equilibrium(paper: abbsim.Params) -> None:
    p = paper.replace(eccentricity_ratio=0.025)  # 2 m/M = 0.02 < eps/R
    with pytest.raises(abbsim.NoEquilibriumError, match="imbalance"):
        abbsim.balanced_equilibrium(p)
    rep = abbsim.stability(p)
    assert rep.verdict == "no_equilibrium" and math.isnan(rep.abscissa) and not rep.stable
    assert rep.eigenvalues.shape == (0,)


def test_literature_half_speed_settles_to_balls_together(paper: abbsim.Params) -> None:
    eqs = abbsim.unbalanced_equilibria(paper.replace(omega_ratio=0.5))
    stable = [e for e in eqs if e.stable]
    assert len(stable) == 1
    s = stable[0]
    assert s.phi[0] == pytest.approx(s.phi[1], abs=1e-9)
    assert s.r > 0 and s.abscissa < 0
    assert s.q.shape == (6,) and s.q[0] == pytest.approx(s.r * math.cos(s.psi))


# -- API --------------------------------------------------------------------------------------


def test_results_are_frozen_and_readable(paper: abbsim.Params) -> None:
    rep = abbsim.stability(paper)
    with pytest.raises(AttributeError):
        rep.verdict = "stable"  # type: ignore[misc]
    assert "verdict='unstable'" in repr(rep)
    e = abbsim.unbalanced_equilibria(paper.replace(omega_ratio=0.5))[0]
    with pytest.raises(AttributeError):
        e.r = 0.0  # type: ignore[misc]
    assert repr(e).startswith("UnbalancedEquilibrium(r=")
    assert rep.char_poly.shape == (13,) and rep.char_poly[-1] == 1.0
    assert rep.equilibrium.shape == (6,) and rep.structural_zeros == 0


def test_onset_speeds(paper: abbsim.Params) -> None:
    speeds = abbsim.onset_speeds(paper)
    trans = abbsim.onset_transitions(paper, omega_ratio=(0.0, 5.0))
    assert speeds == [w for w, _, _ in trans] and len(speeds) >= 1
    for w, below, above in trans:
        assert abbsim.stability(paper.replace(omega_ratio=w * (1 - 3e-9))).verdict == below
        assert abbsim.stability(paper.replace(omega_ratio=w * (1 + 3e-9))).verdict == above
    assert abbsim.onset_speeds(paper, omega_ratio=(2.0, 5.0)) == []


@pytest.mark.parametrize(
    "rng, match",
    [((1.0, 1.0), "range end"), ((-1.0, 2.0), "range start"), ((0.0, float("nan")), "range end"), ("ab", "pair"), ((1.0,), "pair")],
)
def test_onset_bad_ranges(paper: abbsim.Params, rng: object, match: str) -> None:
    with pytest.raises(abbsim.ParameterError, match=match):
        abbsim.onset_speeds(paper, omega_ratio=rng)  # type: ignore[arg-type]


def test_not_params_is_a_parameter_error() -> None:
    with pytest.raises(abbsim.ParameterError, match="Params"):
        abbsim.stability("paper")  # type: ignore[arg-type]


# -- property ---------------------------------------------------------------------------------

ratios = st.fixed_dictionaries(
    {
        "omega_ratio": st.floats(0.0, 6.0),
        "mass_ratio": st.floats(1e-4, 0.2),
        "eccentricity_ratio": st.floats(0.0, 0.1),
        "drag_ratio": st.floats(0.0, 1.0),
        "zeta_t": st.floats(0.0, 0.3),
        "zeta_r": st.floats(0.0, 0.3),
        "length_ratio": st.floats(0.3, 3.0),
        "polar_inertia_ratio": st.floats(0.05, 1.0),
    }
)


@settings(max_examples=150, deadline=None)
@given(r=ratios, n=st.integers(1, 6))
def test_property_stability_is_a_result_and_fast_agrees(r: dict[str, float], n: int) -> None:
    p = abbsim.Params.paper().replace(n_balls=n, **r)
    rep = abbsim.stability(p)
    assert rep.verdict in ("stable", "unstable", "marginal", "no_equilibrium")
    if rep.verdict == "no_equilibrium":
        assert math.isnan(rep.abscissa)
    else:
        assert math.isfinite(rep.abscissa)
        assert np.isfinite(rep.eigenvalues).all() and rep.eigenvalues.shape == (2 * n + 8,)
        if rep.routh_hurwitz is not None:
            assert rep.routh_hurwitz == rep.verdict
    assert abbsim._abbsim._verdict_fast(p)[0] == rep.verdict


@settings(max_examples=40, deadline=None)
@given(r=ratios, n=st.integers(1, 4))
def test_property_unbalanced_equilibria_are_equilibria(r: dict[str, float], n: int) -> None:
    p = abbsim.Params.paper().replace(n_balls=n, **r)
    eqs = abbsim.unbalanced_equilibria(p)
    scale = p.M * p.eps * p.omega**2 + 12 * p.EI / p.L**3 * p.R + p.m * p.R * p.omega**2
    for e in eqs:
        assert e.r > 0 and math.isfinite(e.abscissa) and e.stable == (e.abscissa < 0)
        _, N = abbsim.eom(p, e.q, np.zeros(p.ndof))
        assert np.abs(N).max() <= 1e-9 * scale


def test_cross_time_response_settles_to_the_stable_unbalanced_state(paper: abbsim.Params) -> None:
    """Consistency of the two halves (issue 5): the omega/omega0 = 0.5 response from the paper's
    initial state settles to the stable unbalanced equilibrium, to 1e-6 relative. The slowest
    mode decays at 1.73 rad/s, so 15 s leaves ~1e-11 of the initial offset."""
    p = paper.replace(omega_ratio=0.5)
    sol = abbsim.simulate(p, t_end=15.0)
    assert sol.success
    final = np.array([sol.x[-1], sol.y[-1], sol.alpha[-1], sol.beta[-1]])
    phi = np.sort(np.angle(np.exp(1j * sol.phi[:, -1])))[::-1]
    (s,) = [e for e in abbsim.unbalanced_equilibria(p) if e.stable]
    np.testing.assert_allclose(final, s.q[:4], rtol=1e-6, atol=1e-6 * np.abs(s.q[:4]).max())
    np.testing.assert_allclose(phi, s.phi, rtol=1e-6)
