"""A Rust panic, should one ever escape, surfaces as abbsim.PanicException and the interpreter
survives it (issue 8). No public function panics on input; a test-only entry point panics on
purpose so that the safety net itself is tested."""

from __future__ import annotations

import subprocess
import sys

import pytest

import abbsim
from abbsim import _abbsim


def test_panic_becomes_panic_exception_and_interpreter_survives() -> None:
    with pytest.raises(abbsim.PanicException, match="deliberate panic"):
        _abbsim._panic_for_tests("one")
    # the library still works afterwards, in the same interpreter
    assert abbsim.stability(abbsim.Params.paper().replace(omega_ratio=3.0)).verdict == "stable"
    with pytest.raises(abbsim.PanicException):
        _abbsim._panic_for_tests("two")


def test_panic_is_not_an_ordinary_exception() -> None:
    # PanicException derives from BaseException: `except Exception` does not swallow it
    assert not issubclass(abbsim.PanicException, Exception)
    code = (
        "from abbsim import _abbsim\n"
        "try:\n    _abbsim._panic_for_tests('x')\nexcept Exception:\n    print('swallowed')\n"
        "except BaseException as e:\n    print('surfaced', type(e).__name__)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert "surfaced PanicException" in res.stdout
