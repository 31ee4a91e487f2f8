"""Floquet stability of the balanced state on anisotropic supports: abbsim against scipy.

Per cell, abbsim's verdict (``abbsim.stability``: three linearizations, the monodromy over one
period by a fixed-step 8th-order scheme on the structure A = [[0, I], [B(t)]], one eigen-solve)
against a scipy script computing the same monodromy: ``solve_ivp`` (DOP853, rtol 1e-10,
atol 1e-12) of Phi' = A(t) Phi over T = pi/Omega with the same A(t) = A0 + cos(2 w t) Ac +
sin(2 w t) As (from ``abbsim._abbsim._floquet_matrices``, not timed), then ``numpy.linalg.eigvals``.
Both run in this process, side by side; the multipliers are compared. Then the map: cells/s of
``abbsim.stability_map`` over omega_ratio x mass_ratio of the paper's rotor with anisotropic
supports, on 1 and 2 threads, and the time a 200 x 200 map takes at that rate.

Run with a release build (``pip install .``):

    python benches/python/floquet.py [--cells 40] [--map 60]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.integrate import solve_ivp

import abbsim
from abbsim import _abbsim


def scipy_multipliers(p: object) -> np.ndarray:
    a0, ac, as_, t = _abbsim._floquet_matrices(p)
    n = a0.shape[0]
    w = np.pi / t

    def rhs(s: float, y: np.ndarray) -> np.ndarray:
        a = a0 + np.cos(2 * w * s) * ac + np.sin(2 * w * s) * as_
        return (a @ y.reshape(n, n)).ravel()

    sol = solve_ivp(rhs, (0.0, t), np.eye(n).ravel(), method="DOP853", rtol=1e-10, atol=1e-12)
    return np.linalg.eigvals(sol.y[:, -1].reshape(n, n))


def match(a: np.ndarray, b: np.ndarray) -> float:
    used = np.zeros(len(b), bool)
    worst = 0.0
    for x in a:
        d = np.abs(b - x)
        d[used] = np.inf
        k = int(np.argmin(d))
        used[k] = True
        worst = max(worst, d[k])
    return worst


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cells", type=int, default=40)
    ap.add_argument("--map", type=int, default=60, help="map side (cells per axis)")
    a = ap.parse_args()
    base = abbsim.Params.paper().replace(anisotropy=0.2)
    ratios = np.linspace(0.5, 6.0, a.cells)
    cells = [base.replace(omega_ratio=float(r)) for r in ratios]
    abbsim.stability(cells[0])  # warm
    t0 = time.perf_counter()
    reps = [abbsim.stability(c) for c in cells]
    t_abb = (time.perf_counter() - t0) / len(cells)
    t0 = time.perf_counter()
    ref = [scipy_multipliers(c) for c in cells]
    t_sci = (time.perf_counter() - t0) / len(cells)
    worst = max(match(r.multipliers, m) for r, m in zip(reps, ref))
    agree = sum((r.verdict == "unstable") == bool((np.abs(m) > 1 + 1e-9).any()) for r, m in zip(reps, ref))
    print(f"paper rotor, anisotropy 0.2, {len(cells)} speeds 0.5 .. 6 omega0 (state dimension 12):")
    print(f"  abbsim.stability  {t_abb * 1e3:8.3f} ms/cell")
    print(f"  scipy solve_ivp   {t_sci * 1e3:8.3f} ms/cell (same monodromy, DOP853 rtol 1e-10)")
    print(f"  ratio scipy/abbsim {t_sci / t_abb:6.1f}x; largest multiplier difference {worst:.2e}; verdicts agree {agree}/{len(cells)}")
    x = ("omega_ratio", np.linspace(0.5, 6.0, a.map))
    y = ("mass_ratio", np.linspace(0.01, 0.2, a.map))
    for threads in (1, 2):
        t0 = time.perf_counter()
        m = abbsim.stability_map(base, x, y, method="full", n_threads=threads, boundary=False)
        dt = time.perf_counter() - t0
        rate = a.map * a.map / dt
        print(f"  stability_map {a.map}x{a.map}, {threads} thread(s): {rate:8.0f} cells/s; 200 x 200 would take {40000 / rate:6.1f} s"
              f" ({np.count_nonzero(m.stable)} stable cells)")


if __name__ == "__main__":
    main()
