"""
The JSV 2011 rig: anisotropic supports, four resonances, and where the balancer helps
=====================================================================================

Rodrigues, Champneys, Friswell & Wilson (J. Sound Vib. 330 (2011) 385–403) built a rigid rotor on
two bearings that are stiffer in X than in Y, with a single-plane balancer of two balls
(``abbsim.System.jsv2011_rig``). Without the balls the rotor has four rigid-body resonances:
a cylindrical and a conical one in each direction, split by the anisotropy, with backward whirl
between the two of each pair. The paper's measure is the mean of the largest displacements at the
two bearings (their eq. (3)).

Top: the plain rotor from ``abbsim.unbalance_response`` (exact: the stationary-frame whirl is an
ellipse, solved by harmonic balance), its four peaks beside the paper's simulated and measured
ones. The bearing stiffness is read as twice Table 3's (the literal reading puts every peak about
30 % low; see the guide page on anisotropic supports). Dots: the balancer's settled response from
simulation (8 s at each speed from the same start, balls at 45 and 90 degrees). As the paper
reports, the balls make the vibration *worse* below the first resonance (they settle on the
heavy side), vary between the resonances, and balance above about 2700 rpm, leaving only the
couple imbalance a single plane cannot cancel.

Bottom: the forward and backward whirl circles of the plain rotor's centre — backward whirl
between the split critical speeds of each pair.
"""

import matplotlib.pyplot as plt
import numpy as np

import abbsim

RPM = 2 * np.pi / 60
L1, L2 = 0.110, -0.150  # the bearings' axial positions from the rotor's centre, m


def amax(x: np.ndarray) -> np.ndarray:
    """The mean over the two bearings of the largest displacement (the ellipse's major
    semi-axis), from the stationary complex amplitudes (rows: speeds)."""
    out = 0.0
    for z in (L1, L2):
        xx, yy = x[..., 0] + z * x[..., 3], x[..., 1] - z * x[..., 2]
        out = out + 0.5 * (abs((xx + 1j * yy) / 2) + abs((np.conj(xx) + 1j * np.conj(yy)) / 2))
    return out


rig = abbsim.System.jsv2011_rig()
rpm = np.arange(600.0, 5001.0, 2.0)
u = abbsim.unbalance_response(rig, omega=rpm * RPM)
plain = amax(u.stationary)
from scipy.signal import find_peaks  # noqa: E402

peaks = rpm[find_peaks(plain)[0]]
print("plain-rotor peaks, rpm:", peaks, "(paper simulated 1455, 1700, 1920, 2280; measured 1415, 1675, 1944, 2310)")
crit, whirl = abbsim.critical_speeds(rig, omega_ratio=(0.0, 3.0), whirl=True)
print("critical speeds, rpm:", np.round(crit / RPM, 1), whirl)

speeds = np.arange(700.0, 5001.0, 100.0)
abb = []
for s in speeds:
    w = s * RPM
    t = 2 * np.pi / w
    sol = abbsim.simulate(abbsim.System.jsv2011_rig(omega=w), t_end=8.0, method="dop853",
                          t_eval=np.linspace(8.0 - 2 * t, 8.0, 120))
    th = w * sol.t
    c, sn = np.cos(th), np.sin(th)
    q = sol.q
    x, y = c * q[:, 0] - sn * q[:, 1], sn * q[:, 0] + c * q[:, 1]
    a, b = c * q[:, 2] - sn * q[:, 3], sn * q[:, 2] + c * q[:, 3]
    abb.append(sum(0.5 * np.hypot(x + z * b, y - z * a).max() for z in (L1, L2)))
abb = np.array(abb)
for s, v in zip(speeds[::5], abb[::5]):
    print(f"{s:6.0f} rpm: with the balls {v * 1e3:.4f} mm, plain {np.interp(s, rpm, plain) * 1e3:.4f} mm")

fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
ax0.semilogy(rpm, plain * 1e3, label="plain rotor (unbalance_response)")
ax0.semilogy(speeds, abb * 1e3, "o", ms=3, label="with the balancer (simulated, settled)")
for p in (1455, 1700, 1920, 2280):
    ax0.axvline(p, color="0.6", lw=0.6, ls="--")
for p in (1415, 1675, 1944, 2310):
    ax0.axvline(p, color="C3", lw=0.6, ls=":")
ax0.set_ylabel("mean max. bearing displacement [mm]")
ax0.set_title("JSV 2011 rig, 3 washers (dashed: paper simulated, dotted: measured peaks)", fontsize=9)
ax0.legend(fontsize=8)
ax1.semilogy(rpm, u.forward[0] * 1e3, label="forward circle")
ax1.semilogy(rpm, np.maximum(u.backward[0], 1e-12) * 1e3, label="backward circle")
ax1.set_ylabel("centre whirl [mm]")
ax1.set_xlabel("speed [rpm]")
ax1.legend(fontsize=8)
fig.tight_layout()
plt.show()
