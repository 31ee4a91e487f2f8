"""``python -m abbsim reproduce``: the paper's figures 3-7 and the numbers behind them.

Writes, into the output folder:

* ``fig3a.png`` ... ``fig4c.png``: stability of the balanced state over omega/omega0 against
  m/M, eps/R, D/(m R^2 omega0), zeta_t and zeta_r (all other ratios 0.01, L/R = 1);
* ``fig5.png``, ``fig6.png``, ``fig7.png``: time responses at omega/omega0 = 0.5, 1 and 3 from
  the paper's initial state (r = 1 mm, psi = 0, alpha = beta = 18 deg, phi = 45 deg, 90 deg,
  zero rates);
* ``runup.png``: a run-up of the paper's rotor from 0.2 to 2.5 omega0 (a 10-s linear ramp,
  then 4 s at 2.5 omega0) with and without the balls, from r = 1 mm, psi = alpha = beta = 0,
  phi = 45 deg, 90 deg: spin, r/R, the balls' lag phi_i_dot (their rate in the rotor frame,
  against the estimate -m R^2 omegadot / D of the drag-limited lag) and the drive torque; the
  summary counts how many of 9 neighbouring starts end balanced (the end state after the
  passage through the critical speeds is not robust);
* ``bifurcation.png``: the bifurcation diagram of the paper's rotor in omega/omega0 (the
  balanced branch with its Hopf points, the unbalanced branches through
  ``unbalanced_equilibria`` at 0.5 omega0 with their folds, and the family of periodic orbits
  born at the first Hopf point with its Floquet special points; Hopf points, folds and the
  cycle family's range also in the summary; ``run(bifurcation=False)`` leaves it out);
* ``campbell.png``: the Campbell diagram of the paper's rotor over 0 ... 3 omega0, without
  balls (a) and with its two balls about the balanced state (b): forward whirl blue with
  upward triangles, backward red dashed with downward triangles, ball modes grey, the 1x line,
  the forward critical speeds starred, unstable stretches underlaid in red (the critical
  speeds and the balancer's unstable range also in the summary);
* ``fig_basin.png``: the basin of attraction over the two initial ball angles at
  omega/omega0 = 1.2, just above the onset of stability (1.083): which starts balance and
  which end with the balls circulating;
* ``summary.json`` and ``summary.md``: natural frequencies, onset speeds, settled values,
  the run-up's numbers, the paper's claims as checked on the computed results, and the errata
  applied.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Optional

import numpy as np

import abbsim

from . import _abbsim, _checks

# The one definition of the map figures (grid, labels, titles, verdict colours), shared with
# `abbsim figures`: crates/abbsim-cli/src/figures.rs, read through the extension.
_X_FIGURE, _MAP_FIGURES, _VERDICT_STYLES = _abbsim._paper_figures()

#: The maps of figures 3 and 4: (file stem, y parameter, y range, y label); x is omega/omega0
#: on ``X_RANGE``.
MAPS: list[tuple[str, str, tuple[float, float], str]] = [
    (stem, name, (float(lo), float(hi)), label) for stem, name, (lo, hi), label, _title in _MAP_FIGURES
]

#: The x axis of every map: (parameter, (lo, hi), label).
X_NAME, X_RANGE, X_LABEL = _X_FIGURE[0], (float(_X_FIGURE[1][0]), float(_X_FIGURE[1][1])), _X_FIGURE[2]

#: Title of each map figure, by stem.
MAP_TITLES: dict[str, str] = {stem: title for stem, _n, _r, _l, title in _MAP_FIGURES}

#: Verdicts in code order with their colour (``#rrggbb``) and legend label.
VERDICT_STYLES: list[tuple[str, str, str]] = [tuple(v) for v in _VERDICT_STYLES]  # type: ignore[misc]

#: The time responses of figures 5-7: (file stem, omega/omega0).
RESPONSES: list[tuple[str, float]] = [("fig5", 0.5), ("fig6", 1.0), ("fig7", 3.0)]

#: The run-up: omega/omega0 from, to, ramp duration (s), hold after the ramp (s).
RUNUP = (0.2, 2.5, 10.0, 4.0)

#: Starts around the run-up's (ball angles shifted by -4 ... 4 deg) whose end states the summary
#: counts: the end state after the passage through the critical speeds is not robust (most
#: histories leave the balls circulating although the balanced state is stable at 2.5 omega0).
RUNUP_NEIGHBOURS = 9

ERRATA_APPLIED = [
    "1. Ball mass m = 0.01 kg (m/M = 0.01), not the printed 0.001 kg.",
    "2. Balanced ball angles from eq. (24): phi1 = -phi2 = arccos(-M eps/(2 m R)) = +-120 deg, not eq. (31).",
    "3. Eq. (37) stiffness entry 2L^2 (not 2L^3) for the natural frequencies omega1, omega2.",
    "4. Eq. (4) T_omega (not T_omega omega).",
    "5. Eqs. (18)-(22) implemented as printed (first-order truncation; non-symmetric mass matrix kept).",
    "6. Integration and linearization in the regular rotor-fixed coordinates x = r cos psi, y = -r sin psi.",
    "7. Linearization in the regular coordinates: n + 4 degrees of freedom, state matrix 2n + 8.",
    "8. Gyroscopic term (Jz - 2J) omega kept (it vanishes for the paper's disk).",
    "9. Structural zero eigenvalues recognised analytically, not by rounding.",
    "10. Initial rates of the time responses taken as zero.",
    "11. Conclusion (3) is not encoded; stability is computed (see the claims below).",
]


def _progress(step: int, total: int, text: str, t0: float) -> None:
    print(f"[{step}/{total}] {text} ({time.perf_counter() - t0:.1f} s)", file=sys.stderr, flush=True)


def _plot_map(m: Any, x: np.ndarray, y: np.ndarray, ylabel: str, title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    codes = {name: k for k, (name, _colour, _label) in enumerate(VERDICT_STYLES)}
    failed = codes["failed"]
    verdict = np.asarray(m.verdict)
    grid = np.vectorize(lambda v: codes.get(v, failed))(verdict)
    colors = [colour for _name, colour, _label in VERDICT_STYLES]
    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=120)
    ax.pcolormesh(x, y, grid, cmap=ListedColormap(colors), vmin=-0.5, vmax=len(colors) - 0.5, shading="nearest")
    stable = (grid == codes["stable"]).astype(float)
    if 0 < stable.sum() < stable.size:
        ax.contour(x, y, stable, levels=[0.5], colors="k", linewidths=1.0)
    ax.set_xlabel(X_LABEL)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    present = sorted(set(grid.ravel().tolist()))
    names = [label for _name, _colour, label in VERDICT_STYLES]
    ax.legend(
        handles=[Patch(facecolor=colors[k], edgecolor="k", label=names[k]) for k in present],
        loc="upper right",
        fontsize=8,
        framealpha=0.9,
    )
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _wrap_deg(a: np.ndarray) -> np.ndarray:
    """Angles in degrees wrapped to (-180, 180], with NaN at the wrap so lines do not jump."""
    w = (np.degrees(a) + 180.0) % 360.0 - 180.0
    out = w.astype(float).copy()
    jumps = np.abs(np.diff(w)) > 180.0
    out[1:][jumps] = np.nan
    return out


def _plot_response(sol: Any, p: abbsim.Params, title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.asarray(sol.t)
    fig, axes = plt.subplots(4, 1, figsize=(6.4, 8.0), dpi=120, sharex=True)
    axes[0].plot(t, np.asarray(sol.r) / p.R, "k-", lw=0.8)
    axes[0].set_ylabel("(a) r/R [-]")
    axes[1].plot(t, np.degrees(sol.alpha), "k-", lw=0.8)
    axes[1].set_ylabel(r"(b) $\alpha$ [deg]")
    axes[2].plot(t, np.degrees(sol.beta), "k-", lw=0.8)
    axes[2].set_ylabel(r"(c) $\beta$ [deg]")
    phi = np.asarray(sol.phi)
    styles = ["k-", "r--", "b-.", "g:", "m-"]
    # Balls that keep circulating relative to the rotor (figure 6) are drawn as integrated;
    # balls that settle are drawn wrapped to (-180, 180] deg, as in figure 7(d).
    circulating = bool(np.ptp(np.degrees(phi), axis=1).max() > 720.0)
    for i in range(phi.shape[0]):
        y = np.degrees(phi[i]) if circulating else _wrap_deg(phi[i])
        axes[3].plot(t, y, styles[i % len(styles)], lw=0.9, label=rf"$\phi_{i + 1}$")
    if circulating:
        axes[3].set_ylabel(r"(d) $\phi_i$ [deg, unwrapped]")
    else:
        axes[3].set_ylabel(r"(d) $\phi_i$ [deg]")
        axes[3].set_ylim(-180, 180)
        axes[3].set_yticks([-180, -120, -60, 0, 60, 120, 180])
    axes[3].legend(loc="upper right", fontsize=8)
    axes[3].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, lw=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _run_up(base: abbsim.Params, path: Path) -> dict[str, Any]:
    """The run-up figure and its numbers (DOP853, rtol 1e-8)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    w0 = base.omega0
    lo, hi, duration, hold = RUNUP
    spin = abbsim.Spin.ramp(lo * w0, hi * w0, duration)
    t_end = duration + hold
    ts = np.linspace(0.0, t_end, int(round(t_end * 1000.0)) + 1)
    runs = {}
    for n in (base.n_balls, 0):
        p = base.replace(n_balls=n)
        y0 = np.zeros(2 * p.ndof)
        y0[0] = 1e-3
        y0[4 : 4 + n] = np.radians(45.0) * np.arange(1, n + 1)
        sol = abbsim.simulate(p, t_end, y0, spin=spin, method="dop853", rtol=1e-8, atol=1e-11, t_eval=ts)
        if not sol.success:
            raise abbsim.ConvergenceError(f"run-up with {n} balls failed: {sol.message}")
        runs[n] = (p, sol)
    p2, s2 = runs[base.n_balls]
    p0, s0 = runs[0]
    ramp = (ts > 0.1 * duration) & (ts < duration)
    lag_estimate = -p2.m * p2.R**2 * (hi - lo) * w0 / duration / p2.D
    fig, axes = plt.subplots(4, 1, figsize=(6.4, 8.8), dpi=120, sharex=True)
    axes[0].plot(ts, s2.omega / w0, "k-", lw=0.9)
    axes[0].set_ylabel(r"(a) $\omega/\omega_0$ [-]")
    axes[1].plot(ts, s0.r / p0.R, "r-", lw=0.7, label="without balls")
    axes[1].plot(ts, s2.r / p2.R, "k-", lw=0.7, label=f"with {p2.n_balls} balls")
    axes[1].set_ylabel("(b) r/R [-]")
    axes[1].legend(loc="upper right", fontsize=8)
    styles = ["k-", "b--", "g-.", "m:"]
    for i in range(p2.n_balls):
        axes[2].plot(ts, s2.qdot[:, 4 + i], styles[i % len(styles)], lw=0.8, label=rf"$\dot\phi_{i + 1}$")
    axes[2].axhline(lag_estimate, color="r", lw=0.6, ls=":", label=r"$-mR^2\dot\omega/D$")
    axes[2].set_ylabel(r"(c) $\dot\phi_i$ [rad/s]")
    axes[2].legend(loc="lower right", fontsize=8)
    axes[3].plot(ts, s0.torque, "r-", lw=0.7, label="without balls")
    axes[3].plot(ts, s2.torque, "k-", lw=0.7, label=f"with {p2.n_balls} balls")
    axes[3].set_ylabel("(d) drive torque [N m]")
    axes[3].set_xlabel("t [s]")
    axes[3].legend(loc="upper right", fontsize=8)
    for ax in axes:
        ax.grid(True, lw=0.3)
    fig.suptitle(f"Run-up {lo:g} -> {hi:g} omega0 in {duration:g} s (paper's rotor)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)

    # how robust the end state is: the same run-up from neighbouring starts (the ball angles
    # shifted by -4 ... 4 deg), each balanced if r/R < 1e-4 and the balls at rest at the end
    shifts = np.radians(np.linspace(-4.0, 4.0, RUNUP_NEIGHBOURS))
    balanced = 0
    for dphi in shifts:
        y0 = np.zeros(2 * p2.ndof)
        y0[0] = 1e-3
        y0[4 : 4 + p2.n_balls] = np.radians(45.0) * np.arange(1, p2.n_balls + 1) + dphi
        sn = abbsim.simulate(p2, t_end, y0, spin=spin, method="dop853", rtol=1e-8, atol=1e-11, t_eval=[0.0, t_end])
        if not sn.success:
            raise abbsim.ConvergenceError(f"run-up from a neighbouring start failed: {sn.message}")
        rest = np.all(np.abs(sn.qdot[-1, 4:]) < 1e-3 * hi * w0)
        balanced += int(sn.r[-1] / p2.R < 1e-4 and rest)
    early = (ts > 0.1 * duration) & (ts < 0.3 * duration)

    def peak(sol: Any, p: abbsim.Params) -> dict[str, float]:
        r = np.asarray(sol.r) / p.R
        k = int(np.argmax(r))
        return {"peak_r_over_R": float(r[k]), "omega_ratio_at_peak": float(sol.omega[k] / w0), "r_over_R_end": float(r[-1])}

    return {
        "spin": repr(spin),
        "t_end_s": t_end,
        "with_balls": {
            **peak(s2, p2),
            "mean_lag_during_ramp_rad_s": [float(np.mean(s2.qdot[ramp, 4 + i])) for i in range(p2.n_balls)],
            "mean_lag_early_ramp_rad_s": [float(np.mean(s2.qdot[early, 4 + i])) for i in range(p2.n_balls)],
            "balanced_at_end": bool(s2.r[-1] / p2.R < 1e-4 and np.all(np.abs(s2.qdot[-1, 4:]) < 1e-3 * hi * w0)),
            "neighbouring_starts": int(len(shifts)),
            "neighbouring_starts_balanced": int(balanced),
            "lag_estimate_rad_s": float(lag_estimate),
            "phi_end_deg_mod360": [_deg_mod(a) for a in s2.q[-1, 4:]],
            "peak_torque_N_m": float(np.abs(s2.torque).max()),
        },
        "without_balls": {**peak(s0, p0), "peak_torque_N_m": float(np.abs(s0.torque).max())},
    }


def _deg_mod(a: float) -> float:
    return float((math.degrees(a) + 180.0) % 360.0 - 180.0)


#: Largest map, in cells (``MAX_CELLS`` of abbsim-sweep).
MAX_CELLS = 50_000_000

#: Range of the length of the time responses, s (the figures show 20 s; the output has 2000
#: points per second, so the upper end bounds the memory at about 1 GB).
T_END_RANGE = (1e-3, 1e3)


#: Range of the basin resolution (ball angles per axis; the upper end is 10^6 runs).
BASIN_RANGE = (2, 1000)

#: Spin speed of the basin map, omega/omega0: just above the onset of the balanced state's
#: stability (1.083), where balancing and circulating balls coexist (at 3 omega0 every start
#: balances, a true result that says nothing about the starts).
BASIN_OMEGA_RATIO = 1.2

#: Length of each run of the basin map, s (long enough for the balls to settle or to show
#: that they keep lagging the rotor at 1.2 omega0).
BASIN_T_END = 20.0


def check_options(out: str | Path, nx: object, ny: object, t_end: object, basin: object = 24) -> None:
    """Validate the options of :func:`run` (named as on the command line) before any work.

    Raises
    ------
    ParameterError
        ``--out`` empty or an existing non-folder (or below one); ``--nx``/``--ny`` not an
        integer >= 2 or more than ``MAX_CELLS`` cells together; ``--t-end`` not a real in
        ``T_END_RANGE``.
    """
    text = str(out) if isinstance(out, Path) else out
    if not isinstance(text, str) or not text:
        raise abbsim.ParameterError(f"invalid option `--out` = {out!r}: must name an output folder")
    if "\0" in text:
        raise abbsim.ParameterError(f"invalid option `--out` = {out!r}: contains a NUL character")
    path = Path(text)
    for up in (path, *path.parents):
        if up.exists():
            if not up.is_dir():
                raise abbsim.ParameterError(
                    f"invalid option `--out` = {text!r}: {str(up)!r} exists and is not a folder"
                )
            break
    counts = []
    for name, n in (("--nx", nx), ("--ny", ny)):
        counts.append(_checks.integer(name, n))
        if counts[-1] < 2:
            raise abbsim.ParameterError(f"invalid option `{name}` = {n!r}: must be an integer >= 2")
    if counts[0] * counts[1] > MAX_CELLS:
        raise abbsim.ParameterError(
            f"invalid option `--nx` x `--ny` = {counts[0]} x {counts[1]}: a map may have at most {MAX_CELLS} cells"
        )
    t = _checks.real("--t-end", t_end)
    lo, hi = T_END_RANGE
    if not lo <= t <= hi:  # also refuses NaN
        raise abbsim.ParameterError(f"invalid option `--t-end` = {t!r}: must be a time in [{lo:g}, {hi:g}] s")
    nb = BASIN_RANGE[0] if basin is None else _checks.integer("--basin", basin)
    if not BASIN_RANGE[0] <= nb <= BASIN_RANGE[1]:
        raise abbsim.ParameterError(
            f"invalid option `--basin` = {basin!r}: must be an integer from {BASIN_RANGE[0]} to {BASIN_RANGE[1]}"
        )


def run(
    out: Path,
    *,
    nx: int = 401,
    ny: int = 201,
    t_end: float = 20.0,
    basin: Optional[int] = 24,
    quiet: bool = False,
    runup: bool = True,
    campbell: bool = True,
    bifurcation: bool = True,
) -> dict[str, Any]:
    """Compute everything and write the files; returns the summary dictionary. ``runup=False``
    leaves out the run-up, ``campbell=False`` the Campbell diagram, ``bifurcation=False`` the
    bifurcation diagram and ``basin=None`` the basin map (the paper's own figures and numbers
    only).

    The options are validated first (:func:`check_options`); nothing is written if one is bad.
    """
    check_options(out, nx, ny, t_end, basin)
    nx, ny, t_end = int(nx), int(ny), float(t_end)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    total = len(MAPS) + len(RESPONSES) + 2 + int(runup) + int(campbell) + int(bifurcation) + int(basin is not None)
    step = 0

    def progress(text: str) -> None:
        nonlocal step
        step += 1
        if not quiet:
            _progress(step, total, text, t0)

    base = abbsim.Params.paper()
    summary: dict[str, Any] = {
        "abbsim_version": abbsim.__version__,
        "baseline": base.to_dict(),
        "errata_applied": ERRATA_APPLIED,
        "files": [],
    }
    claims: list[dict[str, Any]] = []

    # -- stability maps (figures 3 and 4)
    xs = np.linspace(X_RANGE[0], X_RANGE[1], nx)
    maps: dict[str, Any] = {}
    for stem, name, (lo, hi), label in MAPS:
        ys = np.linspace(lo, hi, ny)
        m = abbsim.stability_map(base, x=(X_NAME, xs), y=(name, ys), method="fast")
        maps[stem] = (m, ys)
        _plot_map(m, xs, ys, label, MAP_TITLES[stem], out / f"{stem}.png")
        summary["files"].append(f"{stem}.png")
        progress(f"map {stem}: omega_ratio x {name}, {nx}x{ny} cells")

    # claims on the maps
    m3a, y3a = maps["fig3a"]
    v3a = np.asarray(m3a.verdict)
    below = 2.0 * y3a < base.eccentricity_ratio
    claims.append(
        {
            "claim": "2m/M < eps/R -> no balanced equilibrium (figure 3a, eq. 36)",
            "holds": bool(np.all(v3a[below, :] == "no_equilibrium") and not np.any(v3a[~below, :] == "no_equilibrium")),
        }
    )
    m3b, y3b = maps["fig3b"]
    v3b = np.asarray(m3b.verdict)
    above = y3b > 2.0 * base.mass_ratio
    claims.append(
        {
            "claim": "eps/R > 2m/M -> no balanced equilibrium (figure 3b, eq. 36)",
            "holds": bool(np.all(v3b[above, :] == "no_equilibrium")),
        }
    )
    for stem, label in [("fig4a", "D = 0"), ("fig4b", "zeta_t = 0")]:
        m, ys = maps[stem]
        row = np.asarray(m.stable)[0, :]
        claims.append(
            {
                "claim": f"{label} -> unstable at every speed of the map (figure {stem[3:]})",
                "holds": bool(ys[0] == 0.0 and not row.any()),
            }
        )
    m4c, y4c = maps["fig4c"]
    claims.append(
        {
            "claim": "zeta_r = 0 -> a stable region exists (figure 4c)",
            "holds": bool(y4c[0] == 0.0 and np.asarray(m4c.stable)[0, :].any()),
        }
    )

    # -- single-point results
    w1, w2 = abbsim.natural_frequencies(base)
    onsets = abbsim.onset_speeds(base, omega_ratio=(0.0, 5.0))
    summary["natural_frequencies"] = {
        "omega_1_rad_s": w1,
        "omega_2_rad_s": w2,
        "omega_1_ratio": w1 / base.omega0,
        "omega_2_ratio": w2 / base.omega0,
    }
    summary["onset_speeds_omega_ratio"] = [float(o) for o in onsets]
    verdicts = {}
    for w in (0.5, 1.0, 3.0):
        rep = abbsim.stability(base.replace(omega_ratio=w))
        verdicts[w] = rep
        summary.setdefault("stability", {})[str(w)] = {
            "verdict": rep.verdict,
            "abscissa_rad_s": float(rep.abscissa),
        }
    claims.append(
        {
            "claim": "omega/omega0 = 0.5 and 1 unstable, 3 stable (section 5)",
            "holds": bool(
                verdicts[0.5].verdict == "unstable"
                and verdicts[1.0].verdict == "unstable"
                and verdicts[3.0].verdict == "stable"
            ),
        }
    )
    zr = abbsim.stability(base.replace(omega_ratio=3.0, zeta_r=0.0))
    claims.append({"claim": "zeta_r = 0 -> stable at omega/omega0 = 3", "holds": bool(zr.verdict == "stable")})
    phi_star = np.degrees(np.asarray(abbsim.balanced_equilibrium(base.replace(omega_ratio=3.0))))
    summary["balanced_phi_deg"] = phi_star.tolist()
    claims.append(
        {
            "claim": "n = 2 balanced ball angles are +-120 deg (eq. 24, ERRATA 2)",
            "holds": bool(np.allclose(np.sort(phi_star), [-120.0, 120.0], atol=1e-9)),
        }
    )
    unstable_above_w1 = [w for w in (0.5, 1.0, 3.0) if w > w1 / base.omega0 and verdicts[w].verdict != "stable"]
    claims.append(
        {
            "claim": "conclusion (3): stable whenever omega > omega_1 (ERRATA 11)",
            "holds": not unstable_above_w1,
            "note": (
                f"omega_1/omega0 = {w1 / base.omega0:.6g}; unstable although above omega_1 at omega/omega0 = "
                f"{unstable_above_w1}; onset speeds {[round(float(o), 6) for o in onsets]}"
            ),
        }
    )
    progress("natural frequencies, onset speeds, single-point verdicts")

    # -- time responses (figures 5-7)
    responses: dict[str, Any] = {}
    for stem, w in RESPONSES:
        p = base.replace(omega_ratio=w)
        # output on a fixed grid (dense output / exact stepping): memory grows with the plot,
        # not with the number of steps; 0.5 ms resolves the fastest transient (|lambda| ~ 1.4e3
        # 1/s at omega/omega0 = 3) without aliasing in the plot
        n_out = max(4001, int(round(t_end * 2000.0)) + 1)
        sol = abbsim.simulate(p, t_end, t_eval=np.linspace(0.0, t_end, n_out))
        if not sol.success:
            raise abbsim.ConvergenceError(f"time response at omega/omega0 = {w} failed: {sol.message}")
        _plot_response(sol, p, f"Figure {stem[3:]}: time response at omega/omega0 = {w:g}", out / f"{stem}.png")
        summary["files"].append(f"{stem}.png")
        phi_end = np.asarray(sol.phi)[:, -1]
        responses[str(w)] = {
            "t_end_s": float(sol.t[-1]),
            "r_over_R_end": float(sol.r[-1] / p.R),
            "alpha_end_rad": float(sol.alpha[-1]),
            "beta_end_rad": float(sol.beta[-1]),
            "phi_end_deg_mod360": [_deg_mod(a) for a in phi_end],
            "method": "generalized-alpha (default settings)",
            "nfev": int(sol.nfev),
        }
        progress(f"time response {stem}: omega/omega0 = {w:g}, {t_end:g} s")
    summary["time_responses"] = responses
    r3 = responses["3.0"]
    claims.append(
        {
            "claim": "omega/omega0 = 3 balances: r/R < 1e-5, |alpha|, |beta| < 1e-4, phi -> +-120 deg (figure 7)",
            "holds": bool(
                r3["r_over_R_end"] < 1e-5
                and abs(r3["alpha_end_rad"]) < 1e-4
                and abs(r3["beta_end_rad"]) < 1e-4
                and np.allclose(sorted(r3["phi_end_deg_mod360"]), [-120.0, 120.0], atol=0.01)
            ),
        }
    )
    r05 = responses["0.5"]
    claims.append(
        {
            "claim": "omega/omega0 = 0.5 settles with r != 0 and phi1 = phi2 (figure 5)",
            "holds": bool(r05["r_over_R_end"] > 1e-4 and abs(r05["phi_end_deg_mod360"][0] - r05["phi_end_deg_mod360"][1]) < 0.01),
        }
    )
    try:
        eqs = abbsim.unbalanced_equilibria(base.replace(omega_ratio=0.5))
        summary["unbalanced_equilibria_0.5"] = [
            {
                "r_over_R": float(e.r / base.R),
                "psi_deg": math.degrees(e.psi),
                "alpha_rad": float(e.alpha),
                "beta_rad": float(e.beta),
                "phi_deg": [_deg_mod(a) for a in e.phi],
                "stable": bool(e.stable),
            }
            for e in eqs
        ]
    except abbsim.AbbError as exc:  # reported, not hidden
        summary["unbalanced_equilibria_0.5"] = f"failed: {exc}"
    progress("unbalanced equilibria at omega/omega0 = 0.5")

    if runup:
        summary["run_up"] = _run_up(base, out / "runup.png")
        summary["files"].append("runup.png")
        progress(f"run-up {RUNUP[0]:g} -> {RUNUP[1]:g} omega0 with and without balls")

    if campbell:
        summary["campbell"] = _campbell(base, out / "campbell.png")
        summary["files"].append("campbell.png")
        progress(f"Campbell diagram 0 ... {CAMPBELL_RANGE[1]:g} omega0, without and with the balls")

    if bifurcation:
        summary["bifurcation"] = _bifurcation(base, out / "bifurcation.png")
        summary["files"].append("bifurcation.png")
        progress(f"bifurcation diagram in omega/omega0 on {BIFURCATION_RANGE}")

    # -- basin of attraction just above the onset speed over the two initial ball angles
    if basin is not None:
        nb = int(basin)
        summary["basin"] = _basin(base.replace(omega_ratio=BASIN_OMEGA_RATIO), nb, out / "fig_basin.png")
        summary["files"].append("fig_basin.png")
        progress(f"basin map at omega/omega0 = {BASIN_OMEGA_RATIO:g}: {nb}x{nb} starts, {BASIN_T_END:g} s each")

    summary["claims"] = claims
    summary["elapsed_s"] = time.perf_counter() - t0
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    (out / "summary.md").write_text(_markdown(summary))
    summary["files"] += ["summary.json", "summary.md"]
    return summary


def _cli(out: str | Path, nx: int, ny: int, t_end: float, basin: int) -> int:
    """``abbsim reproduce`` after the command line (crates/abbsim-cli) has parsed and validated
    the options: run, print the claims; returns the exit code (2 with ``error: ...`` on stderr
    for a failed computation, an unwritable folder or a missing matplotlib)."""
    try:
        summary = run(Path(out), nx=nx, ny=ny, t_end=t_end, basin=basin)
    except abbsim.AbbError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # an output folder that cannot be created or written
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except ImportError as exc:  # matplotlib missing for the plots
        print(f"error: {exc} (install the plotting extra: pip install 'abbsim[plot]')", file=sys.stderr)
        return 2
    print(f"wrote {len(summary['files'])} files to {out}")
    for c in summary["claims"]:
        print(("  holds        " if c["holds"] else "  DOES NOT HOLD ") + c["claim"])
    # Claims that do not hold are findings, reported in summary.md; conclusion (3) is expected
    # not to hold (ERRATA 11), so the exit code does not depend on them.
    sys.stdout.flush()
    return 0
#: Range of the bifurcation figure, omega/omega0, and the speed of its unbalanced starts.
BIFURCATION_RANGE = (0.05, 3.0)
BIFURCATION_UNBALANCED_AT = 0.5
#: Orbits of the cycle family born at the Hopf point drawn in the bifurcation figure.
BIFURCATION_CYCLES = 40


def _bifurcation(p: abbsim.Params, path: Path) -> dict[str, Any]:
    """Bifurcation diagram of the paper's rotor in omega/omega0: the balanced branch (r = 0)
    with its Hopf points, the unbalanced branches through ``unbalanced_equilibria`` at
    omega/omega0 = 0.5 with their folds; r/R against omega/omega0, stable solid, unstable
    dashed. Returns the Hopf points and folds for the summary."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lo, hi = BIFURCATION_RANGE
    fig, ax = plt.subplots(figsize=(7, 4.5))
    balanced = abbsim.continuation(p, "omega_ratio", (max(lo, 0.2), hi))
    balanced.plot(ax=ax, R=p.R, color="k", label="balanced")
    branches = [balanced]
    seen: list[Any] = []
    p_u = p.replace(omega_ratio=BIFURCATION_UNBALANCED_AT)
    for k, eq in enumerate(e for e in abbsim.unbalanced_equilibria(p_u) if e.r > 0):
        br = abbsim.continuation(p_u, "omega_ratio", (lo, hi), start=eq)
        # two starts on one branch give the same branch: keep it once
        key = (
            round(float(br.parameter.max()), 6),
            round(float(br.parameter.min()), 6),
            tuple(round(s.parameter, 8) for s in br.special_points if s.kind == "fold"),
        )
        if key in seen:
            continue
        seen.append(key)
        # C1 (orange) is the cycle family's colour (PeriodicOrbits.plot)
        br.plot(ax=ax, R=p.R, color=f"C{0 if k == 0 else k + 1}", label="unbalanced" if k == 0 else None)
        branches.append(br)
    # -- the cycle family born at the balanced state's first Hopf point (the onset of
    #    stability), max r/R along each orbit on the same axes
    hopf = [s for s in balanced.special_points if s.kind == "hopf"]
    cycles = None
    if hopf:
        cycles = abbsim.periodic_orbits(p, hopf[0], "omega_ratio", (lo, hi), max_points=BIFURCATION_CYCLES)
        cycles.plot(ax=ax)
        ax.plot([], [], "-", color="C1", label="cycles (max r/R)")
        # the family is small beside the unbalanced branches: an inset around it
        x0, x1 = float(cycles.parameter.min()), float(cycles.parameter.max())
        pad = 0.25 * (x1 - x0)
        ins = ax.inset_axes((0.55, 0.35, 0.4, 0.35))
        balanced.plot(ax=ins, R=p.R, color="k")
        cycles.plot(ax=ins)
        ins.set_xlim(x0 - pad, x1 + pad)
        ins.set_ylim(-0.05 * float(cycles.amplitude.max()), 1.15 * float(cycles.amplitude.max()))
        ins.set_xlabel("")
        ins.set_ylabel("")
        ins.set_title("cycles near the Hopf point", fontsize=8)
        ins.tick_params(labelsize=7)
    ax.set_xlabel("omega / omega0")
    ax.set_ylabel("r / R")
    ax.set_title("Bifurcation diagram of the paper's rotor (stable solid, unstable dashed)")
    ax.legend(loc="upper right", fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return {
        "range_omega_ratio": [lo, hi],
        "hopf_omega_ratio": [
            {"omega_ratio": s.parameter, "frequency_rad_s": s.frequency, "lyapunov": s.lyapunov}
            for s in balanced.special_points
            if s.kind == "hopf"
        ],
        "folds_omega_ratio": sorted(
            {round(s.parameter, 12) for b in branches[1:] for s in b.special_points if s.kind == "fold"}
        ),
        "unbalanced_hopf_omega_ratio": sorted(
            {round(s.parameter, 12) for b in branches[1:] for s in b.special_points if s.kind == "hopf"}
        ),
        "unbalanced_branches": len(branches) - 1,
        "cycles": None
        if cycles is None
        else {
            "orbits": len(cycles.parameter),
            "omega_ratio": [float(cycles.parameter.min()), float(cycles.parameter.max())],
            "period_s": [float(cycles.period.min()), float(cycles.period.max())],
            "max_r_over_R": float(cycles.amplitude.max()),
            "stable_orbits": int(cycles.stable.sum()),
            "special_points": [
                {"kind": s.kind, "omega_ratio": s.parameter, "period_s": s.period} for s in cycles.special_points
            ],
        },
    }


#: Speed range of the Campbell figure, omega/omega0, and its number of speeds.
CAMPBELL_RANGE = (0.0, 3.0)
CAMPBELL_SPEEDS = 301


def _campbell(p: abbsim.Params, path: Path) -> dict[str, Any]:
    """The Campbell diagram of the rotor alone and of the rotor with its balls (about the
    balanced state), side by side, and the critical speeds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    speeds = np.linspace(*CAMPBELL_RANGE, CAMPBELL_SPEEDS)
    cb = abbsim.campbell(p, omega_ratio=speeds)
    # omega = 0 is left out with the balls: without spin their angles are not determined
    cbb = abbsim.campbell(p, omega_ratio=speeds[speeds > 0], balancer=True)
    crit = abbsim.critical_speeds(p, omega_ratio=CAMPBELL_RANGE)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    cb.plot(ax=ax1)
    cbb.plot(ax=ax2)
    ax1.set_title("(a) rotor alone (no balls)")
    ax2.set_title(f"(b) with its {p.n_balls} balls, about the balanced state")
    ax2.set_ylabel("")
    fig.suptitle("Campbell diagram of the paper's rotor")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    w0 = p.omega0
    unstable = ~cbb.stable & (cbb.damping_ratio < 0)
    grow = cbb.omega[unstable.any(axis=1)] / w0
    return {
        "range_omega_ratio": list(CAMPBELL_RANGE),
        "speeds": CAMPBELL_SPEEDS,
        "critical_speeds_rad_s": [float(w) for w in crit],
        "critical_speeds_omega_ratio": [float(w / w0) for w in crit],
        "whirl_at_rest_rad_s": sorted({round(float(f), 9) for f in cb.frequency[0]}),
        "balancer_modes": int(cbb.n_modes),
        "balancer_unstable_omega_ratio": [float(grow.min()), float(grow.max())] if grow.size else None,
    }


def _basin(p: abbsim.Params, n: int, path: Path) -> dict[str, Any]:
    """The basin map over (phi_1, phi_2) in [0, 360) deg at ``p``'s speed, its figure, and its
    summary. The question it answers: from which starting ball positions do the balls reach
    the balanced state, just above the speed where it becomes stable?"""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    angles = np.radians(np.arange(n) * (360.0 / n))
    b = abbsim.basin_map(p, x=("phi_1", angles), y=("phi_2", angles), t_end=BASIN_T_END)
    w = p.omega_ratio
    onset = abbsim.onset_speeds(p.replace(omega_ratio=1.0))
    from matplotlib.patches import Patch

    from ._ensemble import _COLOURS

    fig, ax = plt.subplots(figsize=(5.8, 6.0))
    b.plot(ax=ax, legend=False)
    ax.set_aspect("equal")
    labels = {"balanced": "balanced", "circulating": "balls circulating", "other": "still moving at t_end"}
    present = [o for o, c in b.ensemble.counts().items() if c]
    ax.legend(
        handles=[Patch(color=_COLOURS[o], label=labels.get(o, o)) for o in present],
        loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=len(present), fontsize="small",
    )  # fmt: skip
    ax.set_title(
        f"Which starts balance at omega/omega0 = {w:g}?\n"
        f"(the balanced state is stable above {onset[0]:.4g}): {b.fraction('balanced'):.0%} balance, "
        f"{b.fraction('circulating'):.0%} circulate",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return {
        "question": (
            f"Just above the onset speed of stability ({onset[0]:.6g} omega0), from which starting "
            f"ball positions do the balls reach the balanced state at omega/omega0 = {w:g}?"
        ),
        "omega_ratio": w,
        "grid": f"{n}x{n} ball angles phi_1, phi_2 in [0, 360) deg; r0 = 1 mm, alpha = beta = 18 deg",
        "t_end_s": BASIN_T_END,
        "method": "dop853 (rtol 1e-8, atol 1e-10)",
        "fraction_balanced": b.fraction("balanced"),
        "fraction_circulating": b.fraction("circulating"),
        "counts": b.ensemble.counts(),
    }


def _markdown(s: dict[str, Any]) -> str:
    nf = s["natural_frequencies"]
    lines = [
        "# abbsim: the paper's results, reproduced",
        "",
        f"abbsim {s['abbsim_version']}; baseline omega0 = {s['baseline']['omega0']:.6f} rad/s.",
        "",
        "## Natural frequencies of the rotor without balls (eq. 37, corrected)",
        "",
        f"- omega_1 = {nf['omega_1_rad_s']:.6g} rad/s (omega_1/omega0 = {nf['omega_1_ratio']:.6g})",
        f"- omega_2 = {nf['omega_2_rad_s']:.6g} rad/s (omega_2/omega0 = {nf['omega_2_ratio']:.6g})",
        "",
        "## Onset speeds (unstable <-> stable transitions on 0 < omega/omega0 <= 5)",
        "",
        ", ".join(f"{o:.9g}" for o in s["onset_speeds_omega_ratio"]) or "none",
        "",
        "## Stability of the balanced state",
        "",
        "| omega/omega0 | verdict | spectral abscissa [rad/s] |",
        "|---|---|---|",
    ]
    for w, v in s["stability"].items():
        lines.append(f"| {w} | {v['verdict']} | {v['abscissa_rad_s']:.6e} |")
    lines += ["", "## Time responses (end of run)", "", "| omega/omega0 | r/R | alpha [rad] | beta [rad] | phi [deg, mod 360] |", "|---|---|---|---|---|"]
    for w, v in s["time_responses"].items():
        phis = ", ".join(f"{a:.5f}" for a in v["phi_end_deg_mod360"])
        lines.append(f"| {w} | {v['r_over_R_end']:.5e} | {v['alpha_end_rad']:.5e} | {v['beta_end_rad']:.5e} | {phis} |")
    lines += ["", "## Unbalanced equilibria at omega/omega0 = 0.5", ""]
    ue = s.get("unbalanced_equilibria_0.5")
    if isinstance(ue, list):
        lines += ["| r/R | psi [deg] | alpha [rad] | beta [rad] | phi [deg] | stable |", "|---|---|---|---|---|---|"]
        for e in ue:
            phis = ", ".join(f"{a:.5f}" for a in e["phi_deg"])
            lines.append(
                f"| {e['r_over_R']:.5e} | {e['psi_deg']:.5f} | {e['alpha_rad']:.5e} | {e['beta_rad']:.5e} | {phis} | {e['stable']} |"
            )
    else:
        lines.append(str(ue))
    bf = s.get("bifurcation")
    if bf:
        lo, hi = bf["range_omega_ratio"]
        lines += [
            "",
            f"## Bifurcation diagram in omega/omega0, {lo:g} ... {hi:g} (bifurcation.png)",
            "",
        ]
        for h in bf["hopf_omega_ratio"]:
            kind = "supercritical" if h["lyapunov"] is not None and h["lyapunov"] < 0 else "subcritical"
            lines.append(
                f"- balanced state, Hopf point at omega/omega0 = {h['omega_ratio']:.10g} "
                f"(frequency {h['frequency_rad_s']:.6g} rad/s, l1 = {h['lyapunov']:.4g}, {kind})"
            )
        lines.append("- unbalanced branches, folds at omega/omega0 = " + (", ".join(f"{f:.10g}" for f in bf["folds_omega_ratio"]) or "none"))
        lines.append(
            "- unbalanced branches, Hopf points at omega/omega0 = "
            + (", ".join(f"{f:.10g}" for f in bf["unbalanced_hopf_omega_ratio"]) or "none")
        )
        cy = bf.get("cycles")
        if cy:
            sps = ", ".join(f"{c['kind']} at {c['omega_ratio']:.8g}" for c in cy["special_points"]) or "none"
            lines.append(
                f"- cycles born at the first Hopf point: {cy['orbits']} orbits on omega/omega0 in "
                f"[{cy['omega_ratio'][0]:.6g}, {cy['omega_ratio'][1]:.6g}], period {cy['period_s'][0]:.6g} ... "
                f"{cy['period_s'][1]:.6g} s, max r/R up to {cy['max_r_over_R']:.3g}, {cy['stable_orbits']} stable; "
                f"special points: {sps}"
            )
    cb = s.get("campbell")
    if cb:
        lo, hi = cb["range_omega_ratio"]
        crit = ", ".join(
            f"{w:.9g} rad/s ({r:.9g} omega0)" for w, r in zip(cb["critical_speeds_rad_s"], cb["critical_speeds_omega_ratio"])
        )
        lines += [
            "",
            f"## Campbell diagram, {lo:g} ... {hi:g} omega0 (campbell.png)",
            "",
            f"Forward synchronous critical speeds of the rotor without balls: {crit or 'none'}.",
        ]
        un = cb.get("balancer_unstable_omega_ratio")
        lines.append(
            f"With the balls ({cb['balancer_modes']} modes about the balanced state): "
            + (f"a growing mode from {un[0]:.4g} to {un[1]:.4g} omega0." if un else "no growing mode.")
        )
    bs = s.get("basin")
    if bs:
        counts = ", ".join(f"{k} {v}" for k, v in bs["counts"].items() if v)
        lines += [
            "",
            f"## Basin of attraction at omega/omega0 = {bs['omega_ratio']:g} (fig_basin.png)",
            "",
            f"{bs['question']}",
            "",
            f"{bs['grid']}, {bs['t_end_s']:g} s each: **{bs['fraction_balanced']:.1%} balance**, "
            f"{bs['fraction_circulating']:.1%} end with the balls circulating ({counts}).",
        ]
    ru = s.get("run_up")
    if ru:
        wb, nb = ru["with_balls"], ru["without_balls"]
        lines += [
            "",
            f"## Run-up ({ru['spin']}, then constant to t = {ru['t_end_s']:g} s)",
            "",
            "| | peak r/R | at omega/omega0 | r/R at the end | peak drive torque [N m] |",
            "|---|---|---|---|---|",
            f"| with balls | {wb['peak_r_over_R']:.5g} | {wb['omega_ratio_at_peak']:.4g} | {wb['r_over_R_end']:.3e} | {wb['peak_torque_N_m']:.4g} |",
            f"| without balls | {nb['peak_r_over_R']:.5g} | {nb['omega_ratio_at_peak']:.4g} | {nb['r_over_R_end']:.3e} | {nb['peak_torque_N_m']:.4g} |",
            "",
            "Mean ball lag during the ramp (phi_i_dot, rad/s): "
            + ", ".join(f"{v:.4g}" for v in wb["mean_lag_during_ramp_rad_s"])
            + f" (drag-limited estimate -m R^2 omegadot / D = {wb['lag_estimate_rad_s']:.4g}); ball angles at the end "
            + ", ".join(f"{a:.3f}" for a in wb["phi_end_deg_mod360"])
            + " deg.",
            "",
            f"End state: {'balanced' if wb['balanced_at_end'] else 'not balanced (the balls still circulate)'}; "
            f"from {wb['neighbouring_starts']} neighbouring starts (ball angles shifted by -4 ... 4 deg) "
            f"{wb['neighbouring_starts_balanced']} end balanced: the outcome of the passage through the "
            "critical speeds depends on the start, although the balanced state is stable at the end speed.",
        ]
    lines += ["", "## The paper's claims, checked on the computed results", ""]
    for c in s["claims"]:
        mark = "holds" if c["holds"] else "DOES NOT HOLD"
        note = f" ({c['note']})" if c.get("note") else ""
        lines.append(f"- **{mark}**: {c['claim']}{note}")
    lines += ["", "## Errata applied", ""] + [f"- {e}" for e in s["errata_applied"]]
    lines += ["", f"Computed in {s['elapsed_s']:.1f} s.", ""]
    return "\n".join(lines)
