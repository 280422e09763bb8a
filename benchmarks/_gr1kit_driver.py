"""Run gr1kit's pipeline on one file up to a chosen phase; print one JSON object.

Used by the benchmark runners where ``gr1kit check`` does not give what they
need:

- ``compare_peers.py`` times realizability alone (``--until realizability``)
  and realizability plus the symbolic strategy (``--until strategy``), the
  work that omega's solver does, without ``check``'s explicit enumeration;
- ``run_benchmarks.py --probe-timeouts`` reruns an instance that timed out
  to learn in which phase the time went (``--until verify``): before each
  phase this driver writes ``PHASE <name>`` on stderr, flushed, so the last
  such line of a killed run names the phase it was in.

The phases and their order are those of ``gr1kit check`` (load, encode,
fixpoint, initial, strategy, explicit, certificate, verify); the seconds
reported use the same keys.

Usage::

    python _gr1kit_driver.py FILE [--until PHASE] [--max-states N] [--jobs N]

``--jobs`` is passed to the fixpoint, the strategy, the certificate and
its check, as ``gr1kit check --jobs`` does (default: their own choice,
which forks for large games).  ``peak_rss_mb`` is this process's peak;
``workers_peak_rss_mb`` the largest forked process's (shared pages count in
both), 0 when none ran.
"""
from __future__ import annotations

import argparse
import json
import resource
import sys
import time

UNTIL = ("realizability", "strategy", "explicit", "verify")


def _phase(name):
    sys.stderr.write(f"PHASE {name}\n")
    sys.stderr.flush()


def run(path, until, max_states, jobs=None):
    from gr1kit.formats import load_spec, spec_semantics
    from gr1kit.symbolic import (available_backends, certificate, extract_explicit,
                                 solve_gr1, synthesize_strategy)
    # Import the BDD package (dd.cudd, which imports networkx: about 0.1 s)
    # and the slugs readers (which load_spec imports on first use; 3-4 ms
    # of compiling where PYTHONDONTWRITEBYTECODE is set, as on the
    # benchmark machine) before the clocks start, as _omega_driver.py does
    # for omega and dd; the wall time in the runners' CSV still includes it.
    available_backends()
    import gr1kit.formats.slugsin  # noqa: F401
    import gr1kit.formats.structuredslugs  # noqa: F401
    seconds = {}
    out = {"file": path}
    _phase("load")
    t = time.perf_counter()
    spec = load_spec(path)
    seconds["load"] = time.perf_counter() - t
    semantics = spec_semantics(path) or "standard"

    # solve_gr1 as gr1kit check calls it (the rival forked while encoding,
    # the choice between racing and sharing the goals); the phase marker
    # falls between the encoding and the fixpoint.
    _phase("encode")
    stop = UNTIL.index(until)
    # Realizability alone keeps no layers for a strategy (with the fixpoint
    # in two processes they would be sent back for nothing).
    sol = solve_gr1(spec, semantics, jobs=jobs, keep_layers=stop >= 1,
                    encoded=lambda: _phase("fixpoint"))
    seconds.update(sol.seconds)
    out["realizable"] = bool(sol.realizable)
    out["fixpoint_processes"] = sol.iterations.get("processes", 1)
    out["rival_won"] = sol.iterations.get("rival_won")
    if sol.realizable and stop >= 1:
        _phase("strategy")
        t = time.perf_counter()
        strat = synthesize_strategy(sol, jobs=jobs)
        seconds["strategy"] = time.perf_counter() - t
        if stop >= 2:
            _phase("explicit")
            t = time.perf_counter()
            explicit = extract_explicit(strat, max_states)
            seconds["explicit"] = time.perf_counter() - t
            out["explicit_complete"] = bool(explicit.complete)
            out["strategy_states"] = explicit.states if explicit.complete else None
            if stop >= 3:
                from gr1kit.check import verify_certificate, verify_strategy
                if explicit.complete:
                    _phase("verify")
                    t = time.perf_counter()
                    res = verify_strategy(spec, explicit.doc, semantics)
                else:
                    _phase("certificate")
                    t = time.perf_counter()
                    cert = certificate(strat, jobs=jobs)
                    seconds["certificate"] = time.perf_counter() - t
                    _phase("verify")
                    t = time.perf_counter()
                    res = verify_certificate(spec, cert, semantics, jobs=jobs)
                seconds["verify"] = time.perf_counter() - t
                out["verified"] = bool(res.ok)
    _phase("done")
    out["seconds"] = {k: round(v, 4) for k, v in seconds.items()}
    out["bdd"] = sol.game.mgr.statistics()
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("file")
    p.add_argument("--until", choices=UNTIL, default="strategy")
    p.add_argument("--max-states", type=int, default=100_000)
    p.add_argument("--jobs", type=int, default=None)
    a = p.parse_args(argv)
    out = run(a.file, a.until, a.max_states, a.jobs)
    out["peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    out["workers_peak_rss_mb"] = round(
        resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024, 1)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
