"""
Bifurcation diagram: how does the balanced state gain stability, and what whirl is there below?
===============================================================================================

*A designer's question:* the stability map says the balanced state is stable above
omega/omega0 = 1.083. What happens there: which kind of bifurcation is it, and what
oscillation does the rotor settle into just below it?

``abbsim.continuation`` follows the balanced state in omega/omega0 with its stability (solid
stable, dashed unstable), and the unbalanced equilibria (the balls not cancelling the
imbalance) from ``abbsim.unbalanced_equilibria`` at 0.5 omega0; it locates the Hopf point of
the balanced state, with the first Lyapunov coefficient l1 (its
sign says whether the cycles born there are stable). ``abbsim.periodic_orbits`` then follows
the family of periodic orbits (the whirl of the balls lagging the rotor) from that Hopf point:
their largest r/R, stable orbits solid. The Hopf point is supercritical (l1 < 0): just below
the onset speed the rotor settles on a small stable whirl, which loses stability at a period
doubling a little lower.
"""

import matplotlib.pyplot as plt

import abbsim

p = abbsim.Params.paper()
balanced = abbsim.continuation(p, "omega_ratio", (0.2, 3.0))
hopf = [s for s in balanced.special_points if s.kind == "hopf"]
for s in hopf:
    kind = "supercritical" if s.lyapunov < 0 else "subcritical"
    print(f"Hopf point at omega/omega0 = {s.parameter:.6f}, frequency {s.frequency:.5g} rad/s, "
          f"l1 = {s.lyapunov:.3g} ({kind})")
# 75 RK4 steps per shooting segment (default 150) give the same family here, twice as fast
cycles = abbsim.periodic_orbits(p, hopf[0], "omega_ratio", (0.2, 3.0), max_points=30, steps_per_segment=75)
print(cycles)

# the unbalanced equilibria (balls not cancelling the imbalance), followed from 0.5 omega0
p_u = p.replace(omega_ratio=0.5)
unbalanced = [
    abbsim.continuation(p_u, "omega_ratio", (0.2, 3.0), start=e) for e in abbsim.unbalanced_equilibria(p_u) if e.r > 0
]
stable_u = [e for e in abbsim.unbalanced_equilibria(p_u) if e.r > 0 and e.stable]
print(f"{len(unbalanced)} unbalanced branches; stable at 0.5 omega0: r/R = "
      + ", ".join(f"{e.r / p.R:.4f}" for e in stable_u))

fig, (ax, ins) = plt.subplots(1, 2, figsize=(11, 4.2))
for k, br in enumerate(unbalanced):
    br.plot(ax=ax, R=p.R, color="C0", label="unbalanced equilibria" if k == 0 else None)
for a in (ax, ins):
    balanced.plot(ax=a, R=p.R, color="k", label="balanced state")
    cycles.plot(ax=a)
    a.plot([], [], "-", color="C1", label="cycles born at the Hopf point (max r/R)")
    a.set_xlabel("omega / omega0")
    a.set_ylabel("r / R")
ax.set_title("equilibria and cycles, 0.2 ... 3 omega0")
ax.legend(loc="upper right", fontsize="small")
x0, x1 = float(cycles.parameter.min()), float(cycles.parameter.max())
pad = 0.3 * (x1 - x0)
ins.set_xlim(x0 - pad, x1 + pad)
ins.set_ylim(-0.05 * float(cycles.amplitude.max()), 1.2 * float(cycles.amplitude.max()))
ins.set_title("near the Hopf point")
ins.legend(loc="upper right", fontsize="small")
fig.tight_layout()
