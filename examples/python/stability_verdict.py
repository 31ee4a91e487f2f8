"""Is the balanced state stable? Verdict, spectral abscissa and eigenvalues at a few speeds.

Run: python examples/python/stability_verdict.py
"""

from __future__ import annotations

import abbsim


def main() -> None:
    base = abbsim.Params.paper()
    w1, w2 = abbsim.natural_frequencies(base)
    print(f"natural frequencies of the rotor without balls: {w1 / base.omega0:.4f}, {w2 / base.omega0:.4f} omega0")
    for w in (0.5, 1.0, 3.0):
        rep = abbsim.stability(base.replace(omega_ratio=w))
        print(f"omega/omega0 = {w:3.1f}: {rep.verdict:9s} abscissa = {rep.abscissa:+.4e} rad/s")
    print("onset speeds on (0, 5]:", [round(o, 6) for o in abbsim.onset_speeds(base, omega_ratio=(0.0, 5.0))])
    try:
        abbsim.balanced_equilibrium(base.replace(mass_ratio=0.004))  # 2m/M < eps/R
    except abbsim.NoEquilibriumError as e:
        print("as expected:", e)


if __name__ == "__main__":
    main()
