"""The map and ensemble family on an ``abbsim.System`` (issue 22 item 4): ``stability_map``,
``ensemble``, ``basin_map``, ``monte_carlo`` and ``abbsim.dask``.

* cross-method: each preset given as a System (``Params.to_system()``: paper, Jeffcott, the
  rigid two-plane rotor) gives the Params route's verdicts over corresponding axes
  (``omega_ratio`` against ``omega`` in rad/s, ``m`` against ``balancers[0].ball_mass``,
  ``imbalance_phase`` against ``imbalances[0].phase``; every cell the same system); the
  abscissae agree to 1e-12 of the cell's spectral radius (measured: at most 5.5e-16), not bit
  for bit and not to 1e-12 of the abscissa itself, because the System route is other
  arithmetic (the stationary-frame matrices turned into the spinning frame and the general
  eigen-solve, as ``abbsim.stability(system)``): an abscissa near 0 (a cell near the
  boundary) carries the eigen-solve's absolute error over its own small size. Ensembles:
  the same outcomes, final states to 1e-12 relative (measured: bit for bit);
* a map around the ROSS fixture rotor equals ``abbsim.stability(system.with_(...))`` cell by
  cell, bit for bit (the same arithmetic); an ensemble on it classifies a start at its stable
  balanced state as ``"balanced"``;
* ensembles and basins of a System equal ``simulate`` of it member by member, bit for bit;
* ``abbsim.dask`` equals the local call bit for bit on a LocalCluster of 2 worker processes;
* hostile input: unknown quantities, a balancer that does not exist, Params-only names, a
  grid too big, a value out of a quantity's domain, Ctrl-C: each refused or honoured without
  a panic; results pickle and save/load.
"""

from __future__ import annotations

import pickle
import threading
import _thread
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import abbsim

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "fixtures" / "ross_rotor.npz"


def _ross_rotor() -> abbsim.Rotor:
    with np.load(FIXTURE, allow_pickle=False) as z:
        fx = {k: z[k] for k in z.files}
    nodes = [
        {"name": f"node {n}", "translation": row[:2].tolist(), "tilt": row[2:].tolist()}
        for n, row in zip(fx["nodes"], fx["layout"])
    ]
    return abbsim.Rotor.from_matrices(fx["M"], fx["K"], fx["C"], None, fx["G"], nodes=nodes)


def _ross_system(omega: float = 300.0) -> abbsim.System:
    """The fixture's rotor (28 DOF) with a balancer at disk 2 (3 balls of 20 g at 0.1 m) and
    1e-4 kg m of imbalance at the same node (test_system.py ``_ross_system(2)``)."""
    b = abbsim.Balancer(2, 3, 0.02, 0.1, 1e-3)
    return abbsim.System(_ross_rotor(), [b], [abbsim.Imbalance(2, 1e-4, phase=0.4)], omega)


PRESETS = {
    "paper": abbsim.Params.paper(),
    "jeffcott": abbsim.Params.paper().replace(rotor="jeffcott"),
    "rigid-two-plane": abbsim.Params.rodrigues_2011(
        mass_ratio=0.01, eccentricity_ratio=0.005, couple=0.004, imbalance_phase=0.7, drag_ratio=0.05, omega_ratio=2.0
    ),
}


def _spectral_radius(c: Any) -> float:
    return float(np.abs(abbsim.stability(c).eigenvalues).max())


# ---------------------------------------------------------------------------------------------
# stability_map
# ---------------------------------------------------------------------------------------------


#: The y axis of the cross-method maps: (Params name, System quantity, values). Each pair sets
#: the same thing: ``p.replace(name=v).to_system() == p.to_system().with_(quantity, v)``
#: (checked below). The rigid two-plane preset has two balancers that ``m`` sets together, and
#: its ``eps`` also changes the imbalance's polar inertia, so its y axis is the phase.
Y_AXES = {
    "paper": ("m", "balancers[0].ball_mass", PRESETS["paper"].m * np.array([0.6, 1.0, 1.7])),
    "jeffcott": ("m", "balancers[0].ball_mass", PRESETS["jeffcott"].m * np.array([0.6, 1.0, 1.7])),
    "rigid-two-plane": ("imbalance_phase", "imbalances[0].phase", np.array([0.2, 0.7, 2.0])),
}


