"""Baseline for abbsim's stability maps: the same grid filled with vectorised numpy.

The state matrices of the balanced state (n = 2, non-dimensional units M = R = 1, time 1/omega0)
are built for all cells at once from the linearization of eqs. (18)-(22) in the regular
coordinates (x, y, alpha, beta, phi_1, phi_2), then ``numpy.linalg.eigvals`` runs batched over
the stacked 12x12 matrices, 4096 cells per call (``--numpy-chunk``; the one-call version over the
whole grid is timed too: it is slower and varies with its page faults). The same run times
``abbsim.stability_map`` (fast and full) on the same grid and prints the ratios to the chunked
numpy pipeline.

Run after a release build of the extension into a separate venv (not .venv-test):
    python -m venv .venv-bench && .venv-bench/bin/pip install numpy maturin
    VIRTUAL_ENV=$PWD/.venv-bench .venv-bench/bin/maturin develop --release
    .venv-bench/bin/python benches/python/map_baseline.py [--n 256] [--threads 2]

``state_matrices`` is also imported by tests/python/test_maps.py as the independent
computation of the abscissa.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

if __name__ == "__main__":
    # numpy single-threaded (per-core figures): the BLAS thread count must be fixed before numpy
    # is imported; --numpy-threads changes it (see main)
    _nt = "1"
    for _i, _a in enumerate(os.sys.argv):
        if _a == "--numpy-threads" and _i + 1 < len(os.sys.argv):
            _nt = os.sys.argv[_i + 1]
        elif _a.startswith("--numpy-threads="):
            _nt = _a.split("=", 1)[1]
    for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS"):
        os.environ[_v] = _nt

import numpy as np


def state_matrices(
    w: np.ndarray,
    mr: np.ndarray,
    er: np.ndarray,
    dr: np.ndarray,
    zt: np.ndarray,
    zr: np.ndarray,
    lr: float = 1.0,
    jr: float = 0.25,
    jzr: float = 0.5,
) -> tuple[np.ndarray, np.ndarray]:
    """State matrices A (shape (..., 12, 12)) of the balanced state for n = 2 balls, and the mask
    of cells where it exists (2 m/M >= eps/R). Arguments are the paper's ratios (broadcast):
    omega/omega0, m/M, eps/R, D/(m R^2 omega0), zeta_t, zeta_r, and L/R, J/(M R^2), Jz/(M R^2).
    Eigenvalues of A are lambda/omega0. phi_1 = -phi_2 = +arccos(-eps/(2 m/M)) (ERRATA 2).

    Linearization (k = 12EI/L^3 = 1, kc = 6EI/L^2, kr = 4EI/L, Mt = 1 + 2m, s_j = sin phi_j,
    c_j = cos phi_j), rows x, y, alpha, beta, phi_j:
      x:   Mt x'' - m s_j phi_j'' + c_t x' - 2 w Mt y' - 2 w m c_j phi_j'
           + (1 - Mt w^2) x - c_t w y - kc beta + m w^2 s_j phi_j = 0
      y:   Mt y'' + m c_j phi_j'' + c_t y' + 2 w Mt x' - 2 w m s_j phi_j'
           + (1 - Mt w^2) y + c_t w x + kc alpha - m w^2 c_j phi_j = 0
      alpha: (J + m S_ss) alpha'' + c_r alpha' + (Jz - 2J) w beta' + kc y
           + (kr + (Jz - J) w^2 + m w^2 S_ss) alpha = 0       (S_cs = 0 for phi_2 = -phi_1)
      beta:  (J + m S_cc) beta'' + c_r beta' - (Jz - 2J) w alpha' - kc x
           + (kr + (Jz - J) w^2 + m w^2 S_cc) beta = 0
      phi_j: m phi_j'' + D phi_j' - m s_j (x'' - 2 w y' - w^2 x) + m c_j (y'' + 2 w x' - w^2 y) = 0
    """
    b = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (w, mr, er, dr, zt, zr)))
    w, m, e, dr, zt, zr = b
    shape = w.shape
    exists = 2.0 * m >= e
    cphi = np.where(exists, -e / np.where(m > 0, 2.0 * m, 1.0), -1.0).clip(-1.0, 1.0)
    sphi = np.sqrt(1.0 - cphi**2)
    c = np.stack([cphi, cphi], -1)
    s = np.stack([sphi, -sphi], -1)
    ei = lr**3 / 12.0
    k, kc, kr = 12 * ei / lr**3, 6 * ei / lr**2, 4 * ei / lr
    j, jz = jr, jzr
    ct = 4 * zt * np.sqrt(3 * ei / lr**3)
    cr = 4 * zr * np.sqrt(j * ei / lr)
    d = dr * m
    mt = 1.0 + 2.0 * m
    sss, scc = (s**2).sum(-1), (c**2).sum(-1)
    nd = 6
    M = np.zeros(shape + (nd, nd))
    C = np.zeros_like(M)
    K = np.zeros_like(M)
    M[..., 0, 0] = M[..., 1, 1] = mt
    M[..., 2, 2] = j + m * sss
    M[..., 3, 3] = j + m * scc
    C[..., 0, 0] = C[..., 1, 1] = ct
    C[..., 0, 1] = -2 * w * mt
    C[..., 1, 0] = 2 * w * mt
    C[..., 2, 2] = C[..., 3, 3] = cr
    C[..., 2, 3] = (jz - 2 * j) * w
    C[..., 3, 2] = -(jz - 2 * j) * w
    K[..., 0, 0] = K[..., 1, 1] = k - mt * w**2
    K[..., 0, 1] = -ct * w
    K[..., 1, 0] = ct * w
    K[..., 0, 3] = -kc
    K[..., 3, 0] = -kc
    K[..., 1, 2] = kc
    K[..., 2, 1] = kc
    K[..., 2, 2] = kr + (jz - j) * w**2 + m * w**2 * sss
    K[..., 3, 3] = kr + (jz - j) * w**2 + m * w**2 * scc
    for jj in range(2):
        p = 4 + jj
        sj, cj = s[..., jj], c[..., jj]
        M[..., 0, p] = -m * sj
        M[..., 1, p] = m * cj
        C[..., 0, p] = -2 * w * m * cj
        C[..., 1, p] = -2 * w * m * sj
        K[..., 0, p] = m * w**2 * sj
        K[..., 1, p] = -m * w**2 * cj
        M[..., p, p] = m
        M[..., p, 0] = -m * sj
        M[..., p, 1] = m * cj
        C[..., p, p] = d
        C[..., p, 0] = 2 * w * m * cj
        C[..., p, 1] = 2 * w * m * sj
        K[..., p, 0] = m * w**2 * sj
        K[..., p, 1] = -m * w**2 * cj
    Minv = np.linalg.inv(M)
    A = np.zeros(shape + (2 * nd, 2 * nd))
    A[..., :nd, nd:] = np.eye(nd)
    A[..., nd:, :nd] = -Minv @ K
    A[..., nd:, nd:] = -Minv @ C
    return A, exists


def numpy_map(xs: np.ndarray, ys: np.ndarray, y_name: str = "mass_ratio", chunk: int = 0) -> np.ndarray:
    """Abscissa / omega0 on the grid (len(ys), len(xs)) of omega_ratio x y_name, NaN where no
    balanced state exists; other ratios at the paper's 0.01, L/R = 1. ``chunk`` > 0 builds and
    solves ``chunk`` cells at a time (the arrays of a whole 256 x 256 grid are 75 MB for A alone:
    allocated afresh in every call, their page faults cost numpy 1-3x its eigvals time, varying
    from run to run; chunks of a few thousand cells stay in cache and are the faster, steadier
    numpy pipeline, the baseline of the ratios)."""
    base = dict(mr=0.01, er=0.01, dr=0.01, zt=0.01, zr=0.01)
    key = {"mass_ratio": "mr", "eccentricity_ratio": "er", "drag_ratio": "dr", "zeta_t": "zt", "zeta_r": "zr"}[y_name]
    W, Y = np.meshgrid(xs, ys)
    kw = {k: np.full(W.size, v) for k, v in base.items()}
    kw[key] = Y.ravel()
    w = W.ravel()
    step = chunk if chunk > 0 else w.size
    out = np.empty(w.size)
    for s in range(0, w.size, step):
        part = slice(s, s + step)
        A, exists = state_matrices(w[part], **{k: v[part] for k, v in kw.items()})
        ab = np.linalg.eigvals(A).real.max(-1)
        out[part] = np.where(exists, ab, np.nan)
    return out.reshape(W.shape)


def _lapack_hqr_per_cell(A: np.ndarray, cells: int) -> tuple[str, float] | None:
    """(routine, best-of-3 seconds per matrix) of LAPACK's eigenvalue-only Hessenberg QR through
    scipy.linalg.lapack on the first ``cells`` matrices of ``A``: dgebal + dgehrd + dhseqr where
    scipy wraps dhseqr, else dgebal + dgees (dgehrd + dhseqr inside, no Schur vectors); None
    without scipy."""
    try:
        from scipy.linalg import lapack
    except ImportError:
        return None
    mats = [np.asfortranarray(a) for a in A.reshape(-1, 12, 12)[:cells]]
    if hasattr(lapack, "dhseqr"):
        name = "dgebal + dgehrd + dhseqr"

        def run() -> None:
            for a in mats:
                ba, lo, hi, _, _ = lapack.dgebal(a, scale=1, permute=1)
                hq, _, _ = lapack.dgehrd(ba, lo=lo, hi=hi)
                lapack.dhseqr(hq, ilo=lo, ihi=hi, job="E", compz="N")

    elif hasattr(lapack, "dgees") and hasattr(lapack, "dgebal"):
        name = "dgebal + dgees (no vectors)"

        def run() -> None:
            for a in mats:
                ba = lapack.dgebal(a, scale=1, permute=1)[0]
                lapack.dgees(lambda wr, wi: 0, ba, compute_v=0, sort_t=0)

    else:
        return None
    try:
        run()
    except (TypeError, ValueError):  # another wrapper signature
        return None
    return name, min(_timed(run) for _ in range(3)) / len(mats)


def _timed(f) -> float:  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def main() -> None:
    import abbsim

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=256, help="grid points per axis (figure 3a: 256)")
    ap.add_argument("--threads", type=int, default=2, help="abbsim threads of the parallel figures")
    ap.add_argument("--repeat", type=int, default=5, help="timed rounds after the warm-up (best of k)")
    ap.add_argument("--numpy-threads", default="1", help="BLAS threads of numpy (set before import)")
    ap.add_argument("--lapack-cells", type=int, default=2000, help="matrices of the scipy LAPACK loop")
    ap.add_argument(
        "--numpy-chunk", type=int, default=4096, help="cells per numpy call of the baseline (0: the whole grid)"
    )
    a = ap.parse_args()
    xs = np.linspace(0.05, 5.0, a.n)
    ys = np.linspace(0.0002, 0.05, a.n)
    cells = a.n * a.n
    p = abbsim.Params.paper()

    def amap(method: str, threads: int):  # type: ignore[no-untyped-def]
        return lambda: abbsim.stability_map(
            p, ("omega_ratio", xs), ("mass_ratio", ys), method, threads, boundary=False
        )

    sides = {
        "numpy": lambda: numpy_map(xs, ys, chunk=a.numpy_chunk),
        "numpy_whole": lambda: numpy_map(xs, ys),
        "fast_1": amap("fast", 1),
        "full_1": amap("full", 1),
        f"fast_{a.threads}": amap("fast", a.threads),
        f"full_{a.threads}": amap("full", a.threads),
    }
    wall: dict[str, list[float]] = {k: [] for k in sides}
    cpu: dict[str, list[float]] = {k: [] for k in sides}
    out = {k: f() for k, f in sides.items()}  # warm-up of every side
    for _ in range(a.repeat):
        for k, f in sides.items():
            c0, t0 = time.process_time(), time.perf_counter()
            f()
            wall[k].append(time.perf_counter() - t0)
            cpu[k].append(time.process_time() - c0)
    # the LAPACK references on the same matrices
    W, Y = np.meshgrid(xs, ys)
    base = {k: np.full_like(W, 0.01) for k in ("er", "dr", "zt", "zr")}
    A, _ = state_matrices(W, Y, **base)
    np.linalg.eigvals(A)
    t_eig = min(_timed(lambda: np.linalg.eigvals(A)) for _ in range(a.repeat))
    t_hqr = _lapack_hqr_per_cell(A, a.lapack_cells)

    best = {k: min(v) for k, v in wall.items()}
    cpu_best = {k: min(v) for k, v in cpu.items()}
    print(
        f"grid {a.n} x {a.n} = {cells} cells (figure 3a), best of {a.repeat} interleaved rounds "
        f"after a warm-up; numpy BLAS threads = {a.numpy_threads}; load {os.getloadavg()[0]:.2f}"
    )
    print(f"{'side':<34}{'best s':>9}{'cells/s':>12}{'us/cell':>9}{'CPU us/cell':>12}{'x numpy (best)':>16}{'x numpy (paired median)':>25}")
    for k in sides:
        paired = statistics.median(n / t for n, t in zip(wall["numpy"], wall[k]))
        if k == "numpy":
            label = f"numpy pipeline ({a.numpy_chunk or cells}-cell calls)"
        elif k == "numpy_whole":
            label = f"numpy pipeline ({cells}-cell call)"
        else:
            method, threads = k.split("_")
            label = f"abbsim {method}, {threads} thread(s)"
        print(
            f"{label:<34}{best[k]:9.3f}{cells / best[k]:12.0f}{best[k] / cells * 1e6:9.2f}"
            f"{cpu_best[k] / cells * 1e6:12.2f}{best['numpy'] / best[k]:16.1f}{paired:25.1f}"
        )
    print(f"numpy.linalg.eigvals alone (LAPACK dgeev from C): {t_eig / cells * 1e6:.2f} us/matrix")
    if t_hqr is not None:
        print(f"scipy.linalg.lapack {t_hqr[0]} (per call from Python): {t_hqr[1] * 1e6:.2f} us/matrix")
    assert np.array_equal(out["numpy"], out["numpy_whole"], equal_nan=True)
    ab_np = out["numpy"]
    m_full, m_fast = out["full_1"], out["fast_1"]
    ok = np.isfinite(ab_np) & np.isfinite(m_full.abscissa)
    diff = np.abs(m_full.abscissa[ok] / p.omega0 - ab_np[ok]).max()
    print(f"max |abscissa_full - abscissa_numpy| = {diff:.2e} omega0 over {int(ok.sum())} cells")
    same = (m_fast.codes == m_full.codes).all() and (out[f"full_{a.threads}"].codes == m_full.codes).all()
    print(f"fast and full verdicts identical (and equal on 1 and {a.threads} threads): {bool(same)}")


if __name__ == "__main__":
    main()
