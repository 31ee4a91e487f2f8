"""Time response of the paper's balancer at omega/omega0 = 3 (figure 7): the balls find +-120 deg.

Run: python examples/python/time_response.py [--t-end 20] [--png response.png]
"""

from __future__ import annotations

import argparse

import numpy as np

import abbsim


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--t-end", type=float, default=20.0, help="simulated time, s")
    ap.add_argument("--png", default=None, help="also draw the four panels of figure 7 to this file")
    args = ap.parse_args()

    p = abbsim.Params.paper().replace(omega_ratio=3.0)
    sol = abbsim.simulate(p, t_end=args.t_end)  # the paper's initial state, generalized-alpha
    print(sol)
    print(f"r/R at the end      : {sol.r[-1] / p.R:.3e}")
    print(f"alpha, beta at end  : {sol.alpha[-1]:.3e}, {sol.beta[-1]:.3e} rad")
    phi_deg = (np.degrees(sol.phi[:, -1]) + 180.0) % 360.0 - 180.0
    print(f"ball angles at end  : {np.round(phi_deg, 4)} deg")
    if args.png:
        fig = sol.plot()
        fig.savefig(args.png)
        print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
