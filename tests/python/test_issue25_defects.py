"""Issue 25, the Python / CLI / Dask / save-load defects (items 7-11, 14, 16-19, 21, 23-28).

Each test asserts what a user expects (the issue's "what they expect"), not what the code
happened to do: bad options are one ``ParameterError`` up front (before any member runs, any
parameter set is drawn, any Dask task is submitted or any file is written), saved results come
back equal, and the messages name what the user typed.
"""

from __future__ import annotations

import math
import pickle
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import abbsim

P3 = abbsim.Params.paper().replace(omega_ratio=3.0)
PHI = np.radians([0.0, 90.0])

#: The solver options of item 7 that `simulate` refuses, with the option name its message names.
BAD_SOLVER = [
    ({"rtol": 0.0}, "rtol"),
    ({"atol": 1e-150}, "atol"),
    ({"rho_inf": 2.0}, "rho_inf"),
    ({"first_step": -1.0}, "first_step"),
    ({"max_step": 0.0}, "max_step"),
]


def _simulate_message(kw: dict[str, float]) -> str:
    """The message of `simulate`'s refusal: the one rule every route must give."""
    with pytest.raises(abbsim.ParameterError) as e:
        abbsim.simulate(P3, 0.1, method="dop853", **kw)
    return str(e.value)


class _NoRun:
    """A progress callback that fails the test if any chunk of members ran."""

    def __call__(self, done: int, total: int) -> None:
        if done > 0:
            raise AssertionError(f"{done} members ran before the options were refused")


# ---------------------------------------------------------------- item 7: solver options


@pytest.mark.parametrize("kw,name", BAD_SOLVER)
def test_item7_ensemble_refuses_bad_solver_options_as_simulate_does(kw: dict[str, float], name: str) -> None:
    y0 = np.array([abbsim.state_from_paper(P3)])
    expected = _simulate_message(kw)
    with pytest.raises(abbsim.ParameterError) as e:
        abbsim.ensemble(P3, y0, t_end=0.1, progress=_NoRun(), **kw)
    assert f"`{name}`" in str(e.value) and str(e.value) == expected


@pytest.mark.parametrize("kw,name", BAD_SOLVER)
def test_item7_basin_map_refuses_bad_solver_options_as_simulate_does(kw: dict[str, float], name: str) -> None:
    expected = _simulate_message(kw)
    with pytest.raises(abbsim.ParameterError) as e:
        abbsim.basin_map(P3, x=("phi_1", PHI), y=("phi_2", PHI), t_end=0.1, progress=_NoRun(), **kw)
    assert str(e.value) == expected


@pytest.mark.parametrize("kw,name", BAD_SOLVER)
def test_item7_monte_carlo_refuses_bad_solver_options_before_drawing(kw: dict[str, float], name: str) -> None:
    drawn: list[int] = []

    def dist(rng: np.random.Generator, n: int) -> np.ndarray:
        drawn.append(n)
        return rng.uniform(0.008, 0.012, n)

    with pytest.raises(abbsim.ParameterError, match=f"`{name}`"):
        abbsim.monte_carlo(P3, {"mass_ratio": dist}, 3, seed=1, t_end=0.1, **kw)
    assert drawn == [], "parameter sets were drawn before the options were checked"


def test_item7_cli_basin_refuses_rtol_0_and_writes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "b"
    r = _cli("basin", "--x", "phi_1=0:6:2", "--y", "phi_2=1:3:2", "--t-end", "0.1", "--rtol", "0", "--out", str(out))
    assert r.returncode == 2 and "`rtol`" in r.stderr
    assert not out.exists(), f"files written on a bad option: {list(out.iterdir())}"


# ---------------------------------------------------------------- items 8, 9: monte_carlo


def test_item8_monte_carlo_names_a_misspelled_parameter() -> None:
    with pytest.raises(abbsim.ParameterError, match="mass_ration"):
        abbsim.monte_carlo(P3, {"mass_ration": lambda rng, n: rng.uniform(0.008, 0.012, n)}, 2, seed=1, t_end=0.1)


