"""The ``gr1kit`` command: argument parsing and exit codes only.

Each subcommand lives in :mod:`gr1kit.commands` as a module with
``add_parser(subparsers)`` and ``run(args) -> int``; register it in
:data:`COMMANDS`.  Exit codes: 0 realizable / success, 1 unrealizable,
2 bad input or usage, 3 over budget, 4 a strategy failed verification,
5 an internal error (a bug of gr1kit's).  Every
:class:`~gr1kit.errors.Gr1kitError` becomes one line on stderr, and so does
any other exception (with ``GR1KIT_TRACEBACK=1`` in the environment it is
raised instead, traceback and all).
"""
from __future__ import annotations

import argparse
import functools
import importlib
import json
import os
import sys

from .commands._common import (add_memory_argument, asynchronous_stops, memory_exceeded,
                               noted_stop)
from .errors import Gr1kitError
from .limits import default_memory_mb, memory_budget, set_memory_budget

__all__ = ["main", "entry", "COMMANDS"]

# name -> module under gr1kit.commands
COMMANDS = {
    "check": "check",
    "compile": "compile",
    "verify": "verify",
    "explain": "explain",
    "play": "play",
    "run": "run",
    "simulate": "simulate",
    "bench": "bench",
}


DESCRIPTION = ("Provably correct high-level controllers from GR(1) specifications:"
               " decide realizability, extract a strategy, check it independently"
               " with z3, and explain a specification that cannot be met.")
EPILOG = ("Exit codes: 0 success (check: realizable), 1 unrealizable (check), 2 bad input"
          " or usage,"
          " 3 over the --timeout or --memory budget or interrupted, 4 a strategy failed"
          " verification (a bug of gr1kit's), 5 an internal error, 141 the reader of"
          " standard output went away (as a Unix tool stopped by SIGPIPE).  'gr1kit"
          " COMMAND --help' lists a command's options.")


@functools.lru_cache(maxsize=None)
def _columns() -> int:
    # shutil.get_terminal_size's width: $COLUMNS, else standard output's
    # terminal, else 80.
    try:
        columns = int(os.environ.get("COLUMNS", ""))
    except ValueError:
        columns = 0
    if columns <= 0:
        try:
            columns = os.get_terminal_size(sys.__stdout__.fileno()).columns
        except (AttributeError, ValueError, OSError):
            columns = 0
    return columns or 80


