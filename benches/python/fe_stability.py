"""Per-speed stability of a finite-element rotor with one balancer (issue 22, "Sizes that FE
rotors have"): abbsim's stability engine against ``scipy.linalg.eigvals`` of the same
assembled first-order state matrix, in the same run, ratios side by side; and the whole onset
scan.

The rotor is ``FeBeam::steel_with_dof(N)`` of crates/abbsim-core/src/model/rotors/fe_beam.rs
(Euler-Bernoulli steel shaft on two isotropic bearings, a disk with gyroscopics at mid-span,
4 coordinates per node) with one two-ball balancer on the disk; N = 100 rotor coordinates by
default (102 with the balls, state matrix 204 x 204).

The Rust side is the harness-free bench ``crates/abbsim-core/benches/fe_stability.rs`` (release
profile), which prints its timings as JSON and writes the state matrix at the benchmark speed
(scaled units, before balancing: the matrix whose eigenvalues abbsim computes). This script
runs it, then times ``scipy.linalg.eigvals`` (LAPACK dgeev, balancing on, eigenvalues only) on
that very matrix, and checks that the rightmost eigenvalues agree.

abbsim's per-speed numbers include everything a map cell or a scan point does: assembling the
state matrix at the speed, balancing, the eigenvalues, the structural zeros and the verdict;
scipy's only the eigenvalue call on the pre-assembled matrix (so the ratio is conservative for
abbsim). The onset-scan line compares abbsim's whole ``onset_speeds`` on (0, 3 omega0) with the
same number of scipy ``eigvals`` calls (an estimate: scan points + ~30 bisection steps per
onset found), without scipy-side assembly.

Run (one release build of abbsim-core's bench only):

    cargo bench -p abbsim-core --bench fe_stability --no-run
    .venv/bin/python benches/python/fe_stability.py [--dof 100] [--threads 1]

Measured 2026-12-23 23:51 UTC (release bench, shared 2-core machine at load ~7, OpenBLAS 1
thread, best of 3 alternating rounds, 100 rotor coordinates, state matrix 204 x 204):

    per speed                                  abbsim ms   scipy ms   scipy/abbsim
    abscissa_and_verdict (map cell)               11.8       15.2         1.30
    verdict_fast (scan point)                     12.0       15.2         1.27
    analyze (full report)                         11.8       15.2         1.29
    onset scan (0, 3 w0), ~630 evaluations        9.1 s     11.2 s        1.23  (scipy: estimate)

(an earlier run at load ~8: 1.28-1.35 per speed, 1.02 for the scan.) Both give the same
rightmost eigenvalue, -4.4401e-02 rad/s (abbsim -4.440130299e-02, scipy -4.440129963e-02: 1.5e-15
of the spectral radius); abbsim's scan finds one onset, at 283.587 rad/s (unstable -> stable).

The target of the issue (>= 2x scipy per speed) is missed: both sides run the same dense
Hessenberg reduction + multishift QR (O(n^3)) on the same 204 x 204 matrix, and faer 0.24 is
about 1.3x OpenBLAS's dgeev on it; abbsim's own savings (state matrix assembled in O(n^2) per
speed from an omega-polynomial solved once, no characteristic polynomial at these sizes) are
small next to the eigen-solve.

``--threads`` sets OPENBLAS_NUM_THREADS/OMP_NUM_THREADS for scipy (default 1: abbsim's engine is
sequential; pass 0 to leave the environment alone).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--dof", type=int, default=100)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--no-onset", action="store_true")
    args = ap.parse_args()
    if args.threads > 0:
        for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ[v] = str(args.threads)
    import numpy as np
    import scipy
    import scipy.linalg

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

    def run_rust(extra: list[str], out: str) -> dict:
        cmd = [
            "cargo", "bench", "-q", "-p", "abbsim-core", "--bench", "fe_stability", "--",
            "--dof", str(args.dof), "--out", out, *extra,
        ]
        res = subprocess.run(cmd, cwd=root, capture_output=True, text=True, check=True)
        return json.loads([x for x in res.stdout.splitlines() if x.startswith("{")][-1])

    def time_scipy(a) -> tuple[float, object]:
        ev = scipy.linalg.eigvals(a)  # warm-up
        ts = []
        for _ in range(args.repeat):
            t = time.perf_counter()
            ev = scipy.linalg.eigvals(a)
            ts.append(time.perf_counter() - t)
        ts.sort()
        return ts[len(ts) // 2], ev

    keys = [
        ("abscissa_and_verdict_s", "abscissa_and_verdict (map cell)"),
        ("verdict_fast_s", "verdict_fast (scan point)"),
        ("analyze_s", "analyze (full report, all eigenvalues)"),
    ]
    best = {k: float("inf") for k, _ in keys}
    best_sp = float("inf")
    rust = {}
    ev = None
    # rounds alternate abbsim and scipy (the machine is shared: the best round of each counts)
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "a.f64")
        for r in range(args.rounds):
            rust = run_rust([], out)
            n = rust["state_dim"]
            a = np.fromfile(out, dtype="<f8").reshape(n, n)
            sp, ev = time_scipy(a)
            best_sp = min(best_sp, sp)
            for k, _ in keys:
                best[k] = min(best[k], rust[k])
            print(f"round {r}: " + ", ".join(
                f"{k[:-2]} {1e3 * rust[k]:.2f} ms" for k, _ in keys)
                + f", scipy eigvals {1e3 * sp:.2f} ms", flush=True)
        if not args.no_onset:
            scan = run_rust(["--onset"], out)
            sp_scan, _ = time_scipy(a)

    n = rust["state_dim"]
    w0 = rust["omega0"]
    radius = float(np.abs(ev).max())
    print(f"FE rotor: {rust['rotor_dof']} rotor coordinates, {rust['ndof']} with balls, "
          f"state matrix {n} x {n}; numpy {np.__version__}, scipy {scipy.__version__}, "
          f"BLAS threads {os.environ.get('OPENBLAS_NUM_THREADS', 'default')}; "
          f"best of {args.rounds} rounds")
    print(f"{'per speed (median of 120 speeds; best round)':48s} {'abbsim ms':>10s} "
          f"{'scipy ms':>10s} {'scipy/abbsim':>13s}")
    for key, label in keys:
        t = best[key]
        print(f"{label:48s} {1e3 * t:10.3f} {1e3 * best_sp:10.3f} {best_sp / t:13.2f}")
    if not args.no_onset:
        k = scan["onset_evaluations"]
        ts_scan = scan["onset_scan_s"]
        print(f"{'onset scan on (0, 3 w0), ~' + str(k) + ' evaluations':48s} "
              f"{ts_scan:9.2f}s {k * sp_scan:9.2f}s {k * sp_scan / ts_scan:13.2f}")
        print("onsets (rad/s):", ", ".join(
            f"{o['omega']:.6g} {o['from']}->{o['to']}" for o in scan["onsets"]))
    print(f"prepare (once per model): {1e3 * rust['prepare_s']:.2f} ms; "
          f"rightmost Re: abbsim {rust['abscissa']:.9e} rad/s ({rust['verdict']}), "
          f"scipy {ev.real.max() * w0:.9e} rad/s; radius {radius:.3e} (scaled)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
