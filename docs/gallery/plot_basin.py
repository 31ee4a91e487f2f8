"""
Basin of attraction: do the balls always find the balanced state?
=================================================================

*A designer's question:* just above the onset speed of stability (omega/omega0 = 1.083 for
the paper's rotor), the balanced state is stable. Do the balls reach it from any starting
position, or only from some?

Every cell is one 20-s run from the paper's initial state (r = 1 mm, alpha = beta = 18 deg)
with the two ball angles set to the cell's values, classified by ``abbsim.basin_map``:
*balanced* (rotor centred, balls at rest at the balancing angles) or *circulating* (the balls
keep lagging the rotor: a whirl the balancer does not remove). At 1.2 omega0 both coexist: a
stable balanced state is not enough, the start decides.
"""

import numpy as np

import abbsim

p = abbsim.Params.paper().replace(omega_ratio=1.2)
angles = np.radians(np.arange(0.0, 360.0, 45.0))  # 8 x 8 starts (python -m abbsim reproduce: 24 x 24)
b = abbsim.basin_map(p, x=("phi_1", angles), y=("phi_2", angles), t_end=20.0)
print(b)
print({k: v for k, v in b.ensemble.counts().items() if v})
ax = b.plot()
ax.set_title(f"omega/omega0 = 1.2: {b.fraction('balanced'):.0%} of the starts balance")
ax.set_aspect("equal")
ax.figure.tight_layout()
