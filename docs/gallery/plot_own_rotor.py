"""
Your own rotor: where does a balancer on a ROSS rotor work?
===========================================================

*A designer's question:* a finite-element rotor built in ROSS (a 1.5 m steel shaft of six
Timoshenko elements on two bearings, two 32.6 kg disks at nodes 2 and 4) gets a ball balancer
on the disk at node 2. At which speeds and for which ball masses is its balanced state stable,
and what does a run-up through the first two critical speeds look like with and without it?

The rotor is ROSS's example geometry with isotropic damped bearings (k = 1e6 N/m, c = 200 N s/m).
With ROSS installed (``pip install abbsim[ross]``, CPython >= 3.13) the script builds it in ROSS
and reads it with ``abbsim.Rotor.from_ross``; without ROSS it reads the same matrices from the
fixture ``tests/fixtures/ross_rotor.npz``, written by ROSS 3.2.0 (the test suite checks that the
two agree). The balancer: two balls of 1 g on a 0.1 m race (drag 0.01 N m s) at node 2, twice
the capacity needed for the imbalance, 1e-4 kg m, which is at the same disk, so the balls can
bring the whole rotor to rest.

The map (``abbsim.stability_map`` over the system quantities ``omega`` and
``balancers[0].ball_mass``) answers the first half: the balanced state is stable everywhere
above the first critical speed, except in a band just below the second one (wider for heavier
balls) and, for balls over about 30 g, above the fourth. The run-up (a spin ramp
from 20 to 400 rad/s in 4 s, ``abbsim.Spin.ramp``, the balls starting apart at 0.5 and 2.5 rad)
answers the second, and not in the balancer's favour: through both critical speeds the balls
lag the rotor and the disk whirls more than without them, and at 400 rad/s, although the
balanced state is stable there, they have not settled yet. The printed abscissa says why: the
slowest mode of the balanced state decays at 0.003 /s (these bearings damp little), so
the balls need minutes, not seconds, to balance. A design lesson of the kind the map alone
does not give.
"""

from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.colors import ListedColormap
import numpy as np

import abbsim


def ross_rotor() -> abbsim.Rotor:
    """The rotor from ROSS if it is installed, else the same matrices from the fixture."""
    try:
        import ross
        from ross.materials import steel
    except ImportError:
        here = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
        fixture = here.parents[1] / "tests" / "fixtures" / "ross_rotor.npz"
        with np.load(fixture) as z:
            nodes = [
                {"name": f"node {n}", "translation": row[:2].tolist(), "tilt": row[2:].tolist()}
                for n, row in zip(z["nodes"], z["layout"])
            ]
            return abbsim.Rotor.from_matrices(z["M"], z["K"], z["C"], None, z["G"], nodes=nodes)
    shaft = [
        ross.ShaftElement(0.25, 0.0, 0.05, material=steel, shear_effects=True, rotary_inertia=True, gyroscopic=True)
        for _ in range(6)
    ]
    disks = [ross.DiskElement.from_geometry(n=n, material=steel, width=0.07, i_d=0.05, o_d=0.28) for n in (2, 4)]
    bearings = [ross.BearingElement(n=n, kxx=1e6, cxx=200.0) for n in (0, 6)]
    return abbsim.Rotor.from_ross(ross.Rotor(shaft, disks, bearings))


rotor = ross_rotor()
imbalance = [abbsim.Imbalance(2, 1e-4)]
system = abbsim.System(rotor, [abbsim.Balancer(2, 2, 1e-3, 0.1, 1e-2)], imbalance, 300.0)
crit = abbsim.critical_speeds(system, omega_ratio=(0.0, 1500.0 / system.omega0)) # rad/s
print(f"{rotor.ndof} rotor DOFs; forward critical speeds below 1500 rad/s: {np.round(crit, 1)}")

# --- the stability map over spin speed and ball mass -------------------------------------------
speeds = np.linspace(20.0, 1500.0, 100)
masses = np.geomspace(6e-4, 0.05, 30)
m = abbsim.stability_map(system, x=("omega", speeds), y=("balancers[0].ball_mass", masses))
stable = m.stable
print(f"stable cells: {stable.mean():.0%} of {stable.size}")
for k in (0, len(masses) // 2, len(masses) - 1):
    w = speeds[stable[k]]
    print(f"  ball mass {masses[k] * 1e3:5.2f} g: " + (f"stable from {w.min():.0f} rad/s" if w.size else "never stable"))

# --- a run-up through the first two critical speeds, with and without the balls -----------------
spin = abbsim.Spin.ramp(20.0, 400.0, 4.0)
t = np.linspace(0.0, 4.0, 2001)
runs = {}
for name, balancers in (("with 2 balls of 1 g", system.balancers), ("without balls", [])):
    s = abbsim.System(rotor, balancers, imbalance, 20.0)
    y0 = np.zeros(2 * s.ndof)
    y0[rotor.ndof : s.ndof] = [0.5, 2.5][: len(balancers) and 2]  # the balls start apart
    sol = abbsim.simulate(s, 4.0, y0, spin=spin, method="dop853", t_eval=t)
    q = np.asarray(sol.q)
    runs[name] = (np.asarray(sol.omega), np.hypot(q[:, 8], q[:, 9]))  # node 2: x, y = DOFs 8, 9
for name, (w, r) in runs.items():
    peaks = [r[(w > 0.8 * c) & (w < 1.2 * c)].max() for c in crit[:2]]
    print(f"{name}: peak whirl of disk 2 near {crit[0]:.0f} and {crit[1]:.0f} rad/s: "
          f"{peaks[0] * 1e6:.1f} and {peaks[1] * 1e6:.1f} um; at 400 rad/s {r[-1] * 1e6:.2f} um")

end = abbsim.stability(system.with_("omega", 400.0))
print(f"at 400 rad/s the balanced state is {end.verdict}, abscissa {end.abscissa:.4f} 1/s "
      f"(time constant {-1.0 / end.abscissa:.0f} s)")

fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 7.5), height_ratios=(1.2, 1))
ax1.pcolormesh(speeds, masses * 1e3, stable, cmap=ListedColormap(["0.45", "white"]), shading="nearest")
ax1.plot([400.0], [1.0], "k*", ms=9, label="the run-up's end (1 g balls, 400 rad/s)")
ax1.legend(loc="upper center", fontsize=8)
for c in crit:
    ax1.axvline(c, color="tab:red", ls=":", lw=1.0)
ax1.set_yscale("log")
ax1.set_xlabel(r"spin speed $\omega$ [rad/s]")
ax1.set_ylabel("ball mass [g]")
ax1.set_title("balanced state stable (white) or unstable (grey); dotted: critical speeds", fontsize=10)
for name, (w, r) in runs.items():
    ax2.semilogy(w, r * 1e6, lw=0.8, label=name)
for c in crit[:2]:
    ax2.axvline(c, color="tab:red", ls=":", lw=1.0)
ax2.set_xlabel(r"spin speed $\omega$ [rad/s] (ramp 20 -> 400 rad/s in 4 s)")
ax2.set_ylabel(r"whirl of disk 2 [$\mu$m]")
ax2.legend(loc="lower right")
fig.tight_layout()
