"""``gr1kit compile TASK.json|PROJECT.spec -o SPEC.json``: English + map -> GR(1).

Reads a gr1kit task file (``"format": "gr1kit-task"``) or an LTLMoP
project (``.spec``), compiles it and writes the GR(1) specification as
gr1kit spec JSON with the source (file, line, column, sentence) of every
conjunct.  Exit 0 on success, 2 on bad input.
"""
from __future__ import annotations

import sys

from ..errors import InputError
from ._common import warn

#: ``gr1kit.lang.ENCODINGS``, spelled out so that building the command line
#: does not import the language compiler (tests/cli checks they agree).
ENCODINGS = ("onehot", "int")

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> None:
    """Add the ``compile`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "compile", help="compile a task file or LTLMoP project to a GR(1) spec",
        description="Compile structured English on a map (a gr1kit task file, or an"
                    " LTLMoP .spec project) into a GR(1) specification (gr1kit spec JSON)"
                    " whose conjuncts point back to their sentences.")
    p.add_argument("input", metavar="TASK.json|PROJECT.spec")
    p.add_argument("-o", "--output", metavar="SPEC.json", required=True,
                   help="where to write the specification ('-' for stdout)")
    p.add_argument("--encoding", choices=ENCODINGS, default=None,
                   help="region encoding (default: the task's, or LTLMoP's bit encoding"
                        " setting)")
    p.add_argument("--plot", metavar="MAP.png", default=None,
                   help="also draw the task's map (gr1kit task files only)")
    p.set_defaults(run=run)


def run(args) -> int:
    """Compile and write; print a one-line summary on stderr."""
    from ..formats.jsonspec import dump_spec_json, write_spec_json
    from ..tasks import compile_file
    task, m = compile_file(args.input, args.encoding)
    spec = task.spec
    if args.output == "-":
        sys.stdout.write(dump_spec_json(spec))
    else:
        write_spec_json(spec, args.output)
    if args.plot:
        if m is None:
            raise InputError("--plot needs a gr1kit task file", args.input)
        from ..maps.plot import plot_map
        plot_map(m, args.plot)
    n = sum(1 for _ in spec.conjuncts())
    sys.stderr.write(f"gr1kit: compiled {args.input}: {len(spec.variables)} variables,"
                     f" {n} conjuncts, {len(task.topology.locations)} locations"
                     f" ({task.region_encoding}), {len(task.groups)} groups,"
                     f" {len(task.resynthesis_triggers)} re-synthesis triggers\n")
    for w in task.warnings:
        warn(w)
    return 0
