"""A journal of the goals of a certificate check that are verified.

A certificate's goals are checked independently of each other (each on its
own solver, ``certificate.py``), so a check that is stopped, by a budget,
a signal or a crash, has still proved the goals it finished.  With a
journal (``verify_certificate(journal=PATH)``, ``gr1kit verify --journal``)
each goal verified without failure is written as one line as soon as it
is done, and the next run with the same journal checks only the others.

A journal is bound to one check by its ``key``: a SHA-256 digest of the
specification as the checker reads it (variables, domains and every
conjunct, as a DAG), of the certificate's bits, nodes, invariant and
goals, and of the checker itself (the source of ``gr1kit.check`` and ``gr1kit.logic``,
and z3's version).  The goals' obligations read nothing else: the
certificate's ``initial`` map and the semantics enter only the initial
check, which every run does again.  A journal whose key differs is not
used and not overwritten: it is an error (exit 2).  Goals that failed are
not written, so a failure is found again, with its counterexample, by
every run.

Format: JSON lines.  The first line is the header ``{"format":
"gr1kit-verify-journal", "version": 1, "key": ..., "goals": n, ...}``;
each further line is ``{"goal": j, "queries": q, "z3_seconds": {...},
"seconds": t, "at": "ISO time"}``.  A last line cut short (the process was
killed while writing it) is ignored; any other malformed line is an error.
"""
from __future__ import annotations

import dataclasses
import datetime
import hashlib
import json
import os
from pathlib import Path

import z3

from ..errors import InputError
from ..files import read_text
from ..logic.ast import Node, fold
from ..logic.spec import PARTS

__all__ = ["Journal", "check_key", "checker_digest"]

FORMAT = "gr1kit-verify-journal"
VERSION = 1

_CHECKER_DIGEST = None


def checker_digest() -> str:
    """SHA-256 of the checker's source (``gr1kit/check``, ``gr1kit/logic``)
    and of z3's version: a journal written by another checker is not used."""
    global _CHECKER_DIGEST
    if _CHECKER_DIGEST is None:
        h = hashlib.sha256(z3.get_full_version().encode())
        root = Path(__file__).resolve().parent.parent
        for pkg in ("check", "logic"):
            for f in sorted((root / pkg).iterdir()):
                if f.suffix in (".py", ".lark"):
                    h.update(f"{pkg}/{f.name}\0".encode())
                    h.update(f.read_bytes())
        _CHECKER_DIGEST = h.hexdigest()
    return _CHECKER_DIGEST


def check_key(spec, cert) -> str:
    """The digest that binds a journal to the goal checks of ``cert`` against
    ``spec`` by this checker (see the module docstring)."""
    h = hashlib.sha256()

    def put(obj):
        h.update(json.dumps(obj, separators=(",", ":")).encode())
        h.update(b"\n")

    put(["checker", checker_digest()])
    put(["variables", [[v.name, v.owner, v.describe()] for v in spec.variables]])
    # The formulas as DAGs, one row per distinct node (a shared subterm once;
    # printing them as text would expand slugs' shared buffers, exponentially
    # in the worst case).
    rows, memo = [], {}

    def row(node, kids):
        rows.append([type(node).__name__, kids] + [
            getattr(node, f.name) for f in dataclasses.fields(node)
            if not isinstance(getattr(node, f.name), (Node, tuple))])
        return len(rows) - 1

    for part in PARTS:
        put([part, [[c.id, fold(c.formula, row, memo)] for c in spec.part(part)]])
    put(["formula nodes", rows])
    put(["bits", cert.bits])
    put(["invariant", cert.invariant])
    put(["goals", [[[[y, list(xs)] for y, xs in g["layers"]], g["outputs"]]
                   for g in cert.goals]])
    enc = json.JSONEncoder(separators=(",", ":")).encode
    for nd in cert.nodes:       # the bulk: one line per node, no big string
        h.update(enc(nd).encode())
        h.update(b"\n")
    return h.hexdigest()


class Journal:
    """An open journal: the goals it records as verified, and appending.

    Parameters
    ----------
    path : str or path
        Created if it does not exist.
    key : str
        :func:`check_key` of the check.
    n_goals : int
        The certificate's number of goals (a recorded goal must be below).
    spec_name : str
        For the header (information only).

    Attributes
    ----------
    done : dict
        Goal -> its record, for the goals an earlier run verified.

    Raises
    ------
    InputError
        The file is not a journal, is malformed, or belongs to another
        check (exit 2).
    """

    def __init__(self, path, key: str, n_goals: int, spec_name: str = ""):
        self.path = str(path)
        self.key = key
        self.done = {}
        text = read_text(self.path) if Path(path).exists() else ""
        # The last item is "" after a complete last line, else a line cut short.
        lines = text.split("\n")[:-1]
        complete = text.endswith("\n")
        if not text:
            head = {"format": FORMAT, "version": VERSION, "key": key, "goals": n_goals,
                    "spec": spec_name, "created": _now()}
            self._append(head, truncate=True)
            return
        try:
            head = json.loads(lines[0]) if lines else None
        except json.JSONDecodeError:
            head = None
        if not isinstance(head, dict) or head.get("format") != FORMAT \
                or head.get("version") != VERSION:
            raise InputError(f"line 1: not a {FORMAT} version {VERSION} file", self.path)
        if head.get("key") != key:
            raise InputError("this journal belongs to another check (its specification,"
                             " certificate or checker differ); remove it or give another"
                             " journal file", self.path)
        for n, line in enumerate(lines[1:], start=2):
            rec = self._parse(line, n)
            j = rec.get("goal")
            if not (isinstance(j, int) and not isinstance(j, bool) and 0 <= j < n_goals):
                raise InputError(f"line {n}: expected a goal number 0..{n_goals - 1},"
                                 f" got {j!r}", self.path)
            self.done[j] = rec
        if not complete:
            # Drop the cut line so that the next record starts a line of its own.
            self._rewrite(lines)

    def _parse(self, line, n) -> dict:
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as exc:
            raise InputError(f"line {n}, column {exc.colno}: {exc.msg}", self.path) from None
        if not isinstance(obj, dict):
            raise InputError(f"line {n}: expected a JSON object", self.path)
        return obj

    def _rewrite(self, lines) -> None:
        tmp = self.path + ".tmp"
        try:
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.write("".join(line + "\n" for line in lines))
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path)
        except OSError as exc:
            raise InputError(f"cannot write the journal: {exc.strerror}", self.path) from None

    def _append(self, obj, truncate=False) -> None:
        try:
            with open(self.path, "w" if truncate else "a", encoding="utf-8") as fh:
                fh.write(json.dumps(obj, separators=(",", ":")) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as exc:
            raise InputError(f"cannot write the journal: {exc.strerror}", self.path) from None

    def record(self, goal: int, queries: int, z3_seconds: dict, seconds: float) -> None:
        """Write that ``goal`` was verified (call only for a goal without failures)."""
        rec = {"goal": goal, "queries": queries,
               "z3_seconds": {k: round(v, 3) for k, v in sorted(z3_seconds.items())},
               "seconds": round(seconds, 3), "at": _now()}
        self._append(rec)
        self.done[goal] = rec


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
