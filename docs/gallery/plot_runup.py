"""
Run-up: does the balancer help the rotor through its critical speed?
====================================================================

*A designer's question:* the machine is started with a linear spin ramp. How large does the
whirl get on the way through the critical speed, with the two balls and without them, and
where does it end?

Both runs start from r = 1 mm (balls at 45 and 90 deg) and follow the same ramp from 0.2 to
2.5 omega0 in 10 s, then 4 s at 2.5 omega0 (``abbsim.Spin.ramp``; the equations carry the
Euler terms of the spin acceleration). The printed numbers answer the question: below the
onset speed of balancing the balls lag the rotor and cannot cancel the imbalance, so the rotor
still passes a resonance peak; above it they settle at their balancing angles and the whirl
decays by orders of magnitude, while the rotor without balls keeps whirling at about its
eccentricity.
"""

import matplotlib.pyplot as plt
import numpy as np

import abbsim

base = abbsim.Params.paper()
w0 = base.omega0
spin = abbsim.Spin.ramp(0.2 * w0, 2.5 * w0, 10.0)
t = np.linspace(0.0, 14.0, 1401)
runs = {}
for n in (2, 0):
    p = base.replace(n_balls=n)
    y0 = abbsim.state_from_paper(p, r=1e-3, alpha=0.0, beta=0.0)
    runs[n] = abbsim.simulate(p, 14.0, y0, spin=spin, method="dop853", t_eval=t)
    s = runs[n]
    k = int(np.argmax(s.r))
    print(
        f"{n} balls: peak r/R = {s.r[k] / p.R:.4f} at omega/omega0 = {s.omega[k] / w0:.3f}, "
        f"r/R at the end = {s.r[-1] / p.R:.2e}"
    )

crit = abbsim.critical_speeds(base, omega_ratio=(0.2, 2.5)) / w0
onset = abbsim.onset_speeds(base)[0]
fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True, height_ratios=(1, 2.2))
ax1.plot(t, runs[2].omega / w0, "k-", lw=1.0)
ax1.set_ylabel(r"$\omega/\omega_0$")
ax2.semilogy(t, runs[0].r / base.R, "r-", lw=0.8, label="without balls")
ax2.semilogy(t, runs[2].r / base.R, "k-", lw=0.8, label="with 2 balls")
for w, text, colour in [(c, "critical speed", "0.3") for c in crit] + [(onset, "onset of balancing", "tab:green")]:
    tw = float(np.interp(w, runs[2].omega / w0, t))
    for a in (ax1, ax2):
        a.axvline(tw, color=colour, ls=":", lw=0.9)
    ax1.annotate(f"{text} ({w:.3g})", (tw, w), xytext=(4, 6), textcoords="offset points", fontsize=8, color=colour)
ax2.set_xlabel("t [s]")
ax2.set_ylabel("whirl radius r/R")
ax2.legend(loc="lower left")
ax1.set_title("Run-up 0.2 -> 2.5 omega0 in 10 s, then 4 s at 2.5 omega0")
fig.tight_layout()
