#!/usr/bin/env bash
# The before/after table of the stability maps (issue 17), one command:
#
#   benches/python/map_table.sh [BEFORE_COMMIT] [ROUNDS]        (defaults: 016803e, 5)
#
# 1. Builds examples/map_profile (the 256 x 256 map of figure 3a, the workload of
#    benches/sweep.rs) at BEFORE_COMMIT (a temporary detached worktree, the example file copied
#    in; built in a temporary target dir of its own) and at the current checkout (into
#    $CARGO_TARGET_DIR, default ./target), release.
# 2. Runs them alternately (before, after, before, after, ...) ROUNDS times for full and fast on
#    1 thread (per core) and on 2 threads, and prints each side's best wall time, the ratio of
#    the bests and the median of the paired per-round ratios.
# 3. With valgrind installed: instructions per cell of both (callgrind, 128 x 128 grid, 1
#    thread): the load-independent figure on a shared machine.
# 4. With $PYTHON set to an interpreter that imports a release build of abbsim (maturin develop
#    --release) and numpy: benches/python/map_baseline.py, the ratios to the numpy pipeline per
#    core and on 2 threads, with the LAPACK references.
#
# Measured in the third issue-17 session (verdict map: per-row parameters and det Q, trimmed
# Routh), before = 60a3311, after = 5dad338, 5 paired rounds, load 1.4-1.9:
#
#   method threads  before s  after s  best/best  paired median
#   full   1         0.434     0.438     0.99        0.99
#   full   2         0.231     0.217     1.06        1.07
#   fast   1         0.065     0.020     3.24        2.95
#   fast   2         0.035     0.013     2.76        2.70
#   instructions per cell (callgrind, 128 x 128): full 104,429 -> 102,999; fast 11,314 -> 3,384
#
#   map_baseline.py (release wheel, numpy pipeline in 4096-cell calls 19.2 us/cell): fast 49x per
#   core, 102x on 2 threads (paired median 98x); full 3.2x per core, 5.7x on 2 threads.
#
set -euo pipefail

BEFORE=${1:-016803e}
ROUNDS=${2:-5}
ROOT=$(git rev-parse --show-toplevel)
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$ROOT/target}
WORK=$(mktemp -d /tmp/map_table.XXXXXX)
WT=$WORK/before
cleanup() {
    git -C "$ROOT" worktree remove --force "$WT" 2>/dev/null || true
    rm -rf "$WORK"
}
trap cleanup EXIT

git -C "$ROOT" worktree add --detach --quiet "$WT" "$BEFORE"
cp "$ROOT/examples/map_profile.rs" "$WT/examples/map_profile.rs"
# the before side builds into its own target dir under $WORK (removed at exit): two checkouts
# of the workspace share crate names and metadata hashes, so in one target dir the second build
# can find the first one's libraries fresh and link them (a cold release build, a few minutes)
(cd "$WT" && CARGO_TARGET_DIR="$WORK/target" cargo build --release --quiet --example map_profile)
cp "$WORK/target/release/examples/map_profile" "$WORK/before.bin"
# and the workspace crates of this checkout rebuilt: a build of another checkout into the same
# target dir (as an earlier version of this script did) leaves its libraries there looking fresh
(cd "$ROOT" && cargo clean --release --quiet -p abbsim-core -p abbsim-sweep -p abbsim &&
    cargo build --release --quiet --example map_profile)
cp "$CARGO_TARGET_DIR/release/examples/map_profile" "$WORK/after.bin"
cmp -s "$WORK/before.bin" "$WORK/after.bin" && { echo "before and after binaries are identical" >&2; exit 1; }

best_s() { "$1" "$2" 256 1 "$3" | sed -n 's/^best_s=\([0-9.]*\).*/\1/p'; }

echo "map 256 x 256 (figure 3a), $ROUNDS paired rounds, before = $BEFORE, after = $(git -C "$ROOT" rev-parse --short HEAD); load $(cut -d' ' -f1 /proc/loadavg)"
printf '%-6s %-8s %12s %12s %14s %14s %10s %14s\n' method threads "before s" "after s" "before cell/s" "after cell/s" "best/best" "paired median"
for m in full fast; do
    for t in 1 2; do
        b=(); a=()
        for _ in $(seq "$ROUNDS"); do
            b+=("$(best_s "$WORK/before.bin" $m $t)")
            a+=("$(best_s "$WORK/after.bin" $m $t)")
        done
        python3 - "$m" "$t" "${b[*]}" "${a[*]}" <<'EOF'
import statistics, sys
m, t, b, a = sys.argv[1], sys.argv[2], [float(v) for v in sys.argv[3].split()], [float(v) for v in sys.argv[4].split()]
cells = 256 * 256
paired = statistics.median(x / y for x, y in zip(b, a))
print(f"{m:<6} {t:<8} {min(b):12.3f} {min(a):12.3f} {cells / min(b):14.0f} {cells / min(a):14.0f} {min(b) / min(a):10.2f} {paired:14.2f}")
EOF
    done
done

if command -v valgrind >/dev/null; then
    echo "instructions per cell (callgrind, 128 x 128, 1 thread):"
    for m in full fast; do
        for side in before after; do
            n=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$WORK/$side.bin" $m 128 1 1 2>&1 \
                | sed -n 's/.*refs: *\([0-9,]*\).*/\1/p' | tr -d ,)
            echo "  $m $side: $((n / 16384))"
        done
    done
fi

if [ -n "${PYTHON:-}" ]; then
    "$PYTHON" "$ROOT/benches/python/map_baseline.py" --n 256 --threads 2 --repeat "$ROUNDS"
fi
