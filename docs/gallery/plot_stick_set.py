"""
Friction: how well does a balancer with sticking balls balance?
===============================================================

*A designer's question:* the balls of a real balancer stop wherever friction can hold them.
How large is the residual vibration then, at worst and on average, and how does it change with
the friction coefficient and the speed?

The paper's rotor at 3 omega0 with its two balls: ``abbsim.stick_set`` maps, over the two balls'
angles, the friction coefficient each configuration needs to stay at rest. For a static
coefficient of 1e-2 the stick set (outlined) is large and the dead band about the balanced states
(filled) holds a third of all configurations; ``statistics`` gives the residual whirl for balls at
rest uniformly over it. ``abbsim.dead_band`` gives the band's worst case exactly: to first order
2 mu R at this balanced state, whatever the speed and the damping, as the second panel shows for
three speeds (the lines fall on each other until mu (M + 2m)/m is no longer small). Below the
freeze speed (``abbsim.freeze_speed``) every configuration sticks: the balls stay wherever they
are.
"""

import matplotlib.pyplot as plt
import numpy as np

import abbsim

p = abbsim.Params.paper().replace(omega_ratio=3.0)
s = abbsim.stick_set(p, mu_static=1e-2, n=181)
st = s.statistics()
print(s)
print(
    f"dead band: {st['cells'] / s.ratio.size:.0%} of the configurations; residual whirl "
    f"worst {st['whirl']['worst'] * 1e3:.2f} mm, median {st['whirl']['quantiles'][0.5] * 1e3:.2f} mm "
    f"(R = {p.R * 1e3:.0f} mm)"
)

fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4.6))
s.plot(ax=ax0)

mus = np.logspace(-5, -2.7, 12)  # above ~2e-3 the band is no longer small: dead_band refuses
for w in (1.5, 3.0, 6.0):
    q = p.replace(omega_ratio=w)
    worst = [abbsim.dead_band(q, mu).worst_whirl for mu in mus]
    ax1.loglog(mus, np.array(worst) / p.R, "o-", ms=3, label=f"omega = {w:g} omega0")
ax1.loglog(mus, 2 * mus, "k--", lw=1, label="first order: 2 mu R")
ax1.set_xlabel("static friction coefficient mu")
ax1.set_ylabel("worst residual whirl / R")
ax1.legend()
w_f = abbsim.freeze_speed(p, 1e-2, n=61)
ax1.set_title(f"freeze speed at mu = 1e-2: {w_f / p.omega0:.3f} omega0")
fig.tight_layout()
plt.show()
