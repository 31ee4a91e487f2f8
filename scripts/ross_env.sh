#!/usr/bin/env bash
# A virtual environment with ROSS (ross-rotordynamics, the optional extra abbsim[ross]) for the
# ROSS comparison tests: created if missing under a CPython >= 3.13 (ROSS 3.x requires it) found
# through pyenv or on PATH, ROSS installed into it, checked by importing it.
#
# Usage: PY=$(bash scripts/ross_env.sh)
#   stdout: the venv's interpreter path (exit 0), or one line "skipped: <reason>" (exit 3) when
#           no CPython >= 3.13 is found or installing ROSS fails; progress goes to stderr.
#   exit 0  ready; 3 skipped (not an error: the caller skips the ROSS tests and says why);
#           anything else: this script is broken.
# Environment:
#   ABBSIM_ROSS_VENV   where the venv lives (default ${XDG_CACHE_HOME:-~/.cache}/abbsim/ross-venv;
#                      ~1.2 GB with numba and its LLVM, so outside the repository and kept)
#   ABBSIM_ROSS_SPEC   what pip installs (default "ross-rotordynamics==3.2.0", the version the
#                      fixture tests/fixtures/ross_rotor.npz was made with)
#   ABBSIM_ROSS_PYTHON the CPython to build the venv from (skips the search)
#   ABBSIM_ROSS_INSTALL_TIMEOUT  seconds for the pip install (default 1200)
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${ABBSIM_ROSS_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/abbsim/ross-venv}"
SPEC="${ABBSIM_ROSS_SPEC:-ross-rotordynamics==3.2.0}"
TIMEOUT="${ABBSIM_ROSS_INSTALL_TIMEOUT:-1200}"
say() { printf '  ross_env: %s\n' "$*" >&2; }
skip() { echo "skipped: $*"; exit 3; }

# ROSS's import prints CoolProp's REFPROP notice on stdout: keep it out of ours.
# The version is written to file descriptor 3, which is our stdout for that moment.
ross_version() { "$1" -c 'import os, ross; os.write(3, ross.__version__.encode())' 3>&1 >/dev/null 2>&1; }
wanted_version() { sed -n 's/^[^=<>~!]*==\([0-9][0-9.]*\)$/\1/p' <<<"$SPEC"; }
is_cpython_313() {  # prints major.minor for a CPython >= 3.13, nothing otherwise
    "$1" -c 'import platform, sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}" if platform.python_implementation() == "CPython" and sys.version_info >= (3, 13) else "")' 2>/dev/null || true
}

ready() {  # the venv's python imports ROSS of the wanted version (any, if SPEC is not "==")
    [ -x "$VENV/bin/python" ] || return 1
    local have want
    have=$(ross_version "$VENV/bin/python" 2>/dev/null) || return 1
    [ -n "$have" ] || return 1
    want=$(wanted_version)
    [ -z "$want" ] || [ "$have" = "$want" ]
}

if ready; then
    say "ROSS $(ross_version "$VENV/bin/python") ready in $VENV"
    echo "$VENV/bin/python"
    exit 0
fi

# A CPython >= 3.13: the one given, else the lowest such version among pyenv's and PATH's.
base=""
if [ -n "${ABBSIM_ROSS_PYTHON:-}" ]; then
    [ -n "$(is_cpython_313 "$ABBSIM_ROSS_PYTHON")" ] || skip "ABBSIM_ROSS_PYTHON=$ABBSIM_ROSS_PYTHON is not a CPython >= 3.13"
    base="$ABBSIM_ROSS_PYTHON"
else
    candidates=()
    if command -v pyenv >/dev/null 2>&1; then
        root=$(pyenv root)
        while IFS= read -r d; do
            [ -x "$d/bin/python3" ] && candidates+=("$d/bin/python3")
        done < <(ls -d "$root"/versions/3.* 2>/dev/null | sort -V)
    fi
    for v in 13 14 15; do
        p=$(command -v "python3.$v" 2>/dev/null || true)
        [ -n "$p" ] && candidates+=("$p")
    done
    p=$(command -v python3 2>/dev/null || true)
    [ -n "$p" ] && candidates+=("$p")
    found=()
    for p in "${candidates[@]}"; do
        v=$(is_cpython_313 "$p")
        [ -n "$v" ] && found+=("$v $p")
    done
    if [ "${#found[@]}" -gt 0 ]; then
        base=$(printf '%s\n' "${found[@]}" | sort -V -k1,1 -s | head -n 1 | cut -d' ' -f2-)
    fi
    [ -n "$base" ] || skip "no CPython >= 3.13 found (pyenv versions, python3.13+ or python3 on PATH); ROSS 3.x requires one"
fi
say "building the ROSS venv in $VENV from $base ($("$base" --version 2>&1))"

mkdir -p "$(dirname "$VENV")"
LOG="$VENV.install.log"
if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c 'import sys' >/dev/null 2>&1; then
    rm -rf "$VENV"
    "$base" -m venv "$VENV" >"$LOG" 2>&1 || { tail -n 20 "$LOG" >&2; skip "creating a venv with $base failed (log: $LOG)"; }
fi
t0=$SECONDS
if ! timeout "$TIMEOUT" "$VENV/bin/python" -m pip install -q --disable-pip-version-check "$SPEC" >>"$LOG" 2>&1; then
    tail -n 20 "$LOG" >&2
    skip "pip install $SPEC failed or took over $TIMEOUT s (log: $LOG)"
fi
have=$(ross_version "$VENV/bin/python" 2>/dev/null || true)
[ -n "$have" ] || skip "ROSS installed but does not import in $VENV (log: $LOG)"
want=$(wanted_version)
[ -z "$want" ] || [ "$have" = "$want" ] || skip "pip installed ROSS $have, wanted $want"
say "installed $SPEC (ROSS $have) in $((SECONDS - t0)) s"
echo "$VENV/bin/python"
