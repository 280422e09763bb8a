"""Fuzzing gr1kit's readers through its command line: targets, seeds, the contract.

Every kind of file gr1kit reads is a :class:`Target`: the file that gets
the mutated bytes, the command that reads it and the other files it needs
beside it (a task's map, a project's regions, a strategy's specification).
:func:`make_seeds` writes one directory with a valid file of every kind
(from ``docs/examples`` and, where present, ``../shared/corpus/ltlmop``);
:func:`run_target` copies it, puts the mutated bytes in place and runs the
command in this process; :func:`violation` says how the result breaks the
contract of issue 44:

    exit 0-4, one line on stderr for an error, never a traceback, never
    exit 5, within the time and memory budgets.

The hypothesis suite (``tests/test_fuzz_readers.py``) and the coverage-guided
script (``benchmarks/fuzz_readers.py``) both drive this module.
"""
from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "docs" / "examples"
LTLMOP = ROOT.parent / "shared" / "corpus" / "ltlmop" / "ltlworkshop"

#: Budgets every fuzzed command runs under.
SECONDS = 10
MEMORY_MB = 1500
#: A run this much over its time budget breaks the contract.
SLACK_SECONDS = 10

_T1 = "example1_search_rescue"


@dataclass(frozen=True)
class Target:
    """One kind of file: where the mutated bytes go and the command reading them.

    Attributes
    ----------
    name : str
    file : str
        The seed file whose bytes are mutated (its name in the seed directory).
    argv : tuple of str
        The command line; ``{d}`` stands for the run's directory.
    needs_ltlmop : bool
        The seeds come from ``../shared/corpus/ltlmop`` (absent: skipped).
    """

    name: str
    file: str
    argv: tuple
    needs_ltlmop: bool = False

    def command(self, directory: Path) -> list:
        return [a.format(d=directory) for a in self.argv]


def _budget(*argv, timeout=True):
    out = list(argv)
    if timeout:
        out += ["--timeout", str(SECONDS)]
    if _HAS_MEMORY:
        out += ["--memory", str(MEMORY_MB)]
    return tuple(out)


def _has_memory() -> bool:
    from gr1kit.commands import _common
    return hasattr(_common, "add_memory_argument")


_HAS_MEMORY = _has_memory()


TARGETS = (
    Target("slugsin", "door.slugsin", _budget("check", "{d}/door.slugsin")),
    Target("structuredslugs", "door.structuredslugs",
           _budget("check", "{d}/door.structuredslugs")),
    Target("spec-json", "spec.json", _budget("check", "{d}/spec.json")),
    Target("task-json", f"{_T1}.task.json", _budget("check", f"{{d}}/{_T1}.task.json")),
    Target("map-json", f"{_T1}.map.json",
           _budget("compile", f"{{d}}/{_T1}.task.json", "-o", "{d}/out.json", timeout=False)),
    Target("geojson", "geo.map.geojson",
           _budget("compile", "{d}/geo.task.json", "-o", "{d}/out.json", timeout=False)),
    Target("ltlmop-spec", "patrol.spec", _budget("check", "{d}/patrol.spec"), True),
    Target("ltlmop-regions", "floorplan.regions",
           _budget("compile", "{d}/patrol.spec", "-o", "{d}/out.json", timeout=False), True),
    Target("strategy", "door.strategy.json",
           _budget("verify", "{d}/door.structuredslugs", "{d}/door.strategy.json")),
    Target("certificate", "door.certificate.json",
           _budget("verify", "{d}/door.structuredslugs", "{d}/door.certificate.json")),
    Target("journal", "door.journal",
           _budget("verify", "{d}/door.structuredslugs", "{d}/door.certificate.json",
                   "--journal", "{d}/door.journal")),
    Target("events", f"{_T1}.events.json",
           _budget("run", f"{{d}}/{_T1}.task.json", "--events", f"{{d}}/{_T1}.events.json",
                   "--out", "{d}/run", "--steps", "6")),
    Target("scenario", f"{_T1}.scenario.json",
           _budget("simulate", f"{{d}}/{_T1}.scenario.json", "--out", "{d}/sim",
                   "--steps", "3")),
)
BY_NAME = {t.name: t for t in TARGETS}


def available_targets() -> tuple:
    """The targets whose seeds exist here (the LTLMoP ones need ``../shared``)."""
    return tuple(t for t in TARGETS if not t.needs_ltlmop or LTLMOP.is_dir())