@pytest.mark.parametrize("name", list(PRESETS))
def test_cross_method_preset_map_as_system_equals_params_map(name: str) -> None:
    p = PRESETS[name]
    s = p.to_system()
    ratios = np.array([0.3, 0.8, 1.3, 2.0, 3.0, 4.5])
    pname, qname, ys = Y_AXES[name]
    # the System's omega axis in rad/s: the same doubles as the Params cells' omega
    omegas = np.array([p.replace(omega_ratio=r).omega for r in ratios])
    for v in ys:  # the axes correspond: the same systems cell by cell
        for r, w in zip(ratios, omegas):
            assert p.replace(**{pname: v}).replace(omega_ratio=r).to_system() == s.with_(qname, v).with_("omega", w)
    full = {}
    for method in ("fast", "full"):
        a = abbsim.stability_map(p, ("omega_ratio", ratios), (pname, ys), method, boundary=False)
        b = abbsim.stability_map(s, ("omega", omegas), (qname, ys), method, boundary=False)
        assert (b.x_name, b.y_name) == ("omega", qname)
        np.testing.assert_array_equal(b.x, omegas)
        assert b.failures == 0 and a.failures == 0
        assert np.array_equal(a.codes, b.codes), (name, method, a.verdict, b.verdict)
        assert len(set(a.verdict.ravel())) >= 2  # both stable and unstable cells
        full[method] = (a, b)
    a, b = full["full"]
    # abscissae: 1e-12 of each cell's spectral radius (other arithmetic, see the module docs)
    for iy, v in enumerate(ys):
        for ix, w in enumerate(omegas):
            tol = 1e-12 * _spectral_radius(s.with_(qname, float(v)).with_("omega", float(w)))
            assert abs(a.abscissa[iy, ix] - b.abscissa[iy, ix]) <= tol, (iy, ix)


def test_cross_method_preset_map_boundary_as_system() -> None:
    """The traced boundary of the paper's map over omega: the System's crossings (rad/s) are the
    Params ones (omega_ratio) times omega0, within the bisection tolerance."""
    p = PRESETS["paper"]
    s = p.to_system()
    ratios = np.linspace(0.5, 5.0, 19)
    masses = p.m * np.array([0.7, 1.0, 1.4])
    a = abbsim.stability_map(p, ("omega_ratio", ratios), ("m", masses), rel_tol=1e-9)
    b = abbsim.stability_map(s, ("omega", ratios * p.omega0), ("balancers[0].ball_mass", masses), rel_tol=1e-9)
    assert np.array_equal(a.codes, b.codes)
    assert len(a.boundary) == len(b.boundary) >= 1
    for ca, cb in zip(a.boundary, b.boundary):
        assert (ca.from_verdict, ca.to_verdict, ca.direction) == (cb.from_verdict, cb.to_verdict, cb.direction)
        np.testing.assert_allclose(cb.x, ca.x * p.omega0, rtol=1e-8)
        np.testing.assert_array_equal(cb.y, ca.y)


def test_ross_map_cells_equal_stability_of_each_cell() -> None:
    s = _ross_system()
    w0 = s.omega0
    omegas = w0 * np.array([0.4, 0.9, 1.6, 2.5, 3.5])
    masses = np.array([0.01, 0.02, 0.04])
    m = abbsim.stability_map(s, ("omega", omegas), ("balancers[0].ball_mass", masses), "full", boundary=False)
    assert m.shape == (3, 5) and m.failures == 0
    for iy, ix in [(0, 0), (0, 4), (1, 2), (2, 1), (2, 3), (1, 4)]:
        cell = s.with_("balancers[0].ball_mass", float(masses[iy])).with_("omega", float(omegas[ix]))
        rep = abbsim.stability(cell)
        assert m.verdict[iy, ix] == rep.verdict, (iy, ix)
        assert m.abscissa[iy, ix] == rep.abscissa, (iy, ix, m.abscissa[iy, ix], rep.abscissa)
    # the fast method: the same verdicts
    f = abbsim.stability_map(s, ("omega", omegas), ("balancers[0].ball_mass", masses), boundary=False)
    assert np.array_equal(f.codes, m.codes)


