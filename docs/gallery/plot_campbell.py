"""
Campbell diagram: where does the rotor cross a natural frequency?
=================================================================

*A designer's question:* at which spin speeds does the unbalance excite a natural frequency
of the rotor (a critical speed), and what do the balls do to the modes?

The left panel is the rotor alone: each whirl frequency (stationary frame) against the spin
speed, forward whirl in blue (upward triangles), backward whirl in red (downward triangles),
the synchronous line 1x dash-dotted. The unbalance turns with the rotor, so it excites
forward whirl where a forward line crosses 1x: the critical speed, marked with a star. The
right panel is the rotor with its two balls about the balanced state: the balls add their own
modes (grey: ball motion, mixed whirl) and the balanced state is unstable (red underlay) below
the onset speed.
"""

import matplotlib.pyplot as plt
import numpy as np

import abbsim

p = abbsim.Params.paper()
w = np.linspace(0.0, 3.0, 151)
alone = abbsim.campbell(p, omega_ratio=w)
with_balls = abbsim.campbell(p, omega_ratio=w[1:], balancer=True)  # omega = 0: balls undetermined
crit = abbsim.critical_speeds(p, omega_ratio=(0.0, 3.0))
print(alone)
print("critical speeds: " + ", ".join(f"{c:.4g} rad/s = {c / p.omega0:.4f} omega0" for c in crit))
print(f"onset of the balanced state's stability: {abbsim.onset_speeds(p)[0]:.4f} omega0")

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
alone.plot(ax=ax1)
with_balls.plot(ax=ax2)
ax2.set_ylabel("")
fig.tight_layout()
