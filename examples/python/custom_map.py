"""A custom stability map: spin speed against the ball mass for a three-ball balancer.

Run: python examples/python/custom_map.py [--png map.png] [--nx 201 --ny 101]
"""

from __future__ import annotations

import argparse

import numpy as np

import abbsim


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--png", default=None, help="draw the map to this file")
    ap.add_argument("--nx", type=int, default=201)
    ap.add_argument("--ny", type=int, default=101)
    args = ap.parse_args()

    p = abbsim.Params.paper().replace(n_balls=3)
    xs = np.linspace(0.05, 5.0, args.nx)
    ys = np.linspace(0.004, 0.05, args.ny)
    m = abbsim.stability_map(p, x=("omega_ratio", xs), y=("mass_ratio", ys), method="fast")
    print(m)
    print(f"stable fraction: {np.mean(m.stable):.3f}")
    if args.png:
        ax = m.plot()  # matplotlib axes with the map, its boundary and a legend
        ax.figure.savefig(args.png, dpi=120)
        print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
