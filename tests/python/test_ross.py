"""A finite-element rotor from ROSS (ross-rotordynamics): the committed fixture, the reader
``abbsim._ross.ross_matrices``, and abbsim's core against ROSS's own results.

Three groups:

* (a) fixture-only, always run (no ROSS): the matrices of tests/fixtures/ross_rotor.npz
  (made by tests/fixtures/make_ross_fixture.py under ROSS) have the structure they should, the
  tilt sign is the right-handed one, and their eigenvalues reproduce ROSS's recorded
  ``run_modal`` and ``run_campbell`` results: this checks the reduction to the lateral DOFs and
  ROSS's conventions (where and with which sign ``Omega G`` enters) independently of abbsim's
  core. Cross-method.
* (b) ROSS: the reader on freshly built ROSS rotors (the fixture's and its speed-dependent and
  anisotropic variants); run only where ROSS imports (scripts/test_ross.sh sets that up).
* (c) abbsim's core: ``abbsim.Rotor.from_matrices`` (from the fixture, always run) and
  ``from_ross`` (ROSS only) with ``abbsim.campbell`` and ``abbsim.natural_frequencies``
  against ROSS to 1e-6 relative.

Every test that needs ROSS itself takes the ``ross`` fixture, which skips with the reason
``NO_ROSS`` where ``import ross`` fails (ROSS 3.x needs CPython >= 3.13).
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest
import scipy.linalg as sla

import abbsim
from abbsim import _ross

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "fixtures" / "ross_rotor.npz"
GENERATOR = ROOT / "tests" / "fixtures" / "make_ross_fixture.py"
RTOL = 1e-6  # the tolerance against ROSS (agreement found: ~2e-12)
NO_ROSS = "ROSS (ross-rotordynamics, CPython >= 3.13) is not importable here: scripts/test_ross.sh runs these"


@pytest.fixture(scope="module")
def fx() -> dict[str, Any]:
    with np.load(FIXTURE, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _eig(M: np.ndarray, C: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues with Im > 0 (ascending Im) and their eigenvectors' displacement part, of the
    first-order form of ``M q'' + C q' + K q = 0``: ``[[0, I], [-M^-1 K, -M^-1 C]]``."""
    n = M.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam, v = np.linalg.eig(a)
    keep = lam.imag > 0
    lam, v = lam[keep], v[:n, keep]
    order = np.argsort(lam.imag, kind="stable")
    return lam[order], v[:, order]


def _log_dec(lam: np.ndarray) -> np.ndarray:
    """ROSS's log decrement ``2 pi zeta / sqrt(1 - zeta^2)``, ``zeta = -Re / |lambda|``, which
    is ``-2 pi Re(lambda) / Im(lambda)``."""
    return -2.0 * np.pi * lam.real / lam.imag


