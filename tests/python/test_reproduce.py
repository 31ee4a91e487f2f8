"""``python -m abbsim reproduce`` writes every promised file (on a coarse grid, short runs)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import abbsim

FILES = [f"fig{k}.png" for k in ("3a", "3b", "4a", "4b", "4c", "5", "6", "7", "_basin")] + ["runup.png", "campbell.png", "summary.md", "summary.json"]


def test_reproduce_writes_everything(tmp_path: Path) -> None:
    out = tmp_path / "figs"
    res = subprocess.run(
        [sys.executable, "-m", "abbsim", "reproduce", "--out", str(out), "--nx", "41", "--ny", "21", "--t-end", "8", "--basin", "4"],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert res.returncode == 0, res.stderr
    assert "[14/14]" in res.stderr  # progress is shown
    for name in FILES:
        f = out / name
        assert f.is_file() and f.stat().st_size > 1000, name
    s = json.loads((out / "summary.json").read_text())
    assert abs(s["natural_frequencies"]["omega_1_ratio"] - 0.39099) < 1e-4
    assert len(s["onset_speeds_omega_ratio"]) == 1
    assert len(s["errata_applied"]) == 11
    claims = {c["claim"]: c["holds"] for c in s["claims"]}
    assert len(claims) == 11
    # every claim of the paper holds on the computed results, except conclusion (3) (ERRATA 11)
    for claim, holds in claims.items():
        assert holds == (not claim.startswith("conclusion (3)")), claim
    ru = s["run_up"]
    wb, nb = ru["with_balls"], ru["without_balls"]
    # what is robust about the run-up (the end state is not: the passage through the critical
    # speeds leaves the balls circulating from most starts, in either Euler-term convention):
    # the balls lower the peak through the critical speed; without them the rotor whirls at
    # about eps/R at the end; early in the ramp the balls lag by about -m R^2 omegadot / D
    assert wb["peak_r_over_R"] < 0.8 * nb["peak_r_over_R"]
    assert 0.5 < nb["r_over_R_end"] / 0.01 < 2.0
    lag = wb["mean_lag_early_ramp_rad_s"]
    assert all(0.5 < v / wb["lag_estimate_rad_s"] < 2.0 for v in lag), lag
    # the end state is reported, and the count of neighbouring starts that balance agrees with it
    assert not wb["balanced_at_end"] or wb["r_over_R_end"] < 1e-4
    assert 0 <= wb["neighbouring_starts_balanced"] <= wb["neighbouring_starts"] == 9
    md = (out / "summary.md").read_text()
    assert "DOES NOT HOLD" in md and "Errata applied" in md
    # the basin just above the onset speed (4 x 4 ball angles): the figure answers "which
    # starts balance?" because both outcomes are there (at 3 omega0 every start balanced)
    bs = s["basin"]
    assert bs["omega_ratio"] == 1.2 and sum(bs["counts"].values()) == 16
    assert bs["counts"]["balanced"] > 0 and bs["counts"]["circulating"] > 0, bs["counts"]
    assert "balance**" in md and "from which starting ball positions" in md
    # the Campbell diagram 0 ... 3 omega0 of the rotor without balls: its critical speeds are
    # those of abbsim.critical_speeds, the first one between omega_1 and omega0 (paper sec. 4)
    cb = s["campbell"]
    p = abbsim.Params.paper()
    want = abbsim.critical_speeds(p, omega_ratio=(0.0, 3.0))
    assert cb["range_omega_ratio"] == [0.0, 3.0] and len(cb["critical_speeds_rad_s"]) == len(want) >= 1
    assert cb["critical_speeds_rad_s"] == [float(w) for w in want]
    assert cb["critical_speeds_omega_ratio"] == [float(w / p.omega0) for w in want]
    assert s["natural_frequencies"]["omega_1_ratio"] < cb["critical_speeds_omega_ratio"][0] < 1.0
    assert "Forward synchronous critical speeds" in md and "campbell.png" in md
    # the bifurcation diagram: the balanced branch's Hopf point is the onset speed
    bf = s["bifurcation"]
    assert [h["omega_ratio"] for h in bf["hopf_omega_ratio"]] == pytest.approx(s["onset_speeds_omega_ratio"], abs=1e-9)
    assert len(bf["folds_omega_ratio"]) >= 1 and (out / "bifurcation.png").stat().st_size > 1000
    assert "bifurcation.png" in md


def test_reproduce_bad_output_folder(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = subprocess.run(
        [sys.executable, "-m", "abbsim", "reproduce", "--out", str(blocker / "sub"), "--nx", "5", "--ny", "3"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode != 0
    assert "Traceback" not in res.stderr and "error" in res.stderr.lower()


BAD_OPTIONS = [
    (["--nx", "-5"], "--nx"),
    (["--nx", "0"], "--nx"),
    (["--ny", "1"], "--ny"),
    (["--nx", "100000", "--ny", "100000"], "--nx"),
    (["--t-end", "nan"], "--t-end"),
    (["--t-end", "inf"], "--t-end"),
    (["--t-end", "-inf"], "--t-end"),
    (["--t-end", "1e12"], "--t-end"),
    (["--t-end", "0"], "--t-end"),
    (["--t-end", "-1"], "--t-end"),
    (["--nx", "abc"], "--nx"),
    (["--basin", "1"], "--basin"),
    (["--basin", "1001"], "--basin"),
    (["--basin", "x"], "--basin"),
]


@pytest.mark.parametrize("extra,option", BAD_OPTIONS)
def test_reproduce_bad_option_is_refused_before_any_work(tmp_path: Path, extra: list[str], option: str) -> None:
    out = tmp_path / "figs"
    res = subprocess.run(
        [sys.executable, "-m", "abbsim", "reproduce", "--out", str(out), "--nx", "5", "--ny", "3", *extra],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr
    assert "error:" in res.stderr and option in res.stderr, res.stderr
    assert "[1/" not in res.stderr  # no progress: nothing was computed
    assert not out.exists()  # nothing was written
    assert list(tmp_path.iterdir()) == []


def test_reproduce_empty_out_is_an_error(tmp_path: Path) -> None:
    res = subprocess.run(
        [sys.executable, "-m", "abbsim", "reproduce", "--out", "", "--nx", "5", "--ny", "3"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "error:" in res.stderr and "--out" in res.stderr
    assert list(tmp_path.iterdir()) == []


def test_reproduce_out_that_is_a_file_is_refused_up_front(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = subprocess.run(
        [sys.executable, "-m", "abbsim", "reproduce", "--out", str(blocker), "--nx", "5", "--ny", "3"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "error:" in res.stderr and "--out" in res.stderr and "[1/" not in res.stderr
    assert blocker.read_text() == "x"


def test_run_validates_its_options_too(tmp_path: Path) -> None:
    from abbsim import _reproduce

    for kw in ({"nx": 1}, {"ny": True}, {"t_end": float("nan")}, {"nx": 2.5}, {"basin": 1}, {"basin": 3.0}):
        with pytest.raises(abbsim.ParameterError):
            _reproduce.run(tmp_path / "x", **kw)  # type: ignore[arg-type]
    assert not (tmp_path / "x").exists()
