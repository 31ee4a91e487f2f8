"""Smoke tests: every script in examples/python runs and prints what it promises."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "python"


@pytest.mark.parametrize(
    "script, args, expect",
    [
        ("stability_verdict.py", [], "omega/omega0 = 3.0: stable"),
        ("custom_map.py", ["--nx", "21", "--ny", "11"], "stable fraction"),
        ("time_response.py", ["--t-end", "0.2"], "ball angles at end"),
    ],
)
def test_example_runs(script: str, args: list[str], expect: str, tmp_path: Path) -> None:
    png = tmp_path / "out.png"
    extra = ["--png", str(png)] if script != "stability_verdict.py" else []
    res = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args, *extra],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert res.returncode == 0, res.stderr
    assert expect in res.stdout
    if extra:
        assert png.stat().st_size > 10_000
