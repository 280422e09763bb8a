"""The explicit strategy: the reachable part of a symbolic strategy
enumerated as a Mealy automaton (``docs/formats/strategy.md``).

States are valuations of ``x, y`` with a goal counter; from each, one
successor per input env safety allows, its outputs chosen by the goal's
output functions (:func:`~gr1kit.symbolic.strategy.output_functions`).
The enumeration is breadth-first over batches of states, evaluated with
numpy (:mod:`gr1kit.symbolic.batch`).  A small strategy is enumerated in
plain Python first, the BDDs walked one assignment at a time: importing
numpy alone costs more than that whole enumeration.  There a goal's
outputs are first chosen state by state without its relation: the moves
the relation would allow from the state, made from ``sys_trans`` and the
goal's layer and mode holding it, and the least of them in the output
functions' order (``_CHOICE_OPS_PER_NODE``, ``_CHOICE_POT``).  Where the
relations cost more than the whole enumeration (small games with many
layers, or layers that are complex functions of integer bits) none is
made; on a wide game with few reachable states (a one-hot grid: 256
output bits, 186 states) it is many times cheaper than the functions.  Both
enumerations make the same document, state for state.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

from .backend import DagExport, let
from .strategy import SymbolicStrategy, output_functions, variables_doc

__all__ = ["ExplicitStrategy", "extract_explicit"]


@dataclass(frozen=True)
class ExplicitStrategy:
    """An explicit Mealy automaton (``docs/formats/strategy.md``).

    ``doc`` is the JSON document; ``complete`` is False when ``max_states``
    stopped the enumeration (``doc`` is then None).
    """

    doc: dict | None
    complete: bool
    states: int
    seconds: float
    reason: str = ""


def _strategy_doc(game, sol, init_ids, states) -> dict:
    return {
        "format": "gr1kit-strategy", "version": 1,
        "spec": game.spec.name, "semantics": sol.semantics,
        "variables": variables_doc(game.spec),
        "goals": len(game.sys_live),
        "initial": init_ids,
        "states": states,
    }


def extract_explicit(strategy: SymbolicStrategy, max_states: int = 100_000,
                     progress=None, *, plain: bool = True) -> ExplicitStrategy:
    """Enumerate the reachable part of ``strategy`` as a Mealy automaton.

    Only states reachable from the initial states under the strategy are
    built.  Stops (``complete=False``, with the reason) once more than
    ``max_states`` states or ``50 * max_states`` transitions are found.
    Dynamic reordering is paused throughout (the first BDD operation after
    the strategy would otherwise sift a table full of strategy relations,
    however soon the enumeration stops).  With ``plain`` (the default) a
    small strategy is enumerated without numpy; ``plain=False`` always
    uses numpy.  Guaranteed: the same result either way.
    """
    with strategy.game.mgr.reordering_paused():
        return _extract_explicit(strategy, max_states, progress, plain)


def _extract_explicit(strategy, max_states, progress, plain=True):
    t0 = time.perf_counter()
    game = strategy.game
    sol = strategy.solution
    mgr = game.mgr
    bdd = mgr.bdd
    cur_bits = game.x + game.y

    if sol.semantics == "robotics":
        init = game.env_init & game.sys_init
        n_init = bdd.count(init, nvars=len(cur_bits)) if init != mgr.false else 0
        if n_init > max_states:
            return ExplicitStrategy(None, False, int(n_init), time.perf_counter() - t0,
                                    f"{int(n_init)} initial states exceed --max-states {max_states}")
        initial = [dict(a) for a in bdd.pick_iter(init, care_vars=set(cur_bits))]
    else:
        env_only = mgr.exist(game.y, game.env_init)
        n_init = bdd.count(env_only, nvars=len(game.x)) if env_only != mgr.false else 0
        if n_init > max_states:
            return ExplicitStrategy(None, False, int(n_init), time.perf_counter() - t0,
                                    f"{int(n_init)} initial inputs exceed --max-states {max_states}")
        initial = []
        good = game.env_init & game.sys_init & sol.winning
        for xa in bdd.pick_iter(env_only, care_vars=set(game.x)):
            u = let(bdd, xa, good)
            ya = bdd.pick(u, care_vars=set(game.y))
            if ya is None:
                raise AssertionError("realizable, yet an env init has no winning sys init")
            a = dict(xa)
            a.update(ya)
            initial.append(a)

    small = _extract_plain(strategy, initial, max_states, progress, t0) if plain else None
    if small is not None:
        return small
    return _extract_batched(strategy, initial, max_states, progress, t0)


#: The plain enumeration's bounds: input bits (a list of every input is
#: made) and steps: BDD nodes visited, admissible inputs listed and BDD
#: operations of the outputs chosen at a state; past either, the
#: numpy one starts over.  About the time of importing numpy.
_PLAIN_MAX_INPUT_BITS = 10
_PLAIN_MAX_STEPS = 500_000


#: The plain enumeration chooses a goal's outputs state by state (a BDD
#: operation an output bit, and a few a state to make its moves) while
#: that has cost fewer than this many operations per output bit and node
#: of ``sys_trans`` and the goal's layers (a measure of what its output
#: functions would cost), or while a pot shared by all goals lasts:
#: ``_CHOICE_POT`` operations per node of the relations' forecast
#: (:meth:`~gr1kit.symbolic.strategy.SymbolicStrategy.relation_estimate`);
#: beyond both it makes the goal's relation and output functions, cheaper
#: for many states.  A batch of states that would spend more than the pot
#: has left closes it before it is spent.  Both choose the same outputs.
_CHOICE_OPS_PER_NODE = 0.15
_CHOICE_POT = 1.0
#: Where the output bits are in the manager's order, the least move at an
#: input is found by one walk of the moves' BDD (else bit by bit, a BDD
#: operation each); the same choice either way.
_WALK_CHOICES = True


class _PlainGoal:
    """What the plain enumeration keeps of a goal: the references, in the
    DAG of every BDD walked, of the goal and, once read, of its layers and
    modes and of its output functions; the goal joined with ``Z'``; and
    what is left of its choosing budget."""

    __slots__ = ("reached", "ys", "xs", "reach", "budget", "funcs")

    def __init__(self, reached, reach, budget):
        self.reached, self.ys, self.xs, self.funcs = reached, None, None, None
        self.reach, self.budget = reach, budget


class _OverBudget(Exception):
    """The plain enumeration has done its share of work."""


def _extract_plain(strategy, initial, max_states, progress, t0):
    """:func:`_extract_batched`'s document, made without numpy, or None
    when the strategy is not small (too many input bits, more than
    ``_PLAIN_MAX_STEPS`` steps of work, or past ``max_states`` or the
    transition bound, whose reports the batched enumeration makes).

    It takes the batched enumeration's steps in its order: a batch is the
    states found and not yet expanded (the transition bound keeps a batch
    under ``_BATCH_ROWS``), its states' inputs in increasing order (input
    bit ``k`` is bit ``k`` of the index), the states it finds numbered in
    the order of :func:`_batched_key`."""
    game = strategy.game
    bdd = game.bdd
    nx = len(game.x)
    if nx > _PLAIN_MAX_INPUT_BITS:
        return None
    cur = list(game.x) + list(game.y)
    yp = list(game.yp)
    false = game.mgr.false
    width = len(cur)
    column = {b: k for k, b in enumerate(cur + list(game.xp) + list(game.yp))}
    n_goals = len(game.sys_live)
    max_transitions = _TRANSITIONS_PER_STATE * max_states
    steps = [0]

    # One DAG for every BDD walked (the goals' output functions share most
    # of their nodes), its variables as columns of a row.
    shared, walked = DagExport(bdd), []

    def compile_(roots):
        """The references of ``roots`` in ``walked``."""
        refs = shared.add(roots)
        walked.extend((column[v], lo, hi) for v, lo, hi in shared.nodes[len(walked):])
        return refs

    def value(ref, a):
        n = 1
        while ref > 1:
            c, lo, hi = walked[ref - 2]
            ref = hi if a[c] else lo
            n += 1
        steps[0] += n
        if steps[0] > _PLAIN_MAX_STEPS:
            raise _OverBudget
        return ref == 1

    env_refs = compile_({"env": game.env_trans})
    env_ref = env_refs["env"]
    support = bdd.support(game.env_trans)
    env_cols = [k for k, b in enumerate(cur) if b in support]
    inputs = [[bool(i >> k & 1) for k in range(nx)] for i in range(1 << nx)]
    admissible = {}     # projection onto env safety's support -> admissible inputs
    goals = [None] * n_goals

    def inputs_of(row):
        key = tuple(row[k] for k in env_cols)
        got = admissible.get(key)
        if got is None:
            got = admissible[key] = allowed(row)
        return got

    def allowed(row):
        """The inputs env safety allows at ``row``, in increasing order:
        its DAG walked once with the state's bits fixed, both ways at an
        input bit, every completion of the input bits a path to true
        leaves open taken."""
        found = []
        stack = [(env_ref, 0, 0)]      # (ref, input bits decided, their values)
        n = 0
        while stack:
            ref, decided, val = stack.pop()
            while ref > 1:
                c, lo, hi = walked[ref - 2]
                n += 1
                if c < width:
                    ref = hi if row[c] else lo
                    continue
                bit = 1 << (c - width)
                decided |= bit
                stack.append((lo, decided, val))
                ref, val = hi, val | bit
            n += 1
            if ref == 1:
                subsets = [val]
                for k in range(nx):
                    if not decided >> k & 1:
                        subsets += [s | 1 << k for s in subsets]
                found += subsets
        steps[0] += n + len(found)
        if steps[0] > _PLAIN_MAX_STEPS:
            raise _OverBudget
        found.sort()
        return found

    z_next = strategy.relation_inputs()[0]      # Z', as the relations have it
    not_env = [~e for e in game.env_live]
    primed = {}     # a layer's or mode's set -> its primed copy

    def prime(u):
        p = primed.get(u)
        if p is None:
            p = primed[u] = game.prime(u)
        return p

    def goal(j):
        g = goals[j]
        if g is None:
            layers = strategy.layers[j]
            g = goals[j] = _PlainGoal(
                compile_({"J": game.sys_live[j]})["J"], game.sys_live[j] & z_next,
                _CHOICE_OPS_PER_NODE * len(yp) * game.mgr.shared_size(
                    [game.sys_trans] + [u for y_r, xs in layers for u in (y_r, *xs)]))
        return g

    def layers_of(g, j):
        """Goal ``j``'s layers and modes in the DAG (read once, when a
        state's moves are first made without the relation)."""
        if g.ys is None:
            layers = strategy.layers[j]
            roots = {}
            for r, (y_r, xs) in enumerate(layers):
                roots[r] = y_r
                roots.update((((r, i), x) for i, x in enumerate(xs)))
            refs = compile_(roots)
            g.ys = [refs[r] for r in range(len(layers))]
            g.xs = [[refs[r, i] for i in range(len(xs))] for r, (_, xs) in enumerate(layers)]
        return g.ys, g.xs

    def moves_at(j, row, hint):
        """Goal ``j``'s relation with the state ``row`` fixed, a BDD over
        ``x', y'``, made without the relation: the pieces
        :func:`~gr1kit.symbolic.strategy._goal_relation` joins for the
        state's least layer ``r`` and mode ``i`` only (reach the goal, go
        down to ``Y[r - 1]``, stay in ``X[r][i]`` while env liveness ``i``
        fails), within ``sys_trans`` (the state is in ``Z``).  ``hint``
        (or None): the layer the state is likely in, tried first (a move
        down from layer ``r`` mostly lands in ``r - 1``); any gives the
        same layer.  Also returns the layer."""
        g = goal(j)
        before = steps[0]
        ys, all_xs = layers_of(g, j)
        lo, hi = 0, len(ys) - 1     # the layers grow: the least holding row
        if hint is not None and hint < hi:
            if value(ys[hint], row):
                hi = hint
                if hint and not value(ys[hint - 1], row):
                    lo = hint
            else:
                lo = hint + 1
        while lo < hi:
            mid = (lo + hi) // 2
            if value(ys[mid], row):
                hi = mid
            else:
                lo = mid + 1
        xs = all_xs[lo]
        i = 0
        while i + 1 < len(xs) and not value(xs[i], row):
            i += 1
        steps[0] += moves_ops
        if g.budget > 0:
            g.budget -= steps[0] - before
        else:
            pot[0] -= steps[0] - before
        at = dict(zip(cur, row))
        layers = strategy.layers[j]
        here = let(bdd, at, g.reach)
        if lo:
            here = here | prime(layers[lo - 1][0])
        if not_env[i] != false:
            here = here | (let(bdd, at, not_env[i]) & prime(layers[lo][1][i]))
        return let(bdd, at, game.sys_trans) & here, lo

    choice_ops = len(yp) + 1        # BDD operations of one choice from a state's moves
    moves_ops = 8                   # ... and of making those moves
    true = game.mgr.true
    levels = [bdd.level_of_var(b) for b in yp]
    position = ({b: k for k, b in enumerate(yp)}
                if _WALK_CHOICES and levels == sorted(levels) else None)
    low_of = [~bdd.var(b) for b in yp]
    high_of = [bdd.var(b) for b in yp]
    xp = list(game.xp)
    pot = [_CHOICE_POT * strategy.relation_estimate()]
    # The state being expanded: its moves and layer, once made, the layer
    # its predecessor's move pointed at, and the choices its moves make.
    here = [None, None, None, None]
    least = {}                      # a state's moves -> input index -> its outputs
    hints = {}                      # a found state's id -> a likely layer

    def outputs(j, a, i):
        """The outputs goal ``j``'s functions give at ``a`` (x, y, x'; the
        input's index ``i``)."""
        g = goal(j)
        if g.funcs is None and (g.budget > 0 or pot[0] > 0):
            # Chosen here while few states are asked; past a share of the
            # functions' cost, make them.
            if here[0] is None:
                here[0], here[1] = moves_at(j, a[:width], here[2])
                here[3] = least.get(here[0])
                if here[3] is None:
                    # States with the same moves (the same function) make
                    # the same choices: each made once.
                    here[3] = least[here[0]] = {}
            ys = here[3].get(i)
            if ys is None:
                ys = here[3][i] = choose(g, a)
            else:
                steps[0] += 1
            return ys
        if g.funcs is None:
            # The first goal to need functions makes every relation (in
            # several processes where that pays): the rest will follow.
            strategy.relations
            funcs = output_functions(strategy, j, small=False)
            refs = compile_({b: f for b, f in funcs})
            g.funcs = [refs[b] for b, _ in funcs]
        return [value(ref, a) for ref in g.funcs]

    def choose(g, a):
        """The least move at ``a``'s input among the state's moves
        (``here``), bit by bit as the output functions choose: each bit 0
        where some completion allows it.  Its BDD operations count in the
        enumeration's budget too: on a wide game with many states they are
        most of the work."""
        if g.budget > 0:
            g.budget -= choice_ops
        else:
            pot[0] -= choice_ops
        steps[0] += choice_ops
        if steps[0] > _PLAIN_MAX_STEPS:
            raise _OverBudget
        choice = let(bdd, dict(zip(xp, a[width:])), here[0])
        if choice == false:
            raise AssertionError("a reachable state and input with no move")
        if position is not None:
            # The output bits in the manager's order: the least choice
            # is one walk, low wherever the low branch is not false.
            ys = [False] * len(yp)
            while choice != true:
                low, high = choice.low, choice.high
                if choice.negated:
                    low, high = ~low, ~high
                if low == false:
                    ys[position[choice.var]] = True
                    choice = high
                else:
                    choice = low
            return ys
        ys = []
        for low, high in zip(low_of, high_of):
            zero = choice & low
            ys.append(zero == false)
            choice = choice & high if ys[-1] else zero
        return ys

    ids, rows, goal_of, successors = {}, [], [], []
    try:
        for a in initial:
            row = [bool(a[b]) for b in cur]
            key = _batched_key(row, 0)
            if key not in ids:
                ids[key] = len(rows)
                rows.append(row)
                goal_of.append(0)
                successors.append(None)
        init_ids = list(range(len(rows)))
        known = sum(len(inputs_of(r)) for r in rows)
        if known > max_transitions:
            return None
        head = 0
        while head < len(rows):
            if len(rows) > max_states:
                return None
            if head + 1 < len(rows) and sum(len(inputs_of(rows[k]))
                                            for k in range(head, len(rows))) > _BATCH_ROWS:
                return None     # the batched enumeration would split this batch
            batch = sorted(range(head, len(rows)), key=goal_of.__getitem__)
            head = len(rows)
            if pot[0] > 0:
                # A batch that would spend more than the pot left on choices
                # (beyond its goals' own budgets) is better served by the
                # output functions: the pot is closed before, not after.
                pending, budgets = 0, {}
                for sid in batch:
                    g = goal(goal_of[sid])
                    if g.funcs is None:
                        pending += moves_ops + choice_ops * len(inputs_of(rows[sid]))
                        budgets[goal_of[sid]] = max(g.budget, 0)
                if pending - sum(budgets.values()) > pot[0]:
                    pot[0] = 0
            found = {}      # key -> (row, goal), of this batch's successors
            found_hints = {}    # key -> a likely layer
            moves = []      # per batch state: its successors' keys
            for sid in batch:
                row, j = rows[sid], goal_of[sid]
                reached = goal(j).reached
                keys = []
                here[0] = None
                here[2] = hints.pop(sid, None)
                for i in inputs_of(row):
                    a = row + inputs[i]
                    ys = outputs(j, a, i)
                    nxt_goal = (j + 1) % n_goals if value(reached, a + ys) else j
                    nxt = inputs[i] + ys
                    key = _batched_key(nxt, nxt_goal)
                    found.setdefault(key, (nxt, nxt_goal))
                    keys.append(key)
                    if nxt_goal == j and here[0] is not None and here[1]:
                        found_hints.setdefault(key, here[1] - 1)
                moves.append(keys)
            fresh = []
            for key in sorted(found):
                if key not in ids:
                    if len(rows) >= max_states:
                        return None
                    ids[key] = len(rows)
                    if key in found_hints:
                        hints[len(rows)] = found_hints[key]
                    rows.append(found[key][0])
                    goal_of.append(found[key][1])
                    successors.append(None)
                    fresh.append(rows[-1])
            known += sum(len(inputs_of(r)) for r in fresh)
            if known > max_transitions:
                return None
            for sid, keys in zip(batch, moves):
                successors[sid] = [ids[k] for k in keys]
            if progress is not None:
                progress(f"{head} states expanded, {len(rows)} found")
    except _OverBudget:
        return None
    col = {b: k for k, b in enumerate(cur)}
    states = []
    for sid, row in enumerate(rows):
        valuation = {}
        for v in game.spec.variables:
            if v.is_bool:
                valuation[v.name] = row[col[v.name]]
            else:
                valuation[v.name] = v.lo + sum(1 << k for k, b in
                                               enumerate(game.layout.bits(v.name))
                                               if row[col[b]])
        states.append({"id": sid, "valuation": valuation, "goal": goal_of[sid],
                       "successors": successors[sid]})
    return ExplicitStrategy(_strategy_doc(game, strategy.solution, init_ids, states), True,
                            len(states), time.perf_counter() - t0)