def test_ross_map_over_drag_imbalance_and_a_matrix_scale() -> None:
    s = _ross_system()
    omegas = s.omega0 * np.array([0.5, 2.0, 3.0])
    for yname, ys in [
        ("balancers[0].drag", [5e-4, 1e-3, 4e-3]),
        ("imbalances[0].me", [5e-5, 1e-4, 3e-4]),
        ("rotor.K", [0.8, 1.0, 1.25]),
    ]:
        m = abbsim.stability_map(s, ("omega", omegas), (yname, ys), "full", boundary=False)
        assert m.y_name == yname and m.failures == 0
        for iy, ix in [(0, 0), (2, 2), (1, 1)]:
            cell = s.with_(yname, ys[iy]).with_("omega", float(omegas[ix]))
            rep = abbsim.stability(cell)
            assert (m.verdict[iy, ix], m.abscissa[iy, ix]) == (rep.verdict, rep.abscissa), (yname, iy, ix)


def test_system_map_pickles_and_saves(tmp_path: Path) -> None:
    s = _ross_system()
    m = abbsim.stability_map(s, ("omega", s.omega0 * np.array([0.5, 2.0, 3.0])), ("balancers[0].ball_mass", [0.01, 0.03]))
    assert pickle.loads(pickle.dumps(m)) == m
    m.save(tmp_path / "m.npz")
    back = type(m).load(tmp_path / "m.npz")
    assert back == m and back.x_name == "omega" and back.y_name == "balancers[0].ball_mass"


# ---------------------------------------------------------------------------------------------
# hostile input
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "x, words",
    [
        (("omeg", [100.0, 200.0]), ["omeg"]),
        (("balancers[1].ball_mass", [0.01, 0.02]), ["balancers[1].ball_mass"]),
        (("balancers[0].mass", [0.01, 0.02]), ["balancers[0].mass"]),
        (("imbalances[3].me", [1e-4, 2e-4]), ["imbalances[3].me"]),
        (("omega_ratio", [0.5, 1.0]), ["omega_ratio"]),
        (("mass_ratio", [0.01, 0.02]), ["mass_ratio"]),
        (("balancers[0].ball_mass", [-0.01, 0.02]), ["balancers[0].ball_mass", "-0.01"]),
        (("balancers[0].n_balls", [2.0, 2.5]), ["n_balls", "2.5"]),
    ],
)
def test_hostile_system_map_names_and_values(x: tuple[str, list[float]], words: list[str]) -> None:
    s = _ross_system()
    for fn in (abbsim.stability_map, abbsim._abbsim._map_check):
        with pytest.raises(abbsim.ParameterError) as ei:
            fn(s, x, ("omega", [100.0, 200.0])) if fn is abbsim.stability_map else fn(
                s, x[0], np.asarray(x[1], dtype=float), "omega", np.array([100.0, 200.0])
            )
        msg = str(ei.value)
        for w in words:
            assert w in msg, (w, msg)


def test_hostile_system_map_params_name_on_a_params_route_and_coupled_axes() -> None:
    # a System name given for a Params is refused by the Params route
    with pytest.raises(abbsim.ParameterError, match=r"balancers\[0\]\.ball_mass"):
        abbsim.stability_map(abbsim.Params.paper(), ("balancers[0].ball_mass", [0.01]), ("omega_ratio", [1.0]))
    s = _ross_system()
    with pytest.raises(abbsim.ParameterError, match="different"):
        abbsim.stability_map(s, ("omega", [100.0, 200.0]), ("omega", [100.0, 200.0]))


