"""The ``centripush`` command (MODEL.md §8).

Each subcommand lives in its own module under ``design/commands/`` that exposes
``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``; this file only
dispatches.  Exit status: 0 success, 1 "infeasible" / "not verified", 2 bad input.
With ``--json`` a single JSON object goes to stdout and nothing else does.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from typing import NoReturn

from centripush.design.case import CaseError

#: subcommand modules, in the order ``--help`` lists them
COMMANDS = (
    "centripush.design.commands.limits",
    "centripush.design.commands.simulate",
    "centripush.design.commands.periodic",
    "centripush.design.commands.optimise",
    "centripush.design.commands.report",
    "centripush.design.commands.reproduce",
    "centripush.design.commands.study",
    "centripush.design.commands.identify",
)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # argparse's own errors: one line, exit 2
        self.print_usage(sys.stderr)
        print(f"centripush: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, object]]:
    parser = _Parser(
        prog="centripush",
        description="Design the compliant manipulator of a centripetal-force microrobot.",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    modules: dict[str, object] = {}
    for name in COMMANDS:
        module = importlib.import_module(name)
        p = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        modules[module.NAME] = module
    return parser, modules


def main(argv: Sequence[str] | None = None) -> int:
    parser, modules = build_parser()
    args = parser.parse_args(argv)
    module = modules[args.command]
    try:
        return int(module.run(args))  # type: ignore[attr-defined]
    except CaseError as exc:
        print(f"centripush: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("centripush: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
