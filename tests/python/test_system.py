"""Your own rotor from Python (issue 22): ``abbsim.Rotor`` / ``Balancer`` / ``Imbalance`` /
``System`` and every analysis that takes a ``Params`` taking a ``System``.

* cross-method: each built-in rotor as a System (its stationary-frame matrices through the
  general path) gives its Params results: eigenvalues to 1e-10 of the spectral radius, onset
  speeds to 1e-9 (rad/s), balanced angles, natural frequencies, Campbell diagram, simulation,
  unbalanced equilibria;
* value semantics: pickle, ==, hash, repr, save/load (abbsim-system/1, JSON + npz; TOML read);
* hostile input: each refusal a ParameterError naming what is wrong (never a PanicException);
* the ROSS fixture (tests/fixtures/ross_rotor.npz) as a System with balancers at its disks:
  stability, natural frequencies (= ROSS's), the balanced state with and without residual
  whirl.
"""

from __future__ import annotations

import json
import math
import pickle
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

import abbsim

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "fixtures" / "ross_rotor.npz"


def _presets() -> list[abbsim.Params]:
    out = []
    for w, n in [(0.5, 2), (1.0, 2), (3.0, 2), (2.2, 3), (1.7, 1)]:
        p = abbsim.Params.paper().replace(omega_ratio=w, n_balls=n, polar_inertia_ratio=0.61)
        out += [p, p.replace(rotor="jeffcott")]
    for w in (0.7, 2.0, 4.5):
        out.append(
            abbsim.Params.rodrigues_2011(
                mass_ratio=0.01, eccentricity_ratio=0.005, couple=0.004, imbalance_phase=0.7, drag_ratio=0.05, omega_ratio=w
            )
        )
    return out


PRESETS = _presets()
IDS = [f"{p.rotor}-w{p.omega_ratio:g}-n{p.n_balls}" for p in PRESETS]


def _sorted(ev: np.ndarray) -> np.ndarray:
    return ev[np.lexsort((-ev.imag, -ev.real))]


@pytest.mark.parametrize("p", PRESETS, ids=IDS)
def test_cross_method_preset_as_system_stability_and_balance(p: abbsim.Params) -> None:
    s = p.to_system()
    assert s == abbsim.System.from_params(p)
    a, b = abbsim.stability(p), abbsim.stability(s)
    assert a.verdict == b.verdict and a.structural_zeros == b.structural_zeros
    assert a.eigenvalues.shape == b.eigenvalues.shape
    radius = np.abs(a.eigenvalues).max()
    assert np.abs(_sorted(a.eigenvalues) - _sorted(b.eigenvalues)).max() <= 1e-10 * radius
    try:
        phi = abbsim.balanced_equilibrium(p)
    except abbsim.NoEquilibriumError:
        with pytest.raises(abbsim.NoEquilibriumError):
            abbsim.balanced_equilibrium(s)
        return
    bal = abbsim.balanced_equilibrium(s)
    assert isinstance(bal, abbsim.BalancedState)
    np.testing.assert_allclose(bal.phi, phi, rtol=0, atol=1e-12)
    assert bal.residual_whirl == 0.0 and not bal.rotor.any()  # the imbalance in the balls' plane


@pytest.mark.parametrize("p", PRESETS, ids=IDS)
def test_cross_method_preset_as_system_frequencies_campbell_simulation(p: abbsim.Params) -> None:
    s = p.to_system()
    wp, ws = abbsim.natural_frequencies(p), abbsim.natural_frequencies(s)
    assert isinstance(ws, np.ndarray)
    np.testing.assert_allclose(ws[: len(wp)], sorted(set(wp)) if len(ws) < 2 else wp, rtol=1e-12)
    speeds = np.array([0.0, 0.3, 1.1]) * p.omega0
    ca, cb = abbsim.campbell(p, omega=speeds), abbsim.campbell(s, omega=speeds)
    np.testing.assert_allclose(cb.frequency, ca.frequency, rtol=1e-10, atol=1e-10)
    assert np.array_equal(ca.whirl, cb.whirl)
    t = np.array([0.0, 0.01, 0.02])
    sa = abbsim.simulate(p, 0.02, method="dop853", rtol=1e-11, atol=1e-14, t_eval=t)
    sb = abbsim.simulate(s, 0.02, method="dop853", rtol=1e-11, atol=1e-14, t_eval=t)
    assert sb.success and sb.q.shape == sa.q.shape and sb.rotor_ndof == sa.rotor_ndof
    np.testing.assert_allclose(sb.q, sa.q, rtol=1e-8, atol=1e-14)
    np.testing.assert_allclose(sb.torque, sa.torque, rtol=1e-8, atol=1e-15)


