#!/usr/bin/env python3
"""Where one goal of a certificate's z3 check spends its time, query by query.

Runs the checker's own check of goal GOAL (``_CertChecker.check_goal``, the
code `gr1kit verify` runs, unchanged) with every z3 ``check`` call timed,
and prints the time per obligation, how many sys safety claims make most of
the safety time, and the dearest queries with the conjunct (id, file:line,
text) each one refutes:

    .venv/bin/python benchmarks/profile_goal.py SPEC CERT GOAL --top 20 --csv out.csv

A goal's queries are, in the checker's order: one well-formed claim, one
claim per top-level part of each sys safety conjunct
(``_CertChecker.safety_claims``), closure (completeness) and progress
(liveness).  If the checker ever asks another number of queries, this
script says so and stops (exit 1) rather than label them wrongly.

Exit codes: 0 the goal verified, 4 it failed (the failures are printed),
2 bad input (one line), 1 the query sequence was not the one expected.
"""
from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))


def _timed_checks(calls):
    """Patch ``z3.Solver.check`` so that each call appends its seconds to
    ``calls``; returns a function that undoes the patch."""
    import z3
    original = z3.Solver.check

    def check(self, *assumptions):
        t = time.perf_counter()
        try:
            return original(self, *assumptions)
        finally:
            calls.append(time.perf_counter() - t)

    z3.Solver.check = check
    return lambda: setattr(z3.Solver, "check", original)


def profile_goal(spec, cert, j: int):
    """``(checker, rows)``: the checker after its check of goal ``j`` and one
    row ``(query, obligation, seconds, conjunct, part)`` per z3 query."""
    from gr1kit.check.certificate import _CertChecker
    from gr1kit.check.explicit import resolve_semantics
    chk = _CertChecker(spec, cert, resolve_semantics(None, cert.semantics), 10, None)
    chk.build_nodes()
    claims = chk.safety_claims()
    calls = []
    undo = _timed_checks(calls)
    try:
        chk.check_goal(j)
    finally:
        undo()
    labels = ([("well-formed", None, None)] + [("safety", c, p) for c, p, _ in claims]
              + [("completeness", None, None), ("liveness", None, None)])
    if len(calls) != len(labels) or chk.queries != len(labels):
        raise RuntimeError(f"the checker asked {len(calls)} queries for goal {j}, not the"
                           f" {len(labels)} this script labels (1 + {len(claims)} safety"
                           " claims + 2); update benchmarks/profile_goal.py")
    rows = [(q + 1, ob, secs, c, p) for q, ((ob, c, p), secs) in enumerate(zip(labels, calls))]
    return chk, rows


def _conjunct(c, p) -> tuple:
    """``(id, file:line, text, part text)`` of a safety claim's conjunct
    ``c`` and part ``p`` (``""`` for what is missing)."""
    from gr1kit.check.result import conjunct_ref
    from gr1kit.logic.printer import to_text
    if c is None:
        return "", "", "", ""
    ref = conjunct_ref(c)
    return ref.id, ref.where, ref.text, to_text(p) if p is not None else ""


def _describe(c, p) -> str:
    from gr1kit.check.certificate import _clip
    if c is None:
        return ""
    cid, where, text, part = _conjunct(c, p)
    return f"{cid} ({where}){' part' if part else ''}: {_clip(part or text)}"


def report(rows, top: int, share: float = 0.9) -> list:
    """The lines printed: totals per obligation, the smallest set of safety
    claims that makes ``share`` of the safety time, the ``top`` dearest
    queries."""
    total = {}
    for _, ob, secs, _, _ in rows:
        total[ob] = total.get(ob, 0.0) + secs
    out = [f"{len(rows)} z3 queries, {sum(total.values()):.1f} s: "
           + ", ".join(f"{ob} {s:.1f} s" for ob, s in total.items())]
    safety = sorted((r for r in rows if r[1] == "safety"), key=lambda r: -r[2])
    if safety and total["safety"] > 0:
        acc, k = 0.0, 0
        while k < len(safety) and acc < share * total["safety"]:
            acc += safety[k][2]
            k += 1
        out.append(f"safety: {k} of {len(safety)} claims take {100 * acc / total['safety']:.1f}%"
                   f" of its time (each {safety[k - 1][2]:.3f} s or more); the median claim"
                   f" {safety[len(safety) // 2][2] * 1000:.1f} ms")
    for q, ob, secs, c, p in sorted(rows, key=lambda r: -r[2])[:top]:
        out.append(f"  {secs:9.3f} s  query {q:5d}  {ob:12s} {_describe(c, p)}".rstrip())
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("spec")
    p.add_argument("certificate")
    p.add_argument("goal", type=int)
    p.add_argument("--top", type=int, default=15, help="dearest queries listed (default 15)")
    p.add_argument("--csv", default=None, help="write every query's row to this file")
    a = p.parse_args(argv)
    from gr1kit.check.certificate import read_certificate
    from gr1kit.errors import InputError
    from gr1kit.tasks import load_spec
    try:
        spec = load_spec(a.spec)
        cert = read_certificate(a.certificate, spec)
    except InputError as e:
        print(f"profile_goal: {e}", file=sys.stderr)
        return 2
    if not 0 <= a.goal < len(cert.goals):
        print(f"profile_goal: {a.certificate}: goal {a.goal} out of range (the certificate"
              f" has goals 0-{len(cert.goals) - 1})", file=sys.stderr)
        return 2
    try:
        chk, rows = profile_goal(spec, cert, a.goal)
    except RuntimeError as e:
        print(f"profile_goal: {e}", file=sys.stderr)
        return 1
    print(f"{Path(a.spec).name} goal {a.goal} ({len(cert.nodes)} nodes):")
    for line in report(rows, a.top):
        print(line)
    if a.csv:
        with open(a.csv, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(["query", "obligation", "seconds", "conjunct", "source", "part"])
            for q, ob, secs, c, p in rows:
                cid, where, _, part = _conjunct(c, p)
                w.writerow([q, ob, f"{secs:.6f}", cid, where, part])
    failures = [f for fs in chk.failures.values() for f in fs]
    for f in failures:
        print(f"FAILED [{f.obligation}] {f.message}")
    return 4 if failures or chk.omitted else 0


if __name__ == "__main__":
    sys.exit(main())
