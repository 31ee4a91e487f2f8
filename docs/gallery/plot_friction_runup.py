"""
Friction: the residual vibration after a run-up, and a temporary speed reduction
================================================================================

*A designer's question:* balls that stick stop wherever friction can hold them, so every run
ends with a different residual vibration. What is its distribution after a run-up, and does a
temporary speed reduction (run up, dwell at a lower speed, return; Machines 8 (2020) 74) make it
smaller?

The paper's rotor with its two balls and rolling resistance mu_s = 1e-3, mu_k = 0.8 mu_s, run up
from 2 to 3 omega0 in 1 s from the rotor at rest and the balls at random angles (48 starts), by
``abbsim.ensemble`` with ``spin=`` a ``Spin.table`` (true stick law, every stick and slip event
located). The second schedule adds a dwell at 2 omega0 (nearer the critical speed, where the
same residual imbalance gives a larger whirl, so the balls slip again and move on). The
distributions of the final whirl r are drawn as empirical CDFs in units of mu R, with the
median's 95 % interval from the order statistics, and the first-order worst case of the dead
band (2 mu R, ``abbsim.dead_band``) as a line: every run ends inside it.

At this coefficient the dwell pulls the whole distribution down (the median from about 1.0 to
about 0.45 mu R when written). It is not a rule: at mu_s = 2e-3 the same dwell made the median
worse in the runs behind the issue's closing note (1.5 against 0.6 mu R) — the schedule has to be
chosen for the balancer, which is what this kind of study is for.
"""

import matplotlib.pyplot as plt
import numpy as np
from scipy.stats import binom

import abbsim

mu = 1e-3
p = abbsim.Params.paper().replace(omega_ratio=3.0, mu_static=mu, mu_kinetic=0.8 * mu)
w0 = p.omega0
rng = np.random.default_rng(1)
n = 48
Y0 = np.array(
    [abbsim.state_from_paper(p, r=0.0, alpha=0.0, beta=0.0, phi=rng.uniform(0, 2 * np.pi, 2)) for _ in range(n)]
)
schedules = {
    "run-up": abbsim.Spin.table([0.0, 1.0, 10.0], [2 * w0, 3 * w0, 3 * w0]),
    "run-up, dwell at 2 omega0, return": abbsim.Spin.table(
        [0.0, 1.0, 4.0, 4.3, 5.3, 5.6, 10.0], [2 * w0, 3 * w0, 3 * w0, 2 * w0, 2 * w0, 3 * w0, 3 * w0]
    ),
}
worst = abbsim.dead_band(p, mu).worst_whirl  # the band's exact worst case at 3 omega0


def median_interval(x: np.ndarray, conf: float = 0.95) -> tuple[float, float]:
    """Distribution-free interval of the median: order statistics j, k with
    P(j <= B < k) >= conf for B ~ Binomial(n, 1/2)."""
    s = np.sort(x)
    j = int(binom.ppf((1 - conf) / 2, len(s), 0.5))
    k = int(binom.ppf(1 - (1 - conf) / 2, len(s), 0.5))
    return float(s[max(j - 1, 0)]), float(s[min(k, len(s) - 1)])


fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4.4))
for name, spin in schedules.items():
    e = abbsim.ensemble(p, Y0, t_end=10.0, spin=spin)
    r = np.hypot(e.final_q[:, 0], e.final_q[:, 1]) / (mu * p.R)
    lo, hi = median_interval(r)
    print(
        f"{name}: outcomes {dict(zip(*np.unique(e.outcome, return_counts=True)))}; residual whirl / (mu R): "
        f"median {np.median(r):.3f} (95 % interval {lo:.3f} .. {hi:.3f}), worst {r.max():.3f}"
    )
    ax0.step(np.sort(r), np.arange(1, n + 1) / n, where="post", label=f"{name} (median {np.median(r):.2f})")
    t = np.linspace(0.0, 10.0, 501)
    ax1.plot(t, [spin.omega(x) / w0 for x in t], label=name)
ax0.axvline(worst / (mu * p.R), color="k", ls="--", lw=1, label="dead band worst case")
ax0.set_xlabel("residual whirl r / (mu R)")
ax0.set_ylabel("fraction of runs")
ax0.set_xlim(left=0.0)
ax0.legend(fontsize=8)
ax1.set_xlabel("t [s]")
ax1.set_ylabel("omega / omega0")
ax1.legend(fontsize=8)
fig.tight_layout()
plt.show()