def test_item8_monte_carlo_refuses_a_non_string_name() -> None:
    with pytest.raises(abbsim.ParameterError, match="distributions"):
        abbsim.monte_carlo(P3, {3: lambda rng, n: rng.uniform(0.008, 0.012, n)}, 2, seed=1, t_end=0.1)


def test_item9_monte_carlo_memory_cap_is_checked_before_any_draw() -> None:
    drawn: list[int] = []

    def dist(rng: np.random.Generator, n: int) -> np.ndarray:
        drawn.append(n)
        return rng.uniform(0.008, 0.012, n)

    t0 = time.perf_counter()
    with pytest.raises(abbsim.ParameterError, match="GB"):
        abbsim.monte_carlo(P3, {"mass_ratio": dist}, 12_000_000, seed=1, t_end=1.0)
    assert drawn == [] and time.perf_counter() - t0 < 2.0


def test_item9_monte_carlo_cap_counts_stored_times() -> None:
    with pytest.raises(abbsim.ParameterError, match="GB"):
        abbsim.monte_carlo(
            P3, {"mass_ratio": lambda rng, n: 1 / 0}, 200_000, seed=1, t_end=1.0, store_times=np.linspace(0, 1, 100)
        )


# ---------------------------------------------------------------- items 10, 27: abbsim.dask


class _FakeClient:
    """Stands in for a distributed.Client and records every task submitted."""

    def __init__(self) -> None:
        self.submitted = 0

    def submit(self, *a: Any, **k: Any) -> Any:
        self.submitted += 1
        raise AssertionError("a task was submitted before the request was refused")

    def gather(self, futures: Any) -> Any:
        raise AssertionError("gather called")


def _dask() -> Any:
    pytest.importorskip("distributed")
    import abbsim.dask

    return abbsim.dask


def test_item10_dask_basin_map_is_capped_before_any_task() -> None:
    dk, c = _dask(), _FakeClient()
    big = np.linspace(0.0, 6.0, 30000)
    with pytest.raises(abbsim.ParameterError, match="GB"):
        dk.basin_map(P3, x=("phi_1", big), y=("phi_2", big), t_end=1.0, client=c)
    assert c.submitted == 0


def test_item10_dask_stability_map_is_capped_before_any_task() -> None:
    dk, c = _dask(), _FakeClient()
    with pytest.raises(abbsim.ParameterError, match="cells"):
        dk.stability_map(
            P3, x=("omega_ratio", np.linspace(0.1, 5, 30000)), y=("mass_ratio", np.linspace(0.001, 0.05, 30000)), client=c
        )
    assert c.submitted == 0


def test_item10_dask_stability_map_refuses_what_the_local_map_refuses() -> None:
    dk, c = _dask(), _FakeClient()
    bad_axes = [
        (("omega_ratio", [1.0, 0.5, 2.0]), ("mass_ratio", [0.01, 0.02])),  # not monotonic
        (("no_such", [1.0, 2.0]), ("mass_ratio", [0.01, 0.02])),  # unknown name
    ]
    for x, y in bad_axes:
        with pytest.raises(abbsim.ParameterError) as local:
            abbsim.stability_map(P3, x=x, y=y)
        with pytest.raises(abbsim.ParameterError) as dist:
            dk.stability_map(P3, x=x, y=y, client=c)
        assert str(dist.value) == str(local.value)
    with pytest.raises(abbsim.ParameterError, match="method"):
        dk.stability_map(P3, x=("omega_ratio", [1.0, 2.0]), y=("mass_ratio", [0.01, 0.02]), method="slow", client=c)
    assert c.submitted == 0


@pytest.mark.parametrize("kw,name", BAD_SOLVER + [({"t_end": -1.0}, "t_end"), ({"n_threads": 0}, "n_threads")])
def test_item27_dask_ensemble_validates_on_the_client(kw: dict[str, float], name: str) -> None:
    dk, c = _dask(), _FakeClient()
    opts: dict[str, Any] = {"t_end": 0.1, **kw}
    y0 = np.array([abbsim.state_from_paper(P3)] * 3)
    with pytest.raises(abbsim.ParameterError, match=f"`{name}`"):
        dk.ensemble(P3, y0, client=c, **opts)
    with pytest.raises(abbsim.ParameterError, match=f"`{name}`"):
        dk.basin_map(P3, x=("phi_1", PHI), y=("phi_2", PHI), client=c, **opts)
    assert c.submitted == 0


