"""The certificate of a symbolic strategy, for the independent checker.

A ``gr1kit-certificate`` document (``docs/formats/certificate.md``) holds an
invariant, each goal's layers ``Y_r`` and ``X_r_i`` and its output
functions, as one shared BDD DAG; ``proofs/certificate.md`` argues why the
checker's claims about them prove the strategy.
"""
from __future__ import annotations

from .backend import export_dag
from .processes import goal_jobs, map_in_processes
from .strategy import (SymbolicStrategy, bits_doc, doc_nodes, output_functions,
                       reachable_states, skolem_functions, strategy_care_set, variables_doc)

__all__ = ["certificate", "certificate_functions", "function_kind", "FUNCTION_KINDS",
           "PARALLEL_EXPORT_NODES", "SMALL_FUNCTIONS_NODES"]

FUNCTION_KINDS = ("auto", "small", "fast")

PARALLEL_EXPORT_NODES = 200_000
"""Strategies whose relations have fewer nodes are exported in one process
by default: a worker costs a fork and a pipe, and such output functions take
little time."""

SMALL_FUNCTIONS_NODES = 15_000
"""With ``functions="auto"``, a goal whose relation has fewer nodes gets
the small kind of output functions, a larger one the fast kind: the small
kind's smaller BDDs save z3 more time than they cost to build only while
the relation is small."""


def certificate(strategy: SymbolicStrategy, jobs: int | None = None,
                progress=None, invariant: str = "reachable", start=None,
                functions: str = "auto") -> dict:
    """The ``gr1kit-certificate`` document (``docs/formats/certificate.md``).

    ``invariant`` chooses the certificate's invariant: ``"reachable"`` (the
    default) the states the strategy relations can reach from the initial
    states (:func:`~gr1kit.symbolic.strategy.reachable_states`; ``start``, a
    BDD of states, is added to the initial ones), ``"winning"`` the winning
    set ``Z``.  Each layer and output function is written simplified against
    the invariant or against ``Z`` (it is right on both), whichever BDD is
    smaller, so the reachable invariant never has larger ones and usually
    has smaller ones, which z3 checks sooner.  ``functions`` chooses how
    each goal's output functions are built (:func:`certificate_functions`;
    ``"auto"``, the default, by the size of the goal's relation).

    The output functions of the goals (most of the cost) are computed in
    ``jobs`` forked processes, each exporting its goals' functions as a DAG
    that this process merges node by node (the same variable order, so the
    same shared DAG as one process writes, up to the numbering of its
    nodes).  Default: one process per CPU, at most ``MAX_BDD_JOBS``,
    when the strategy relations have at least ``PARALLEL_EXPORT_NODES``
    nodes and there is more than one goal, else 1; without the ``fork``
    start method, 1.  ``progress`` is called as ``progress(message)`` after
    each goal.  Dynamic reordering is paused throughout (as in
    :func:`~gr1kit.symbolic.explicit.extract_explicit`).

    Raises
    ------
    ValueError
        An unknown ``invariant`` or ``functions``, or ``start`` with the
        winning invariant.
    """
    if invariant not in ("reachable", "winning"):
        raise ValueError(f"unknown invariant {invariant!r}; choose reachable or winning")
    if start is not None and invariant != "reachable":
        raise ValueError("start states apply to the reachable invariant only")
    _check_kind(functions)
    jobs = goal_jobs(jobs, len(strategy.relations), lambda: sum(
        len(r) for r in strategy.relations) >= PARALLEL_EXPORT_NODES)
    with strategy.game.mgr.reordering_paused():
        inv = (reachable_states(strategy, start) if invariant == "reachable"
               else strategy.solution.winning)
        return _certificate(strategy, inv, jobs, progress or (lambda msg: None), functions)


def _check_kind(kind):
    if kind not in FUNCTION_KINDS:
        raise ValueError(f"unknown output functions {kind!r}; choose one of "
                         + ", ".join(FUNCTION_KINDS))


def function_kind(strategy: SymbolicStrategy, j: int, kind: str = "auto") -> str:
    """The kind of output functions (``"small"`` or ``"fast"``) that
    :func:`certificate_functions` builds for goal ``j`` when asked for
    ``kind``: ``kind`` itself, or for ``"auto"`` the one the size of the
    goal's relation chooses (``SMALL_FUNCTIONS_NODES``)."""
    _check_kind(kind)
    if kind == "auto":
        return "small" if len(strategy.relations[j]) < SMALL_FUNCTIONS_NODES else "fast"
    return kind


