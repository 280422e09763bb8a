#!/usr/bin/env python
"""Write slugs' benchmark files in gr1c's language; check gr1c's verdicts on them.

::

    .venv/bin/python benchmarks/gr1c_translation.py FILE.slugsin -o FILE.spc
    .venv/bin/python benchmarks/gr1c_translation.py --check [--timeout 300]

The first form writes one file with :func:`gr1kit.formats.gr1c.dump_gr1c`
and prints the ``-n`` option gr1c needs on stdout.  ``--check`` translates
every benchmark file (``--benchmarks DIR``, default ``../shared/benchmarks``;
``--match REGEX`` to choose), runs ``gr1c -r -n INIT`` on each (exit 0
realizable, 3 unrealizable) and compares the verdict with the known one
(``run_benchmarks.KNOWN_VERDICTS``): one line per file, and exit status 1
when a verdict differs, else 0 (a timeout is reported, not counted as a
difference).  gr1c is found as ``compare_peers.py`` finds it
(``benchmarks/_peers.py``).
"""
from __future__ import annotations

import argparse
import re
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _peers import peer_binary  # noqa: E402
from _proc import run_child  # noqa: E402
from run_benchmarks import (DEFAULT_BENCHMARKS, KNOWN_VERDICTS,  # noqa: E402
                            expected_for)

GR1C_EXIT = {0: "realizable", 3: "unrealizable"}


def translate(path: Path):
    """The :class:`~gr1kit.formats.gr1c.Gr1cSpec` of a specification file."""
    from gr1kit.formats.gr1c import dump_gr1c
    from gr1kit.tasks import load_spec
    return dump_gr1c(load_spec(str(path)))


def check(args) -> int:
    gr1c = peer_binary("gr1c")
    if gr1c is None:
        print("gr1c_translation.py: no gr1c (run benchmarks/install_peers.sh --gr1c TREE)",
              file=sys.stderr)
        return 2
    files = sorted(p for p in args.benchmarks.rglob("*.slugsin")
                   if not args.match or re.search(args.match, p.relative_to(args.benchmarks)
                                                  .as_posix()))
    if not files:
        print(f"gr1c_translation.py: no .slugsin files under {args.benchmarks}",
              file=sys.stderr)
        return 2
    differ = 0
    with tempfile.TemporaryDirectory() as tmp:
        for path in files:
            rel = path.relative_to(args.benchmarks).as_posix()
            expected = expected_for(rel.rsplit(".", 1)[0], KNOWN_VERDICTS)
            out = translate(path)
            spc = Path(tmp) / "spec.spc"
            spc.write_text(out.text, encoding="utf-8")
            res = run_child([gr1c, "-r", "-n", out.init, str(spc)], timeout=args.timeout)
            if res.killed:
                verdict, status = "", "timeout"
            else:
                verdict = GR1C_EXIT.get(res.returncode, "")
                if not verdict:
                    status = "error: " + (res.stderr.strip().splitlines() or ["?"])[-1][:120]
                elif expected == "unknown":
                    status = "ok (no known verdict)"
                elif verdict == expected:
                    status = "ok"
                else:
                    status = "DIFFERS"
            differ += status == "DIFFERS" or status.startswith("error")
            extra = f", {len(out.goal_vars)} goal variable(s) added" if out.goal_vars else ""
            print(f"{rel:60s} {verdict or '-':12s} known {expected:12s} {res.wall:8.2f}s"
                  f"  {status}{extra}", flush=True)
    return 1 if differ else 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("file", nargs="?", type=Path, help="a specification file to translate")
    p.add_argument("-o", "--output", type=Path, help="where to write the .spc text")
    p.add_argument("--check", action="store_true",
                   help="translate every benchmark file and compare gr1c's verdicts")
    p.add_argument("--benchmarks", type=Path, default=DEFAULT_BENCHMARKS)
    p.add_argument("--match", default=None, metavar="REGEX")
    p.add_argument("--timeout", type=float, default=300.0, help="seconds per gr1c run")
    args = p.parse_args(argv)
    from gr1kit.errors import Gr1kitError
    try:
        if args.check:
            return check(args)
        if args.file is None or args.output is None:
            p.error("give FILE -o OUT.spc, or --check")
        out = translate(args.file)
    except Gr1kitError as exc:
        print(f"gr1c_translation.py: {exc}", file=sys.stderr)
        return 2
    args.output.write_text(out.text, encoding="utf-8")
    print(f"-n {out.init}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