def test_item27_dask_ensemble_unknown_option_is_refused_on_the_client() -> None:
    dk, c = _dask(), _FakeClient()
    with pytest.raises(TypeError, match="rtoll"):
        dk.ensemble(P3, np.array([abbsim.state_from_paper(P3)]), t_end=0.1, rtoll=1e-6, client=c)
    assert c.submitted == 0


def test_item27_a_client_that_is_not_a_client_is_a_type_error_naming_it() -> None:
    dk = _dask()
    y0 = np.array([abbsim.state_from_paper(P3)])
    for call in (
        lambda: dk.ensemble(P3, y0, t_end=-1, n_threads=0, client="x"),
        lambda: dk.basin_map(P3, x=("phi_1", PHI), y=("phi_2", PHI), t_end=1.0, client="x"),
        lambda: dk.stability_map(P3, x=("omega_ratio", [1.0, 2.0]), y=("mass_ratio", [0.01, 0.02]), client=3),
    ):
        with pytest.raises(TypeError, match="`client`"):
            call()


# ---------------------------------------------------------------- items 11, 16, 23: save/load, hash

ROTORS = {
    "stodola-green": abbsim.Params.paper(),
    "jeffcott": abbsim.Params.paper().replace(rotor="jeffcott"),
    "rigid-two-plane": abbsim.Params.rodrigues_2011(
        mass_ratio=0.01, eccentricity_ratio=0.005, couple=0.004, imbalance_phase=1.0, drag_ratio=0.01, omega_ratio=3.0
    ).replace(race_ratio=1.5),
}


def _results(p: abbsim.Params) -> dict[str, Any]:
    """One of every result class that has save/load (Branch and BifurcationCurve: the other
    helper's), computed for `p`."""
    p_run = p.replace(omega_ratio=3.0)
    out: dict[str, Any] = {
        "Campbell": abbsim.campbell(p, omega_ratio=[0.0, 0.5, 1.0]),
        "Campbell_balancer": abbsim.campbell(p_run, omega_ratio=[2.5, 3.0], balancer=True),
        "Solution": abbsim.simulate(p_run, 0.02, t_eval=[0.0, 0.01]),
        "StabilityMap": abbsim.stability_map(p, x=("omega_ratio", [0.5, 3.0]), y=("mass_ratio", [0.01, 0.02])),
    }
    b = abbsim.basin_map(p_run, x=("phi_1", PHI), y=("phi_2", PHI), t_end=0.01)
    out["BasinMap"] = b
    out["Ensemble"] = b.ensemble
    out["MonteCarlo"] = abbsim.monte_carlo(
        p_run, {"omega_ratio": lambda rng, n: rng.uniform(2.9, 3.1, n)}, 2, seed=3, t_end=0.01
    )
    hopf = [s for s in abbsim.continuation(p, "omega_ratio", (0.3, 4.0)).special_points if s.kind == "hopf"]
    out["PeriodicOrbits"] = abbsim.periodic_orbits(
        p, hopf[0], "omega_ratio", (0.3, 4.0), max_points=3, steps_per_segment=50
    )
    return out


@pytest.mark.parametrize("rotor", list(ROTORS))
def test_item11_every_saved_result_of_every_rotor_loads_equal(rotor: str, tmp_path: Path) -> None:
    p = ROTORS[rotor]
    for name, obj in _results(p).items():
        path = tmp_path / f"{name}.npz"
        obj.save(path)
        back = type(obj).load(path)
        assert type(back) is type(obj) and back == obj, f"{name} of {rotor} changed in save/load"
        if hasattr(obj, "params"):
            assert back.params == p if name == "Campbell" else back.params == p.replace(omega_ratio=3.0)
            for k, v in p.to_dict().items():  # every parameter of the rotor, bit for bit
                assert back.params.to_dict()[k] == v or (name != "Campbell" and k in ("omega", "omega_ratio")), k


