"""How much of a realizability check is the variable order (issue 6).

Encodes one slugsin file, optionally sets CUDD's sifting limit or puts the
variables into an order saved by an earlier run, then runs the fixpoint
(``solve_game(keep_layers=False)``, one process unless ``--jobs 2``) and
prints one JSON object: the encode and fixpoint seconds, the sifting
seconds and count, the peak node count, and the variable order after
encoding and at the end (top level first).

Usage::

    .venv/bin/python benchmarks/order_probe.py FILE [--max-swaps N]
        [--order-from SAVED.json --order-key fin_order|enc_order]
        [--save SAVED.json] [--jobs N] [--declare reversed]

``--max-swaps`` is CUDD's limit of variable swaps per sifting (its
default: 2000000).  ``--order-from`` loads an order written by ``--save``
and applies it (``dd.cudd.reorder`` to those levels) right after encoding;
dynamic reordering stays on.  ``--declare reversed`` declares the
variables (each bit followed by its primed copy, as encoding does) in the
reverse of the file's order before encoding; ``--declare env-live-first``
those the environment's liveness goals read first, then the others, each
in the file's order.  docs/performance.md, "Issue 6, tenth pass",
has what this measured.
"""
from __future__ import annotations

import argparse
import json
import sys
import time


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("file")
    p.add_argument("--max-swaps", type=int, default=None)
    p.add_argument("--order-from", default=None)
    p.add_argument("--order-key", default="fin_order", choices=("fin_order", "enc_order"))
    p.add_argument("--save", default=None)
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--declare", choices=("as-given", "reversed", "env-live-first"),
                   default="as-given")
    a = p.parse_args(argv)

    from gr1kit.errors import InputError
    from gr1kit.formats import load_spec, spec_semantics
    from gr1kit.symbolic import available_backends, encode_spec, make_manager, solve_game
    if "cudd" not in available_backends():
        sys.exit("order_probe: needs dd.cudd")
    import dd.cudd

    try:
        spec = load_spec(a.file)
    except InputError as e:
        sys.exit(f"order_probe: {e}")
    mgr = make_manager("cudd")
    if a.max_swaps is not None:
        mgr.bdd.configure(max_swaps=a.max_swaps)
    if a.declare != "as-given":
        # encode_spec declares the same names again (a no-op) and groups
        # each bit with its primed copy, which stay adjacent here.
        from gr1kit.logic.ast import variables_of
        from gr1kit.symbolic.fixpoint import declare_in_order
        if a.declare == "reversed":
            first = list(reversed(spec.variables))
        else:
            read = {x.name for c in spec.part("env_liveness") for x in variables_of(c.formula)}
            first = ([v for v in spec.variables if v.name in read]
                     + [v for v in spec.variables if v.name not in read])
        declare_in_order(mgr, spec, first)
    t = time.perf_counter()
    game = encode_spec(spec, mgr=mgr)
    encode = time.perf_counter() - t
    bdd = mgr.bdd

    def order():
        return sorted(bdd.vars, key=bdd.level_of_var)

    enc_order = order()
    applied = None
    if a.order_from:
        try:
            with open(a.order_from, encoding="utf-8") as f:
                wanted = json.load(f)[a.order_key]
        except (OSError, ValueError, KeyError, TypeError) as e:
            sys.exit(f"order_probe: {a.order_from}: no {a.order_key} read ({type(e).__name__}: {e})")
        if not isinstance(wanted, list) or sorted(map(str, wanted)) != sorted(bdd.vars):
            sys.exit(f"order_probe: {a.order_from} has the variables of another game")
        t = time.perf_counter()
        dd.cudd.reorder(bdd, {v: k for k, v in enumerate(wanted)})
        applied = time.perf_counter() - t
    sol = solve_game(game, spec_semantics(a.file) or "standard", keep_layers=False, jobs=a.jobs)
    st = mgr.statistics()
    out = {"file": a.file, "declare": a.declare, "max_swaps": a.max_swaps,
           "order_from": a.order_from,
           "realizable": bool(sol.realizable), "encode": round(encode, 3),
           "order_seconds": None if applied is None else round(applied, 3),
           "fixpoint": round(sol.seconds["fixpoint"], 3),
           "processes": sol.iterations.get("processes", 1),
           "reordering_seconds": st["reordering_seconds"], "reorderings": st["reorderings"],
           "peak_nodes": st["peak_nodes"], "enc_order": enc_order, "fin_order": order()}
    if a.save:
        with open(a.save, "w", encoding="utf-8") as f:
            json.dump(out, f)
    print(json.dumps({k: v for k, v in out.items() if not k.endswith("_order")}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