def _whirl(v: np.ndarray, layout: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Whirl of each mode ``q ~ v exp(lambda t)`` (Im lambda > 0) from the orbits of the node
    translations: forward (0.0, turning from x to y like the spin) when
    ``sum_n Im(conj(x_n) y_n) < 0``, else backward (1.0); and how far each mode is from a
    circular one (0: every node's orbit a circle, ``y_n = -i x_n`` forward or ``+i x_n``
    backward)."""
    x, y = v[layout[:, 0]], v[layout[:, 1]]
    s = np.sum(np.imag(np.conj(x) * y), axis=0)
    norm = np.linalg.norm(np.vstack([x, y]), axis=0)
    circ = np.minimum(np.linalg.norm(y + 1j * x, axis=0), np.linalg.norm(y - 1j * x, axis=0)) / norm
    return np.where(s < 0.0, 0.0, 1.0), circ


# ---------------------------------------------------------------------------------------------
# (a) the fixture alone
# ---------------------------------------------------------------------------------------------


def test_fixture_is_small_and_says_where_it_comes_from(fx: dict[str, Any]) -> None:
    assert FIXTURE.stat().st_size < 300_000
    assert str(fx["ross_version"]).startswith("3."), fx["ross_version"]
    d = json.loads(str(fx["description"]))
    assert d["generator"] == "tests/fixtures/make_ross_fixture.py"
    assert fx["M"].shape == (28, 28) and fx["speeds"].shape == (6,)


def test_fixture_matrices_symmetric_skew_and_definite(fx: dict[str, Any]) -> None:
    M, K, C, G = fx["M"], fx["K"], fx["C"], fx["G"]
    for name, a, sign in (("M", M, 1), ("K", K, 1), ("C", C, 1), ("G", G, -1)):
        assert np.isfinite(a).all(), name
        scale = np.abs(a).max()
        assert scale > 0, name
        assert np.abs(a - sign * a.T).max() <= 1e-14 * scale, name
    assert np.linalg.eigvalsh(M).min() > 0.0  # positive definite: a mass matrix
    assert np.linalg.eigvalsh(K).min() > 0.0  # the bearings ground every lateral rigid-body mode
    assert np.linalg.eigvalsh(C).min() >= -1e-12 * np.abs(C).max()  # bearing dampers: semidefinite
    # the bearing damping sits on the bearing nodes' translations only
    lay = fx["layout"]
    bearing_xy = {int(i) for b in fx["bearing_nodes"] for i in lay[list(fx["nodes"]).index(b), :2]}
    rows = {int(i) for i in np.nonzero(np.abs(C).sum(axis=1))[0]}
    assert rows == bearing_xy


def test_fixture_node_layout(fx: dict[str, Any]) -> None:
    nodes, lay, z = fx["nodes"], fx["layout"], fx["node_positions"]
    assert nodes.tolist() == list(range(7)) and lay.shape == (7, 4)
    assert sorted(lay.ravel().tolist()) == list(range(28))  # every DOF once, every node tilts
    assert np.all(np.diff(z) > 0) and z[0] == 0.0
    assert set(fx["disk_nodes"].tolist()) <= set(nodes.tolist())
    assert set(fx["bearing_nodes"].tolist()) <= set(nodes.tolist())
    # ROSS's order per node: x, y, alpha, beta
    assert lay.tolist() == np.arange(28).reshape(7, 4).tolist()
    # a disk's node carries its mass on x and y and its transverse inertia on both tilts
    d = json.loads(str(fx["description"]))
    i = int(fx["disk_nodes"][0])
    shaft_only = fx["M"][lay[i, 0], lay[i, 0]] - d["disk_mass"][0]
    assert 0.0 < shaft_only < 0.2 * d["disk_mass"][0]


def test_fixture_axisymmetric(fx: dict[str, Any]) -> None:
    rep = _ross.axisymmetry({k: fx[k] for k in "MKCG"}, fx["layout"], fx["nodes"])
    assert rep["axisymmetric"], rep
    assert max(rep["violation"].values()) <= 1e-14


def test_fixture_tilt_sign_is_right_handed(fx: dict[str, Any]) -> None:
    """A rigid tilt ``beta`` about y moves the node at z by ``x = +z beta`` (and a tilt
    ``alpha`` about x by ``y = -z alpha``): then the shaft's elastic forces vanish and ``K``
    acts only through the bearings (``k z`` at a bearing's translation). With the opposite sign
    (``x = -z beta``) the shaft is bent and every node feels it."""
    K, lay, z = fx["K"], fx["layout"], fx["node_positions"]
    k_b = 1e6
    bearings = {int(b) for b in fx["bearing_nodes"]}
    for tilt, trans, sign in ((3, 0, 1.0), (2, 1, -1.0)):  # beta -> x = +z; alpha -> y = -z
        v = np.zeros(28)
        v[lay[:, tilt]] = 1.0
        v[lay[:, trans]] = sign * z
        f = K @ v
        expect = np.zeros(28)
        for n in bearings:
            expect[lay[n, trans]] = k_b * sign * z[n]
        scale = np.abs(K).max() * np.abs(v).max()
        assert np.abs(f - expect).max() <= 1e-12 * scale
        v[lay[:, trans]] = -sign * z  # the left-handed reading bends the shaft
        assert np.abs(K @ v - 0.0).max() > 1e-3 * scale


def test_fixture_undamped_natural_frequencies_equal_ross_at_rest(fx: dict[str, Any]) -> None:
    """``sqrt(eig(K, M))`` against ROSS's ``run_modal(0)`` of the rotor without bearing damping
    (then ROSS's ``wn = |lambda|`` and ``wd = Im lambda`` are both the undamped natural
    frequencies)."""
    w = np.sqrt(sla.eigh(fx["K"], fx["M"], eigvals_only=True))
    ross = np.sort(fx["rest_undamped_wn"])
    np.testing.assert_allclose(w, ross, rtol=RTOL, atol=0.0)
    assert np.abs(w - ross).max() / ross.min() < 1e-9  # what is found: ~1e-11 of the lowest


@pytest.mark.parametrize("i", range(6))
def test_fixture_eigenvalues_equal_ross_modal(fx: dict[str, Any], i: int) -> None:
    """The stationary-frame eigenvalues of ``(M, C + Omega G, K)`` equal ROSS's ``run_modal``
    at each recorded speed: ``wd`` (damped natural frequency, ``Im lambda``), ``wn``
    (``|lambda|``) and the log decrement, every one of the 28 lateral modes."""
    w = float(fx["speeds"][i])
    lam, _ = _eig(fx["M"], fx["C"] + w * fx["G"], fx["K"])
    assert len(lam) == 28
    np.testing.assert_allclose(lam.imag, fx["modal_wd"][i], rtol=RTOL, atol=0.0)
    np.testing.assert_allclose(np.abs(lam), fx["modal_wn"][i], rtol=RTOL, atol=0.0)
    np.testing.assert_allclose(_log_dec(lam), fx["modal_log_dec"][i], rtol=RTOL, atol=1e-9)
    np.testing.assert_allclose(lam, fx["modal_evalues"][i], rtol=RTOL, atol=0.0)


def test_fixture_gyroscopic_term_enters_with_plus_omega(fx: dict[str, Any]) -> None:
    """The eigenvalues alone cannot tell ``+Omega G`` from ``-Omega G`` (mirroring y maps one
    onto the other, forward onto backward); the whirl directions can. With ``C + Omega G`` our
    orbit directions equal ROSS's Forward/Backward labels at every speed > 0, with
    ``C - Omega G`` they are all opposite. ROSS labels some modes "Mixed": its rule calls a
    mode mixed when any node's orbit turns the other way, and at a node of rounding-level
    amplitude (the midspan node 3 of the symmetric rotor's antisymmetric modes) that is noise;
    each of those modes is circular here (isotropic rotor), so they are checked for that."""
    lay = fx["layout"]
    checked = 0
    for i, w in enumerate(fx["speeds"]):
        if w == 0.0:
            continue  # at rest every frequency is double and the labels arbitrary, in both codes
        ross = fx["modal_whirl"][i]
        fb = (ross == 0.0) | (ross == 1.0)
        assert fb.sum() >= 14, ross
        lam, v = _eig(fx["M"], fx["C"] + w * fx["G"], fx["K"])
        ours, circ = _whirl(v, lay)
        assert np.array_equal(ours[fb], ross[fb]), (w, ours, ross)
        assert circ.max() < 1e-8
        _, v_neg = _eig(fx["M"], fx["C"] - w * fx["G"], fx["K"])
        wrong, _ = _whirl(v_neg, lay)
        assert np.all(wrong[fb] != ross[fb])
        checked += int(fb.sum())
    assert checked >= 5 * 14
    # the physics of +Omega G: the first forward line rises with speed, the first backward falls
    f0 = [fx["modal_wd"][i][fx["modal_whirl"][i] == 0.0][0] for i in range(1, 6)]
    b0 = [fx["modal_wd"][i][fx["modal_whirl"][i] == 1.0][0] for i in range(1, 6)]
    assert np.all(np.diff(f0) > 0) and np.all(np.diff(b0) < 0)


@pytest.mark.parametrize("i", range(6))
def test_fixture_eigenvalues_equal_ross_campbell(fx: dict[str, Any], i: int) -> None:
    """ROSS's ``run_campbell`` (ARPACK, MAC-tracked columns) lists, besides the torsional mode
    that abbsim's lateral matrices do not have, the lowest lateral modes: their frequencies and
    log decrements equal our lowest eigenvalues; Forward/Backward labels agree (speed > 0)."""
    w = float(fx["speeds"][i])
    lateral = fx["campbell_mode_type"][i] == 0
    assert 1 <= (~lateral).sum() <= 2 and lateral.sum() >= 8  # one torsional line here
    wd, ld, wh = (fx[k][i][lateral] for k in ("campbell_wd", "campbell_log_dec", "campbell_whirl"))
    order = np.argsort(wd, kind="stable")
    wd, ld, wh = wd[order], ld[order], wh[order]
    lam, v = _eig(fx["M"], fx["C"] + w * fx["G"], fx["K"])
    m = len(wd)
    np.testing.assert_allclose(wd, lam.imag[:m], rtol=RTOL, atol=0.0)
    np.testing.assert_allclose(ld, _log_dec(lam[:m]), rtol=RTOL, atol=1e-9)
    if w > 0.0:
        ours, _ = _whirl(v[:, :m], fx["layout"])
        fb = (wh == 0.0) | (wh == 1.0)
        assert fb.sum() >= m // 2 and np.array_equal(ours[fb], wh[fb])


# ---------------------------------------------------------------------------------------------
# (b) ROSS: the reader on rotors built afresh
# ---------------------------------------------------------------------------------------------


def _generator() -> ModuleType:
    name = "abbsim_make_ross_fixture"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, GENERATOR)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def ross() -> ModuleType:
    return pytest.importorskip("ross", reason=NO_ROSS)


@pytest.fixture(scope="module")
def build(ross: ModuleType) -> Any:
    return _generator().build_rotor


def _lateral_ross_modal(rotor: Any, speed: float) -> np.ndarray:
    """ROSS's lateral eigenvalues (Im > 0, ascending) at ``speed``, every one (scipy eig)."""
    with np.errstate(all="ignore"):
        modal = rotor.run_modal(speed=speed, num_modes=2 * rotor.ndof, sparse=False)
    lat = _generator().lateral_modes(modal)
    return np.asarray(lat["evalues"])


def test_ross_matrices_equal_the_fixture(build: Any, fx: dict[str, Any]) -> None:
    d = _ross.ross_matrices(build("isotropic"))
    same_version = d["ross_version"] == str(fx["ross_version"])
    for k in "MKCG":
        scale = np.abs(fx[k]).max()
        err = np.abs(d[k] - fx[k]).max() / scale
        # ROSS sums its elements in set order (object ids), so the rounding differs run to run
        assert err <= (1e-14 if same_version else 1e-12), (k, err, d["ross_version"], str(fx["ross_version"]))
    assert np.array_equal(d["nodes"], fx["nodes"]) and np.array_equal(d["layout"], fx["layout"])
    np.testing.assert_array_equal(d["node_positions"], fx["node_positions"])
    assert d["dofs"][:8] == ["x_0", "y_0", "alpha_0", "beta_0", "x_1", "y_1", "alpha_1", "beta_1"]
    assert d["ross_dofs"][:8].tolist() == [0, 1, 3, 4, 6, 7, 9, 10]
    assert d["axisymmetric"] is True and d["speed"] is None
    assert not d["C_rotor"].any()  # no rotor damping: C is the bearings'


def test_ross_matrices_speed_dependent_bearing_refused(build: Any) -> None:
    rotor = build("speed_dependent")
    with pytest.raises(abbsim.ParameterError, match=r"BearingElement 'speed-dependent' at node 6.*kxx, kyy.*speed=") as e:
        _ross.ross_matrices(rotor)
    assert "speed-dependent" in str(e.value)


def test_ross_matrices_speed_dependent_bearing_at_a_speed(build: Any) -> None:
    """With ``speed=w`` the bearings are taken at w, as ROSS's ``run_modal(speed=w)`` does: the
    eigenvalues of the matrices equal ROSS's there, and differ from those at another speed."""
    rotor = build("speed_dependent")
    w = 500.0
    d = _ross.ross_matrices(rotor, speed=w)
    assert d["speed"] == w and d["axisymmetric"]
    i6 = d["layout"][6, 0]
    assert d["K"][i6, i6] == pytest.approx(float(rotor.K(w)[36, 36]), rel=1e-15)
    lam, _ = _eig(d["M"], d["C"] + w * d["G"], d["K"])
    ross_lam = _lateral_ross_modal(rotor, w)
    np.testing.assert_allclose(lam, ross_lam, rtol=RTOL, atol=0.0)
    d0 = _ross.ross_matrices(rotor, speed=0.0)  # kxx = 1e6 at rest, 1.2e6 at 500 rad/s
    assert d["K"][i6, i6] - d0["K"][i6, i6] == pytest.approx(0.2e6, rel=1e-9)


def test_ross_matrices_reports_anisotropy(build: Any) -> None:
    d = _ross.ross_matrices(build("anisotropic"))
    rep = d["axisymmetry"]
    assert d["axisymmetric"] is False and rep["axisymmetric"] is False
    node, dof, v = rep["worst"]["K"]
    assert node == 6 and dof in ("x", "y")
    assert v == pytest.approx(0.2e6 / np.abs(d["K"]).max(), rel=1e-12)  # kxx - kyy, relative
    assert rep["violation"]["M"] == rep["violation"]["G"] == rep["violation"]["C"] == 0.0


def test_ross_beam_element_tilt_sign_cantilever(ross: ModuleType) -> None:
    """ROSS's own beam element (Euler-Bernoulli), clamped at node 0, loaded at node 1:
    ``F_x`` gives ``x1 = F L^3/(3 EI)`` and ``beta1 = +F L^2/(2 EI)``; ``F_y`` gives
    ``y1 = F L^3/(3 EI)`` and ``alpha1 = -F L^2/(2 EI)``: ``beta = dx/dz``,
    ``alpha = -dy/dz``, the right-handed convention (abbsim's ``ia = alpha``, ``ib = beta``)."""
    from ross.materials import steel

    L, d = 0.5, 0.05
    el = ross.ShaftElement(L, 0.0, d, material=steel, shear_effects=False, rotary_inertia=False, gyroscopic=False)
    dof = el.dof_mapping()
    free = [dof[k] for k in ("x_1", "y_1", "alpha_1", "beta_1")]
    K = np.asarray(el.K())[np.ix_(free, free)]
    EI = steel.E * np.pi * d**4 / 64
    F = 1.0
    x1, y1, a1, b1 = np.linalg.solve(K, [F, 0.0, 0.0, 0.0])
    assert x1 == pytest.approx(F * L**3 / (3 * EI), rel=1e-12) and y1 == 0.0 and a1 == 0.0
    assert b1 == pytest.approx(F * L**2 / (2 * EI), rel=1e-12)
    x1, y1, a1, b1 = np.linalg.solve(K, [0.0, F, 0.0, 0.0])
    assert y1 == pytest.approx(F * L**3 / (3 * EI), rel=1e-12) and x1 == 0.0 and b1 == 0.0
    assert a1 == pytest.approx(-F * L**2 / (2 * EI), rel=1e-12)


def test_ross_disk_gyroscopic_sign(ross: ModuleType) -> None:
    """A disk's ``G[alpha, beta] = +Ip``: ``Id alpha'' + Omega Ip beta' = M_x``, the angular
    momentum of a spin Omega > 0 about +z (from x to y), entering ROSS's ``C + speed G``."""
    disk = ross.DiskElement(n=0, m=1.0, Id=0.1, Ip=0.3)
    G, m = np.asarray(disk.G()), disk.dof_mapping()
    assert G[m["alpha_0"], m["beta_0"]] == 0.3 and G[m["beta_0"], m["alpha_0"]] == -0.3
    rotor = _generator().build_rotor("isotropic")
    A = rotor.A(speed=100.0)
    n = rotor.ndof
    np.testing.assert_allclose(
        A[n:, n:], -np.linalg.solve(rotor.M(100.0), rotor.C(100.0) + 100.0 * rotor.G()), rtol=1e-12, atol=1e-9
    )


def test_ross_matrices_support_node(ross: ModuleType) -> None:
    """A bearing on a support (``n_link`` to a point mass on its own bearing): the support node
    has x and y only (layout ``[ix, iy, -1, -1]``), and the eigenvalues still equal ROSS's."""
    from ross.materials import steel

    shaft = [ross.ShaftElement(0.25, 0.0, 0.05, material=steel) for _ in range(4)]
    disk = [ross.DiskElement.from_geometry(n=2, material=steel, width=0.07, i_d=0.05, o_d=0.28)]
    bearings = [
        ross.BearingElement(n=0, kxx=1e6, cxx=300.0),
        ross.BearingElement(n=4, kxx=1e6, cxx=100.0, n_link=5),
        ross.BearingElement(n=5, kxx=5e6, cxx=500.0),
    ]
    rotor = ross.Rotor(shaft, disk, bearings, point_mass_elements=[ross.PointMass(n=5, m=8.0)])
    d = _ross.ross_matrices(rotor)
    assert d["nodes"].tolist() == [0, 1, 2, 3, 4, 5]
    row = d["layout"][5]
    assert row[2] == row[3] == -1 and row[0] >= 0 and np.isnan(d["node_positions"][5])
    assert d["M"][row[0], row[0]] == 8.0 and d["M"].shape == (22, 22)
    assert d["axisymmetric"]
    w = 300.0
    lam, _ = _eig(d["M"], d["C"] + w * d["G"], d["K"])
    np.testing.assert_allclose(lam, _lateral_ross_modal(rotor, w), rtol=RTOL, atol=0.0)


def test_ross_matrices_bad_input(build: Any) -> None:
    with pytest.raises(abbsim.ParameterError, match="`rotor`.*ross.Rotor"):
        _ross.ross_matrices(np.eye(4))
    rotor = build("isotropic")
    for bad in (-1.0, float("nan"), float("inf"), "fast", True):
        with pytest.raises(abbsim.ParameterError, match="`speed`"):
            _ross.ross_matrices(rotor, speed=bad)  # type: ignore[arg-type]


# ---------------------------------------------------------------------------------------------
# (c) abbsim's core against ROSS (Rotor.from_matrices / from_ross, campbell on the rotor alone)
# ---------------------------------------------------------------------------------------------


def _core_rotor_from_fixture(fx: dict[str, Any]) -> abbsim.Rotor:
    nodes = {int(n): [int(i) for i in row] for n, row in zip(fx["nodes"], fx["layout"])}
    return abbsim.Rotor.from_matrices(M=fx["M"], K=fx["K"], C=fx["C"], G=fx["G"], nodes=nodes)


def _core_campbell(rotor: abbsim.Rotor, speeds: np.ndarray) -> abbsim.Campbell:
    system = abbsim.System(rotor, [], [])
    return abbsim.campbell(system, omega=np.asarray(speeds, dtype=float))


def _core_natural_frequencies(rotor: abbsim.Rotor) -> np.ndarray:
    system = abbsim.System(rotor, [], [])
    return np.sort(np.asarray(abbsim.natural_frequencies(system), dtype=float).ravel())


def _assert_campbell_equals_ross(
    c: Any, wd: np.ndarray, ld: np.ndarray, whirl: np.ndarray, log_dec: bool = True
) -> None:
    """abbsim's Campbell (``frequency`` ascending per speed, ``whirl`` names) against ROSS's
    lateral modes (ascending ``wd``); whirl only where ROSS says Forward/Backward, speed > 0;
    the log decrements too unless ``log_dec`` is False."""
    k, n = wd.shape
    f = np.asarray(c.frequency)
    assert f.shape == (k, n), f.shape
    np.testing.assert_allclose(f, wd, rtol=RTOL, atol=0.0)
    if log_dec:
        np.testing.assert_allclose(np.asarray(c.log_dec), ld, rtol=RTOL, atol=1e-9)
    names = np.asarray(c.whirl)
    for i in range(1, k):
        fb = (whirl[i] == 0.0) | (whirl[i] == 1.0)
        expect = np.where(whirl[i][fb] == 0.0, "forward", "backward")
        assert np.array_equal(names[i][fb], expect), (i, names[i], whirl[i])


def test_core_from_matrices_campbell_frequencies_equal_ross(fx: dict[str, Any]) -> None:
    """Whirl frequencies (1e-6 relative; found: <= 3.3e-7) and whirl directions of abbsim's
    Campbell diagram of the fixture's matrices equal ROSS's ``run_modal`` at its six speeds."""
    c = _core_campbell(_core_rotor_from_fixture(fx), fx["speeds"])
    _assert_campbell_equals_ross(c, fx["modal_wd"], fx["modal_log_dec"], fx["modal_whirl"], log_dec=False)


def test_core_from_matrices_campbell_log_dec_equals_ross(fx: dict[str, Any]) -> None:
    """Log decrements and frequencies as ROSS's (1e-6): the eigen-solve balances the state matrix
    first (its entries span 1e4 ... 3e9; unbalanced, log decrements of ~4e-6 were off by 0.3)."""
    c = _core_campbell(_core_rotor_from_fixture(fx), fx["speeds"])
    _assert_campbell_equals_ross(c, fx["modal_wd"], fx["modal_log_dec"], fx["modal_whirl"])


def test_core_from_matrices_natural_frequencies_equal_ross(fx: dict[str, Any]) -> None:
    """Undamped, at rest: each of ROSS's double frequencies once."""
    w = _core_natural_frequencies(_core_rotor_from_fixture(fx))
    np.testing.assert_allclose(w, np.sort(fx["rest_undamped_wn"])[::2], rtol=RTOL, atol=0.0)


def test_core_from_matrices_takes_anisotropic_supports_and_refuses_an_anisotropic_mass(fx: dict[str, Any]) -> None:
    """Issue 23: a stiffness that differs in the two directions (kyy = 0.8 kxx at node 6, a
    bearing) is taken (the rotor's natural frequencies at rest split: no frequency twice at the
    bearing's modes); a mass that is not round is refused, naming M and the node."""
    K = fx["K"].copy()
    iy = int(fx["layout"][6, 1])
    K[iy, iy] -= 0.2 * _generator().K_BEARING  # the bearing at node 6: kyy = 0.8 kxx
    nodes = {int(n): [int(i) for i in row] for n, row in zip(fx["nodes"], fx["layout"])}
    r = abbsim.Rotor.from_matrices(M=fx["M"], K=K, C=fx["C"], G=fx["G"], nodes=nodes)
    w = _core_natural_frequencies(r)
    iso = _core_natural_frequencies(_core_rotor_from_fixture(fx))
    # every frequency once (the isotropic list has each pair once), the lowest pair split
    assert len(w) == 2 * len(iso) and w[0] > 0.0 and w[1] - w[0] > 1e-4 * w[0], w[:4]
    np.testing.assert_allclose(w[1::2][-3:], iso[-3:], rtol=1e-3)
    M = fx["M"].copy()
    M[iy, iy] *= 1.1
    with pytest.raises(abbsim.ParameterError, match=r"M.*node 6"):
        abbsim.Rotor.from_matrices(M=M, K=fx["K"], C=fx["C"], G=fx["G"], nodes=nodes)


def _live(build: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray]:
    """ROSS's isotropic fixture rotor built afresh, its speeds, lateral eigenvalues and whirl."""
    rotor = build("isotropic")
    speeds = np.array([0.0, 150.0, 400.0, 900.0])
    lam = np.array([_lateral_ross_modal(rotor, float(w)) for w in speeds])
    with np.errstate(all="ignore"):
        whirl = np.array(
            [
                _generator().lateral_modes(rotor.run_modal(speed=float(w), num_modes=2 * rotor.ndof, sparse=False))["whirl"]
                for w in speeds
            ]
        )
    return rotor, speeds, lam, whirl


def test_core_from_ross_campbell_frequencies_equal_live_ross(build: Any) -> None:
    rotor, speeds, lam, whirl = _live(build)
    c = _core_campbell(abbsim.Rotor.from_ross(rotor), speeds)
    _assert_campbell_equals_ross(c, lam.imag, _log_dec(lam), whirl, log_dec=False)


def test_core_from_ross_campbell_log_dec_equals_live_ross(build: Any) -> None:
    rotor, speeds, lam, whirl = _live(build)
    c = _core_campbell(abbsim.Rotor.from_ross(rotor), speeds)
    _assert_campbell_equals_ross(c, lam.imag, _log_dec(lam), whirl)


def test_core_from_ross_node_numbers_and_refusals(build: Any) -> None:
    r = abbsim.Rotor.from_ross(build("isotropic"))
    c = _core_campbell(r, np.array([0.0, 500.0]))
    assert np.asarray(c.frequency).shape == (2, 28)
    with pytest.raises(abbsim.ParameterError, match=r"node 6.*speed="):
        abbsim.Rotor.from_ross(build("speed_dependent"))


def test_core_from_ross_anisotropic_bearing_campbell_equals_live_ross(build: Any) -> None:
    """Anisotropic bearings (issue 23: kyy = 0.8 kxx at node 6) are carried over by
    ``Rotor.from_ross``; abbsim's stationary-frame modes of the rotor alone (exact there) equal
    ROSS's ``run_modal``: frequencies and log decrements (1e-6), whirl where ROSS says forward or
    backward; the split pairs are there (no frequency twice)."""
    rotor = build("anisotropic")
    speeds = np.array([0.0, 150.0, 400.0, 900.0])
    lam = np.array([_lateral_ross_modal(rotor, float(w)) for w in speeds])
    with np.errstate(all="ignore"):
        whirl = np.array(
            [
                _generator().lateral_modes(rotor.run_modal(speed=float(w), num_modes=2 * rotor.ndof, sparse=False))["whirl"]
                for w in speeds
            ]
        )
    c = _core_campbell(abbsim.Rotor.from_ross(rotor), speeds)
    _assert_campbell_equals_ross(c, lam.imag, _log_dec(lam), whirl)
    f = np.asarray(c.frequency)[0]
    assert np.min(np.diff(f[:4])) > 1e-3 * f[0], f[:4]