def test_item11_rigid_two_plane_campbell_keeps_couple_phase_and_race_ratio(tmp_path: Path) -> None:
    p = ROTORS["rigid-two-plane"]
    c = abbsim.campbell(p, omega_ratio=[0.0, 1.0, 2.0])
    c.save(tmp_path / "c.npz")
    back = abbsim.Campbell.load(tmp_path / "c.npz")
    assert (back.params.couple, back.params.imbalance_phase, back.params.race_ratio) == (0.004, 1.0, 1.5)
    assert back == c


def _junk_files(tmp: Path, cls: type) -> list[Path]:
    text = tmp / "notes.txt"
    text.write_text("not a result\n")
    plain = tmp / "plain.npz"
    np.savez(plain, a=np.arange(3))
    bad_json = tmp / "bad_json.npz"
    np.savez(bad_json, __abbsim__=np.array("{not json"))
    not_dict = tmp / "not_dict.npz"
    np.savez(not_dict, __abbsim__=np.array("[1, 2]"))
    npy = tmp / "array.npy"
    np.save(npy, np.arange(4))
    missing_fields = tmp / "no_fields.npz"
    np.savez(missing_fields, __abbsim__=np.array('{"class": "%s", "format": 1}' % cls.__name__))
    return [text, plain, bad_json, not_dict, npy, missing_fields]


@pytest.mark.parametrize("cls", [abbsim.Campbell, abbsim.StabilityMap, abbsim.Solution, abbsim.Ensemble, abbsim.BasinMap, abbsim.MonteCarlo])
def test_item16_loading_a_non_abbsim_file_is_a_parameter_error_naming_it(cls: type, tmp_path: Path) -> None:
    for path in _junk_files(tmp_path, cls):
        with pytest.raises(abbsim.ParameterError) as e:
            cls.load(path)  # type: ignore[attr-defined]
        assert str(e.value) == f"not an abbsim result file: {path}", str(e.value)


def test_item23_campbell_is_hashable_consistently_with_equality(tmp_path: Path) -> None:
    c = abbsim.campbell(abbsim.Params.paper(), omega_ratio=[0.0, 1.0])
    twin = pickle.loads(pickle.dumps(c))
    assert twin == c and hash(twin) == hash(c) and len({c, twin}) == 1
    other = abbsim.campbell(abbsim.Params.paper(), omega_ratio=[0.0, 2.0])
    assert other != c and len({c, other}) == 2


# ---------------------------------------------------------------- item 14, 24, 28: command line


def _cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "abbsim", *args], capture_output=True, text=True, cwd=cwd, timeout=600
    )


@pytest.mark.parametrize(
    "args",
    [
        ["map", "--x", "omega_ratio=0.5:4:3", "--y", "mass_ratio=0.004:0.04:3", "--size", "0x0", "--out", "OUT"],
        ["figures", "--nx", "3", "--ny", "3", "--size", "0x0", "--out", "OUT"],
        ["basin", "--x", "phi_1=0:6:2", "--y", "phi_2=1:3:2", "--t-end", "0.05", "--size", "0x0", "--out", "OUT"],
    ],
)
def test_item14_cli_bad_size_writes_nothing(args: list[str], tmp_path: Path) -> None:
    out = tmp_path / "out"
    r = _cli(*[str(out) if a == "OUT" else a for a in args])
    assert r.returncode == 2 and "`size`" in r.stderr, r.stderr
    assert not out.exists() or not any(out.iterdir()), f"written: {sorted(out.iterdir())}"


@pytest.mark.parametrize(
    "args",
    [
        ["simulate", "--omega-ratio", "3", "--t-end", "0.01", "--points", "11", "--out", "OUT"],
        ["campbell", "--points", "3", "--out", "OUT"],
        ["runup", "--duration", "0.01", "--hold", "0.0", "--points", "11", "--out", "OUT"],
    ],
)
def test_item14_cli_unwritable_png_writes_nothing(args: list[str], tmp_path: Path) -> None:
    out = tmp_path / "x.csv"
    r = _cli(*[str(out) if a == "OUT" else a for a in args], "--png", "/nonexistent/x.png")
    assert r.returncode == 2 and "png" in r.stderr, r.stderr
    assert not out.exists(), "the CSV was written although the PNG option was bad"


