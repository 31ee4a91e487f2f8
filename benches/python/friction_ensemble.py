"""Friction ensemble throughput (issue 24): ``abbsim.ensemble`` with ball friction (true stick
law, every stick and slip event located) against the same ensemble without friction, and
against a scipy ``solve_ivp`` DOP853 stick-slip integration of the same equations with terminal
events (``friction_reference.py``, an independent numpy transcription), in the same run.

Problem: the Jeffcott rotor of ``Params.paper()`` at omega = 2 omega0, zeta_t = 0.05, two balls,
mu_s = 0.01, mu_k = 0.008, runs of ``--t-end`` s (default 2) from the rotor at 1 mm with the balls
at random angles (seed 0), DOP853 at rtol 1e-10, atol 1e-12 on both sides. Printed: runs per
second of each, the ratios, the number of events per run, and for every scipy member the
agreement of its event sequence and final state with abbsim's.

Measured 2026-12-24 09:43 UTC (release wheel, shared 2-core machine at load ~1.5, 64 members of
2 s, scipy on 4 and 2 members):

    threads   abbsim friction   abbsim no friction   scipy events   friction/no   abbsim/scipy
    1         60.1 runs/s       39.3 runs/s          0.5 runs/s     1.53          133x
    2         117.2 runs/s      77.0 runs/s          0.5 runs/s     1.52          252x

(the frictionless members keep moving for the whole 2 s, the friction members stop once their
balls stick, so the friction ensemble is the faster one here). 2-11 events per run; the scipy
runs give the same event sequence as abbsim's, with event times within 1.4e-12 s and final
states within 6.5e-11 (x, y in mm, angles in rad).

Run with a release build of the extension, e.g.::

    maturin build --release -o /tmp/wheels
    python -m venv /tmp/abbsim-bench && /tmp/abbsim-bench/bin/pip install /tmp/wheels/abbsim-*.whl scipy
    /tmp/abbsim-bench/bin/python benches/python/friction_ensemble.py
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import abbsim

sys.path.insert(0, str(Path(__file__).resolve().parent))
from friction_reference import Jeffcott  # noqa: E402

RTOL, ATOL = 1e-10, 1e-12
KINDS = {0: "stuck", 1: "forward", -1: "backward"}


def problem(mu_s: float, mu_k: float) -> abbsim.Params:
    return abbsim.Params.paper().replace(rotor="jeffcott", omega_ratio=2.0, zeta_t=0.05, mu_static=mu_s, mu_kinetic=mu_k)


def starts(p: abbsim.Params, k: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    y = np.zeros((k, 8))
    y[:, 0] = 1e-3
    y[:, 2:4] = rng.uniform(0.0, 2 * np.pi, (k, 2))
    return y


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--k", type=int, default=64, help="members of the abbsim ensembles")
    ap.add_argument("--scipy", type=int, default=4, help="members run with scipy")
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    pf, p0 = problem(0.01, 0.008), problem(0.0, 0.0)
    y0 = starts(pf, a.k)
    kw = dict(t_end=a.t_end, method="dop853", rtol=RTOL, atol=ATOL, n_threads=a.threads)
    rows = []
    for name, p in (("abbsim, friction", pf), ("abbsim, no friction", p0)):
        t = time.perf_counter()
        e = abbsim.ensemble(p, y0, **kw)
        dt = time.perf_counter() - t
        rows.append((name, a.k / dt))
        print(f"{name:24s} {a.k / dt:9.1f} runs/s  outcomes {dict(zip(*np.unique(e.outcome, return_counts=True)))}")
    # events per run, and the scipy members with their agreement
    ref = Jeffcott.of(pf)
    t_sc = 0.0
    worst_dt, worst_q, n_events = 0.0, 0.0, []
    for i in range(a.scipy):
        t = time.perf_counter()
        y_ref, ev = ref.run(y0[i], a.t_end, rtol=RTOL, atol=ATOL)
        t_sc += time.perf_counter() - t
        s = abbsim.simulate(pf, a.t_end, y0[i], method="dop853", rtol=RTOL, atol=ATOL, t_eval=[0.0, a.t_end])
        n_events.append(len(s.event_t))
        same = len(ev) == len(s.event_t) and all(
            e[1] == b and e[2] == kd and KINDS[e[3]] == md
            for e, b, kd, md in zip(ev, s.event_ball, s.event_kind, s.event_mode)
        )
        if same:
            worst_dt = max(worst_dt, max(abs(e[0] - t) for e, t in zip(ev, s.event_t)))
        worst_q = max(worst_q, float(np.max(np.abs(y_ref[:4] - s.q[-1]) / np.array([1e-3, 1e-3, 1.0, 1.0]))))
        print(f"member {i}: {len(ev)} scipy events, {len(s.event_t)} abbsim events, same sequence: {same}")
    rows.append(("scipy solve_ivp events", a.scipy / t_sc))
    print(f"{'scipy solve_ivp events':24s} {a.scipy / t_sc:9.1f} runs/s")
    fr = rows[0][1]
    print(f"\nfriction / frictionless (abbsim): {fr / rows[1][1]:.2f}")
    print(f"abbsim friction / scipy friction: {fr / rows[2][1]:.0f}x")
    print(f"events per run (scipy members): {n_events}; event times agree to {worst_dt:.1e} s; final state to "
          f"{worst_q:.1e} (x, y in mm, angles in rad)")


if __name__ == "__main__":
    main()
