"""The ``gr1kit`` command: argument parsing and exit codes only.

Each subcommand lives in :mod:`gr1kit.commands` as a module with
``add_parser(subparsers)`` and ``run(args) -> int``; register it in
:data:`COMMANDS`.  Exit codes: 0 realizable / success, 1 unrealizable,
2 bad input or usage, 3 over budget, 4 a strategy failed verification.
Every :class:`~gr1kit.errors.Gr1kitError` becomes one line on stderr.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from .errors import Gr1kitError

__all__ = ["main", "COMMANDS"]

# name -> module under gr1kit.commands
COMMANDS = {
    "check": "check",
    "compile": "compile",
    "verify": "verify",
    "explain": "explain",
    "play": "play",
}


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, like every input error
        sys.stderr.write(f"gr1kit: {message}\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="gr1kit", description=__doc__.splitlines()[0])
    from . import __version__
    parser.add_argument("--version", action="version", version=f"gr1kit {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, module in COMMANDS.items():
        mod = importlib.import_module(f"{__package__}.commands.{module}")
        mod.add_parser(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except Gr1kitError as exc:
        sys.stderr.write(f"gr1kit: {exc}\n")
        return exc.exit_code
    except KeyboardInterrupt:
        sys.stderr.write("gr1kit: interrupted\n")
        return 3
    except MemoryError:
        sys.stderr.write("gr1kit: out of memory\n")
        return 3
    except RecursionError:
        sys.stderr.write("gr1kit: formula too deeply nested\n")
        return 2


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