def make_seeds(directory: Path) -> Path:
    """Write a valid file of every kind into ``directory`` (made if missing).

    The strategy, certificate and journal are made by ``gr1kit check`` of
    ``robot_door.structuredslugs``; the spec JSON by ``gr1kit compile`` of
    Example 1; the GeoJSON map is Example 1's map converted.
    """
    from gr1kit.cli import main
    from gr1kit.formats.slugsin import dump_slugsin
    from gr1kit.maps import map_to_geojson, read_map
    from gr1kit.tasks import load_spec

    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    shutil.copy(EXAMPLES / "robot_door.structuredslugs", d / "door.structuredslugs")
    (d / "door.slugsin").write_text(dump_slugsin(load_spec(str(d / "door.structuredslugs"))))
    for suffix in ("task.json", "map.json", "events.json", "scenario.json"):
        shutil.copy(EXAMPLES / f"{_T1}.{suffix}", d / f"{_T1}.{suffix}")
    task = json.loads((d / f"{_T1}.task.json").read_text())
    task["map"] = "geo.map.geojson"
    (d / "geo.task.json").write_text(json.dumps(task, indent=1))
    (d / "geo.map.geojson").write_text(json.dumps(map_to_geojson(read_map(
        str(d / f"{_T1}.map.json"))), indent=1))
    if LTLMOP.is_dir():
        shutil.copy(LTLMOP / "patrol.spec", d / "patrol.spec")
        shutil.copy(LTLMOP / "floorplan.regions", d / "floorplan.regions")
    quiet = io.StringIO()
    with contextlib.redirect_stdout(quiet), contextlib.redirect_stderr(quiet):
        codes = [main(["compile", str(d / f"{_T1}.task.json"), "-o", str(d / "spec.json")]),
                 main(["check", str(d / "door.structuredslugs"), "--strategy",
                       str(d / "door.strategy.json"), "--certificate",
                       str(d / "door.certificate.json"), "--journal", str(d / "door.journal")])]
    if codes != [0, 0]:
        raise RuntimeError(f"the seeds could not be made: {quiet.getvalue()}")
    return d


@dataclass(frozen=True)
class Outcome:
    """What one fuzzed command did."""

    target: str
    code: int
    stdout: str
    stderr: str
    seconds: float


def run_target(target: Target, data: bytes, seeds: Path, work: Path) -> Outcome:
    """Run ``target``'s command with its file replaced by ``data``.

    ``work`` (made afresh, removed after) receives a copy of ``seeds``.
    The command runs in this process (``gr1kit.cli.main``, unsupervised),
    its output captured.
    """
    from gr1kit.cli import main

    work = Path(work)
    if work.exists():
        shutil.rmtree(work)
    shutil.copytree(seeds, work)
    try:
        (work / target.file).write_bytes(data)
        out, err = io.StringIO(), io.StringIO()
        t = time.perf_counter()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(target.command(work))
            except SystemExit as exc:   # argparse: a usage error
                code = exc.code if isinstance(exc.code, int) else 2
        return Outcome(target.name, code, out.getvalue(), err.getvalue(),
                       time.perf_counter() - t)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def violation(o: Outcome) -> str | None:
    """How ``o`` breaks the contract, in one line (None: it keeps it)."""
    lines = [ln for ln in o.stderr.splitlines() if ln.strip()]
    errors = [ln for ln in lines if not ln.startswith("gr1kit: warning:")]
    if "Traceback" in o.stderr or "Traceback" in o.stdout:
        return f"{o.target}: a traceback: {o.stderr.strip()[-300:]}"
    if o.code not in (0, 1, 2, 3, 4):
        return f"{o.target}: exit {o.code}: {errors[-1] if errors else '(no message)'}"
    if o.code in (2, 3) and len(errors) != 1:
        return f"{o.target}: exit {o.code} with {len(errors)} error lines: {errors[:3]}"
    if o.seconds > SECONDS + SLACK_SECONDS:
        return f"{o.target}: {o.seconds:.0f} s, over the budget of {SECONDS} s"
    return None


def signature(message: str) -> str:
    """A short key for a violation: the target and the message's kind
    (``internal error ... ValueError: ... [file:line in f`` to its place)."""
    if "[" in message and "internal error" in message:
        return message.split(":", 1)[0] + ":" + message.rsplit("[", 1)[1].split(";")[0]
    return message[:120]
