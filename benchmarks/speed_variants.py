"""Back-to-back comparison of solver variants (issue 6).

Each measurement is a fresh child process (one BDD manager each); for every
instance the variants are run alternately, ``--repeats`` rounds, and the
median (with min-max) of each phase is printed.  Phases: ``encode``,
``fixpoint`` (+ initial check), ``strategy`` (``synthesize_strategy``),
with ``--explicit N`` the explicit enumeration (``extract_explicit(strategy,
N)``, output functions computed per goal as reached), and with ``--skolem``
the output functions of every goal (``_skolem_functions``, the
certificate's share).

Variants (``--variants a,b,...``):

``base``
    the current code.
``nogroup``
    ``encode_spec(group_pairs=False)``: bit and bit' not grouped for
    reordering (before issue 6; ``base`` groups them).
``reorder_strategy``
    dynamic reordering left on during ``synthesize_strategy`` (before
    issue 6; ``base`` pauses it there).
``static_order``
    one explicit sifting after encoding, then no dynamic reordering in the
    fixpoints.
``norecycle``
    ``solve_game(recycle=False)``.
``nolayers``
    ``solve_game(recycle=False, keep_layers=False)``: no iterates kept
    during the solve (the strategy recomputes them).
``mem8g``
    CUDD created with an 8 GiB memory estimate (before issue 6, part 2;
    ``base`` creates it with 1 GiB and sets ``loose_up_to`` as 8 GiB would).
``mem1g``
    CUDD created with a 1 GiB memory estimate and its ``loose_up_to``
    (dd's default manager).
``reorder_explicit``
    dynamic reordering left on in ``extract_explicit`` (and the Skolem
    phase); ``base`` pauses it there.
``growthG``
    CUDD's ``max_growth`` (how much sifting lets a BDD grow while moving
    one variable) set to ``G``, e.g. ``growth1.05``; CUDD's default is 1.2.
``swapsN``
    CUDD's ``max_swaps`` (the variable swaps one sifting may make) set to
    ``N``, e.g. ``swaps50000``; CUDD's default is 2000000.
``mem64m``
    CUDD created with a 64 MiB memory estimate (``base``: 1 GiB) and the
    same ``loose_up_to``: a smaller start-up allocation, but CUDD's soft
    memory limit (nine tenths of the estimate) then switches its garbage
    collection to the aggressive setting much sooner.
``sift_strategy``
    one group sifting of the manager after the solve, before
    ``synthesize_strategy`` (which runs with reordering paused).
``skolem_compose``
    with ``--skolem``: each chosen bit substituted into the relation with
    CUDD's compose (``BDD.let``) instead of the relational product
    ``exists b. rel & (b <-> f)``; the same functions.
``skolem_chain``
    with ``--skolem``: the projections ``P_k = exists y'_(>k). rel``
    computed once, backwards, and each function read off its projection
    after one vector compose of the choices before it (CUDD's
    ``Cudd_bddVectorCompose``); the same functions.
``no_y_stop``
    ``mu Y`` takes the step that shows ``Y = Z`` unchanged (before the
    seventh pass; ``base`` stops when ``Y`` reaches ``Z``).
``no_x_stop``
    each ``nu X`` takes the step that shows an iterate equal to ``Y``
    unchanged (before the seventh pass; ``base`` stops there).
``no_prequantify``
    ``Cpre`` quantifies all primed sys bits in the relational product
    (before issue 6, fourteenth pass; ``base`` first quantifies from its
    target the primed sys bits ``sys_trans`` does not read,
    ``fixpoint._PREQUANTIFY``).
``prequantify``
    the same as ``base`` now (kept so that older commands still run).
``rename_primes``
    every ``X'`` and ``Y'`` of the fixpoint renamed from ``X`` and ``Y``
    (before issue 6, eighth pass; ``base`` reuses primes it already has:
    ``Z'`` where an ``X`` iteration starts at ``Z``, the last iterate's
    prime, and ``Y'`` as the union of the primes of its parts).
``no_direct``
    dd's own calls for every quantification, relational product and
    priming (before issue 6, fifteenth pass; ``base`` calls CUDD's
    ``Cudd_bddAndAbstract``, ``Cudd_bddExistAbstract`` and
    ``Cudd_bddUnivAbstract`` with kept cubes and primes by
    ``Cudd_bddVarMap``, ``gr1kit/symbolic/_cudd_direct.py``).
``offload``
    the fixpoint's kept iterates move to a side store (a second CUDD
    manager that does not reorder) once they have 50000 nodes
    (``fixpoint.OFFLOAD_NODES``; ``base`` keeps them in the manager).
``serial_fixpoint``
    ``solve_game(jobs=1)``: the fixpoint in one process.  With
    ``--realizability`` ``base`` forks a second one once the solve has run
    ``fixpoint.PARALLEL_FIXPOINT_SECONDS`` on a machine with two CPUs or
    more; without it ``base`` keeps layers and so stays in one process too.
``serial_offload``
    ``serial_fixpoint`` and ``offload`` together.
``gather_sift``, ``gather_none``
    the fixpoint in two processes (``solve_game(jobs=2)``) although it keeps
    layers; the layers sent back are loaded into this process's order and
    then one sifting is run (``gather_sift``, what ``--jobs 2`` does) or
    none (``gather_none``; ``fixpoint._GATHER``).
``fast_functions``
    with ``--certify``: the certificate's output functions computed from the
    relation simplified against the invariant's care set first
    (``certificate(functions="fast")``); ``base`` has ``"auto"``.
``small_functions``
    with ``--certify``: the certificate's output functions from the whole
    relation (``certificate(functions="small")``, before the auto choice).
``winning_invariant``
    with ``--certify``: the certificate's invariant is the winning set ``Z``
    (``certificate(invariant="winning")``; before issue 3's reachable
    invariant) instead of the states the strategy reaches.
``serial_strategy``
    ``synthesize_strategy(jobs=1)``: the strategy relations in one process
    (``base`` lets large multi-goal games use one process per CPU).  The
    peak memory printed is this process's only.
``nobudget``
    no reordering budget (``base`` turns dynamic reordering off for good
    once sifting has taken at least 5 s and more than three quarters of the
    time since the manager was made;
    ``Manager.check_reordering_budget``).
``priority_strategy``, ``priority_serial``
    the strategy relation as before issue 6, sixth pass: a preference order
    within each (state, input) pair (goal, then the layer below, then stays
    by env liveness), each candidate added outside the projection of the
    candidates before it (``base``: the moves of the rank rule, one
    conjunction with ``sys_trans``); ``priority_serial`` in one process.
``cache256k``
    CUDD's computed table started at dd's default of 262144 slots
    (``base``: 16384, grown by CUDD on demand).
``eval_nodes``
    the batch evaluator of explicit extraction on packed words as before
    issue 6, tenth pass: one numpy step per BDD node (``base``: one per
    height, all the nodes of a height at once).
``plain_layers``, ``narrow_layers``
    the strategy relations with the layers conjoined with the allowed
    moves only at the end (``plain_layers``, as before issue 6,
    thirteenth pass) or always before the primed sets
    (``narrow_layers``); ``base`` decides per specification
    (``strategy._narrow_first``).
``eval_v1``
    the batch evaluator of explicit extraction as before issue 6, part 2
    (a dict of values, the free list rebuilt on every call).

Usage::

    .venv/bin/python benchmarks/speed_variants.py --variants base,reorder_strategy \\
        amba_jcss12/jcss12_3 amba_synt15/synt15_10 genbuf/genbuf_20
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
BENCH = os.path.normpath(os.path.join(HERE, "..", "..", "shared", "benchmarks"))
VARIANTS = ("base", "nogroup", "reorder_strategy", "static_order", "norecycle",
            "mem8g", "mem1g", "mem64m", "reorder_explicit", "eval_v1", "nolayers",
            "sift_strategy", "skolem_compose", "skolem_chain", "serial_strategy", "nobudget",
            "cache256k", "priority_strategy", "priority_serial", "winning_invariant",
            "fast_functions", "small_functions", "no_y_stop", "no_x_stop", "prequantify", "no_prequantify",
            "rename_primes", "offload", "serial_fixpoint", "serial_offload", "gather_sift", "gather_none",
            "eval_nodes", "plain_layers", "narrow_layers", "no_direct")


_MERGE_LAYERS_V1 = 8


def _goal_relation_v1(game, j, layers, z_next, allowed, narrow=False):
    """The strategy relation before issue 6, sixth pass: a preference
    order within each (state, input) pair -- goal, then into the layer
    below, then stays by env liveness -- each candidate added outside the
    projection of those before it; above ``_MERGE_LAYERS_V1`` layers one
    candidate per kind of move over all layers."""
    mgr = game.mgr
    goal = game.sys_live[j]
    rel = mgr.false
    covered = mgr.false

    def add(cand):
        nonlocal rel, covered
        if cand == mgr.false:    # e.g. a stay move when env liveness i is true
            return
        rel = rel | (cand & ~covered)
        covered = covered | mgr.exist(game.yp, cand)

    add(game.sys_trans & goal & z_next)
    if len(layers) > _MERGE_LAYERS_V1:
        # Many layers: one candidate per kind of move over all layers,
        # each restricted to the states whose least layer it is (those
        # sets are disjoint, so the preference order within a state is
        # the same), instead of one conjunction with sys_trans per layer.
        desc = mgr.false
        stays = [mgr.false] * len(game.env_live)
        prev_y = None
        for y_r, xs in layers:
            exact = y_r if prev_y is None else y_r & ~prev_y
            if prev_y is not None:
                desc = desc | (exact & game.prime(prev_y))
            for i, x_ri in enumerate(xs):
                stays[i] = stays[i] | (exact & x_ri & game.prime(x_ri))
            prev_y = y_r
        add(game.sys_trans & desc)
        for i, stay in enumerate(stays):
            add(game.sys_trans & stay & ~game.env_live[i])
    else:
        prev_y = None
        for y_r, xs in layers:
            if prev_y is not None:
                add(game.sys_trans & y_r & game.prime(prev_y))
            for i, x_ri in enumerate(xs):
                add(game.sys_trans & x_ri & ~game.env_live[i] & game.prime(x_ri))
            prev_y = y_r
    return rel & allowed


def _last_uses(self) -> dict:
    """Reference -> the last node (index) that reads it; roots: past the end."""
    last = {}
    for k, (lo, hi) in enumerate(zip(self.low.tolist(), self.high.tolist())):
        last[lo] = last[hi] = k
    for r in self.refs.values():
        last[r] = len(self.var)
    return last


def _evaluate_v1(self, columns, names=None):
    import numpy as np
    nodes_var, lows, highs = self.var.tolist(), self.low.tolist(), self.high.tolist()
    last = _last_uses(self)
    rows = columns.shape[1]
    vals = {0: np.zeros(rows, dtype=bool), 1: np.ones(rows, dtype=bool)}
    want = set(self.refs.values()) if names is None else {self.refs[n] for n in names}
    frees = {}
    for ref, k in last.items():
        frees.setdefault(k, []).append(ref)
    for k in range(len(nodes_var)):
        ref = k + 2
        col = columns[nodes_var[k]]
        vals[ref] = np.where(col, vals[highs[k]], vals[lows[k]])
        for r in frees.get(k, ()):
            if r > 1 and r not in want:
                vals.pop(r, None)
    names = self.refs if names is None else names
    return {n: vals[self.refs[n]] for n in names}


def _evaluate_words_by_node(self, words, names=None):
    # CompiledBDDs.evaluate_words before the evaluation by heights: one
    # numpy step per node, each value dropped after its last use.
    import numpy as np

    from gr1kit.symbolic.batch import _select_words
    frees = [[] for _ in range(len(self.var))]
    for r, k in _last_uses(self).items():
        if r > 1 and k < len(self.var):
            frees[k].append(r)
    names = self.refs if names is None else names
    zero = np.zeros(words.shape[1], dtype=np.uint64)
    vals = [zero, ~zero] + [None] * len(self.var)
    cols = list(words)
    for k, (v, lo, hi) in enumerate(zip(self.var.tolist(), self.low.tolist(),
                                        self.high.tolist())):
        vals[k + 2] = _select_words(cols[v], vals[hi], vals[lo])
        for r in frees[k]:
            vals[r] = None
    return {n: vals[self.refs[n]] for n in names}


def _skolem_by_compose(game, rel):
    from gr1kit.symbolic.strategy import strategy_care_set
    bdd, mgr = game.bdd, game.mgr
    care = strategy_care_set(game, rel)
    yp = list(game.yp)
    out = []
    for k, b in enumerate(yp):
        f = mgr.restrict(~mgr.and_exists(rel, ~bdd.var(b), [b] + yp[k + 1:]), care)
        out.append((b[:-1], f))
        rel = bdd.let({b: f}, rel)
    return out


def _skolem_by_chain(game, rel):
    from gr1kit.symbolic.strategy import strategy_care_set
    bdd, mgr = game.bdd, game.mgr
    care = strategy_care_set(game, rel)
    yp = list(game.yp)
    proj = [rel]
    for b in reversed(yp[1:]):
        proj.append(mgr.exist([b], proj[-1]))
    proj.reverse()
    out, chosen = [], {}
    for k, b in enumerate(yp):
        q = bdd.let({b: False}, proj[k])
        f = mgr.restrict(~(bdd.let(chosen, q) if chosen else q), care)
        chosen[b] = f
        out.append((b[:-1], f))
    return out


def child(path, variant, skolem, explicit=None, certify=False, realizability=False):
    from gr1kit.formats import load_spec, spec_semantics
    from gr1kit.symbolic import encode_spec, solve_game, synthesize_strategy
    from gr1kit.symbolic.strategy import _skolem_functions
    from gr1kit.symbolic import backend
    if variant == "mem8g":
        backend._INITIAL_MEMORY = backend._memory_estimate()
    elif variant == "mem1g":
        backend._INITIAL_MEMORY = 2**30
        backend._memory_estimate = lambda: 2**30
    elif variant == "mem64m":
        backend._INITIAL_MEMORY = 2**26
    elif variant in ("priority_strategy", "priority_serial"):
        from gr1kit.symbolic import strategy
        strategy._goal_relation = _goal_relation_v1
    elif variant in ("plain_layers", "narrow_layers"):
        from gr1kit.symbolic import strategy
        strategy._NARROW_FIRST = variant == "narrow_layers"
    elif variant == "no_y_stop":
        from gr1kit.symbolic import fixpoint
        fixpoint._STOP_AT_Z = False
    elif variant in ("prequantify", "no_prequantify"):
        from gr1kit.symbolic import fixpoint
        fixpoint._PREQUANTIFY = variant == "prequantify"
    elif variant == "no_x_stop":
        from gr1kit.symbolic import fixpoint
        fixpoint._STOP_AT_Y = False
    elif variant == "rename_primes":
        from gr1kit.symbolic import fixpoint
        fixpoint._REUSE_PRIMES = False
    elif variant == "no_direct":
        from gr1kit.symbolic import _cudd_direct
        _cudd_direct.ENABLED = False
    elif variant in ("offload", "serial_offload"):
        from gr1kit.symbolic import fixpoint
        fixpoint.OFFLOAD_NODES = 50_000
    elif variant in ("gather_sift", "gather_none"):
        from gr1kit.symbolic import fixpoint
        fixpoint._GATHER = variant[len("gather_"):]
    elif variant == "cache256k":
        backend._INITIAL_CACHE = 2**18
    elif variant == "nobudget":
        backend.REORDERING_BUDGET_MIN_SECONDS = float("inf")
    if variant.startswith(("growth", "swaps")):
        make = backend.Manager.__init__
        setting = ({"max_growth": float(variant[len("growth"):])} if variant.startswith("growth")
                   else {"max_swaps": int(variant[len("swaps"):])})

        def init(self, *args, **kw):
            make(self, *args, **kw)
            self.bdd.configure(**setting)
        backend.Manager.__init__ = init
    backend.available_backends()  # import dd before the clock starts
    out = {"variant": variant}
    spec = load_spec(path)
    semantics = spec_semantics(path) or "standard"
    t = time.perf_counter()
    game = encode_spec(spec, group_pairs=(variant != "nogroup"))
    out["encode"] = time.perf_counter() - t
    t = time.perf_counter()
    if variant == "static_order":
        game.bdd.reorder()
        game.bdd.configure(reordering=False)
    sol = solve_game(game, semantics, recycle=(variant not in ("norecycle", "nolayers")),
                     keep_layers=(variant != "nolayers" and not realizability),
                     jobs=(1 if variant in ("serial_fixpoint", "serial_offload")
                           else 2 if variant.startswith("gather_") else None))
    if variant == "static_order":
        game.bdd.configure(reordering=True)
    out["fixpoint"] = time.perf_counter() - t
    out["realizable"] = bool(sol.realizable)
    out["z_nodes"] = len(sol.winning)
    out["processes"] = sol.iterations.get("processes", 1)
    if sol.realizable and not realizability:
        t = time.perf_counter()
        if variant == "sift_strategy":
            import gc
            gc.collect()
            game.bdd.reorder()
        if variant == "reorder_strategy":
            import contextlib
            game.mgr.reordering_paused = contextlib.nullcontext
            strat = synthesize_strategy(sol)
        else:
            strat = synthesize_strategy(sol, jobs=1 if variant in ("serial_strategy", "priority_serial") else None)
        out["strategy"] = time.perf_counter() - t
        out["rel_nodes"] = sum(len(r) for r in strat.relations)
        if variant == "reorder_explicit":
            import contextlib
            game.mgr.reordering_paused = contextlib.nullcontext
        if variant == "eval_v1":
            from gr1kit.symbolic.batch import CompiledBDDs
            CompiledBDDs.evaluate = _evaluate_v1
        if variant == "eval_nodes":
            from gr1kit.symbolic.batch import CompiledBDDs
            CompiledBDDs.evaluate_words = _evaluate_words_by_node
        if explicit is not None:
            from gr1kit.symbolic import extract_explicit
            t = time.perf_counter()
            ex = extract_explicit(strat, explicit)
            out["explicit"] = time.perf_counter() - t
            out["states"] = ex.states
        if skolem:
            t = time.perf_counter()
            with game.mgr.reordering_paused():
                for rel in strat.relations:
                    if variant == "skolem_compose":
                        _skolem_by_compose(game, rel)
                    elif variant == "skolem_chain":
                        _skolem_by_chain(game, rel)
                    else:
                        _skolem_functions(game, rel)
            out["skolem"] = time.perf_counter() - t
        if certify:
            from gr1kit.check import verify_certificate
            from gr1kit.symbolic import certificate
            t = time.perf_counter()
            cert = certificate(strat, invariant=("winning" if variant == "winning_invariant"
                                                 else "reachable"),
                               functions={"fast_functions": "fast",
                                          "small_functions": "small"}.get(variant, "auto"))
            out["certificate"] = time.perf_counter() - t
            out["cert_nodes"] = len(cert["nodes"])
            t = time.perf_counter()
            res = verify_certificate(spec, cert, semantics)
            out["verify"] = time.perf_counter() - t
            out["verified"] = bool(res.ok)
    out["reordering_stopped"] = game.mgr.reordering_stopped
    out["peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    print(json.dumps(out))


def _setting_variant(v) -> bool:
    """Whether ``v`` is ``growthG`` with a float ``G`` or ``swapsN`` with an integer ``N``."""
    for prefix, kind in (("growth", float), ("swaps", int)):
        if v.startswith(prefix):
            try:
                kind(v[len(prefix):])
                return True
            except ValueError:
                return False
    return False


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("instances", nargs="*", help="family/stem under the benchmark folder")
    p.add_argument("--variants", default="base,reorder_strategy")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--timeout", type=float, default=600)
    p.add_argument("--skolem", action="store_true")
    p.add_argument("--certify", action="store_true",
                   help="also time the certificate's export and its z3 check")
    p.add_argument("--explicit", type=int, metavar="N", default=None,
                   help="also time extract_explicit with max_states N")
    p.add_argument("--realizability", action="store_true",
                   help="stop after the fixpoint, which then keeps no layers for a strategy")
    p.add_argument("--benchmarks", default=BENCH)
    p.add_argument("--child", nargs=2, metavar=("FILE", "VARIANT"), help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.child:
        child(a.child[0], a.child[1], a.skolem, a.explicit, a.certify, a.realizability)
        return 0
    variants = a.variants.split(",")
    for v in variants:
        if v not in VARIANTS and not _setting_variant(v):
            p.error(f"unknown variant {v!r}; choose from {', '.join(VARIANTS)},"
                    " growthG (a float G) or swapsN (an integer N)")
    for inst in a.instances:
        path = os.path.join(a.benchmarks, inst + ".slugsin")
        runs = {v: [] for v in variants}
        for _ in range(a.repeats):
            for v in variants:
                cmd = [sys.executable, __file__, "--child", path, v]
                if a.skolem:
                    cmd.append("--skolem")
                if a.certify:
                    cmd.append("--certify")
                if a.realizability:
                    cmd.append("--realizability")
                if a.explicit is not None:
                    cmd += ["--explicit", str(a.explicit)]
                try:
                    r = subprocess.run(cmd, capture_output=True, text=True, timeout=a.timeout)
                    runs[v].append(json.loads(r.stdout.strip().splitlines()[-1]))
                except (subprocess.TimeoutExpired, IndexError, json.JSONDecodeError) as exc:
                    runs[v].append({"error": type(exc).__name__})
        for v in variants:
            ok = [r for r in runs[v] if "error" not in r]
            cells = []
            for ph in ("encode", "fixpoint", "strategy", "explicit", "skolem",
                       "certificate", "verify"):
                vals = [r[ph] for r in ok if ph in r]
                if vals:
                    cells.append(f"{ph} {statistics.median(vals):.2f} "
                                 f"[{min(vals):.2f}-{max(vals):.2f}]")
            extra = ""
            if ok:
                extra = (f" real={ok[0]['realizable']} z_nodes={ok[0]['z_nodes']}"
                         f" rel_nodes={ok[0].get('rel_nodes')}"
                         f" MiB={max(r['peak_rss_mb'] for r in ok)}"
                         f" processes={sorted({r.get('processes', 1) for r in ok})}")
                stopped = [r.get("reordering_stopped") for r in ok]
                if any(v is not None for v in stopped):
                    extra += f" reordering_stopped_at={stopped}"
                if "states" in ok[0]:
                    extra += f" states={ok[0]['states']}"
                if "cert_nodes" in ok[0]:
                    extra += (f" cert_nodes={ok[0]['cert_nodes']}"
                              f" verified={[r['verified'] for r in ok]}")
            errs = len(runs[v]) - len(ok)
            print(f"{inst:28s} {v:20s} " + "; ".join(cells) + extra
                  + (f" errors={errs}" if errs else ""), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
