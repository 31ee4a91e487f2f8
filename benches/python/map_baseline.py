"""Baseline for abbsim's stability maps: the same grid filled with vectorised numpy.

The state matrices of the balanced state (n = 2, non-dimensional units M = R = 1, time 1/omega0)
are built for all cells at once from the linearization of eqs. (18)-(22) in the regular
coordinates (x, y, alpha, beta, phi_1, phi_2), then ``numpy.linalg.eigvals`` runs batched over
the stacked 12x12 matrices. The same run times ``abbsim.stability_map`` (fast and full) on the
same grid and prints the ratios.

Run after a release build of the extension into a separate venv (not .venv-test):
    python -m venv .venv-bench && .venv-bench/bin/pip install numpy maturin
    VIRTUAL_ENV=$PWD/.venv-bench .venv-bench/bin/maturin develop --release
    .venv-bench/bin/python benches/python/map_baseline.py [--n 256] [--threads 2]

``state_matrices`` is also imported by tests/python/test_maps.py as the independent
computation of the abscissa.
"""

from __future__ import annotations

import argparse
import time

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


def numpy_map(xs: np.ndarray, ys: np.ndarray, y_name: str = "mass_ratio") -> np.ndarray:
    """Abscissa / omega0 on the grid (len(ys), len(xs)) of omega_ratio x y_name, NaN where no
    balanced state exists; other ratios at the paper's 0.01, L/R = 1."""
    base = dict(mr=0.01, er=0.01, dr=0.01, zt=0.01, zr=0.01)
    key = {"mass_ratio": "mr", "eccentricity_ratio": "er", "drag_ratio": "dr", "zeta_t": "zt", "zeta_r": "zr"}[y_name]
    W, Y = np.meshgrid(xs, ys)
    kw = {k: np.full_like(W, v) for k, v in base.items()}
    kw[key] = Y
    A, exists = state_matrices(W, **kw)
    ab = np.linalg.eigvals(A).real.max(-1)
    return np.where(exists, ab, np.nan)


def main() -> None:
    import abbsim

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=256, help="grid points per axis")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    xs = np.linspace(0.05, 5.0, a.n)
    ys = np.linspace(0.0002, 0.05, a.n)
    cells = a.n * a.n
    p = abbsim.Params.paper()

    cpu: dict[str, float] = {}

    def best(name, f):  # type: ignore[no-untyped-def]
        # best wall time of the repeats, and the process CPU time (all threads) of that repeat:
        # on a shared machine the CPU time per cell is the load-independent figure
        ts = []
        for _ in range(a.repeat):
            c0, t0 = time.process_time(), time.perf_counter()
            out = f()
            ts.append((time.perf_counter() - t0, time.process_time() - c0))
        t, cpu[name] = min(ts)
        return t, out

    t_np, ab_np = best("numpy", lambda: numpy_map(xs, ys))
    t_fast, m_fast = best(
        "fast",
        lambda: abbsim.stability_map(p, ("omega_ratio", xs), ("mass_ratio", ys), "fast", a.threads, boundary=False),
    )
    t_full, m_full = best(
        "full",
        lambda: abbsim.stability_map(p, ("omega_ratio", xs), ("mass_ratio", ys), "full", a.threads, boundary=False),
    )
    ok = np.isfinite(ab_np) & np.isfinite(m_full.abscissa)
    diff = np.abs(m_full.abscissa[ok] / p.omega0 - ab_np[ok]).max()
    print(f"grid {a.n} x {a.n} = {cells} cells, abbsim on {a.threads} threads, best of {a.repeat}")
    print(f"numpy baseline (vectorised build + batched eigvals): {t_np:8.3f} s  {cells / t_np:12.0f} cells/s")
    print(f"abbsim fast:                                         {t_fast:8.3f} s  {cells / t_fast:12.0f} cells/s  {t_np / t_fast:6.1f}x numpy")
    print(f"abbsim full:                                         {t_full:8.3f} s  {cells / t_full:12.0f} cells/s  {t_np / t_full:6.1f}x numpy")
    print(
        "CPU time per cell (all threads): "
        + ", ".join(f"{k} {v / cells * 1e6:.2f} us" for k, v in cpu.items())
        + f"; work ratio numpy/full {cpu['numpy'] / cpu['full']:.2f}, numpy/fast {cpu['numpy'] / cpu['fast']:.1f}"
    )
    print(f"max |abscissa_full - abscissa_numpy| = {diff:.2e} omega0 over {int(ok.sum())} cells")
    same = (m_fast.codes == m_full.codes).all()
    print(f"fast and full verdicts identical: {bool(same)}")


if __name__ == "__main__":
    main()
