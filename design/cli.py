"""The ``centripush`` command (``docs/json.md``).

Each subcommand lives in its own module under ``design/commands/`` that exposes
``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``; this file lists
them in :data:`COMMANDS` and dispatches.  Exit status: 0 success, 1 "infeasible" /
"not verified", 2 bad input: one line ``centripush: error: FILE: KEY: REASON``, and for a
mistyped option the usage of the subcommand it was given to.
With ``--json`` a single JSON object goes to stdout and nothing else does.
``centripush --version`` prints the installed version.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence
from types import ModuleType
from typing import NoReturn

import numpy as np

from centripush import __version__
from centripush.design.case import CaseError
from centripush.design.commands import (
    identify,
    limits,
    new,
    optimise,
    periodic,
    report,
    reproduce,
    simulate,
    study,
)
from centripush.design.inputs import clip
from centripush.design.output import OutputError

__all__ = ["COMMANDS", "build_parser", "main"]

#: subcommand modules, in the order ``--help`` lists them
COMMANDS: tuple[ModuleType, ...] = (
    limits,
    simulate,
    periodic,
    optimise,
    report,
    reproduce,
    study,
    identify,
    new,
)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # argparse's own errors: one line, exit 2
        self.print_usage(sys.stderr)
        print(f"centripush: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, ModuleType]]:
    parser, modules, _ = _parsers()
    return parser, modules


def _parsers() -> tuple[
    argparse.ArgumentParser, dict[str, ModuleType], dict[str, argparse.ArgumentParser]
]:
    parser = _Parser(
        prog="centripush",
        description="Design the compliant manipulator of a centripetal-force microrobot.",
        epilog="Exit status: 0 success, 1 infeasible or not verified, 2 bad input. "
        "Keys and units of every --json object: docs/json.md.",
    )
    parser.add_argument("--version", action="version", version=f"centripush {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    modules: dict[str, ModuleType] = {}
    subparsers: dict[str, argparse.ArgumentParser] = {}
    for module in COMMANDS:
        p = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        modules[module.NAME] = module
        subparsers[module.NAME] = p
    return parser, modules, subparsers


def main(argv: Sequence[str] | None = None) -> int:
    parser, modules, subparsers = _parsers()
    args, extras = parser.parse_known_args(argv)
    if extras:  # a mistyped option: the usage of the subcommand it was given to
        subparsers[args.command].error(f"unrecognized arguments: {' '.join(extras)}")
    module = modules[args.command]
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            # numpy's overflow/invalid warnings are not messages for the user: a
            # non-finite result is caught where it is used, and a status says why
            warnings.simplefilter("ignore", RuntimeWarning)
            return int(module.run(args))
    except (CaseError, OutputError) as exc:
        print(f"centripush: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("centripush: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        what = getattr(args, "case", None) or getattr(args, "study", None) or args.command
        kind = "cannot be treated" if isinstance(exc, ValueError | ArithmeticError) else "failed"
        reason = clip(f"{type(exc).__name__}: {exc}", 300)
        print(f"centripush: error: {what}: {kind}: {reason}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
