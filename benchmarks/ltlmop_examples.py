"""gr1kit on a directory of LTLMoP projects: one row per ``.spec``.

    .venv/bin/python benchmarks/ltlmop_examples.py DIR [--timeout S] [--aut-dir OUT]

DIR is a copy of LTLMoP's ``src/examples`` (github.com/VerifiableRobotics/
LTLMoP) or any folder of projects.  Each project runs in a fresh process:
``gr1kit check --json`` (a realizable one's controller verified by z3, and
with ``--aut-dir`` written there as LTLMoP's ``.aut``), and for an
unrealizable one ``gr1kit explain --json`` for the lines of its core.  The
table (Markdown) goes to stdout: project, parser, locations, gr1kit's
verdict, strategy states, verified, the core of an unrealizable one, and
the seconds of the check.  docs/ltlmop.md holds the table of the twenty
examples beside LTLMoP's own verdicts.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

from gr1kit.tasks.ltlmop import parse_spec_file, read_ltlmop_project


def _gr1kit(args, timeout):
    cmd = [sys.executable, "-m", "gr1kit"] + args
    t = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, f"over {timeout:g} s", time.perf_counter() - t
    secs = time.perf_counter() - t
    try:
        return json.loads(p.stdout), None, secs
    except json.JSONDecodeError:
        return None, (p.stderr.strip().splitlines() or [f"exit {p.returncode}"])[-1], secs


def row(path: str, rel: str, timeout: float, aut_dir: str | None) -> list:
    """The table's cells for the project ``path``."""
    parser = str(parse_spec_file(path).option.get("parser", "structured"))
    try:
        locations = str(len(read_ltlmop_project(path).topology.locations))
    except Exception as exc:          # reported in the row; the run goes on
        return [rel, parser, "-", f"error: {exc}", "", "", "", ""]
    args = ["check", "--json", "-q", path]
    if aut_dir:
        out = os.path.join(aut_dir, os.path.splitext(rel)[0].replace(os.sep, "_") + ".aut")
        args += ["--aut", out]
    doc, err, secs = _gr1kit(args, timeout)
    if doc is None:
        return [rel, parser, locations, f"error: {err}", "", "", "", f"{secs:.1f}"]
    verdict = "realizable" if doc["realizable"] else "unrealizable"
    core = ""
    if not doc["realizable"]:
        why, err, _ = _gr1kit(["explain", "--json", path], timeout)
        core = ", ".join(why["core"]) if why else f"({err})"
    states = "" if doc.get("strategy_states") is None else str(doc["strategy_states"])
    verified = {True: "yes", False: "FAILED", None: ""}[doc.get("verified")]
    return [rel, parser, locations, verdict, states, verified, core, f"{secs:.1f}"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", help="a folder of LTLMoP projects (e.g. LTLMoP's src/examples)")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per command")
    ap.add_argument("--aut-dir", help="write each realizable project's controller here")
    a = ap.parse_args(argv)
    specs = sorted(os.path.relpath(os.path.join(d, f), a.dir)
                   for d, _, fs in os.walk(a.dir) for f in fs if f.endswith(".spec"))
    if a.aut_dir:
        os.makedirs(a.aut_dir, exist_ok=True)
    head = ["project", "parser", "locations", "gr1kit", "states", "verified", "core",
            "seconds"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for rel in specs:
        cells = row(os.path.join(a.dir, rel), rel, a.timeout, a.aut_dir)
        print("| " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