def test_item24_cli_onset_reversed_range_prints_nothing_before_the_error() -> None:
    r = _cli("onset", "--from", "5", "--to", "1")
    assert r.returncode == 2 and r.stdout == "", r.stdout
    assert "error:" in r.stderr


def test_item28_cli_params_help_lists_every_rotor() -> None:
    r = _cli("params", "--help")
    assert r.returncode == 0
    for rotor in ("stodola-green", "jeffcott", "rigid-two-plane"):
        assert rotor in r.stdout, f"{rotor} missing from `abbsim params --help`"


def test_item28_cli_csv_and_to_dataframe_name_the_rates_alike(tmp_path: Path) -> None:
    out = tmp_path / "s.csv"
    r = _cli("simulate", "--omega-ratio", "3", "--t-end", "0.01", "--points", "3", "--out", str(out))
    assert r.returncode == 0, r.stderr
    head = out.read_text().splitlines()[0].split(",")
    pd = pytest.importorskip("pandas")
    assert pd is not None
    df = abbsim.simulate(P3, 0.01, t_eval=[0.0, 0.01]).to_dataframe()
    rates = [c for c in df.columns if c.endswith("_dot")]
    assert rates == ["x_dot", "y_dot", "alpha_dot", "beta_dot", "phi_1_dot", "phi_2_dot"]
    assert [c for c in head if "dot" in c] == rates


def test_item28_docs_do_not_call_existing_features_planned() -> None:
    root = Path(__file__).resolve().parents[2]
    for page in ("docs/guide/rotors.rst", "docs/guide/bifurcations.rst"):
        text = (root / page).read_text()
        assert "planned" not in text.lower(), f"{page} still says 'planned'"


# ---------------------------------------------------------------- item 17: Spin


def test_item17_spin_refuses_an_infinite_ramp_acceleration() -> None:
    with pytest.raises(abbsim.ParameterError, match="duration"):
        abbsim.Spin.ramp(0.0, 1.0, 5e-324)


def test_item17_spin_refuses_a_ramp_lost_to_rounding() -> None:
    with pytest.raises(abbsim.ParameterError, match="start"):
        abbsim.Spin.ramp(0.0, 100.0, 1.0, start=1e300)


@pytest.mark.parametrize(
    "make",
    [
        lambda: abbsim.Spin.constant(True),
        lambda: abbsim.Spin.ramp(True, 1.0, 1.0),
        lambda: abbsim.Spin.ramp(0.0, 1.0, 1.0, start=False),
        lambda: abbsim.Spin.motor(1.0, True),
        lambda: abbsim.Spin.constant("3"),
    ],
)
def test_item17_spin_refuses_bools_and_strings_as_numbers(make: Any) -> None:
    with pytest.raises(abbsim.ParameterError):
        make()


def test_item17_spin_accepts_numpy_scalars_and_omega_of_nan_is_nan() -> None:
    s = abbsim.Spin.ramp(np.float64(0.0), np.int64(10), np.array(2.0))
    assert s == abbsim.Spin.ramp(0.0, 10.0, 2.0)
    assert math.isnan(s.omega(float("nan"))) and math.isnan(s.omega_dot(float("nan")))
    assert math.isnan(abbsim.Spin.constant(5.0).omega(float("nan")))
    assert s.omega(1.0) == 5.0


# ---------------------------------------------------------------- item 18: state_from_paper


def test_item18_state_from_paper_without_balls_is_the_rotor_state() -> None:
    p0 = abbsim.Params.paper().replace(n_balls=0)
    y = abbsim.state_from_paper(p0, r=2e-3, psi=0.0, alpha=0.1, beta=0.2)
    assert y.shape == (2 * p0.ndof,) == (8,)
    np.testing.assert_array_equal(y, [2e-3, 0.0, 0.1, 0.2, 0.0, 0.0, 0.0, 0.0])
    sol = abbsim.simulate(p0, 0.01, y, t_eval=[0.0, 0.01])  # a valid start of the rotor alone
    assert sol.success and sol.n_balls == 0


# ---------------------------------------------------------------- item 19: messages


