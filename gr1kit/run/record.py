"""The run directory: what a run writes, and how it goes on after a stop.

::

    DIR/
      run.json          the run's inputs and options (task, events, order, steps, seed)
      inputs/           copies of the task file, its map and the events file
      trace.jsonl       one JSON object per step (docs/formats/run.md)
      summary.json      the run so far: steps, goals completed, re-syntheses
      checkpoint.json   where ``--resume`` goes on from
      0/ 1/ ...         per controller: spec.json, strategy.json, map.json,
                        controller.json (its goal order, groups, start)
      unrealizable-N/   a re-synthesis that failed: spec.json, map.json,
                        explanation.txt and explanation.json
      final_map.png     the map the run ended with and the path taken

Every JSON file but the trace is written atomically (a temporary file,
then a rename); the trace is appended a line per step, and a checkpoint
records how many lines are final, so a run killed at any point resumes
from its last checkpoint with nothing lost or repeated.  Nothing a user
gave is overwritten: a new run needs an empty or missing directory.
"""
from __future__ import annotations

import json
import os
import shutil

from ..errors import InputError
from ..files import read_json, read_jsonl, write_text_atomic

__all__ = ["RunDirectory", "RUN_FORMAT", "SUMMARY_FORMAT"]

RUN_FORMAT = "gr1kit-run"
SUMMARY_FORMAT = "gr1kit-run-summary"


def _dump(doc, compact: bool = False) -> str:
    if compact:       # a strategy: json's C encoder, one line (indent would use its Python one)
        return json.dumps(doc, separators=(",", ":")) + "\n"
    return json.dumps(doc, indent=1) + "\n"


class RunDirectory:
    """A run directory, opened for a new run or to go on with one.

    Raises
    ------
    InputError
        A new run in a directory that is not empty, or a resume in one that
        holds no run.
    """

    def __init__(self, path: str, resume: bool = False):
        self.path = path
        if resume:
            if not os.path.isfile(os.path.join(path, "run.json")):
                raise InputError("--resume: no run here (no run.json)", path)
        else:
            if os.path.exists(path) and (not os.path.isdir(path) or os.listdir(path)):
                raise InputError("--out: not empty; give a new directory, or --resume to"
                                 " go on with the run in it", path)
            try:
                os.makedirs(path, exist_ok=True)
            except OSError as exc:
                raise InputError(f"--out: cannot create: {exc.strerror}", path) from None
            if not os.access(path, os.W_OK):
                raise InputError("--out: cannot write: permission denied", path)
        self._trace = None

    # -- files -------------------------------------------------------------
    def file(self, *parts) -> str:
        return os.path.join(self.path, *parts)

    def write_json(self, doc, *parts, compact: bool = False) -> str:
        path = self.file(*parts)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        write_text_atomic(path, _dump(doc, compact))
        return path

    def write_text(self, text: str, *parts) -> str:
        path = self.file(*parts)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        write_text_atomic(path, text)
        return path

    def read_json(self, *parts):
        return read_json(self.file(*parts))

    def copy_input(self, source: str, name: str) -> str:
        """Copy a file the user gave into ``inputs/`` (once); return the copy."""
        dest = self.file("inputs", name)
        os.makedirs(os.path.dirname(dest), exist_ok=True)
        if not os.path.exists(dest):
            try:
                shutil.copyfile(source, dest)
            except OSError as exc:
                raise InputError(f"cannot copy: {exc.strerror}", source) from None
        return dest

    # -- the trace ---------------------------------------------------------
    def open_trace(self, keep_lines: int | None = None) -> None:
        """Open ``trace.jsonl`` for appending; with ``keep_lines``, first cut
        it to that many lines (a resume drops what followed the checkpoint)."""
        path = self.file("trace.jsonl")
        if keep_lines is not None and os.path.exists(path):
            with open(path, "rb") as fh:
                lines = fh.read().split(b"\n")
            kept = b"".join(line + b"\n" for line in lines[:keep_lines])
            with open(path, "wb") as fh:
                fh.write(kept)
                fh.flush()
                os.fsync(fh.fileno())
        self._trace = open(path, "a", encoding="utf-8")

    def trace(self, row: dict) -> None:
        self._trace.write(json.dumps(row, separators=(",", ":")) + "\n")

    def sync(self) -> None:
        """Make the trace written so far durable (before a checkpoint names it)."""
        self._trace.flush()
        os.fsync(self._trace.fileno())

    def close(self) -> None:
        if self._trace is not None:
            self._trace.close()
            self._trace = None

    def read_trace(self) -> list:
        """Every line of ``trace.jsonl``, parsed."""
        return read_jsonl(self.file("trace.jsonl"))
