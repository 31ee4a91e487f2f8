"""The README's Python quickstart runs as written and prints what its comments say."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_python_quickstart_runs() -> None:
    text = README.read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, "README has no Python block"
    code = "import matplotlib\nmatplotlib.use('Agg')\n" + blocks[0]
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    out = res.stdout.splitlines()
    assert out[0].startswith("346.41")
    assert out[1].startswith("stable -1.605")
    assert out[2].replace(" ", "") == "[120.-120.]"
    assert out[3].startswith("[1.08315429")
    assert "must be > 0" in out[-1] and "`M`" in out[-1]


def test_readme_names_the_two_commands() -> None:
    text = README.read_text()
    assert "pip install '.[plot]' && python -m abbsim reproduce --out figures" in text
    assert "bash scripts/test.sh" in text
    ci = (README.parent / ".ci" / "run").read_text()
    assert "scripts/test.sh" in ci
