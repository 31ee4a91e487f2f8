"""
Unbalance response: where does the balancer help, and where does it hurt?
==========================================================================

``abbsim.unbalance_response`` gives the steady whirl of the rotor *without* its balls, driven by
its imbalance, against speed: the standard Bode plot of rotordynamics (amplitude and phase of the
disk). Beside it, the balancer's settled response from simulation: one run per speed of the
paper's rotor with its two balls from the paper's start (``abbsim.ensemble`` over parameter
sets), reduced to the largest whirl over the last quarter of the run (``late_peak_r``).

Well above the critical speed (the peak, at 0.66 omega0) the balls reach the balanced state and
within 8 s the whirl is four orders of magnitude below the plain rotor's (and still falling).
Below it the balanced state is unstable: the balls settle at an unbalanced equilibrium and the
balancer makes the whirl about three times *larger* than the plain rotor's. Just above the
critical speed (0.7, 1.3 omega0 here) the balls circulate, lagging the rotor, and the balancer
does not help either — the classical result the paper's stability map explains.
"""

import matplotlib.pyplot as plt
import numpy as np

import abbsim

p = abbsim.Params.paper()
u = abbsim.unbalance_response(p, np.linspace(0.05, 3.0, 296))
print(u)

speeds = np.array([0.3, 0.5, 0.7, 1.3, 1.6, 2.0, 2.5, 3.0])
e = abbsim.ensemble(params=[p.replace(omega_ratio=r) for r in speeds], t_end=8.0)
for r, o, a in zip(speeds, e.outcome, e.late_peak_r):
    plain = float(np.interp(r, u.omega / u.omega0, u.amplitude[0]))
    print(f"omega/omega0 = {r:.1f}: {o:10s} whirl {a:.3e} m against {plain:.3e} m without the balls")

fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
ax0.semilogy(u.omega / u.omega0, u.amplitude[0], label="rotor without its balls")
ax0.semilogy(speeds, np.maximum(e.late_peak_r, 1e-16), "o", label="with the balancer (settled, simulated)")
ax0.set_ylabel("disk whirl amplitude [m]")
ax0.legend(fontsize=8)
ax1.plot(u.omega / u.omega0, np.degrees(u.phase[0]))
ax1.set_ylabel("phase [deg] (lag < 0)")
ax1.set_xlabel("omega / omega0")
fig.tight_layout()
plt.show()
