"""
Run-up: does the balancer help the rotor through its critical speed?
====================================================================

*A designer's question:* the machine is started with a linear spin ramp. How large does the
whirl get on the way through the critical speed, with the two balls and without them, and
where does it end?

Both runs start from r = 1 mm (balls at 45 and 90 deg) and follow the same ramp from 0.2 to
2.5 omega0 in 10 s, then 4 s at 2.5 omega0 (``abbsim.Spin.ramp``; the equations carry the
Euler terms of the spin acceleration). The printed numbers answer the question in two parts.
Through the critical speed the balls lower the resonance peak (below the onset speed of
balancing they lag the rotor and cannot cancel the imbalance, so there is still a peak).
Whether they then lock at their balancing angles depends on the history, not only on the end
speed, where the balanced state is stable: the script repeats the run-up from starts with the
balls turned by -4 ... 4 deg and counts how many end balanced. Most leave the balls circulating
(lagging the rotor), and the rotor then whirls more than without them — a reason to check a
design's run-up, not only its stability map.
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

# the end state from neighbouring starts: balanced if r/R < 1e-4 at the end
ends = []
for shift in np.radians(np.linspace(-4.0, 4.0, 9)):
    y0 = abbsim.state_from_paper(base, r=1e-3, alpha=0.0, beta=0.0, phi=np.radians([45.0, 90.0]) + shift)
    end = abbsim.simulate(base, 14.0, y0, spin=spin, method="dop853", t_eval=[0.0, 14.0])
    ends.append(end.r[-1] / base.R < 1e-4)
print(f"{sum(ends)} of {len(ends)} neighbouring starts end balanced")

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
