"""The ``centripush`` command (``docs/json.md``).

Each subcommand lives in its own module under ``design/cli/`` that exposes
``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``; this file lists
them in :data:`COMMANDS` and dispatches.  Only the chosen subcommand's module is imported
(all of them for the list of ``centripush --help``): a command's start-up time is the
import of what it uses.  Exit status: 0 success, 1 "infeasible" /
"not verified", 2 bad input (the user's): one line ``centripush: error: FILE: KEY: REASON``,
and for a mistyped option the usage of the subcommand it was given to; 3 an internal
error (centripush's fault, whatever the input): one line ``centripush: internal error
...`` with the exception's type and message, and with ``--debug`` (before or after the
subcommand) its traceback.  Output folders given as ``--out`` are claimed for the run
(:func:`~centripush.design.output.claim_out_dir`) and released when it ends.
With ``--json`` a single JSON object goes to stdout and nothing else does.
``centripush --version`` prints the installed version.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
import warnings
from collections.abc import Sequence
from types import ModuleType
from typing import NoReturn

import numpy as np

from centripush import __version__
from centripush.design.input.case import CaseError
from centripush.design.input.files import clip
from centripush.design.output import OutputError, release_out_dirs

__all__ = ["COMMANDS", "build_parser", "internal_error", "main"]

#: subcommands (modules of ``centripush.design.cli``), in the order ``--help`` lists them
COMMANDS: tuple[str, ...] = (
    "limits",
    "simulate",
    "periodic",
    "optimise",
    "report",
    "reproduce",
    "study",
    "identify",
    "plan",
    "new",
)


def command_module(name: str) -> ModuleType:
    """The module of subcommand ``name`` (imported now)."""
    return importlib.import_module(f"centripush.design.cli.{name}")


def _chosen(argv: Sequence[str]) -> str | None:
    """The subcommand ``argv`` names before any option that shows the top-level help."""
    for arg in argv:
        if arg in ("-h", "--help", "--version") or not arg.startswith("-"):
            return arg if arg in COMMANDS else None
    return None


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # argparse's own errors: one line, exit 2
        self.print_usage(sys.stderr)
        print(f"centripush: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, ModuleType]]:
    """The parser of every subcommand, and their modules by name."""
    parser, modules, _ = _parsers(None)
    return parser, modules


def _parsers(
    chosen: str | None,
) -> tuple[argparse.ArgumentParser, dict[str, ModuleType], dict[str, argparse.ArgumentParser]]:
    parser = _Parser(
        prog="centripush",
        description="Design the compliant manipulator of a centripetal-force microrobot.",
        epilog="Exit status: 0 success, 1 infeasible or not verified, 2 bad input, "
        "3 internal error (--debug shows the traceback). "
        "Keys and units of every --json object: docs/json.md.",
    )
    parser.add_argument("--version", action="version", version=f"centripush {__version__}")
    parser.add_argument(
        "--debug", action="store_true", help="show the traceback of an internal error (exit 3)"
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    modules: dict[str, ModuleType] = {}
    subparsers: dict[str, argparse.ArgumentParser] = {}
    for name in COMMANDS:
        if chosen is not None and name != chosen:  # named in usage lines; never imported
            sub.add_parser(name)
            continue
        module = command_module(name)
        p = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        hidden = argparse.SUPPRESS  # --debug after the subcommand too, not listed twice
        p.add_argument("--debug", action="store_true", default=hidden, help=hidden)
        modules[module.NAME] = module
        subparsers[module.NAME] = p
    return parser, modules, subparsers


def main(argv: Sequence[str] | None = None) -> int:
    arguments = sys.argv[1:] if argv is None else list(argv)
    parser, modules, subparsers = _parsers(_chosen(arguments))
    args, extras = parser.parse_known_args(arguments)
    if extras:  # a mistyped option: the usage of the subcommand it was given to
        subparsers[args.command].error(f"unrecognized arguments: {' '.join(extras)}")
    module = modules[args.command]
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            # numpy's overflow/invalid warnings are not messages for the user: a
            # non-finite result is caught where it is used, and a status says why
            warnings.simplefilter("ignore", RuntimeWarning)
            return int(module.run(args))
    except (CaseError, OutputError) as exc:  # the user's input: exit 2
        print(f"centripush: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("centripush: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # anything else is centripush's fault: exit 3
        if getattr(args, "debug", False):
            traceback.print_exc(file=sys.stderr)
        print(internal_error(exc, debug=getattr(args, "debug", False)), file=sys.stderr)
        return 3
    finally:
        release_out_dirs()


def internal_error(exc: BaseException, *, debug: bool = False) -> str:
    """The one stderr line of an internal error (exit 3): it is centripush's fault, not
    the input's; the exception's type and message, and how to see the traceback."""
    message = str(exc) or ("out of memory" if isinstance(exc, MemoryError) else "no message")
    reason = clip(f"{type(exc).__name__}: {message}", 300)
    hint = "" if debug else " (run with --debug for the traceback)"
    return f"centripush: internal error of centripush, not of the input: {reason}{hint}"
