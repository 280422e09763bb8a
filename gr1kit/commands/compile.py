"""``gr1kit compile TASK.json|PROJECT.spec -o SPEC.json``: English + map -> GR(1).

Reads a gr1kit task file (``"format": "gr1kit-task"``) or an LTLMoP
project (``.spec``), compiles it and writes the GR(1) specification as
gr1kit spec JSON with the source (file, line, column, sentence) of every
conjunct.  Exit 0 on success, 2 on bad input.
"""
from __future__ import annotations

import sys

from ..errors import InputError
from ._common import plural, warn

#: ``gr1kit.lang.ENCODINGS``, spelled out so that building the command line
#: does not import the language compiler (tests/commands checks they agree).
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


#: What ``-o`` writes, by its suffix.
OUTPUT_KINDS = {".json": "gr1kit spec JSON", ".slugsin": "slugs' .slugsin"}


def run(args) -> int:
    """Compile and write; print a one-line summary on stderr."""
    import os
    from ._common import check_output_paths
    kind = ".json" if args.output == "-" else os.path.splitext(args.output)[1].lower()
    if kind not in OUTPUT_KINDS:
        raise InputError("-o: cannot write this kind of file; expected one of "
                         + ", ".join(f"{k} ({v})" for k, v in OUTPUT_KINDS.items())
                         + " or '-' (spec JSON on stdout)", args.output)
    check_output_paths(("-o", None if args.output == "-" else args.output),
                       ("--plot", args.plot))
    from ..tasks import compile_file
    task, m = compile_file(args.input, args.encoding)
    if args.plot and m is None:
        raise InputError("--plot needs a gr1kit task file", args.input)
    spec = task.spec
    if kind == ".slugsin":
        from ..formats.slugsin import dump_slugsin
        from ._common import write_output
        write_output(args.output, dump_slugsin(spec))
    elif args.output == "-":
        from ..formats.jsonspec import dump_spec_json
        sys.stdout.write(dump_spec_json(spec))
    else:
        from ..formats.jsonspec import write_spec_json
        write_spec_json(spec, args.output)
    if args.plot:
        from ..maps.plot import plot_map
        plot_map(m, args.plot)
    n = sum(1 for _ in spec.conjuncts())
    sys.stderr.write(f"gr1kit: compiled {args.input}: {plural(len(spec.variables), 'variable')},"
                     f" {plural(n, 'conjunct')}, {plural(len(task.topology.locations), 'location')}"
                     f" ({task.region_encoding}), {plural(len(task.groups), 'group')},"
                     f" {plural(len(task.resynthesis_triggers), 're-synthesis trigger')}\n")
    if kind == ".slugsin" and spec.semantics == "robotics":
        warn(f"{args.output} is slugs' format, which records no semantics: check it with"
             " --semantics robotics (slugs: --sysInitRoboticsSemantics) as the task asks")
    if kind == ".slugsin" and (task.groups or task.resynthesis_triggers):
        warn(f"{args.output} is slugs' format, which records no groups or re-synthesis"
             " triggers: a .json output keeps them for an explorer")
    for w in task.warnings:
        warn(w)
    return 0


