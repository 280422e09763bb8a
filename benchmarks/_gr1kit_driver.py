"""Run gr1kit's pipeline on one file up to a chosen phase; print one JSON object.

It calls the library pipeline (:func:`gr1kit.synthesis.synthesize`), as
``gr1kit check`` does, for the benchmark runners where ``check`` does not
give what they need:

- ``compare_peers.py`` times the pipeline in the process that calls it
  (its ``gr1kit-lib`` column), as the explorer calls it: realizability
  alone (``--until realizability``), or a controller written out
  (``--until explicit --strategy OUT.json``, the explicit strategy in
  compact JSON), every module they use imported before the clocks start;
- ``run_benchmarks.py --probe-timeouts`` reruns an instance that timed out
  to learn in which phase the time went (``--until verify``): before each
  phase this driver writes ``PHASE <name>`` on stderr, flushed, so the last
  such line of a killed run names the phase it was in.

The phases and their order are the pipeline's (load, encode, fixpoint,
strategy, explicit, certificate, verify); the seconds reported use the same
keys.

Usage::

    python _gr1kit_driver.py FILE [--until PHASE] [--max-states N] [--jobs N]
                             [--strategy OUT.json]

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
# --until's names, as the runners pass them, and the pipeline's.
_UNTIL = {"realizability": "fixpoint", "strategy": "strategy", "explicit": "explicit",
          "verify": "verify"}


def _phase(name):
    sys.stderr.write(f"PHASE {name}\n")
    sys.stderr.flush()


class _Marks:
    """Writes ``PHASE <name>`` as each of the pipeline's phases starts."""

    def phase(self, name, seconds):
        _phase(name)

    def produced(self, kind, value):
        pass


def run(path, until, max_states, jobs=None, strategy=None):
    from gr1kit.symbolic import available_backends
    from gr1kit.synthesis import SynthesisOptions, synthesize
    from gr1kit.tasks import load_spec
    # Import the BDD package, the slugs readers and the explicit
    # extraction's numpy (which the pipeline imports on first use) before
    # the clocks start, as _omega_driver.py does for omega and dd; the wall
    # time in the runners' CSV still includes them.
    available_backends()
    import gr1kit.formats.slugsin  # noqa: F401
    import gr1kit.formats.structuredslugs  # noqa: F401
    import gr1kit.symbolic.batch  # noqa: F401
    out = {"file": path}
    _phase("load")
    t = time.perf_counter()
    spec = load_spec(path)
    loaded = time.perf_counter() - t
    res = synthesize(spec, SynthesisOptions(until=_UNTIL[until], max_states=max_states,
                                            jobs=jobs), _Marks())
    out["realizable"] = bool(res.realizable)
    out["fixpoint_processes"] = res.iterations.get("processes", 1)
    out["rival_won"] = res.iterations.get("rival_won")
    if res.explicit is not None:
        out["explicit_complete"] = bool(res.explicit.complete)
        out["strategy_states"] = res.explicit.states if res.explicit.complete else None
    if res.verification is not None:
        out["verified"] = bool(res.verified)
    seconds = {"load": loaded, **res.seconds}
    if strategy is not None and res.explicit_doc is not None:
        t = time.perf_counter()
        with open(strategy, "w", encoding="utf-8") as fh:
            fh.write(json.dumps(res.explicit_doc, separators=(",", ":")))
        seconds["write"] = time.perf_counter() - t
    _phase("done")
    out["seconds"] = {k: round(v, 4) for k, v in seconds.items()}
    out["bdd"] = res.bdd
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("file")
    p.add_argument("--until", choices=UNTIL, default="strategy")
    p.add_argument("--max-states", type=int, default=100_000)
    p.add_argument("--jobs", type=int, default=None)
    p.add_argument("--strategy", metavar="OUT.json", default=None,
                   help="write the explicit strategy when it is complete (--until"
                        " explicit or verify); its seconds are 'write'")
    a = p.parse_args(argv)
    out = run(a.file, a.until, a.max_states, a.jobs, a.strategy)
    out["peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    out["workers_peak_rss_mb"] = round(
        resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024, 1)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
