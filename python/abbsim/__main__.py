"""Command line of the Python package: ``python -m abbsim <command>``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence


def _cmd_params(args: argparse.Namespace) -> int:
    import abbsim

    p = abbsim.Params.paper()
    if args.omega_ratio is not None:
        p = p.replace(omega_ratio=args.omega_ratio)
    for k, v in p.to_dict().items():
        print(f"{k:>20} = {v}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m abbsim``."""
    parser = argparse.ArgumentParser(prog="python -m abbsim", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sp = sub.add_parser("params", help="print the paper's baseline parameters")
    sp.add_argument("--omega-ratio", type=float, default=None, help="omega/omega0")
    sp.set_defaults(func=_cmd_params)
    args = parser.parse_args(argv)
    import abbsim

    try:
        return int(args.func(args))
    except abbsim.AbbError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
