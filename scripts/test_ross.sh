#!/usr/bin/env bash
# The ROSS comparison tests (tests/python/test_ross.py) under an interpreter that has ROSS, with
# abbsim installed there from a wheel. Skips (exit 0, saying why) where scripts/ross_env.sh
# finds no CPython >= 3.13 or cannot install ROSS.
#
# Usage: bash scripts/test_ross.sh [ABBSIM_WHEEL]
#   ABBSIM_WHEEL (argument or environment): the abbsim wheel to install into the ROSS venv
#       (e.g. the abi3 wheel scripts/wheel_smoke.sh builds in target/wheel-smoke/dist). Without
#       one, a debug wheel is built with maturin (from ABBSIM_TEST_VENV, .venv or PATH).
#   ABBSIM_ROSS_TEST_TIMEOUT  seconds for pytest (default 300)
# Exit: 0 passed or skipped; non-zero: a test failed or the setup is broken.
set -euo pipefail
cd "$(dirname "$0")/.."
TARGET="${CARGO_TARGET_DIR:-$PWD/target}"
say() { printf '  test_ross: %s\n' "$*"; }
t0=$SECONDS

rc=0
PY=$(bash scripts/ross_env.sh) || rc=$?
if [ "$rc" -eq 3 ]; then
    say "ROSS tests $PY"
    exit 0
fi
[ "$rc" -eq 0 ] || { echo "scripts/ross_env.sh failed (exit $rc): $PY" >&2; exit "$rc"; }
say "ROSS interpreter: $PY (ready after $((SECONDS - t0)) s)"

WHEEL="${1:-${ABBSIM_WHEEL:-}}"
if [ -z "$WHEEL" ]; then
    MATURIN=""
    for m in "${ABBSIM_TEST_VENV:-.venv-test}/bin/maturin" .venv/bin/maturin "$(command -v maturin 2>/dev/null || true)"; do
        [ -n "$m" ] && [ -x "$m" ] && { MATURIN=$m; break; }
    done
    [ -n "$MATURIN" ] || { echo "no abbsim wheel given and no maturin found to build one" >&2; exit 1; }
    OUT="$TARGET/ross-wheel"
    rm -rf "$OUT"
    t1=$SECONDS
    "$MATURIN" build --locked --quiet --out "$OUT" >&2
    WHEEL=$(ls "$OUT"/abbsim-*.whl)
    say "built $(basename "$WHEEL") (debug) in $((SECONDS - t1)) s"
fi
[ -f "$WHEEL" ] || { echo "abbsim wheel not found: $WHEEL" >&2; exit 1; }

t1=$SECONDS
"$PY" -m pip install -q --disable-pip-version-check --force-reinstall --no-deps "$WHEEL"
"$PY" -m pip install -q --disable-pip-version-check "pytest>=7"
say "installed $(basename "$WHEEL") and pytest into the ROSS venv in $((SECONDS - t1)) s"

# From the repository root, so the tests find tests/fixtures; `import abbsim` is the installed
# wheel (the source tree's python/ is not on sys.path under --import-mode=importlib).
t1=$SECONDS
timeout "${ABBSIM_ROSS_TEST_TIMEOUT:-300}" "$PY" -m pytest -q -p no:cacheprovider tests/python/test_ross.py
say "pytest took $((SECONDS - t1)) s; the whole step $((SECONDS - t0)) s"
