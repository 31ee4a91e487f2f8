"""Benchmark: the Campbell diagram of a finite-element rotor, ROSS's ``run_campbell`` against
``abbsim.campbell`` on ``abbsim.Rotor.from_ross`` of the same rotor at the same speeds, timed
side by side (best of k), with numpy's ``eigvals`` of the same first-order matrices per speed as
a floor for any eigenvalue-based Campbell diagram.

The rotor is the fixture rotor of tests/fixtures/make_ross_fixture.py (ROSS's example geometry,
isotropic damped bearings: 7 nodes, 42 ROSS DOFs, 28 lateral). ROSS works on all 42 DOFs (a
84 x 84 state matrix, ARPACK for ``2 (frequencies + 2)`` eigenpairs, its mode-shape
classification and MAC tracking per speed); abbsim on the 28 lateral ones. Not a test and not in
CI: a measurement. Run it in an interpreter with ROSS and abbsim (scripts/test_ross.sh installs
abbsim into the ROSS venv)::

    PY=$(bash scripts/ross_env.sh)
    $PY benches/python/ross_campbell_fe.py [--speeds 100] [--repeat 5] [--ross-repeat 3] [--frequencies 10]

While ``abbsim.Rotor`` does not exist (before the core of issue 22 lands) the abbsim side is
skipped and said so; the ROSS side and the numpy floor still run. The target of issue 22:
abbsim's diagram >= 20x faster than ROSS's.

``abbsim.campbell`` is two computations: the diagram at the given speeds (what ``run_campbell``
computes; ``_abbsim._campbell``) and the forward critical speeds on the speeds' range, which it
adds (``_abbsim._critical_speeds``: here 475 scan speeds, the range being wider than 5 omega0 =
481 rad/s, then Brent's method on each of the 3 crossings, about 600 eigen-solves in all against
the diagram's 100). The last line prints the two apart. Each speed of either is one
eigenvalue-only solve of the 28 x 28 complex first-order matrix (the 14 complex coordinates of
the axisymmetric rotor), assembled from an omega-polynomial, and one null vector of the 14 x 14
pencil per tracked mode.

Measured 2026-12-24 (perf branch, release, the shared 2-core machine at load ~4-7; see the
report of that branch for the before numbers and the commands): ROSS 190-270 ms, abbsim.campbell
175-250 ms (ROSS / abbsim 0.9-1.3; it was 0.6 before), of it the diagram 42-50 ms (ROSS /
diagram 3.8-5.4, diagram / numpy's eigvals floor 0.83), the critical speeds the rest. The 20x
target is not reached: it would need the diagram at ~70 us per speed (ROSS's 139 ms of a quiet
run / 20 / 100 speeds), 6x below numpy's eigenvalue-only solve of the real 56 x 56 first-order
matrix (~10 n^3 = 1.8e6 multiply-adds) and 3x below any of the 28 x 28 complex one (~10 (n/2)^3
complex = 0.9e6 real multiply-adds, half of it), which abbsim already solves; and the critical
speeds add ~6 diagrams' worth of solves on top.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
GENERATOR = ROOT / "tests" / "fixtures" / "make_ross_fixture.py"


def _generator() -> Any:
    spec = importlib.util.spec_from_file_location("abbsim_make_ross_fixture", GENERATOR)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def best_of(k: int, f: Callable[[], Any]) -> tuple[float, Any]:
    best, out = float("inf"), None
    for _ in range(k):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def numpy_floor(M: np.ndarray, C: np.ndarray, G: np.ndarray, K: np.ndarray, speeds: np.ndarray) -> np.ndarray:
    """Eigenvalues (Im > 0, ascending) of ``[[0, I], [-M^-1 K, -M^-1 (C + w G)]]`` per speed."""
    n = M.shape[0]
    mk = np.linalg.solve(M, K)
    mc, mg = np.linalg.solve(M, C), np.linalg.solve(M, G)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -mk
    out = []
    for w in speeds:
        a[n:, n:] = -(mc + w * mg)
        lam = np.linalg.eigvals(a)
        lam = lam[lam.imag > 0]
        out.append(np.sort(lam.imag))
    return np.array(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--speeds", type=int, default=100, help="number of speeds on [0, 1000] rad/s")
    ap.add_argument("--repeat", type=int, default=5, help="best of k for abbsim and numpy")
    ap.add_argument("--ross-repeat", type=int, default=3, help="best of k for ROSS")
    ap.add_argument("--frequencies", type=int, default=10, help="ROSS run_campbell(frequencies=...)")
    args = ap.parse_args()

    gen = _generator()
    ross = gen.import_ross()
    import abbsim
    from abbsim import _ross

    rotor = gen.build_rotor("isotropic")
    speeds = np.linspace(0.0, 1000.0, args.speeds)
    d = _ross.ross_matrices(rotor)
    M, K, C, G = d["M"], d["K"], d["C"], d["G"]
    print(
        f"rotor: ROSS {ross.__version__}, {rotor.ndof} ROSS DOFs ({len(rotor.nodes)} nodes), {M.shape[0]} lateral; "
        f"{len(speeds)} speeds on [0, 1000] rad/s; abbsim {abbsim.__version__}"
    )

    with np.errstate(all="ignore"):
        t_ross, camp = best_of(args.ross_repeat, lambda: rotor.run_campbell(speeds, frequencies=args.frequencies))
    t_np, floor = best_of(args.repeat, lambda: numpy_floor(M, C, G, K, speeds))
    # ROSS's lateral lines against the floor (a check that both computed the same diagram)
    worst = 0.0
    for i, w in enumerate(speeds):
        types = [camp.modal_results[w].shapes[j].mode_type for j in range(args.frequencies)]
        lat = np.sort(np.asarray(camp.wd[i])[[t == "Lateral" for t in types]])
        worst = max(worst, float(np.max(np.abs(lat - floor[i, : len(lat)]) / lat)))
    print(f"ROSS run_campbell(frequencies={args.frequencies}): {t_ross * 1e3:10.1f} ms (best of {args.ross_repeat})")
    print(
        f"numpy eigvals, {2 * M.shape[0]}x{2 * M.shape[0]} per speed: {t_np * 1e3:7.2f} ms (best of {args.repeat}); "
        f"ROSS / numpy = {t_ross / t_np:.0f}; ROSS's lateral lines vs numpy: max rel diff {worst:.1e}"
    )
    if not hasattr(abbsim, "Rotor"):
        print("abbsim side skipped: abbsim.Rotor not available yet (issue 22's core)")
        return
    r = abbsim.Rotor.from_ross(rotor)
    system = abbsim.System(r, [], [])
    t_abb, c = best_of(args.repeat, lambda: abbsim.campbell(system, omega=speeds))
    f = np.asarray(c.frequency)
    diff = float(np.max(np.abs(f - floor) / floor))
    print(
        f"abbsim.campbell (rotor alone, {f.shape[1]} modes): {t_abb * 1e3:7.2f} ms (best of {args.repeat}); "
        f"ROSS / abbsim = {t_ross / t_abb:.1f} (target >= 20); abbsim / numpy = {t_abb / t_np:.2f}; "
        f"abbsim vs numpy frequencies: max rel diff {diff:.1e}"
    )
    # the two parts of abbsim.campbell: the diagram at the given speeds (what run_campbell
    # computes) and the forward critical speeds on the speeds' range, which abbsim.campbell adds
    # (a scan of 401 or more speeds of the same eigen-solve, then Brent's method per crossing)
    from abbsim import _abbsim

    t_diag, _ = best_of(args.repeat, lambda: _abbsim._campbell(system, speeds.tolist(), False))
    t_crit, crit = best_of(args.repeat, lambda: _abbsim._critical_speeds(system, float(speeds[0]), float(speeds[-1])))
    print(
        f"  of it: the diagram {t_diag * 1e3:7.2f} ms (ROSS / diagram = {t_ross / t_diag:.1f}; diagram / numpy = "
        f"{t_diag / t_np:.2f}), the critical speeds {t_crit * 1e3:7.2f} ms ({len(crit)} found: "
        f"{', '.join(f'{w:.2f}' for w in crit)} rad/s)"
    )


if __name__ == "__main__":
    main()