def certificate_functions(strategy: SymbolicStrategy, inv, j: int,
                          kind: str = "auto") -> list:
    """The output functions ``[(bit, f)]`` a certificate with invariant
    ``inv`` gives goal ``j``, of kind (``FUNCTION_KINDS``):

    ``"small"``
        :func:`~gr1kit.symbolic.strategy.output_functions`, from the whole
        relation, each one simplified once more against ``inv`` (and the
        inputs env safety allows) where that gives a smaller BDD, unless
        ``inv`` is ``Z``.
    ``"fast"``
        chosen from the relation simplified first against that care set:
        several times sooner, with more nodes for small relations and fewer
        for large ones.
    ``"auto"``
        ``"small"`` when the relation has fewer than
        ``SMALL_FUNCTIONS_NODES`` nodes, else ``"fast"``.

    All kinds pick one of the relation's moves on ``inv``'s states with an
    input env safety allows, which is all the checker reads.
    """
    game = strategy.game
    kind = function_kind(strategy, j, kind)
    if kind == "fast":
        if inv == strategy.solution.winning:
            return output_functions(strategy, j, small=False)
        rel = strategy.relations[j]
        care = strategy_care_set(game, rel) & inv
        return skolem_functions(game, rel, care, simplify_first=True)
    funcs = output_functions(strategy, j)
    if inv == strategy.solution.winning:
        return funcs
    # Each function simplified once more, against the invariant's care set
    # (inside the winning set's, so the function is still right there),
    # kept only where that is smaller: computing the functions against the
    # smaller care set from the start can give larger ones.
    mgr = game.mgr
    care = inv & strategy_care_set(game, strategy.relations[j])
    out = []
    for b, f in funcs:
        g = mgr.restrict(f, care)
        out.append((b, g if len(g) < len(f) else f))
    return out


def _goal_output_dag(strategy, inv, j, kind):
    """``(bits, nodes, refs)``: goal ``j``'s output functions of ``kind``
    (:func:`certificate_functions`) as a DAG of
    :func:`~gr1kit.symbolic.backend.export_dag`."""
    funcs = certificate_functions(strategy, inv, j, kind)
    return ([b for b, _ in funcs],) + export_dag(strategy.game.bdd, dict(funcs))


def _goal_output_dags(strategy, inv, jobs, say, kind):
    """:func:`_goal_output_dag` of every goal, in ``jobs`` processes."""
    n = len(strategy.relations)
    out = [None] * n
    if jobs <= 1:
        for j in range(n):
            out[j] = _goal_output_dag(strategy, inv, j, kind)
            say(f"certificate: output functions of goal {j + 1}/{n}")
        return out

    def task(j):
        return (j,) + _goal_output_dag(strategy, inv, j, kind)
    for k, (j, bits, nodes, refs) in enumerate(map_in_processes(task, n, jobs)):
        out[j] = (bits, nodes, refs)
        say(f"certificate: output functions of goal {k + 1}/{n} ({jobs} processes)")
    return out


def _merge_dags(parts):
    """One shared DAG from several :func:`export_dag` results.

    ``parts`` is a list of ``(nodes, refs)``; returns ``(nodes, [refs])``
    with every node ``(var, low, high)`` written once.  Each part is reduced
    and all use one variable order, so structural hashing shares exactly
    the subgraphs one export of all roots would share.
    """
    table = {}
    nodes = []
    all_refs = []
    for part_nodes, refs in parts:
        local = [0, 1]
        for name, lo, hi in part_nodes:
            key = (name, local[lo], local[hi])
            g = table.get(key)
            if g is None:
                nodes.append([name, key[1], key[2]])
                g = table[key] = len(nodes) + 1
            local.append(g)
        all_refs.append({k: local[r] for k, r in refs.items()})
    return nodes, all_refs


def _simplified(mgr, u, inv, z):
    """``u`` simplified against ``inv`` or against ``z`` (which holds
    ``inv``), whichever BDD is smaller: both agree with ``u`` on ``inv``."""
    a = mgr.restrict(u, inv)
    if inv == z:
        return a
    b = mgr.restrict(u, z)
    return a if len(a) <= len(b) else b


def _certificate(strategy, inv, jobs, say, kind):
    game = strategy.game
    z = strategy.solution.winning
    roots = {"invariant": inv}
    n = len(strategy.relations)
    for j in range(n):
        # The checker needs the layers inside the invariant only (it proves
        # closure first and then assumes s' in it), so each is simplified
        # against it: smaller DAGs for z3.
        for r, (y, xs) in enumerate(strategy.layers[j]):
            roots[f"g{j}.y{r}"] = _simplified(game.mgr, y, inv, z)
            for i, x in enumerate(xs):
                roots[f"g{j}.y{r}.x{i}"] = _simplified(game.mgr, x, inv, z)
    sets = export_dag(game.bdd, roots)
    outputs = _goal_output_dags(strategy, inv, jobs, say, kind)
    merged, all_refs = _merge_dags([sets] + [(nodes, refs) for _, nodes, refs in outputs])
    refs = all_refs[0]
    goals = []
    for j in range(n):
        layers = []
        for r, (y, xs) in enumerate(strategy.layers[j]):
            layers.append({"y": refs[f"g{j}.y{r}"],
                           "x": [refs[f"g{j}.y{r}.x{i}"] for i in range(len(xs))]})
        out_refs = all_refs[1 + j]
        goals.append({"layers": layers,
                      "outputs": {b: out_refs[b] for b in outputs[j][0]}})
    return {
        "format": "gr1kit-certificate", "version": 1,
        "spec": game.spec.name,
        "semantics": strategy.solution.semantics,
        "variables": variables_doc(game.spec),
        "bits": bits_doc(game),
        "nodes": doc_nodes(merged),
        "invariant": refs["invariant"],
        "goals": goals,
    }