def test_item19_basin_axes_on_the_same_coordinate_are_named_by_their_names() -> None:
    with pytest.raises(abbsim.ParameterError) as e:
        abbsim.basin_map(P3, x=("phi_1", PHI), y=("phi_1", PHI), t_end=0.1)
    msg = str(e.value)
    assert "phi_1" in msg and "Q(" not in msg, msg
    with pytest.raises(abbsim.ParameterError) as e:
        abbsim.basin_map(P3, x=("x", [0.0, 1e-3]), y=("r0", [1e-3, 2e-3]), t_end=0.1)
    msg = str(e.value)
    assert '"r0" with x = "x"' in msg and "Q(" not in msg, msg


def test_item19_campbell_of_a_huge_speed_is_a_parameter_error() -> None:
    with pytest.raises(abbsim.ParameterError, match="omega_ratio"):
        abbsim.campbell(abbsim.Params.paper(), omega_ratio=[1e300])


def test_item19_continuation_start_message_is_not_residual_zero() -> None:
    """At zero spin the balanced state solves the equations exactly but is not isolated (the
    balls' angles are free): the message said "the start is not a solution ... residual 0e0";
    it must say that the start solves the equations and why Newton cannot use it. (A branch in
    omega_ratio from 0 now starts just inside the degenerate end, item 6, and is a branch; a
    branch in another parameter at zero spin is degenerate everywhere.)"""
    p0 = abbsim.Params.paper().replace(omega_ratio=0.0)
    with pytest.raises(abbsim.ParameterError) as e:
        abbsim.continuation(p0, "drag_ratio", (0.005, 0.02))
    msg = str(e.value)
    assert "is not a solution" not in msg and "singular" in msg and "satisfies the equations" in msg, msg


# ---------------------------------------------------------------- item 21: basin axes


@pytest.mark.parametrize(
    "x,y,name",
    [
        (("phi_1", [0.0, 2.0, 1.0]), ("phi_2", PHI), "x"),
        (("phi_1", PHI), ("phi_2", [1.0, 1.0]), "y"),
        (("r0", [-1e-3, 1e-3]), ("phi_2", PHI), "x"),
        (("phi_1", PHI), ("r0", [1e-3, -1e-3]), "y"),
    ],
)
def test_item21_basin_map_refuses_non_monotonic_axes_and_negative_radius(x: Any, y: Any, name: str) -> None:
    with pytest.raises(abbsim.ParameterError, match=f"`{name}` = \"{x[0] if name == 'x' else y[0]}\""):
        abbsim.basin_map(P3, x=x, y=y, t_end=0.1, progress=_NoRun())


def test_item21_decreasing_basin_axes_are_still_accepted() -> None:
    b = abbsim.basin_map(P3, x=("phi_1", [2.0, 1.0]), y=("phi_2", [0.5]), t_end=0.01)
    assert b.shape == (1, 2)


# ---------------------------------------------------------------- item 25, 26: modal


def test_item25_critical_speeds_over_a_huge_range_finds_the_crossing() -> None:
    p = abbsim.Params.paper()
    near = abbsim.critical_speeds(p, omega_ratio=(0.0, 5.0))
    assert len(near) >= 1
    wide = abbsim.critical_speeds(p, omega_ratio=(0.0, 1e6))
    for w in near:
        assert np.any(np.abs(wide - w) <= 1e-8 * w), (near, wide)


def test_item25_critical_speeds_refuses_a_range_it_cannot_scan() -> None:
    with pytest.raises(abbsim.ParameterError, match="omega_ratio"):
        abbsim.critical_speeds(abbsim.Params.paper(), omega_ratio=(0.0, 1e300))


def test_item26_campbell_memory_cap_counts_the_balls() -> None:
    p = abbsim.Params.paper().replace(n_balls=200, mass_ratio=0.001, omega_ratio=3.0)
    t0 = time.perf_counter()
    with pytest.raises(abbsim.ParameterError, match="GB"):
        abbsim.campbell(p, omega_ratio=np.linspace(2.0, 4.0, 1_000_000), balancer=True)
    assert time.perf_counter() - t0 < 5.0
