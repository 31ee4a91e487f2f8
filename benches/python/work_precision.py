"""Work-precision diagram: abbsim's integrators against scipy's on the same equations.

Problem: the paper's ABB at omega/omega0 = 3, from the paper's initial state, over 2 s (the
transient that decides where the balls go). The regular equations M(q) qddot + N(q, qdot) = 0
are transcribed below in numpy (checked against ``abbsim.eom`` at random states before timing)
and given to ``scipy.integrate.solve_ivp`` with DOP853, LSODA and Radau; abbsim runs its own
DOP853 and generalized-alpha. Every run is timed (best of a few repeats for runs under 0.2 s)
and its end state compared with a reference (abbsim DOP853 at rtol 1e-13, itself checked
against scipy DOP853 at rtol 1e-12). Error = largest end-state difference, coordinates in units
of (1 mm, 1 rad), rates in units of (1 mm, 1 rad) x omega. atol = 1e-3 rtol for every solver.

Printed: the table of (method, rtol, wall time, error, steps), the speed ratios of abbsim's
methods over each scipy method at matched accuracy (interpolated in log-log), and the ratio
at the same tolerance rtol = 1e-9 for DOP853 against DOP853. Saved: work_precision.png (if
matplotlib is installed) next to this script or in --out.

Run-up (issue 12): the same rotor from the paper's initial state with the spin ramped from 0.2
to 2.5 omega0 over the 2 s (``abbsim.Spin.ramp``); the numpy equations then carry omega(t) and
the Euler terms omegadot g(q) of docs/spin-euler-terms.md. abbsim DOP853 against scipy DOP853
at the same tolerances, error against abbsim DOP853 at rtol 1e-13; and abbsim's cost of the
run-up against the constant-spin run at the same rtol.

Run with a release build of the extension, for example::

    maturin build --release -o /tmp/wheels
    pip install --target /tmp/abbsim-release /tmp/wheels/abbsim-*.whl
    PYTHONPATH=/tmp/abbsim-release python benches/python/work_precision.py

(a debug build from ``maturin develop`` runs abbsim 10-30x slower than this measures).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import abbsim

T_END = 2.0
OMEGA_RATIO = 3.0


def numpy_rhs(p: abbsim.Params, spin: abbsim.Spin | None = None):  # type: ignore[no-untyped-def]
    """The regular equations of ``abbsim_core::eom`` in numpy: y = (q, qdot) -> ydot; with
    ``spin`` (a prescribed schedule) omega = omega(t) and the Euler terms omegadot g(q)."""
    n = p.n_balls
    d = n + 4
    mb, rr, ll, ei = p.m, p.R, p.L, p.EI
    w0 = p.omega
    mt = p.M + n * mb
    mr, mr2 = mb * rr, mb * rr * rr
    k, kc, kr = 12 * ei / ll**3, 6 * ei / ll**2, 4 * ei / ll
    j, jz, ct, cr, drag = p.J, p.Jz, p.c_t, p.c_r, p.D
    meps = p.M * p.eps
    idx = np.arange(4, d)

    def f(t: float, y: np.ndarray) -> np.ndarray:
        w, wd = (w0, 0.0) if spin is None else (spin.omega(t), spin.omega_dot(t))
        g = (jz - 2 * j) * w
        ka = kr + (jz - j) * w * w
        w2 = w * w
        q, qd = y[:d], y[d:]
        x, yy, al, be = q[0], q[1], q[2], q[3]
        xd, yd, ald, bed = qd[0], qd[1], qd[2], qd[3]
        ph, pd = q[4:], qd[4:]
        s, c = np.sin(ph), np.cos(ph)
        u = 2 * w * pd + w2
        wi2 = (w + pd) ** 2
        a0x = -2 * w * yd - w2 * x
        a0y = 2 * w * xd - w2 * yy
        m = np.zeros((d, d))
        m[0, 0] = m[1, 1] = mt
        m[2, 2] = j + mr2 * np.sum(s * s)
        m[3, 3] = j + mr2 * np.sum(c * c)
        m[2, 3] = m[3, 2] = -mr2 * np.sum(c * s)
        m[idx, 0] = m[0, idx] = -mr * s
        m[idx, 1] = m[1, idx] = mr * c
        m[idx, idx] = mr2
        m[2, idx] = mr2 * be
        nf = np.empty(d)
        nf[0] = mt * a0x + ct * (xd - w * yy) + k * x - kc * be - mr * np.sum(wi2 * c) - meps * w2
        nf[1] = mt * a0y + ct * (yd + w * x) + k * yy + kc * al - mr * np.sum(wi2 * s)
        nf[2] = (
            (cr + 2 * mr2 * np.sum(pd * c * s)) * ald
            + (g + 2 * mr2 * np.sum(pd * s * s)) * bed
            + kc * yy
            + (ka + mr2 * np.sum(u * s * s)) * al
            - mr2 * be * np.sum(u * c * s)
        )
        nf[3] = (
            -(g + 2 * mr2 * np.sum(pd * c * c)) * ald
            + (cr - 2 * mr2 * np.sum(pd * c * s)) * bed
            - kc * x
            - mr2 * al * np.sum(u * c * s)
            + (ka + mr2 * np.sum(u * c * c)) * be
        )
        nf[4:] = drag * pd + mr * (-s * a0x + c * a0y)
        if wd != 0.0:
            nf[0] -= wd * (mt * yy + mr * np.sum(s))
            nf[1] += wd * (mt * x + meps + mr * np.sum(c))
            # form (B) of docs/spin-euler-terms.md (rotation-invariant spin angle)
            nf[2] += wd * ((0.5 * jz - j) * be + mr2 * np.sum(c * (be * c - al * s) - 0.5 * be))
            nf[3] += wd * ((j - 0.5 * jz) * al + mr2 * np.sum(c * (al * c + be * s) - 0.5 * al))
            nf[4:] += wd * (mr2 + mr * (x * c + yy * s))
        return np.concatenate([qd, np.linalg.solve(m, -nf)])

    return f


def check_transcription(p: abbsim.Params) -> None:
    rng = np.random.default_rng(1)
    d = p.ndof
    f = numpy_rhs(p)
    for _ in range(5):
        q = np.r_[rng.normal(size=2) * 1e-3, rng.normal(size=2) * 0.1, rng.uniform(-7, 7, d - 4)]
        qd = np.r_[rng.normal(size=2) * 0.3, rng.normal(size=d - 2) * 100.0]
        m, n = abbsim.eom(p, q, qd)
        ref = np.linalg.solve(m, -n)
        got = f(0.0, np.r_[q, qd])[d:]
        assert np.allclose(got, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max()), (got, ref)


def state_error(p: abbsim.Params, y: np.ndarray, ref: np.ndarray) -> float:
    d = p.ndof
    scale = np.r_[1e-3, 1e-3, np.ones(d - 2)]
    scale = np.r_[scale, scale * p.omega]
    return float(np.max(np.abs(y - ref) / scale))


def timed(run):  # type: ignore[no-untyped-def]
    """(best wall time, result): repeats while the total stays under about 1 s."""
    best, out, total = math.inf, None, 0.0
    for _ in range(5):
        t0 = time.perf_counter()
        out = run()
        dt = time.perf_counter() - t0
        best, total = min(best, dt), total + dt
        if total > 1.0 or dt > 0.2:
            break
    return best, out


def run_up(p: abbsim.Params, y0: np.ndarray) -> None:
    """abbsim DOP853 against scipy DOP853 on a run-up; abbsim's run-up against constant spin."""
    w0 = p.omega0
    spin = abbsim.Spin.ramp(0.2 * w0, 2.5 * w0, T_END)
    f = numpy_rhs(p, spin)
    ref = abbsim.simulate(p, T_END, y0, spin=spin, method="dop853", rtol=1e-13, atol=1e-16, t_eval=[T_END]).y_end
    sp_ref = solve_ivp(f, (0, T_END), y0, method="DOP853", rtol=1e-12, atol=1e-15)
    pe = p.replace(omega_ratio=2.5)  # rates are scaled by the final spin
    print(
        f"\nrun-up {spin!r}: scipy DOP853 rtol 1e-12 differs from the reference by "
        f"{state_error(pe, sp_ref.y[:, -1], ref):.2e}"
    )
    for rtol in (1e-7, 1e-9, 1e-11):
        wa, sa = timed(lambda: abbsim.simulate(p, T_END, y0, spin=spin, method="dop853", rtol=rtol, atol=rtol * 1e-3, t_eval=[T_END]))
        wb, sb = timed(lambda: solve_ivp(f, (0, T_END), y0, method="DOP853", rtol=rtol, atol=rtol * 1e-3))
        ea, eb = state_error(pe, sa.y_end, ref), state_error(pe, sb.y[:, -1], ref)
        print(
            f"  rtol {rtol:.0e}: abbsim {wa * 1e3:8.2f} ms (error {ea:.2e}, {sa.steps} steps), scipy "
            f"{wb * 1e3:9.1f} ms (error {eb:.2e}, {sb.t.size - 1} steps), ratio {wb / wa:.0f}x"
        )
    # run-up against constant spin at 2.5 omega0 (abbsim only): cost per step
    for method in ("dop853", "generalized-alpha"):
        wr, sr = timed(lambda: abbsim.simulate(p, T_END, y0, spin=spin, method=method, t_eval=[T_END]))
        wc, sc = timed(lambda: abbsim.simulate(pe, T_END, y0, method=method, t_eval=[T_END]))
        print(
            f"  {method}: run-up {wr * 1e3:.1f} ms ({sr.steps} steps, {wr / sr.steps * 1e6:.3f} us/step), constant "
            f"2.5 omega0 {wc * 1e3:.1f} ms ({sc.steps} steps, {wc / sc.steps * 1e6:.3f} us/step): per-step ratio "
            f"{(wr / sr.steps) / (wc / sc.steps):.3f}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent)
    ap.add_argument("--budget", type=float, default=60.0, help="skip tighter rtol after a run longer than this (s)")
    ap.add_argument("--runup-only", action="store_true", help="only the run-up comparison")
    args = ap.parse_args()

    p = abbsim.Params.paper().replace(omega_ratio=OMEGA_RATIO)
    y0 = abbsim.state_from_paper(p)
    check_transcription(p)
    if args.runup_only:
        run_up(p, y0)
        return
    f = numpy_rhs(p)

    ref = abbsim.simulate(p, T_END, method="dop853", rtol=1e-13, atol=1e-16, t_eval=[T_END]).y_end
    sp_ref = solve_ivp(f, (0, T_END), y0, method="DOP853", rtol=1e-12, atol=1e-15)
    print(f"reference: abbsim DOP853 rtol 1e-13; scipy DOP853 rtol 1e-12 differs by {state_error(p, sp_ref.y[:, -1], ref):.2e}")
    # RHS cost of the numpy transcription
    t0 = time.perf_counter()
    for _ in range(2000):
        f(0.0, y0)
    print(f"numpy right-hand side: {(time.perf_counter() - t0) / 2000 * 1e6:.1f} us per call")

    runs: dict[str, list[tuple[float, float, float, int]]] = {}

    def record(name: str, rtol: float, wall: float, err: float, steps: int) -> None:
        runs.setdefault(name, []).append((rtol, wall, err, steps))
        print(f"{name:24s} rtol {rtol:7.0e}  time {wall:9.4f} s  error {err:9.2e}  steps {steps}")

    for method, rtols in [
        ("dop853", [1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12]),
        ("generalized-alpha", [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9]),
    ]:
        for rtol in rtols:
            wall, sol = timed(
                lambda: abbsim.simulate(p, T_END, method=method, rtol=rtol, atol=rtol * 1e-3, t_eval=[T_END])
            )
            record(f"abbsim {method}", rtol, wall, state_error(p, sol.y_end, ref), sol.steps)
            if wall > args.budget:
                break
    for method, rtols in [
        ("DOP853", [1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11]),
        ("LSODA", [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]),
        ("Radau", [1e-4, 1e-5, 1e-6, 1e-7, 1e-8]),
    ]:
        for rtol in rtols:
            wall, sol = timed(lambda: solve_ivp(f, (0, T_END), y0, method=method, rtol=rtol, atol=rtol * 1e-3))
            record(f"scipy {method}", rtol, wall, state_error(p, sol.y[:, -1], ref), sol.t.size - 1)
            if wall > args.budget:
                break

    def time_at(name: str, err: float) -> float:
        """Wall time of `name` at error `err`, interpolated in log-log (NaN outside range)."""
        pts = sorted((e, w) for _, w, e, _ in runs[name] if e > 0)
        es, ws = np.log([e for e, _ in pts]), np.log([w for _, w in pts])
        if not (es[0] <= math.log(err) <= es[-1]):
            return math.nan
        return float(np.exp(np.interp(math.log(err), es, ws)))

    print("\nspeed ratios at matched accuracy (scipy time / abbsim time at the scipy run's error):")
    for ours in ("abbsim dop853", "abbsim generalized-alpha"):
        for theirs in ("scipy DOP853", "scipy LSODA", "scipy Radau"):
            ratios = []
            for rtol, w, e, _ in runs[theirs]:
                t_ours = time_at(ours, e)
                if not math.isnan(t_ours):
                    ratios.append((rtol, w / t_ours, e))
            text = ", ".join(f"{r:.0f}x @ err {e:.1e}" for _, r, e in ratios) or "no overlap in accuracy"
            print(f"  {ours} vs {theirs}: {text}")
    a = {r: (w, e) for r, w, e, _ in runs["abbsim dop853"]}
    b = {r: (w, e) for r, w, e, _ in runs["scipy DOP853"]}
    if 1e-9 in a and 1e-9 in b:
        (wa, ea), (wb, eb) = a[1e-9], b[1e-9]
        print(
            f"\nDOP853 at the same tolerance rtol 1e-9: abbsim {wa * 1e3:.2f} ms, scipy {wb * 1e3:.1f} ms, "
            f"ratio {wb / wa:.0f}x; errors {ea:.2e} vs {eb:.2e}"
        )
    run_up(p, y0)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no diagram")
        return
    fig, ax = plt.subplots(figsize=(7, 5))
    for name, pts in runs.items():
        ax.loglog([w for _, w, _, _ in pts], [max(e, 1e-16) for _, _, e, _ in pts], "o-", label=name, ms=4)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("end-state error (units of 1 mm, 1 rad)")
    ax.set_title(f"work-precision, ABB omega/omega0 = {OMEGA_RATIO:g}, 0..{T_END:g} s")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize="small")
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "work_precision.png"
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"diagram: {path}")


if __name__ == "__main__":
    main()
