#!/usr/bin/env bash
# Sets up and runs every test of abbsim: formatting, lints, Rust tests (doctests included),
# the Python extension built into a virtual environment, pytest (with doctests), stubtest, the
# documentation site (warnings are errors, internal links checked) and the release abi3 wheel
# with its sdist, smoke-tested on every CPython >= 3.9 found (scripts/wheel_smoke.sh), and the
# ROSS cross-checks under a CPython >= 3.13 with ROSS where one is found (scripts/test_ross.sh).
# Usage: bash scripts/test.sh        (from the repository root; needs only cargo and python3)
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${ABBSIM_TEST_VENV:-.venv-test}"
step() { printf '\n==> %s   [%d s so far]\n' "$*" "$SECONDS"; }

step "python virtual environment in $VENV"
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install -q --disable-pip-version-check --upgrade pip
"$VENV/bin/python" -m pip install -q --disable-pip-version-check \
    "maturin>=1.8,<2" numpy scipy pytest sympy hypothesis mypy matplotlib "dask[distributed]" xarray pandas \
    "sphinx>=7" "numpydoc>=1.6" "sphinx-gallery>=0.15"

step "structure of abbsim-core (no import cycle, layers, one door, file sizes)"
python3 scripts/check_structure.py

step "cargo fmt --check"
cargo fmt --all --check

step "cargo clippy (all targets, warnings are errors)"
cargo clippy --workspace --all-targets --locked -- -D warnings

step "cargo test (debug, doctests included)"
cargo test --workspace --locked

step "build the extension (debug) into $VENV"
VIRTUAL_ENV="$PWD/$VENV" PATH="$PWD/$VENV/bin:$PATH" "$VENV/bin/maturin" develop --quiet

step "pytest (tests/python and the package's doctests)"
"$VENV/bin/python" -m pytest -q tests/python python/abbsim
# pytest exits 5 when it collects nothing; set -e turns that into a failure too.

step "mypy on the typed package"
"$VENV/bin/python" -m mypy python/abbsim

step "mypy.stubtest on the compiled module"
"$VENV/bin/python" -m mypy.stubtest abbsim._abbsim --ignore-missing-stub

step "documentation site (sphinx, warnings are errors) and its internal links"
rm -rf docs/_build docs/auto_gallery docs/api docs/_generated docs/sg_execution_times.rst  # every example runs
"$VENV/bin/python" -m sphinx -W --keep-going -q -b html docs docs/_build/html
"$VENV/bin/python" docs/check_links.py docs/_build/html

step "release abi3 wheel + sdist, smoke test on every CPython found"
bash scripts/wheel_smoke.sh "$VENV/bin/python"

step "ROSS cross-checks (tests/python/test_ross.py against live ROSS; skipped, saying why, without a CPython >= 3.13)"
ABBSIM_TEST_VENV="$VENV" bash scripts/test_ross.sh "$(ls "${CARGO_TARGET_DIR:-$PWD/target}"/wheel-smoke/dist/abbsim-*.whl | head -1)"

printf '\nall tests passed in %d s\n' "$SECONDS"