def test_cross_method_simulation_with_a_spin_ramp() -> None:
    p = abbsim.Params.paper().replace(omega_ratio=2.0)
    s = p.to_system()
    spin = abbsim.Spin.ramp(0.5 * p.omega0, 2.5 * p.omega0, 0.02)
    t = np.linspace(0.0, 0.02, 5)
    a = abbsim.simulate(p, 0.02, method="dop853", rtol=1e-11, atol=1e-14, t_eval=t, spin=spin)
    b = abbsim.simulate(s, 0.02, method="dop853", rtol=1e-11, atol=1e-14, t_eval=t, spin=spin)
    np.testing.assert_allclose(b.q, a.q, rtol=1e-8, atol=1e-14)
    np.testing.assert_array_equal(b.omega, a.omega)
    np.testing.assert_allclose(b.torque, a.torque, rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("p", [abbsim.Params.paper(), abbsim.Params.paper().replace(rotor="jeffcott")], ids=str)
def test_cross_method_onset_speeds_of_a_preset_as_system(p: abbsim.Params) -> None:
    """The onset speeds in rad/s, to 1e-9 relative: each scan runs in its own frequency unit
    (p.omega0, s.omega0) over the same range in rad/s and bisects to a bracket below 1e-9
    relative, reporting its midpoint, so the two differ by at most 1e-9."""
    s = p.to_system()
    a = abbsim.onset_transitions(p, (0.0, 5.0))
    b = abbsim.onset_transitions(s, (0.0, 5.0 * p.omega0 / s.omega0))
    assert len(a) == len(b) >= 1
    for (wa, fa, ta), (wb, fb, tb) in zip(a, b):
        assert (fa, ta) == (fb, tb)
        assert abs(wa * p.omega0 - wb * s.omega0) <= 1e-9 * wa * p.omega0


def test_cross_method_unbalanced_equilibria_and_critical_speeds() -> None:
    p = abbsim.Params.paper().replace(omega_ratio=0.5)
    s = p.to_system()
    ua, ub = abbsim.unbalanced_equilibria(p), abbsim.unbalanced_equilibria(s)
    assert len(ua) == len(ub) >= 1
    for x, y in zip(ua, ub):
        assert abs(x.r - y.r) <= 1e-7 * x.r and x.stable == y.stable
    q = abbsim.Params.paper().replace(c_t=0.0, c_r=0.0)
    ca = abbsim.critical_speeds(q, (0.0, 5.0))
    cb = abbsim.critical_speeds(q.to_system(), (0.0, 5.0 * q.omega0 / q.to_system().omega0))
    np.testing.assert_allclose(cb, ca, rtol=1e-9)


# ---------------------------------------------------------------------------------------------
# value semantics
# ---------------------------------------------------------------------------------------------


def _two_plane_system() -> abbsim.System:
    """The rigid two-plane preset with its scales changed: two balancers, tilt_terms False."""
    p = abbsim.Params.rodrigues_2011(
        mass_ratio=0.01, eccentricity_ratio=0.005, couple=0.004, imbalance_phase=0.7, drag_ratio=0.05, omega_ratio=2.0
    )
    return p.to_system().replace(**{"rotor.K": 1.25, "rotor.C": 0.5, "imbalances[0].couple_phase": 0.3})


def test_pickle_equality_hash_repr() -> None:
    s = _two_plane_system()
    assert len(s.balancers) == 2 and s.balancers[0].tilt_terms is False
    for obj in (s, s.rotor, s.balancers[1], s.imbalances[0], abbsim.balanced_equilibrium(s)):
        copy = pickle.loads(pickle.dumps(obj))
        assert copy == obj and hash(copy) == hash(obj) and copy is not obj
        assert type(obj).__name__ in repr(obj)
    assert s.replace(omega=s.omega * 1.01) != s
    assert s.with_("balancers[1].ball_mass", 0.02) != s
    assert s.with_("balancers[1].ball_mass", s.get("balancers[1].ball_mass")) == s
    assert s.get("rotor.K") == 1.25 and s.scales["stiffness"] == 1.25
    assert s != abbsim.System.paper() and s != 3
    assert abbsim.Balancer(0, 2, 0.01, 0.1, 0.0) == abbsim.Balancer(0, 2, 0.01, 0.1, 0.0, offset=0.0)
    assert abbsim.Imbalance(0, 1e-3) != abbsim.Imbalance(0, 1e-3, phase=0.1)
    # the scaled system's results are the scaled matrices' results
    r = s.rotor
    scaled = abbsim.System(
        abbsim.Rotor.from_matrices(
            r.M, 1.25 * r.K, 0.5 * r.C, r.C_rot, r.G, nodes=r.nodes, polar_inertia=r.polar_inertia, coords=r.coords
        ),
        s.balancers,
        s.imbalances,
        s.omega,
    )
    np.testing.assert_allclose(
        _sorted(abbsim.stability(scaled).eigenvalues), _sorted(abbsim.stability(s).eigenvalues), rtol=0, atol=1e-12
    )


def test_save_load_round_trip(tmp_path: Path) -> None:
    for s in (abbsim.System.paper(), _two_plane_system(), _ross_system(imbalance_at=4)):
        path = tmp_path / "machine.json"
        s.save(path)
        doc = json.loads(path.read_text())
        assert doc["format"] == "abbsim-system/1" and doc["matrices"] == "machine.npz"
        with np.load(tmp_path / "machine.npz", allow_pickle=False) as z:
            np.testing.assert_array_equal(z["M"], s.rotor.M)  # stored unscaled
        back = abbsim.System.load(path)
        assert back == s, (back, s)
        assert abbsim.stability(back) == abbsim.stability(s)
    # another matrix file name, in a subdirectory
    (tmp_path / "m").mkdir()
    s = _two_plane_system()
    s.save(tmp_path / "two.json", matrices="m/two-plane.npz")
    assert abbsim.System.load(str(tmp_path / "two.json")) == s


def test_load_toml_and_refusals(tmp_path: Path) -> None:
    s = abbsim.System.paper()
    s.save(tmp_path / "paper.json")
    doc = json.loads((tmp_path / "paper.json").read_text())
    lines = [
        'format = "abbsim-system/1"',
        'matrices = "paper.npz"',
        f"omega = {doc['omega']!r}",
        f"polar_inertia = {doc['polar_inertia']!r}",
        "[[nodes]]",
        'name = "disk"',
        "translation = [0, 1]",
        "tilt = [2, 3]",
    ]
    b = doc["balancers"][0]
    lines += ["[[balancers]]"] + [f"{k} = {v!r}" for k, v in b.items()]
    m = doc["imbalances"][0]
    lines += ["[[imbalances]]"] + [f"{k} = {v!r}" for k, v in m.items()]
    (tmp_path / "paper.toml").write_text("\n".join(lines) + "\n")
    t = abbsim.System.load(tmp_path / "paper.toml")
    assert abbsim.stability(t) == abbsim.stability(s)
    assert t.rotor.coords == [f"q{i}" for i in range(4)] and t.balancers == s.balancers

    def broken(change: Callable[[dict[str, Any]], None], match: str) -> None:
        d = json.loads(json.dumps(doc))
        change(d)
        (tmp_path / "bad.json").write_text(json.dumps(d))
        with pytest.raises(abbsim.ParameterError, match=match):
            abbsim.System.load(tmp_path / "bad.json")

    broken(lambda d: d.update(colour="red"), r"`colour`: unknown key")
    broken(lambda d: d["balancers"][0].update(mass=1.0), r"`balancers\[0\]\.mass`: unknown key")
    broken(lambda d: d.pop("omega"), r"`omega`: missing")
    broken(lambda d: d.update(format="abbsim-system/2"), r"`format`")
    broken(lambda d: d["balancers"][0].update(radius=-0.1), r"`balancers\[0\]\.radius` = -0\.1")
    broken(lambda d: d["imbalances"][0].update(node=3), r"`imbalances\[0\]\.node`")
    broken(lambda d: d.update(matrices="nowhere.npz"), r"`matrices`")
    broken(lambda d: d["scales"].update(stiffness=0.0), r"rotor\.K")
    with pytest.raises(abbsim.ParameterError, match=r"`path`"):
        abbsim.System.load(tmp_path / "missing.json")
    with pytest.raises(abbsim.ParameterError, match=r"\.json"):
        s.save(tmp_path / "paper.toml")


# ---------------------------------------------------------------------------------------------
# hostile input (issue 22's list and the classes' own arguments)
# ---------------------------------------------------------------------------------------------


def _jeffcott_like() -> dict[str, Any]:
    m, k, c = 2.0, 1e5, 3.0
    return {"M": m * np.eye(2), "K": k * np.eye(2), "C": c * np.eye(2), "nodes": [(0, 1)]}


def _from(**changes: Any) -> abbsim.Rotor:
    d = _jeffcott_like()
    d.update(changes)
    return abbsim.Rotor.from_matrices(d.pop("M"), d.pop("K"), d.pop("C"), **d)


HOSTILE_ROTORS: list[tuple[str, dict[str, Any], str]] = [
    ("non-square M", {"M": np.ones((2, 3))}, r"`M` = shape \(2, 3\): must be square"),
    ("1-d K", {"K": np.ones(4)}, r"`K` = shape \(4\): must be a 2-d"),
    ("K of another size", {"K": np.eye(4)}, r"`K` = shape \(4, 4\): must be 2 x 2"),
    ("non-symmetric M", {"M": np.array([[1.0, 0.01], [0.0, 1.0]])}, r"`M`.*must be symmetric"),
    ("indefinite M", {"M": np.array([[1.0, 0.0], [0.0, -1.0]])}, r"`M`.*positive definite"),
    ("NaN in C", {"C": np.array([[3.0, 0.0], [0.0, np.nan]])}, r"`C\[1, 1\]` = NaN: must be finite"),
    ("complex K", {"K": np.eye(2) * (1 + 1j)}, r"`K`.*must be a real matrix"),
    ("strings as M", {"M": [["a", "b"], ["c", "d"]]}, r"`M`.*must be a real matrix"),
    # (an anisotropic or cross-coupled K or C is taken: supports, issue 23; the mass is not)
    ("anisotropic M", {"M": np.diag([1.0, 1.2])}, r"`M` = at node 0.*not axisymmetric"),
    ("skew G violated", {"G": np.eye(2)}, r"`G`.*skew-symmetric"),
    ("node index out of range", {"nodes": [(0, 5)]}, r"`nodes\[0\]`.*coordinate 5 does not exist"),
    ("coordinate in two pairs", {"nodes": [(0, 1), (1, 0)]}, r"already in a pair"),
    ("coordinate in no pair", {"M": np.eye(3), "K": np.eye(3), "C": None, "nodes": [(0, 1)]}, r"`nodes`.*in no node"),
    ("a bad node entry", {"nodes": [(0, 1, 2)]}, r"`nodes\[0\]`.*must be \(x, y\) or \(x, y, a, b\)"),
    ("a negative index", {"nodes": [(0, -2)]}, r"`nodes\[0\]`.*>= 0"),
    ("nodes as a string", {"nodes": "01"}, r"`nodes`"),
    ("unknown node key", {"nodes": [{"translation": (0, 1), "tilts": (2, 3)}]}, r"unknown key"),
    ("polar inertia < 0", {"polar_inertia": -1.0}, r"`polar_inertia`"),
    ("coords of the wrong length", {"coords": ["x"]}, r"`coords`"),
    ("coords as one string", {"coords": "xy"}, r"`coords`.*not one string"),
    ("coords not names", {"coords": [1, 2]}, r"`coords`.*names"),
]


@pytest.mark.parametrize("what, change, match", HOSTILE_ROTORS, ids=[h[0] for h in HOSTILE_ROTORS])
def test_hostile_rotor_is_a_parameter_error_naming_it(what: str, change: dict[str, Any], match: str) -> None:
    with pytest.raises(abbsim.ParameterError, match=match):
        _from(**change)


def test_hostile_systems_balancers_imbalances() -> None:
    r = _from()  # one node without tilt
    ok = abbsim.Balancer(0, 2, 0.01, 0.05, 1e-4)
    cases: list[tuple[Callable[[], object], str]] = [
        (lambda: abbsim.System(r, [abbsim.Balancer(1, 2, 0.01, 0.05, 1e-4)], []), r"`balancers\[0\]\.node` = 1.*1 nodes"),
        (lambda: abbsim.System(r, [ok], [abbsim.Imbalance(3, 1e-4)]), r"`imbalances\[0\]\.node` = 3"),
        # a balancer on a node without the coordinates it needs (its plane off a node that does not tilt)
        (lambda: abbsim.System(r, [abbsim.Balancer(0, 2, 0.01, 0.05, 1e-4, offset=0.02)], []), r"`balancers\[0\]\.offset`.*does not tilt"),
        (lambda: abbsim.System(r, [abbsim.Balancer(0, 2, 0.01, 0.05, 1e-4, tilt_terms=True)], []), r"`balancers\[0\]\.offset`.*does not tilt"),
        (lambda: abbsim.System(r, [ok], [abbsim.Imbalance(0, 1e-4, couple=1e-5)]), r"`imbalances\[0\]\.couple`.*does not tilt"),
        (lambda: abbsim.System(r, [ok], [], -1.0), r"`omega` = -1"),
        (lambda: abbsim.System(r, [ok], [], float("nan")), r"`omega`"),
        (lambda: abbsim.System(r, ok, []), r"`balancers`.*list"),  # type: ignore[arg-type]
        (lambda: abbsim.System(r, [r], []), r"`balancers\[0\]`.*abbsim.Balancer"),  # type: ignore[list-item]
        (lambda: abbsim.System("rotor", [], []), r"`rotor`.*abbsim.Rotor"),  # type: ignore[arg-type]
        (lambda: abbsim.System(r, [ok], [], scales={"stifness": 2.0}), r"`scales`.*unknown scale"),
        (lambda: abbsim.System(r, [ok] * 101, []), r"`n_balls`.*at most 200"),
        (lambda: abbsim.Balancer(0, 2, -0.01, 0.05, 1e-4), r"`Balancer.ball_mass` = -0.01"),
        (lambda: abbsim.Balancer(0, 2, 0.01, 0.0, 1e-4), r"`Balancer.radius` = 0"),
        (lambda: abbsim.Balancer(0, 2, 0.01, 0.05, float("inf")), r"`Balancer.drag`"),
        (lambda: abbsim.Balancer(0, 201, 0.01, 0.05, 0.0), r"`Balancer.n_balls` = 201"),
        (lambda: abbsim.Balancer(0, 2.5, 0.01, 0.05, 0.0), r"`Balancer.n_balls`.*integer"),  # type: ignore[arg-type]
        (lambda: abbsim.Balancer(-1, 2, 0.01, 0.05, 0.0), r"`Balancer.node`"),
        (lambda: abbsim.Balancer(True, 2, 0.01, 0.05, 0.0), r"`Balancer.node`.*bool"),
        (lambda: abbsim.Balancer(0, 2, "heavy", 0.05, 0.0), r"`Balancer.ball_mass`.*real number"),  # type: ignore[arg-type]
        (lambda: abbsim.Imbalance(0, -1e-3), r"`Imbalance.me`"),
        (lambda: abbsim.Imbalance(0, 1e-3, phase=float("nan")), r"`Imbalance.phase`"),
        (lambda: abbsim.System.paper().get("balancers[1].ball_mass"), r"`quantity` = balancers\[1\]"),
        (lambda: abbsim.System.paper().with_("balancers[0].n_balls", 2.5), r"`balancers\[0\]\.n_balls`"),
        # the value given, not the 1.8e19 of a saturated cast to an integer
        (lambda: abbsim.System.paper().with_("balancers[0].n_balls", 1e20), r"`balancers\[0\]\.n_balls` = 1e\+?20"),
        (lambda: abbsim.System.paper().with_("balancers[0].n_balls", 201.0), r"`balancers\[0\]\.n_balls` = 201.*0 to 200"),
        (lambda: abbsim.System.paper().replace(omega=-3.0), r"`omega`"),
        # was "`q_eq` = (balanced state): mass matrix is singular" from the solve of infinities
        (lambda: abbsim.System.paper().with_("omega", 1e300), r"`omega` = 1e\+?300: is too large: omega\^2"),
        (lambda: abbsim.System.paper().replace(nonsense=1.0), r"`quantity` = nonsense.*known: omega"),
        (lambda: abbsim.stability("paper"), r"`p`.*Params or an abbsim.System"),  # type: ignore[arg-type]
    ]
    for make, match in cases:
        with pytest.raises(abbsim.ParameterError, match=match):
            make()


def test_hostile_analyses_of_a_system() -> None:
    s = abbsim.System(_from(), [], [abbsim.Imbalance(0, 1e-4)], 100.0)
    with pytest.raises(abbsim.NoEquilibriumError):  # no balls: no balanced state
        abbsim.balanced_equilibrium(s)
    assert abbsim.stability(s).verdict == "no_equilibrium"
    with pytest.raises(abbsim.ParameterError, match=r"`omega`.*not both"):
        abbsim.campbell(s, omega_ratio=[0.0, 1.0], omega=[0.0, 1.0])
    with pytest.raises(abbsim.ParameterError, match=r"`omega\[1\]`"):
        abbsim.campbell(s, omega=[1.0, 0.5])
    with pytest.raises(abbsim.ParameterError, match=r"`y0`"):
        abbsim.simulate(s, 0.01, np.zeros(3))
    with pytest.raises(abbsim.ParameterError, match=r"System.save"):
        abbsim.campbell(s, omega=[0.0, 10.0]).save("/nonexistent/c.npz")


# ---------------------------------------------------------------------------------------------
# the ROSS fixture as a System
# ---------------------------------------------------------------------------------------------


def _fixture() -> dict[str, Any]:
    with np.load(FIXTURE, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _ross_rotor() -> abbsim.Rotor:
    fx = _fixture()
    nodes = [{"name": f"node {n}", "translation": row[:2].tolist(), "tilt": row[2:].tolist()} for n, row in zip(fx["nodes"], fx["layout"])]
    return abbsim.Rotor.from_matrices(fx["M"], fx["K"], fx["C"], None, fx["G"], nodes=nodes)


def _ross_system(imbalance_at: int, omega: float = 300.0) -> abbsim.System:
    """The fixture's rotor (28 DOF, disks at nodes 2 and 4) with a balancer at disk 2
    (3 balls of 20 g at 0.1 m) and 1e-4 kg m of imbalance at ``imbalance_at``."""
    b = abbsim.Balancer(2, 3, 0.02, 0.1, 1e-3)
    return abbsim.System(_ross_rotor(), [b], [abbsim.Imbalance(imbalance_at, 1e-4, phase=0.4)], omega)


def test_ross_fixture_system_stability_and_natural_frequencies() -> None:
    fx = _fixture()
    s = _ross_system(imbalance_at=2)
    assert s.rotor.ndof == 28 and s.ndof == 31 and s.rotor.nodes[2]["name"] == "node 2"
    w = abbsim.natural_frequencies(s)
    np.testing.assert_allclose(w, np.sort(fx["rest_undamped_wn"])[::2], rtol=1e-6)
    assert s.omega0 == pytest.approx(w[0], rel=1e-15)
    rep = abbsim.stability(s)
    assert rep.verdict in ("stable", "unstable") and rep.eigenvalues.shape == (62,)
    assert np.isfinite(rep.abscissa)
    # the balls cancel the imbalance in their own plane: no whirl anywhere
    bal = abbsim.balanced_equilibrium(s)
    assert bal.residual_whirl == 0.0 and bal.whirl.shape == (7,) and bal.phi.shape == (3,)
    np.testing.assert_allclose(np.hypot(*bal.loads[0]), 1e-4, rtol=1e-12)


def test_ross_fixture_residual_whirl_and_two_balancers() -> None:
    """A balancer at disk 2, the imbalance at disk 4: the balls bring node 2 to the axis, the
    rest of the shaft whirls; with a second balancer at disk 4 (two-plane balancing) no node
    whirls."""
    s = _ross_system(imbalance_at=4)
    bal = abbsim.balanced_equilibrium(s)
    assert bal.node_names[2] == "node 2"
    assert bal.whirl[2] <= 1e-12 * bal.whirl.max()  # on the axis to the saddle-point solve's rounding (found: 6e-15)
    assert bal.whirl[4] > 1e-9 and bal.residual_whirl == bal.whirl.max()
    assert np.isnan(bal.tilt).sum() == 0 and bal.tilt.max() > 0.0
    assert abbsim.stability(s).equilibrium.shape == (31,)
    # stability linearizes about this state (with its residual whirl), not about the rotor at rest
    # (solved once in scaled units, once in SI: equal to rounding, found 6e-14)
    np.testing.assert_allclose(abbsim.stability(s).equilibrium, bal.q, rtol=1e-12, atol=1e-12 * np.abs(bal.rotor).max())
    two = abbsim.System(
        s.rotor,
        [abbsim.Balancer(2, 2, 0.02, 0.1, 1e-3), abbsim.Balancer(4, 2, 0.02, 0.1, 1e-3)],
        [abbsim.Imbalance(2, 1e-4), abbsim.Imbalance(4, 5e-5, phase=2.0)],
        300.0,
    )
    bal2 = abbsim.balanced_equilibrium(two)
    assert bal2.residual_whirl == 0.0 and bal2.phi.shape == (4,)
    np.testing.assert_allclose(np.hypot(bal2.loads[:, 0], bal2.loads[:, 1]), [1e-4, 5e-5], rtol=1e-12)
    assert abbsim.stability(two).verdict in ("stable", "unstable")
    c = abbsim.campbell(two, omega=[0.0, 500.0])
    assert c.frequency.shape == (2, 28)


def test_ross_fixture_simulation_stays_at_a_stable_balanced_state() -> None:
    """Where the balanced state with its residual whirl is stable, a simulation started there
    stays there (it is an equilibrium of the nonlinear equations)."""
    for w in (150.0, 300.0, 600.0, 1200.0):
        s = _ross_system(imbalance_at=4, omega=w)
        if abbsim.stability(s).verdict != "stable":
            continue
        q = abbsim.balanced_equilibrium(s).q
        sol = abbsim.simulate(s, 0.05, np.concatenate([q, np.zeros_like(q)]), method="dop853", rtol=1e-11, atol=1e-15, t_eval=[0.0, 0.05])
        np.testing.assert_allclose(sol.q[-1], q, rtol=1e-7, atol=1e-12)
        return
    pytest.fail("no stable balanced state at the speeds tried")