def test_hostile_system_map_too_big_is_refused_up_front() -> None:
    s = _ross_system()
    xs = np.linspace(100.0, 200.0, 10_000)
    ys = np.linspace(0.01, 0.02, 10_000)
    t = time.perf_counter()
    with pytest.raises(abbsim.ParameterError, match=r"50000000 cells"):
        abbsim.stability_map(s, ("omega", xs), ("balancers[0].ball_mass", ys))
    assert time.perf_counter() - t < 5.0  # refused before any cell, not after filling


def test_hostile_system_map_ctrl_c_is_honoured() -> None:
    s = _ross_system()
    xs = s.omega0 * np.linspace(0.3, 4.0, 400)
    ys = np.linspace(0.005, 0.05, 200)  # 80 000 cells of a 31-DOF system: minutes in debug
    timer = threading.Timer(0.5, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            abbsim.stability_map(s, ("omega", xs), ("balancers[0].ball_mass", ys), "full", n_threads=1)
    finally:
        timer.cancel()
    assert time.perf_counter() - t0 < 5.0


# ---------------------------------------------------------------------------------------------
# ensembles
# ---------------------------------------------------------------------------------------------


def test_system_ensemble_members_equal_simulate_of_the_system() -> None:
    s = PRESETS["paper"].replace(omega_ratio=3.0).to_system()
    y0 = np.array([abbsim.state_from_paper(PRESETS["paper"], phi=[a, a + 0.5]) for a in (0.0, 1.0, 2.0)])
    e = abbsim.ensemble(s, y0, t_end=0.05, store_times=[0.02])
    assert len(e) == 3 and e.final_q.shape == (3, 6)
    for i in range(3):
        sol = abbsim.simulate(s, 0.05, y0[i], method="dop853")
        np.testing.assert_array_equal(e.final_q[i], sol.q[-1])
        np.testing.assert_array_equal(e.final_qdot[i], sol.qdot[-1])
    # the default start of a list of systems is simulate's default start
    ss = [s.with_("balancers[0].ball_mass", m) for m in (0.8 * s.get("balancers[0].ball_mass"), s.get("balancers[0].ball_mass"))]
    el = abbsim.ensemble(params=ss, t_end=0.05)
    for i, si in enumerate(ss):
        np.testing.assert_array_equal(el.final_q[i], abbsim.simulate(si, 0.05, method="dop853").q[-1])


@pytest.mark.parametrize("name", list(PRESETS))
def test_cross_method_preset_ensemble_as_system(name: str) -> None:
    """Outcomes equal; final states to 1e-12 relative (measured: bit for bit, the model of a
    preset's System integrates with the preset's arithmetic; 1e-12 leaves the core room to
    reorder sums without making this a different claim)."""
    # a stable speed of each preset, and a t_end of a few thousand rotor periods (the
    # two-plane preset is dimensionless, omega0 = 1 rad/s)
    ratio, t_end = (4.5, 1000.0) if name == "rigid-two-plane" else (3.0, 6.0)
    p = PRESETS[name].replace(omega_ratio=ratio)
    s = p.to_system()
    n = p.n_balls
    y0 = np.array([abbsim.state_from_paper(p, phi=list(np.arange(n) * 0.7 + a)) for a in (0.0, 1.5)])
    a = abbsim.ensemble(p, y0, t_end=t_end)
    b = abbsim.ensemble(s, y0, t_end=t_end)
    assert a.outcome.tolist() == b.outcome.tolist(), (a.outcome, b.outcome)
    assert "balanced" in a.outcome.tolist()
    np.testing.assert_allclose(b.final_q, a.final_q, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(b.final_qdot, a.final_qdot, rtol=1e-12, atol=1e-12)


def test_ross_ensemble_start_at_balanced_state_is_balanced() -> None:
    s = _ross_system(omega=300.0)
    rep = abbsim.stability(s)
    # find a stable speed of the fixture system
    omegas = s.omega0 * np.linspace(1.5, 5.0, 15)
    m = abbsim.stability_map(s, ("omega", omegas), ("balancers[0].ball_mass", [0.02]), "full", boundary=False)
    stable = omegas[m.stable[0]]
    assert stable.size >= 1, (m.verdict, rep.verdict)
    st = s.with_("omega", float(stable[len(stable) // 2]))
    assert abbsim.stability(st).verdict == "stable"
    bal = abbsim.balanced_equilibrium(st)
    y0 = np.concatenate([bal.q, np.zeros(st.ndof)])
    e = abbsim.ensemble(st, y0, t_end=1.0)
    assert e.outcome.tolist() == ["balanced"], (e.outcome, e.error_text)


def test_system_basin_map_equals_simulate_and_pickles(tmp_path: Path) -> None:
    s = PRESETS["paper"].replace(omega_ratio=3.0).to_system()
    b = abbsim.basin_map(s, x=("phi_1", [0.0, 2.0]), y=("phi_2", [1.0, 3.0]), t_end=0.05)
    assert b.shape == (2, 2)
    starts = abbsim._ensemble.basin_starts(s, b)
    for i in range(4):
        np.testing.assert_array_equal(b.ensemble.final_q[i], abbsim.simulate(s, 0.05, starts[i], method="dop853").q[-1])
    np.testing.assert_array_equal(starts[3][[4, 5]], [2.0, 3.0])  # phi_1, phi_2 of cell (1, 1)
    # the same grid on the Params: the same starts (same coordinates, same default start)
    pb = abbsim.basin_map(PRESETS["paper"].replace(omega_ratio=3.0), x=("phi_1", [0.0, 2.0]), y=("phi_2", [1.0, 3.0]), t_end=0.05)
    np.testing.assert_array_equal(starts, abbsim._ensemble.basin_starts(PRESETS["paper"].replace(omega_ratio=3.0), pb))
    assert pb.ensemble.outcome.tolist() == b.ensemble.outcome.tolist()
    assert pickle.loads(pickle.dumps(b)) == b
    b.save(tmp_path / "b.npz")
    assert type(b).load(tmp_path / "b.npz") == b


def test_ross_basin_map_coordinates() -> None:
    s = _ross_system()
    b = abbsim.basin_map(s, x=("phi_1", [0.0, 1.0]), y=("q8", [0.0, 1e-4]), t_end=0.01)
    starts = abbsim._ensemble.basin_starts(s, b)
    assert starts.shape == (4, 62)
    np.testing.assert_array_equal(starts[:, 8], [0.0, 0.0, 1e-4, 1e-4])
    np.testing.assert_array_equal(starts[:, 28], [0.0, 1.0, 0.0, 1.0])
    for bad in ["alpha", "q28", "phi_4", "theta"]:
        with pytest.raises(abbsim.ParameterError, match="coordinate"):
            abbsim.basin_map(s, x=(bad, [0.0, 1.0]), y=("phi_2", [0.0, 1.0]), t_end=0.01)


def test_system_monte_carlo() -> None:
    s = _ross_system()
    mc = abbsim.monte_carlo(
        s, {"balancers[0].ball_mass": lambda rng, n: rng.uniform(0.01, 0.03, n)}, 3, seed=4, t_end=0.01
    )
    assert mc.names == ("balancers[0].ball_mass",) and mc.draws.shape == (3, 1)
    for i in range(3):
        si = s.with_("balancers[0].ball_mass", float(mc.draws[i, 0]))
        np.testing.assert_array_equal(mc.ensemble.final_q[i], abbsim.simulate(si, 0.01, method="dop853").q[-1])
    # a draw outside the domain is a failed member, not an exception
    mc2 = abbsim.monte_carlo(s, {"balancers[0].drag": lambda rng, n: np.array([1e-3, -1.0])[:n]}, 2, seed=1, t_end=0.01)
    assert mc2.ensemble.outcome.tolist()[1] == "failed" and "drag" in mc2.ensemble.error_text[0]
    assert pickle.loads(pickle.dumps(mc)) == mc


@pytest.mark.parametrize(
    "names, word",
    [
        ({"mass_ratio": None}, "mass_ratio"),
        ({"balancers[2].drag": None}, "balancers[2].drag"),
        ({"balancers[0].n_balls": None}, "n_balls"),
    ],
)
def test_hostile_system_monte_carlo_names(names: dict[str, Any], word: str) -> None:
    dists = {k: (lambda rng, n: np.ones(n)) for k in names}
    with pytest.raises(abbsim.ParameterError, match=word.replace("[", r"\[").replace("]", r"\]")):
        abbsim.monte_carlo(_ross_system(), dists, 2, seed=0, t_end=0.01)


def test_hostile_system_ensemble_mixed_and_too_big() -> None:
    s = _ross_system()
    with pytest.raises(abbsim.ParameterError, match="mixing"):
        abbsim.ensemble(params=[s, abbsim.Params.paper()], t_end=0.01)
    # 1000 members keeping 20 000 states of 62 values: 9.9 GB, over the 1 GiB cap; refused
    # before anything runs (as for a Params)
    y0 = np.zeros((1000, 2 * s.ndof))
    t = time.perf_counter()
    with pytest.raises(abbsim.ParameterError, match="cap of 1.074 GB"):
        abbsim.ensemble(s, y0, t_end=0.01, store_times=np.linspace(0, 0.01, 20_000))
    assert time.perf_counter() - t < 5.0


# ---------------------------------------------------------------------------------------------
# abbsim.dask
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    )
    c = distributed.Client(cluster)
    try:
        yield c
    finally:
        c.close()
        cluster.close()


def test_cross_method_dask_system_map_equals_local(client: Any) -> None:
    import abbsim.dask

    s = _ross_system()
    xs = s.omega0 * np.linspace(0.4, 4.0, 9)
    ys = np.array([0.01, 0.02, 0.03, 0.05])
    local = abbsim.stability_map(s, ("omega", xs), ("balancers[0].ball_mass", ys), "full")
    for chunks in [(1, 4), (3, 3)]:
        d = abbsim.dask.stability_map(s, ("omega", xs), ("balancers[0].ball_mass", ys), "full", chunks=chunks, client=client)
        assert d == local
    with pytest.raises(abbsim.ParameterError, match="omega_ratio"):
        abbsim.dask.stability_map(s, ("omega_ratio", [1.0, 2.0]), ("omega", [1.0, 2.0]), client=client)


def test_cross_method_dask_system_ensemble_and_basin_equal_local(client: Any) -> None:
    import abbsim.dask

    s = PRESETS["paper"].replace(omega_ratio=3.0).to_system()
    y0 = np.array([abbsim.state_from_paper(PRESETS["paper"], phi=[a, a + 0.5]) for a in np.linspace(0, 3, 5)])
    local = abbsim.ensemble(s, y0, t_end=0.05)
    assert abbsim.dask.ensemble(s, y0, t_end=0.05, chunk=2, client=client) == local
    ss = [s.with_("balancers[0].drag", d) for d in (0.5, 1.0, 2.0) * np.array(s.get("balancers[0].drag"))]
    assert abbsim.dask.ensemble(params=ss, t_end=0.05, chunk=2, client=client) == abbsim.ensemble(params=ss, t_end=0.05)
    kw: dict[str, Any] = dict(x=("phi_1", [0.0, 1.0, 2.0]), y=("phi_2", [0.5, 2.5]), t_end=0.05)
    assert abbsim.dask.basin_map(s, chunk=4, client=client, **kw) == abbsim.basin_map(s, **kw)


def test_hostile_system_ensemble_and_basin_ctrl_c_is_honoured() -> None:
    """The same polling as for a Params (every 50 ms; running members stop within a step)."""
    s = _ross_system()
    y0 = np.array([abbsim._abbsim._paper_initial_state(s)] * 4)
    for call in (
        lambda: abbsim.ensemble(s, y0, t_end=1e4, n_threads=1),
        lambda: abbsim.basin_map(s, x=("phi_1", [0.0, 1.0]), y=("phi_2", [0.0, 1.0]), t_end=1e4, n_threads=1),
    ):
        timer = threading.Timer(0.5, _thread.interrupt_main)
        t0 = time.perf_counter()
        timer.start()
        try:
            with pytest.raises(KeyboardInterrupt):
                call()
        finally:
            timer.cancel()
        assert time.perf_counter() - t0 < 5.0