def _batched_key(row, goal):
    """The order in which :func:`_extract_batched` numbers the states one
    batch finds (its ``keys_of``): the bits packed eight to a byte, first
    bit highest, then the goal in two bytes, big-endian; as a little-endian
    number where that fits in eight bytes, else as the bytes."""
    packed = bytearray((len(row) + 7) // 8)
    for k, bit in enumerate(row):
        if bit:
            packed[k >> 3] |= 0x80 >> (k & 7)
    packed += goal.to_bytes(2, "big")
    if len(packed) <= 8:
        return int.from_bytes(packed, "little")
    return bytes(packed)


_BATCH_MAX_INPUT_BITS = 16
#: A batch's goals with fewer transitions than this may be evaluated
#: together (where :meth:`~gr1kit.symbolic.batch.SharedDAG.merging_pays`).
_MERGED_ROWS = 256
_TRANSITIONS_PER_STATE = 50
_BATCH_ROWS = 1 << 17
_COUNT_ROWS = 1 << 20   # (projection, input) pairs per evaluation of env safety


def _extract_batched(strategy, initial, max_states, progress, t0):
    """Breadth-first enumeration with numpy: a frontier batch's (state,
    admissible input) pairs form one matrix on which the output functions
    and the goals are evaluated a BDD height at a time (:mod:`gr1kit.symbolic.batch`).
    Admissible inputs come from evaluating env safety on every input (at
    most 2^16) or, for more input bits, from its BDD; either way once per
    distinct projection of the state onto env safety's support.  Stops
    beyond ``max_states`` states or ``50 * max_states`` transitions."""
    # numpy on first use: a realizability check never imports it.
    import numpy as np

    from .batch import SharedDAG, minterm_columns, pack_words

    game = strategy.game
    sol = strategy.solution
    bdd = game.bdd
    nx, ny = len(game.x), len(game.y)
    n_goals = len(game.sys_live)
    # Every goal's relation now, in several processes where that pays: a
    # strategy this large reaches most goals' output functions.
    strategy.relations
    cols3 = list(game.x) + list(game.y) + list(game.xp)
    cols4 = cols3 + list(game.yp)
    # One DAG for all that is evaluated: the goals' output functions share
    # most of their nodes (the moves the specification allows).
    dag = SharedDAG(bdd, cols4)
    env_c = dag.compile({"env": game.env_trans}, len(cols3))
    # The output functions of goal j cost a pass over its relation per bit:
    # compiled when a state with goal j is first expanded, so that a run
    # stopped early by --max-states pays only for the goals it reached.
    out_c, goal_c = [None] * n_goals, [None] * n_goals
    out_refs, goal_refs = {}, {}    # (j, k) -> reference of goal j's k-th output, j -> J's
    merged_c = [None]               # the goals compiled so far, in one

    def compiled(j):
        if out_c[j] is None:
            funcs = output_functions(strategy, j, small=False)
            refs = dag.add({k: f for k, (_, f) in enumerate(funcs)})
            out_refs.update(((j, k), r) for k, r in refs.items())
            out_c[j] = (dag.part(refs, len(cols3)), list(range(len(funcs))))
            goal_refs[j] = dag.add({"J": game.sys_live[j]})["J"]
            goal_c[j] = dag.part({"J": goal_refs[j]})
            merged_c[0] = None
        return out_c[j], goal_c[j]

    def merged():
        """The output functions and goals of every goal compiled so far,
        compiled together (names ``(j, k)`` and ``j``)."""
        if merged_c[0] is None:
            merged_c[0] = (dag.part(out_refs, len(cols3)), dag.part(goal_refs))
        return merged_c[0]
    support = bdd.support(game.env_trans)
    env_cols = [k for k, b in enumerate(game.x + game.y) if b in support]
    small_inputs = nx <= _BATCH_MAX_INPUT_BITS
    n_in = (1 << nx) if small_inputs else 64
    inputs_t = (((np.arange(n_in)[None, :] >> np.arange(nx)[:, None]) & 1).astype(bool)
                if small_inputs else None)
    inputs_w = pack_words(inputs_t) if small_inputs and n_in % 64 == 0 else None
    max_transitions = _TRANSITIONS_PER_STATE * max_states
    # Admissible inputs depend on a state only through env safety's support:
    # per distinct projection, their number (known as soon as a state is
    # found) and, when the state is expanded, the inputs themselves.
    n_admissible = {}    # projection key -> number of admissible inputs
    inputs_of = {}       # projection key -> (nx, k) bool matrix, or a BDD to enumerate

    def projections(S):
        """Per row of ``S``, the key of its projection; and one row per key."""
        proj = S[:, env_cols] if env_cols else np.zeros((len(S), 0), dtype=bool)
        pkeys = np.packbits(proj, axis=1) if env_cols else np.zeros((len(S), 1), np.uint8)
        pview = np.ascontiguousarray(pkeys).view(np.dtype((np.void, pkeys.shape[1]))).ravel()
        uniq, p_first, p_inv = np.unique(pview, return_index=True, return_inverse=True)
        keys = [u.tobytes() for u in uniq]
        return keys, p_first, p_inv.ravel()

    def count_inputs(S):
        """Number of admissible inputs of every row of ``S`` (cached by projection)."""
        keys, p_first, p_inv = projections(S)
        new = [k for k, key in enumerate(keys) if key not in n_admissible]
        if small_inputs:
            # Env safety evaluated on every input, a batch's worth of columns
            # at a time, built packed: a state bit is a constant word.
            chunk = max(1, _COUNT_ROWS // n_in)
            for c0 in range(0, len(new), chunk):
                part = new[c0:c0 + chunk]
                reps = S[p_first[part]]
                # (rows, cols): the admissible (projection, input) pairs, in
                # order, for the whole chunk at once, not a mask over every
                # input per projection, which copies far more.
                if inputs_w is None:
                    E = np.vstack([np.repeat(reps.T, n_in, axis=1),
                                   np.tile(inputs_t, (1, len(part)))])
                    ok = env_c.evaluate(E)["env"]
                    rows, cols = np.nonzero(ok.reshape(len(part), n_in))
                else:
                    W = inputs_w.shape[1]
                    state_w = np.repeat(np.where(reps.T, ~np.uint64(0), np.uint64(0)), W, axis=1)
                    E = np.vstack([state_w, np.tile(inputs_w, (1, len(part)))])
                    ok_w = env_c.evaluate_words(E)["env"]
                    # Few inputs are admissible: only the words with a bit
                    # set are unpacked.
                    nz = np.flatnonzero(ok_w)
                    bits = np.unpackbits(ok_w[nz].view(np.uint8).reshape(-1, 8), axis=1,
                                         bitorder="little")
                    w_i, b_i = np.nonzero(bits)
                    rows, cols = np.divmod(nz[w_i] * 64 + b_i, n_in)
                per = np.bincount(rows, minlength=len(part))
                for k, idx, n_ok in zip(part, np.split(cols, np.cumsum(per)[:-1]), per.tolist()):
                    inputs_of[keys[k]] = inputs_t[:, idx]
                    n_admissible[keys[k]] = n_ok
        else:
            # Counted on the BDD now, enumerated only if the state is expanded.
            for k in new:
                row = S[p_first[k]]
                a = {game.x[c] if c < nx else game.y[c - nx]: bool(row[c]) for c in env_cols}
                u = let(bdd, a, game.env_trans)
                # Capped beyond the budget (any count above it stops the
                # enumeration): 2^nx need not fit the int64 counts below.
                n_admissible[keys[k]] = (min(int(bdd.count(u, nvars=nx)), max_transitions + 1)
                                         if u != bdd.false else 0)
                inputs_of[keys[k]] = u
        per_key = np.array([n_admissible[key] for key in keys], dtype=np.int64)
        return keys, p_inv, per_key[p_inv]

    def admissible(key):
        xs = inputs_of[key]
        if not isinstance(xs, np.ndarray):
            xs = inputs_of[key] = minterm_columns(bdd, xs, game.xp)
        return xs

    def too_many():
        return ExplicitStrategy(None, False, len(bits_of), time.perf_counter() - t0,
                                f"more than {max_transitions} transitions"
                                f" ({_TRANSITIONS_PER_STATE} x --max-states)")

    width = nx + ny
    key_bytes = (width + 7) // 8

    def keys_of(rows, goals):
        """One key per (valuation, goal): the bits packed, then the goal in
        two bytes; a uint64 where that fits in 8 bytes (np.unique sorts
        those far quicker than byte strings), else a byte string."""
        packed = np.packbits(rows, axis=1)
        gbytes = goals.astype(">u2").view(np.uint8).reshape(-1, 2)
        if key_bytes + 2 <= 8:
            buf = np.zeros((len(rows), 8), dtype=np.uint8)
            buf[:, :key_bytes] = packed
            buf[:, key_bytes:key_bytes + 2] = gbytes
            return buf.view(np.uint64).ravel()
        buf = np.ascontiguousarray(np.hstack([packed, gbytes]))
        return buf.view(np.dtype((np.void, buf.shape[1]))).ravel()

    ids = {}
    bits_of = []       # list of bool rows (np arrays) per state
    goal_of = []
    for a in initial:
        row = np.array([bool(a[b]) for b in game.x + game.y], dtype=bool)
        key = keys_of(row[None, :], np.zeros(1, dtype=np.int64)).tolist()[0]
        if key not in ids:
            ids[key] = len(bits_of)
            bits_of.append(row)
            goal_of.append(0)
    init_ids = list(range(len(bits_of)))
    successors = [None] * len(bits_of)
    # Every state found will be expanded, so the transitions of all states
    # found so far are a lower bound of the automaton's: stop as soon as it
    # passes the bound, before paying for the outputs of those transitions.
    # A batch is as many states as have about _BATCH_ROWS transitions in
    # all (their admissible inputs are counted when they are found), not
    # _BATCH_ROWS / 2^nx: states may admit a few of many inputs, and tiny
    # batches spend the time in Python per BDD node.
    n_trans = []       # per state: number of admissible inputs
    if bits_of:
        n_trans.extend(count_inputs(np.array(bits_of, dtype=bool)
                                    .reshape(len(bits_of), width))[2].tolist())
    known_transitions = sum(n_trans)
    if known_transitions > max_transitions:
        return too_many()
    head = 0
    while head < len(bits_of):
        if len(bits_of) > max_states:
            return ExplicitStrategy(None, False, len(bits_of), time.perf_counter() - t0,
                                    f"more than {max_states} reachable states (--max-states)")
        end, rows_in = head + 1, n_trans[head]
        while end < len(bits_of) and rows_in + n_trans[end] <= _BATCH_ROWS:
            rows_in += n_trans[end]
            end += 1
        # Sorted by goal, the batch's transitions are one slice per goal
        # (a view, where a mask per goal would copy them).
        batch = sorted(range(head, end), key=goal_of.__getitem__)
        head = end
        S = np.array([bits_of[i] for i in batch], dtype=bool).reshape(len(batch), width)
        G = np.array([goal_of[i] for i in batch], dtype=np.int64)
        # One column per (state, admissible input); rows x, y, then x'.
        keys, p_inv, counts = count_inputs(S)
        per_proj = [admissible(key) for key in keys]
        state_idx = np.repeat(np.arange(len(batch)), counts)
        X = (np.hstack([per_proj[p] for p in p_inv.ravel()]) if len(batch)
             else np.zeros((nx, 0), dtype=bool))
        M = np.ascontiguousarray(np.vstack([S.T[:, state_idx], X]))
        g = G[state_idx]
        Y = np.zeros((ny, M.shape[1]), dtype=bool)
        g2 = g.copy()
        # Goal j's transitions are the slice starts[j]:starts[j + 1].
        starts = np.searchsorted(g, np.arange(n_goals + 1)).tolist()
        # Goals with few transitions here are evaluated together, on the
        # DAG of all goals compiled so far: a numpy step per height costs
        # about the same for a few columns as for many, and a map's goals
        # share most nodes.
        few = [j for j in range(n_goals) if 0 < starts[j + 1] - starts[j] < _MERGED_ROWS]
        if len(few) < 2 or not dag.merging_pays(
                [(compiled(j)[0][0], starts[j + 1] - starts[j]) for j in few]):
            few = []
        for j in range(n_goals):
            if starts[j] == starts[j + 1] or j in few:
                continue
            sel = slice(starts[j], starts[j + 1])
            (comp, order), goal_j = compiled(j)
            Mj = M[:, sel]
            Yj = comp.evaluate_rows(Mj, order)
            Y[:, sel] = Yj
            reached = goal_j.evaluate(np.vstack([Mj, Yj]))["J"]
            g2[sel] = np.where(reached, (j + 1) % n_goals, j)
        if few:
            orders = [compiled(j)[0][1] for j in few]
            comp, goal_u = merged()
            cols = np.concatenate([np.arange(starts[j], starts[j + 1]) for j in few])
            Mf = M[:, cols]
            # Every goal's outputs on every column; each column keeps its
            # own goal's (rows j * ny ... of the values).
            vals = comp.evaluate_rows(Mf, [(j, k) for j, order in zip(few, orders)
                                           for k in order])
            at = np.repeat(np.arange(len(few)) * ny,
                           [starts[j + 1] - starts[j] for j in few])
            Yf = vals[at[None, :] + np.arange(ny)[:, None], np.arange(len(cols))[None, :]]
            Y[:, cols] = Yf
            reached = goal_u.evaluate_rows(np.vstack([Mf, Yf]), few)
            hit = reached[np.repeat(np.arange(len(few)),
                                    [starts[j + 1] - starts[j] for j in few]),
                          np.arange(len(cols))]
            g_f = g[cols]
            g2[cols] = np.where(hit, (g_f + 1) % n_goals, g_f)
        nxt = np.vstack([M[width:width + nx], Y]).T
        uniq, first, inv = np.unique(keys_of(nxt, g2), return_index=True, return_inverse=True)
        uid = np.empty(len(uniq), dtype=np.int64)
        n_before = len(bits_of)
        for k, key in enumerate(uniq.tolist()):   # ints, or void scalars -> bytes
            sid = ids.get(key)
            if sid is None:
                sid = len(bits_of)
                if sid >= max_states:
                    return ExplicitStrategy(None, False, sid + 1, time.perf_counter() - t0,
                                            f"more than {max_states} reachable states"
                                            " (--max-states)")
                ids[key] = sid
                bits_of.append(nxt[first[k]].copy())
                goal_of.append(int(g2[first[k]]))
                successors.append(None)
            uid[k] = sid
        fresh = [k for k in range(len(uniq)) if uid[k] >= n_before]
        if fresh:
            rows = nxt[first[fresh]]
            counts_new = count_inputs(rows)[2].tolist()
            n_trans.extend(counts_new)
            known_transitions += sum(counts_new)
            if known_transitions > max_transitions:
                return too_many()
        dst = uid[inv.ravel()].tolist()
        # rows are grouped by source state, in batch order
        bounds = [0] + np.cumsum(counts).tolist()
        for k, sid in enumerate(batch):
            successors[sid] = dst[bounds[k]:bounds[k + 1]]
        if progress is not None:
            progress(f"{head} states expanded, {len(bits_of)} found")
    if len(bits_of) > max_states:
        return ExplicitStrategy(None, False, len(bits_of), time.perf_counter() - t0,
                                f"more than {max_states} reachable states (--max-states)")
    # Valuations decoded column by column: integers LSB first, from lo.
    B = np.array(bits_of, dtype=bool).reshape(len(bits_of), width)
    col = {b: k for k, b in enumerate(game.x + game.y)}
    names, columns = [], []
    for v in game.spec.variables:
        names.append(v.name)
        if v.is_bool:
            columns.append(B[:, col[v.name]].tolist())
        else:
            ks = [col[b] for b in game.layout.bits(v.name)]
            weights = np.int64(1) << np.arange(len(ks), dtype=np.int64)
            columns.append((B[:, ks].astype(np.int64) @ weights + v.lo).tolist())
    rows = zip(*columns) if columns else [()] * len(bits_of)
    states = [{"id": sid, "valuation": dict(zip(names, row)), "goal": goal_of[sid],
               "successors": successors[sid]} for sid, row in enumerate(rows)]
    return ExplicitStrategy(_strategy_doc(game, sol, init_ids, states), True, len(states),
                            time.perf_counter() - t0)


