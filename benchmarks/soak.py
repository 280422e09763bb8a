"""A soak: many random specifications through one long-lived process.

    .venv/bin/python benchmarks/soak.py                 # 1000 specifications
    .venv/bin/python benchmarks/soak.py --specs 50 --json

Three passes over the same random specifications (``gr1kit.testing.gr1_specs``,
drawn reproducibly):

1. ``library``: :func:`gr1kit.synthesis.synthesize` on each, decide,
   extract, verify, in this process;
2. ``cli``: ``gr1kit.cli.main(["check", FILE, "--json"])`` on each (the
   spec written as spec JSON), in this process;
3. ``processes``: ``python -m gr1kit check FILE`` as a child process on
   every ``--every``-th one, with its own temporary directory.

For each in-process pass the resident memory is read after every tenth of
the runs; it is *flat* when no reading after the warm-up (imports, z3's
context, caches, the allocator's arenas: the first tenth, or with
``--rounds R`` the first of R runs over the same specifications) exceeds
the warm-up's highest reading by more than 10 %.  Left behind is checked after each pass: file descriptors of this
process, child processes, and (pass 3) files in the children's temporary
directory.  Prints a table (or ``--json``); exit 0 when every pass is flat
and left nothing behind, 1 otherwise.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import subprocess
import sys
import tempfile
import time

#: Growth of resident memory past the warm-up that still counts as flat.
FLAT = 0.10


def resident_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def open_fds() -> int:
    return len(os.listdir("/proc/self/fd"))


def children() -> list:
    """Processes whose parent is this one (zombies included)."""
    me, out = os.getpid(), []
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                with open(f"/proc/{name}/stat", "rb") as f:
                    stat = f.read()
            except OSError:
                continue
            if int(stat[stat.rindex(b")") + 2:].split()[1]) == me:
                out.append(int(name))
    return out


def draw_specs(n: int, seed: int) -> list:
    """``n`` random specifications, the same for the same ``seed``."""
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import strategies as st

    from gr1kit.testing import gr1_specs

    specs = []

    @settings(max_examples=n, database=None, deadline=None, phases=[Phase.generate],
              derandomize=True, suppress_health_check=list(HealthCheck))
    @given(st.integers(0, 0).flatmap(lambda _: gr1_specs(max_bits=8)))
    def collect(spec):
        specs.append(spec)

    import random
    state = random.getstate()
    random.seed(seed)
    try:
        collect()
    finally:
        random.setstate(state)
    return specs[:n]


def _soak(name, specs, run_one, rounds=1) -> dict:
    """Run ``run_one(spec, k)`` on every spec, ``rounds`` times; the memory
    at each tenth of the runs, and its growth past the warm-up."""
    fds, kids = open_fds(), set(children())
    runs = specs * rounds
    tenth = max(1, len(runs) // 10)
    warm_at = len(specs) if rounds > 1 else tenth
    readings, outcomes, warm = [], {}, None
    t = time.perf_counter()
    for k, spec in enumerate(runs):
        got = run_one(spec, k)
        if k < len(specs):
            outcomes[got] = outcomes.get(got, 0) + 1
        if (k + 1) % tenth == 0:
            readings.append(round(resident_mb(), 1))
        if k + 1 <= warm_at and ((k + 1) % tenth == 0 or k + 1 == warm_at):
            # The warm-up's highest reading: the allocator hands memory
            # back and takes it again in chunks, and a leak outgrows them.
            warm = max(warm or 0.0, resident_mb())
    seconds = time.perf_counter() - t
    measured = (len(runs) - warm_at) // tenth    # the readings after the warm-up
    after = readings[len(readings) - measured:] if measured else []
    growth = max(after, default=warm) / warm - 1
    left = sorted(set(children()) - kids)
    return {"pass": name, "specs": len(specs), "rounds": rounds, "seconds": round(seconds, 1),
            "outcomes": outcomes, "resident_mb": readings,
            "growth": round(growth, 4), "flat": growth <= FLAT,
            "fds_before": fds, "fds_after": open_fds(), "children_left": left,
            "ok": growth <= FLAT and open_fds() <= fds and not left}


def library_pass(specs, rounds=1) -> dict:
    from gr1kit.synthesis import synthesize

    def one(spec, k):
        r = synthesize(spec)
        return ("realizable" if r.realizable else "unrealizable") + (
            "" if r.verified in (True, None) else " NOT VERIFIED")
    return _soak("library", specs, one, rounds)


def cli_pass(specs, work, rounds=1) -> dict:
    from gr1kit.cli import main
    from gr1kit.formats.jsonspec import dump_spec_json

    def one(spec, k):
        path = os.path.join(work, "spec.json")
        with open(path, "w", encoding="utf-8") as f:
            f.write(dump_spec_json(spec))
        with contextlib.redirect_stdout(io.StringIO()), \
                contextlib.redirect_stderr(io.StringIO()):
            return f"exit {main(['check', path, '--json'])}"
    return _soak("cli", specs, one, rounds)


def process_pass(specs, every, work) -> dict:
    from gr1kit.formats.jsonspec import dump_spec_json

    tmp = os.path.join(work, "tmp")
    os.makedirs(tmp, exist_ok=True)
    env = dict(os.environ, TMPDIR=tmp)
    fds, kids = open_fds(), set(children())
    outcomes = {}
    t = time.perf_counter()
    chosen = specs[::every]
    for k, spec in enumerate(chosen):
        path = os.path.join(work, f"p{k}.json")
        with open(path, "w", encoding="utf-8") as f:
            f.write(dump_spec_json(spec))
        code = subprocess.run([sys.executable, "-m", "gr1kit", "check", path, "--memory",
                               "2000"], capture_output=True, env=env, timeout=600).returncode
        outcomes[f"exit {code}"] = outcomes.get(f"exit {code}", 0) + 1
    left = sorted(set(children()) - kids)
    files = sorted(os.listdir(tmp))
    return {"pass": "processes", "specs": len(chosen), "seconds":
            round(time.perf_counter() - t, 1), "outcomes": outcomes, "fds_before": fds,
            "fds_after": open_fds(), "children_left": left, "temporary_files_left": files,
            "ok": open_fds() <= fds and not left and not files
            and set(outcomes) <= {"exit 0", "exit 1"}}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--specs", type=int, default=1000)
    p.add_argument("--every", type=int, default=10,
                   help="the processes pass checks every N-th specification (default 10)")
    p.add_argument("--rounds", type=int, default=1,
                   help="in-process passes run the specifications R times, the first a"
                        " warm-up (default 1: the first tenth is the warm-up)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    specs = draw_specs(args.specs, args.seed)
    with tempfile.TemporaryDirectory(prefix="gr1kit-soak-") as work:
        results = [library_pass(specs, args.rounds), cli_pass(specs, work, args.rounds),
                   process_pass(specs, args.every, work)]
    if args.json:
        print(json.dumps(results, indent=1))
    else:
        for r in results:
            mem = r.get("resident_mb")
            print(f"{r['pass']:9} {r['specs']:5} specs {r['seconds']:7.1f} s  "
                  + (f"resident {mem[0]:.0f} .. {max(mem):.0f} MB (past the warm-up"
                     f" {100 * r['growth']:+.1f}%)  "
                     if mem else "")
                  + f"fds {r['fds_before']} -> {r['fds_after']}  children left"
                  f" {len(r['children_left'])}"
                  + (f"  temp files left {len(r['temporary_files_left'])}"
                     if "temporary_files_left" in r else "")
                  + f"  {r['outcomes']}  {'ok' if r['ok'] else 'FAILED'}")
    return 0 if all(r["ok"] for r in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
