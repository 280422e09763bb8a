"""Solve one slugsin GR(1) game with omega 0.4.0; print one JSON object.

Runs in the peers' virtual environment (``benchmarks/install_peers.sh``), not
in gr1kit's: it imports omega and dd only, never gr1kit, so the two tools share
nothing but the input file.  ``compare_peers.py`` starts it as::

    PEER_PYTHON _omega_driver.py FILE [--realizability-only]

The game is the one slugs solves by default, written in omega's terms:

- a Mealy system that moves after seeing the environment's next input
  (``aut.moore = False``) and an environment whose assumptions are implied,
  not conjoined (``aut.plus_one = False``), so omega's controllable
  predecessor is ``forall x'. env_trans -> exists y'. sys_trans & Z'``;
- initial states ``\\A x: \\E y: EnvInit => (SysInit /\\ Win)``
  (``aut.qinit = '\\A \\E'``), slugs' and gr1kit's "standard" semantics for
  env init over inputs only;
- ``win['<>[]']`` = the negated environment liveness formulas and
  ``win['[]<>']`` = the system liveness formulas.

omega's GR(1) solver takes state-based liveness only: a file whose liveness
formulas mention primed variables (slugs' transition goals) is reported as
``"status": "unsupported"`` instead of being solved wrongly.

Output keys: ``status`` (ok / unsupported / error), ``realizable``,
``seconds`` (``parse`` = slugsin -> BDDs, ``fixpoint`` = winning set,
``initial`` = initial-condition check, ``strategy`` = omega's Streett
transducer), ``bdd_nodes``, ``peak_rss_mb`` (of this process).
"""
from __future__ import annotations

import json
import re
import resource
import sys
import threading
import time

SECTIONS = ("INPUT", "OUTPUT", "ENV_INIT", "SYS_INIT", "ENV_TRANS", "SYS_TRANS",
            "ENV_LIVENESS", "SYS_LIVENESS")


def read_slugsin(text):
    """Return ``{section: [line, ...]}`` (comments and blank lines dropped)."""
    out = {k: [] for k in SECTIONS}
    cur = None
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        m = re.fullmatch(r"\[([A-Z_]+)\]", line)
        if m:
            if m.group(1) not in out:
                raise ValueError(f"unknown section [{m.group(1)}]")
            cur = m.group(1)
            continue
        if cur is None:
            raise ValueError(f"text before the first section: {line!r}")
        out[cur].append(line)
    return out


def _primed(formulas):
    return any(re.search(r"[A-Za-z0-9_]'", f) for f in formulas)


def _rename(formula, safe):
    """Rename the variables of a prefix formula (tokens are blank-separated)."""
    out = []
    for tok in formula.split():
        base = tok[:-1] if tok.endswith("'") else tok
        new = safe.get(base)
        out.append(tok if new is None else new + tok[len(base):])
    return " ".join(out)


def solve(path, realizability_only=False):
    import dd
    import omega
    from omega.games import gr1
    from omega.symbolic import bdd as slugsin_bdd
    from omega.symbolic import temporal as trl

    seconds = {}
    t = time.perf_counter()
    with open(path, encoding="utf-8") as fh:
        sec = read_slugsin(fh.read())
    if _primed(sec["ENV_LIVENESS"]) or _primed(sec["SYS_LIVENESS"]):
        return {"status": "unsupported",
                "reason": "liveness with primed variables (transition goals)"}
    # slugs names integer bits like ``level@0.3.107``, which omega's lexer
    # does not take: every variable gets a plain name ``v<i>``.
    names = sec["INPUT"] + sec["OUTPUT"]
    safe = {v: f"v{i}" for i, v in enumerate(names)}
    for k in SECTIONS[2:]:
        sec[k] = [_rename(e, safe) for e in sec[k]]
    aut = trl.Automaton()
    if names:
        aut.declare_variables(**{safe[v]: "bool" for v in names})
    aut.varlist = {"env": [safe[v] for v in sec["INPUT"]],
                   "sys": [safe[v] for v in sec["OUTPUT"]]}
    aut.moore = False
    aut.plus_one = False
    aut.qinit = r"\A \E"
    bdd = aut.bdd

    def conj(lines):
        u = bdd.true
        for e in lines:
            u &= slugsin_bdd.add_expr(e, bdd)
        return u

    aut.init["env"] = conj(sec["ENV_INIT"])
    aut.init["sys"] = conj(sec["SYS_INIT"])
    aut.action["env"] = conj(sec["ENV_TRANS"])
    aut.action["sys"] = conj(sec["SYS_TRANS"])
    env_live = [~slugsin_bdd.add_expr(e, bdd) for e in sec["ENV_LIVENESS"]]
    sys_live = [slugsin_bdd.add_expr(e, bdd) for e in sec["SYS_LIVENESS"]]
    # GR(1) as a Streett(1) game: \/_i <>[] ~J^e_i  \/  /\_j []<> J^s_j;
    # an empty disjunction is FALSE, an empty conjunction TRUE.
    aut.win["<>[]"] = env_live or [bdd.false]
    aut.win["[]<>"] = sys_live or [bdd.true]
    seconds["parse"] = time.perf_counter() - t

    t = time.perf_counter()
    z, yij, xijk = gr1.solve_streett_game(aut)
    seconds["fixpoint"] = time.perf_counter() - t
    t = time.perf_counter()
    realizable = bool(gr1.is_realizable(z, aut))
    seconds["initial"] = time.perf_counter() - t
    if realizable and not realizability_only:
        t = time.perf_counter()
        gr1.make_streett_transducer(z, yij, xijk, aut)
        seconds["strategy"] = time.perf_counter() - t
    import importlib.metadata as md
    return {"status": "ok", "realizable": realizable,
            "seconds": {k: round(v, 4) for k, v in seconds.items()},
            "bdd_nodes": len(bdd),
            "bdd_backend": type(bdd).__module__,
            "omega": md.version("omega"), "dd": md.version("dd")}


def main(argv):
    path = argv[1]
    only = "--realizability-only" in argv[2:]
    result = {}

    def work():
        try:
            result.update(solve(path, only))
        except Exception as exc:  # report, do not crash: the runner records it
            result.update(status="error", reason=f"{type(exc).__name__}: {exc}")

    # omega's slugsin parser recurses once per operator: big stack, deep limit.
    sys.setrecursionlimit(1_000_000)
    threading.stack_size(512 * 1024 * 1024)
    th = threading.Thread(target=work)
    th.start()
    th.join()
    result["peak_rss_mb"] = round(
        resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    # omega prints messages (e.g. why initial conditions fail) on stdout;
    # the JSON object is the last line.
    sys.stdout.write("\n" + json.dumps(result) + "\n")
    return 0 if result.get("status") == "ok" else 2


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
