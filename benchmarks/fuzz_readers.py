"""Coverage-guided fuzzing of every reader gr1kit has, bounded in time.

    .venv/bin/pip install atheris
    .venv/bin/python benchmarks/fuzz_readers.py --minutes 60 --out ../fuzz-out

Each input is one byte choosing a target (``tests/fuzzing.py``: slugsin,
structuredslugs, spec JSON, task JSON, map JSON, GeoJSON, LTLMoP .spec and
.regions, strategy, certificate, journal, events, scenario) and the bytes
of that target's file; the target's command runs in this process on a copy
of the seed files with the file replaced.  atheris (libFuzzer) mutates the
inputs, guided by the coverage of gr1kit's own modules, starting from the
valid seed of every target.

An input that breaks the contract (exit 0-4, one line for an error, no
traceback, no exit 5, within the budgets) is a finding: its bytes go to
``OUT/findings/`` under the violation's signature, once per signature, and
fuzzing goes on.  The fuzzing process is restarted (the time used so far
counted) when it ends early: a crash of the interpreter is a finding too
(libFuzzer's ``crash-*`` file is kept).  At the end the script prints the
inputs run and the findings, and writes them to ``OUT/summary.json``.
Exit 0 when nothing was found, 1 otherwise.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))


def _parse(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--minutes", type=float, default=10.0, help="total fuzzing time")
    p.add_argument("--out", required=True, help="directory for the corpus and the findings")
    p.add_argument("--targets", default=None, help="comma-separated target names (default all)")
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--seconds", type=float, default=None, help=argparse.SUPPRESS)
    return p.parse_args(argv)


def main(argv=None) -> int:
    args = _parse(argv)
    out = Path(args.out)
    (out / "findings").mkdir(parents=True, exist_ok=True)
    if args.child:
        return _child(args, out)
    total = args.minutes * 60
    spent = 0.0
    runs = 0
    log = open(out / "libfuzzer.log", "a")
    while spent < total - 5:
        t = time.monotonic()
        cmd = [sys.executable, __file__, "--child", "--out", str(out),
               "--seconds", str(int(total - spent))]
        if args.targets:
            cmd += ["--targets", args.targets]
        code = subprocess.call(cmd, stdout=log, stderr=log, cwd=str(out))
        spent += time.monotonic() - t
        runs += 1
        print(f"fuzzing process {runs} ended with exit {code} after {spent / 60:.1f} min",
              flush=True)
    summary = _summary(out)
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(f"{summary['inputs']} inputs in {spent / 60:.1f} min ({runs} processes);"
          f" {len(summary['findings'])} findings")
    for f in summary["findings"]:
        print("  " + f)
    return 1 if summary["findings"] else 0


def _summary(out: Path) -> dict:
    inputs = 0
    for stats in out.glob("stats-*.json"):
        inputs += json.loads(stats.read_text())["inputs"]
    findings = sorted(p.read_text().strip() for p in (out / "findings").glob("*.txt"))
    crashes = sorted(p.name for p in out.glob("crash-*")) + sorted(p.name for p in out.glob("oom-*"))
    return {"inputs": inputs, "findings": findings + [f"process died: {c}" for c in crashes]}


def _child(args, out: Path) -> int:
    import atheris

    with atheris.instrument_imports(include=["gr1kit"]):
        import pkgutil

        import gr1kit
        for mod in pkgutil.walk_packages(gr1kit.__path__, "gr1kit."):
            if not mod.name.endswith("__main__"):
                __import__(mod.name)
    import fuzzing

    targets = fuzzing.available_targets()
    if args.targets:
        wanted = set(args.targets.split(","))
        targets = tuple(t for t in targets if t.name in wanted)
    scratch = Path(tempfile.mkdtemp(prefix="gr1kit-fuzz-"))
    seeds = fuzzing.make_seeds(scratch / "seeds")
    corpus = out / "corpus"
    corpus.mkdir(exist_ok=True)
    for i, t in enumerate(targets):
        (corpus / f"seed-{t.name}").write_bytes(bytes([i]) + (seeds / t.file).read_bytes())
    stats_file = out / f"stats-{os.getpid()}.json"
    seen = {p.stem for p in (out / "findings").glob("*.txt")}
    count = [0, time.monotonic()]

    def one(data: bytes) -> None:
        if not data:
            return
        target = targets[data[0] % len(targets)]
        outcome = fuzzing.run_target(target, data[1:], seeds, scratch / "work")
        count[0] += 1
        message = fuzzing.violation(outcome)
        if message is not None:
            key = hashlib.sha1(fuzzing.signature(message).encode()).hexdigest()[:12]
            if key not in seen:
                seen.add(key)
                (out / "findings" / f"{key}.bin").write_bytes(data[1:])
                (out / "findings" / f"{key}.txt").write_text(message + "\n")
        if time.monotonic() - count[1] > 10:
            count[1] = time.monotonic()
            stats_file.write_text(json.dumps({"inputs": count[0]}))

    import atexit
    atexit.register(lambda: stats_file.write_text(json.dumps({"inputs": count[0]})))
    # libFuzzer's own alarm would take SIGALRM from the commands' --timeout.
    atheris.Setup([sys.argv[0], str(corpus), f"-max_total_time={int(args.seconds)}",
                   "-handle_alrm=0", "-rss_limit_mb=6000", "-max_len=65536",
                   f"-artifact_prefix={out}/", "-print_final_stats=1"], one)
    atheris.Fuzz()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