class _Formatter(argparse.HelpFormatter):
    """argparse's help formatter, with the terminal's width found once.

    argparse makes a formatter for every argument it is given (to check the
    argument's metavar), and each asks ``shutil`` for the width: shutil,
    with the compression modules it imports, would be imported by every
    command for that."""

    def __init__(self, prog, indent_increment=2, max_help_position=24, width=None):
        super().__init__(prog, indent_increment, max_help_position,
                         _columns() - 2 if width is None else width)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, exit 2, like every input error
        sys.stderr.write(f"gr1kit: {message}\n")
        raise SystemExit(2)


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The ``gr1kit`` argument parser, with every command, or with command
    ``only`` alone (which imports that command's module only)."""
    parser = _Parser(prog="gr1kit", description=DESCRIPTION, epilog=EPILOG)
    from . import __version__
    parser.add_argument("--version", action="version", version=f"gr1kit {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, module in COMMANDS.items():
        if only is None or name == only:
            mod = importlib.import_module(f"{__package__}.commands.{module}")
            mod.add_parser(sub)
            add_memory_argument(sub.choices[name])
    return parser


def entry() -> int:
    """The ``gr1kit`` program (console script and ``python -m gr1kit``):
    :func:`main` with the hard stops of ``--timeout`` and ``--memory``; the
    process then ends at once (:func:`_end_now`)."""
    return _end_now(main(supervise=True))


def _end_now(code: int) -> int:
    """End the process with ``code``: output flushed and the ``atexit``
    handlers run (multiprocessing's and tempfile's clean-ups among them),
    but not the interpreter's teardown, which frees every BDD node, CUDD's
    tables and every module one by one, a sizeable part of a small game's
    whole run: the operating system takes the memory back at once.
    Returns ``code`` (a normal exit) where ``atexit`` cannot be run first."""
    import atexit
    run_handlers = getattr(atexit, "_run_exitfuncs", None)
    if run_handlers is None:
        return code
    from .commands._supervise import flush_standard_streams
    flush_standard_streams()
    run_handlers()
    flush_standard_streams()
    os._exit(code)


def main(argv=None, supervise: bool = False) -> int:
    """Run the command line ``argv`` (default ``sys.argv[1:]``); return the
    exit code.

    The command runs under its memory budget (``--memory``, by default
    :func:`gr1kit.limits.default_memory_mb`), which CUDD and z3 honour.
    With ``supervise``, a command given ``--timeout`` or ``--memory`` runs
    in a forked child that is killed, helpers and all, if it overruns its
    time budget by more than a few seconds or its processes together hold
    a tenth more than the memory budget (:mod:`gr1kit.commands._supervise`).
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    # A command line naming its command needs that command's parser alone;
    # any other (--help, --version, a misspelt command) gets all of them.
    parser = build_parser(argv[0] if argv and argv[0] in COMMANDS else None)
    args = parser.parse_args(argv)
    seconds = getattr(args, "timeout", None)
    before = memory_budget()
    set_memory_budget(args.memory or default_memory_mb())
    try:
        if supervise and (seconds or args.memory):
            from .commands._supervise import supervised
            return supervised(seconds, lambda: _dispatch(args), args.memory)
        return _dispatch(args)
    finally:
        set_memory_budget(before)   # main() called from Python leaves no budget behind


def _dispatch(args) -> int:
    with asynchronous_stops():
        return _run_command(args)


def _run_command(args) -> int:
    try:
        try:
            return int(args.run(args) or 0)
        except Exception as exc:
            # An alarm or Ctrl-C that surfaced as another error (ctypes
            # wraps one raised while it converts an argument) is that stop.
            stop = noted_stop()
            if stop is None or exc is stop or isinstance(exc, Gr1kitError):
                raise
            try:
                raise stop from None
            finally:
                stop = None   # no cycle through its traceback (within_budget)
    except BrokenPipeError:
        if _stdout_closed():
            return _reader_gone()
        return _internal(BrokenPipeError("a pipe of gr1kit's own closed"))
    except Gr1kitError as exc:
        _error(args, str(exc), exc.exit_code, json_too=not getattr(exc, "reported", False))
        return exc.exit_code
    except KeyboardInterrupt:
        _error(args, "interrupted", 3)
        return 3
    except RecursionError:
        _error(args, "formula too deeply nested", 2)
        return 2
    except Exception as exc:
        over = memory_exceeded(exc)
        if over is not None:
            _error(args, str(over), over.exit_code)
            return over.exit_code
        if os.environ.get("GR1KIT_TRACEBACK"):
            raise
        return _internal(exc)


#: The exit code when the reader of standard output went away (``| head``):
#: what a Unix tool killed by SIGPIPE shows.
EXIT_READER_GONE = 128 + 13


def _error(args, message: str, code: int, json_too: bool = True) -> None:
    """One line on stderr; with ``--json``, the same as one JSON object on
    stdout (so a script reading stdout learns why there is no report)."""
    _say(f"gr1kit: {message}\n")
    if json_too and getattr(args, "json", False):
        try:
            sys.stdout.write(json.dumps({"error": message, "exit_code": code}) + "\n")
            sys.stdout.flush()
        except BrokenPipeError:
            pass


def _say(text: str) -> None:
    try:
        # On a terminal, over the status line of a progress printer.
        clear = "\r\x1b[K" if sys.stderr.isatty() else ""
        sys.stderr.write(clear + text)
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


def _stdout_closed() -> bool:
    """Whether standard output is a pipe whose reader has gone."""
    try:
        import select
        p = select.poll()
        p.register(sys.stdout.fileno(), select.POLLOUT)
        return any(ev & (select.POLLERR | select.POLLHUP) for _, ev in p.poll(0))
    except (OSError, ValueError, AttributeError):
        return False


def _reader_gone() -> int:
    """Stop writing to the closed pipe, quietly, as ``head``'s writer should."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except OSError:
        pass
    return EXIT_READER_GONE


def _internal(exc) -> int:
    where = exc.__traceback__
    name = "?"
    line = 0
    if where is not None:
        while where.tb_next is not None:
            where = where.tb_next
        frame = where.tb_frame.f_code
        name, line = f"{os.path.basename(frame.co_filename)}", where.tb_lineno
        name = f"{name}:{line} in {frame.co_name}"
    _say(f"gr1kit: internal error (a bug of gr1kit's, please report it):"
         f" {type(exc).__name__}: {exc} [{name}; GR1KIT_TRACEBACK=1 shows the"
         " traceback]\n")
    return 5


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(entry())
