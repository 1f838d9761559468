"""The ``stsbio`` command line: one sub-command per module in this package."""
from __future__ import annotations

import argparse
import importlib
import sys

from ..errors import StsbioError

# sub-command name -> module in this package (each has add_parser(sub) and run(args))
COMMAND_MODULES = ("info", "simulate", "model", "validate", "ik", "id", "controller", "optimize",
                   "evaluate", "study")


def _commands() -> dict:
    found = {}
    for name in COMMAND_MODULES:
        try:
            found[name] = importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as err:  # a sub-command whose module is not there yet
            if err.name != f"{__name__}.{name}":
                raise
    return found


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="stsbio",
        description="Predictive sit-to-stand simulation with OpenSim-style models on Simbody.")
    sub = parser.add_subparsers(dest="command", required=True)
    for module in _commands().values():
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(_commands()[args.command].run(args) or 0)
    except StsbioError as err:
        print(f"stsbio {args.command}: error: {err}", file=sys.stderr)
        return 2
    except FileNotFoundError as err:
        print(f"stsbio {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
