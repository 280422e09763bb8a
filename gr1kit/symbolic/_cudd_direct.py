"""CUDD's quantifiers and renaming called without dd's per-call conversions.

``dd.cudd`` builds the quantified cube from variable names on every
``and_exists`` and ``or_forall``, and renames with
``Cudd_bddVectorCompose``, a general substitution whose results do not stay
in CUDD's computed table.  The fixpoints make tens of thousands of such
calls on small BDDs, where those costs are a large part of the whole.
This module calls the same CUDD library that ``dd.cudd`` links (its
extension module exports CUDD's symbols) through :mod:`ctypes`:

- ``Cudd_bddAndAbstract``, ``Cudd_bddExistAbstract`` and
  ``Cudd_bddUnivAbstract`` with a cube kept per set of variables;
- ``Cudd_bddVarMap``, CUDD's cached renaming by the manager's one
  registered map (``Cudd_SetVarMap``), for priming and unpriming: the map
  swaps each bit with its primed copy, which equals the renaming for a BDD
  over one side only (:meth:`Direct.swap`).

dd does not expose the ``DdManager *`` of a BDD manager, so :func:`probe`
finds it in the objects' memory and accepts it only if the layout checks
out without following any pointer (the node pointer of ``bdd.true``, which
``int()`` gives, must sit next to the manager and the BDD object, and the
same manager pointer must be in the BDD object).  If anything is not as
expected (another dd, another platform), :func:`probe` returns None and
the backend keeps dd's own calls.  ``CHECK`` (the test suite sets it)
recomputes every result with dd's calls and raises on a difference.
"""
from __future__ import annotations

import ctypes
import os
import time
import weakref

__all__ = ["Direct", "probe", "direct_of", "retire", "is_retired", "CHECK"]

CHECK = False
"""On: every direct result is compared with dd's (the tests' conftest)."""

_P = ctypes.c_void_p
_LIB = None
#: ``DD_HFP``: ``int (*)(DdManager *, const char *, void *)``.
_HOOK = ctypes.CFUNCTYPE(ctypes.c_int, _P, ctypes.c_char_p, _P)
_PRE_REORDERING, _POST_REORDERING = 2, 3    # Cudd_HookType
#: The reordering hooks of each manager, by its pointer.  A manager calls
#: them until it is freed, so they live here rather than with the Python
#: objects (which may go first); they hold nothing of the manager, whose
#: pointer CUDD passes them, and give way to the next manager probed at the
#: same address.
_HOOKS = {}


def _lib(mod):
    global _LIB
    if _LIB is None:
        # PyDLL: the GIL stays held during each call, as in dd's own calls,
        # so no other thread can enter CUDD meanwhile.
        lib = ctypes.PyDLL(mod.__file__)
        sigs = {
            "Cudd_bddAndAbstract": ([_P, _P, _P, _P], _P),
            "Cudd_bddExistAbstract": ([_P, _P, _P], _P),
            "Cudd_bddUnivAbstract": ([_P, _P, _P], _P),
            "Cudd_bddVarMap": ([_P, _P], _P),
            "Cudd_SetVarMap": ([_P, ctypes.POINTER(_P), ctypes.POINTER(_P), ctypes.c_int],
                               ctypes.c_int),
            "Cudd_ReadSize": ([_P], ctypes.c_int),
            "Cudd_T": ([_P], _P),
            "Cudd_E": ([_P], _P),
            "Cudd_NodeReadIndex": ([_P], ctypes.c_uint),
            "Cudd_IsConstant": ([_P], ctypes.c_int),
            "Cudd_ReadNextReordering": ([_P], ctypes.c_uint),
            "Cudd_SetNextReordering": ([_P, ctypes.c_uint], None),
            "Cudd_AddHook": ([_P, _HOOK, ctypes.c_int], ctypes.c_int),
            "Cudd_ReadKeys": ([_P], ctypes.c_uint),
            "Cudd_ReadDead": ([_P], ctypes.c_uint),
            "Cudd_ReadMemoryInUse": ([_P], ctypes.c_size_t),
            "Cudd_ReadMaxMemory": ([_P], ctypes.c_size_t),
        }
        for name, (args, res) in sigs.items():
            f = getattr(lib, name)
            f.argtypes, f.restype = args, res
        _LIB = lib
    return _LIB


def _manager_pointer(bdd):
    """The ``DdManager *`` of a ``dd.cudd.BDD``, or None if not found safely.

    A ``dd.cudd.Function`` holds ``bdd`` (the BDD object), ``manager`` and
    ``node`` in that order; ``int(f)`` is ``node`` + 2.  Only words inside
    the two Python objects are read.
    """
    one = bdd.true
    node = int(one) - 2
    word = ctypes.sizeof(ctypes.c_size_t)
    if word != ctypes.sizeof(_P):
        return None
    n_fun = type(one).__basicsize__ // word
    n_bdd = type(bdd).__basicsize__ // word
    words = (ctypes.c_size_t * n_fun).from_address(id(one))
    hits = [k for k in range(2, n_fun) if words[k] == node]
    if len(hits) != 1 or hits[0] < 4 or words[hits[0] - 2] != id(bdd):
        return None
    mgr = words[hits[0] - 1]
    if not mgr or mgr not in list((ctypes.c_size_t * n_bdd).from_address(id(bdd))):
        return None
    # A second Function (another node) must carry the same manager.
    zero = bdd.false
    words0 = (ctypes.c_size_t * n_fun).from_address(id(zero))
    if words0[hits[0]] != int(zero) - 2 or words0[hits[0] - 1] != mgr:
        return None
    return mgr


#: How far into the DdManager structure :meth:`Direct.set_soft_memory`
#: looks, in words: not past the structure's end (CUDD 3.0's is 1056
#: bytes on 64-bit Linux, ``maxmem`` at byte 696, its 88th word).
_SCAN_WORDS = 128


def probe(mod, bdd, estimate=None):
    """A :class:`Direct` for ``bdd`` (a ``dd.cudd.BDD``), or None.
    ``estimate`` is the memory estimate ``bdd`` was made with (for
    :meth:`Direct.set_soft_memory`)."""
    try:
        mgr = _manager_pointer(bdd)
        if mgr is None:
            return None
        lib = _lib(mod)
        if lib.Cudd_ReadSize(mgr) != len(bdd.vars):
            return None
        direct = Direct(mod, bdd, lib, mgr)
        direct._soft_target = None if estimate is None else estimate // 10 * 9
        _HOOKS[mgr] = []      # a new manager: an earlier one at this address is gone
    except (OSError, AttributeError, TypeError, ValueError):
        return None
    for key in [k for k, ref in _DIRECTS.items() if ref() is None]:
        del _DIRECTS[key]
    _DIRECTS[id(bdd)] = weakref.ref(direct)
    return direct


# id(dd BDD) -> weak reference to its Direct.  A live Direct holds its BDD,
# so while the reference lives the id is that BDD's.
_DIRECTS = {}


def direct_of(bdd):
    """The :class:`Direct` :func:`probe` made for ``bdd``, if it still lives."""
    ref = _DIRECTS.get(id(bdd))
    direct = ref() if ref is not None else None
    return direct if direct is not None and direct.bdd is bdd else None


class Direct:
    """Direct CUDD calls for one manager (see the module's docstring)."""

    def __init__(self, mod, bdd, lib, mgr):
        self._mod, self.bdd, self._lib, self._mgr = mod, bdd, lib, mgr
        self._cubes = {}
        self._sides = None      # the registered swap map's pairs, each direction
        self._forward = None    # the mapping it was registered from
        self._known = {}        # id -> mapping dicts that are one of its sides
        self._map_size = -1     # Cudd_ReadSize when it was registered
        self._soft_target = None  # maxmem as Cudd_Init set it, if known

    def set_soft_memory(self, estimate: int) -> bool:
        """Give the manager the soft memory target (``maxmem``) that
        ``Cudd_Init`` derives from a memory estimate of ``estimate`` bytes,
        nine tenths of it.  Past that target CUDD collects garbage at a
        fifth of the unique table's slots instead of growing the table, and
        no call sets it after ``Cudd_Init``, so it is written in place: the
        word between the two fields around it, ``memused`` and
        ``maxmemhard``, both read through CUDD's API.  Returns False (and
        writes nothing) unless exactly one place in the manager's first
        :data:`_SCAN_WORDS` words holds the three values in a row."""
        soft = self._soft_target
        if soft is None:
            return False
        lib, mgr = self._lib, self._mgr
        hard = lib.Cudd_ReadMaxMemory(mgr)
        used = lib.Cudd_ReadMemoryInUse(mgr)
        words = (ctypes.c_size_t * _SCAN_WORDS).from_address(mgr)
        hits = [k for k in range(1, _SCAN_WORDS - 1)
                if words[k - 1] == used and words[k] == soft and words[k + 1] == hard]
        if len(hits) != 1:
            return False
        words[hits[0]] = self._soft_target = estimate // 10 * 9
        return True

    def next_reordering(self) -> int:
        """The live nodes at which CUDD sifts next (``Cudd_ReadNextReordering``)."""
        return self._lib.Cudd_ReadNextReordering(self._mgr)

    def live_nodes(self) -> int:
        return self._lib.Cudd_ReadKeys(self._mgr) - self._lib.Cudd_ReadDead(self._mgr)

    def pace_reordering(self, share: float, allowance: float, backoff: float,
                        first_share: float = float("inf"), clock=time.process_time) -> None:
        """Postpone sifting while it costs more than its share.

        After each reordering (a CUDD post-reordering hook): if the
        reorderings so far have taken more than ``share`` times the CPU time
        spent on everything else since this call, plus ``allowance``
        seconds, or this is the first and it took more than
        ``first_share`` times everything before it, the next one waits
        until the live nodes are ``backoff`` times what this one left,
        instead of CUDD's twice; and where that would still be fewer than
        this one found (a sifting that shrank the game ``backoff``-fold or
        more), ``backoff`` times what it found.  A game that reaches CUDD's
        first threshold in milliseconds and costs more to sift than to solve
        is then sifted once, not again and again at a fraction of that size.
        A forked process counts from its first reordering (which the
        first-sifting rule leaves alone: nothing before it is counted).
        ``clock`` is for tests.
        """
        lib = self._lib
        state = {"pid": os.getpid(), "start": clock(), "spent": 0.0, "pre": None,
                 "found": 0, "siftings": 0}

        def pre(mgr, _kind, _data):
            try:
                now = clock()
                if state["pid"] != os.getpid():
                    # no work before a forked process's first sifting
                    # to weigh it against: no first-sifting rule there
                    state.update(pid=os.getpid(), start=now, spent=0.0, siftings=1)
                state["pre"] = now
                state["found"] = lib.Cudd_ReadKeys(mgr) - lib.Cudd_ReadDead(mgr)
            except BaseException:   # noqa: BLE001 - a hook must not fail CUDD's sifting
                pass
            return 1

        def post(mgr, _kind, _data):
            try:
                if state["pre"] is None:
                    return 1
                now = clock()
                state["spent"] += now - state["pre"]
                state["pre"] = None
                work = now - state["start"] - state["spent"]
                first = not state["siftings"]
                state["siftings"] += 1
                if (state["spent"] > share * work + allowance
                        or first and state["spent"] > first_share * work):
                    live = lib.Cudd_ReadKeys(mgr) - lib.Cudd_ReadDead(mgr)
                    # Never sooner than this one came: from what it found
                    # where backing off from what it left would not be.
                    base = live if live * backoff >= state["found"] else state["found"]
                    nxt = int(min(base * backoff, 2**31))
                    if nxt > lib.Cudd_ReadNextReordering(mgr):
                        lib.Cudd_SetNextReordering(mgr, nxt)
            except BaseException:   # noqa: BLE001
                pass
            return 1

        hooks = (_HOOK(pre), _HOOK(post))
        _HOOKS.setdefault(self._mgr, []).extend(hooks)
        lib.Cudd_AddHook(self._mgr, hooks[0], _PRE_REORDERING)
        lib.Cudd_AddHook(self._mgr, hooks[1], _POST_REORDERING)

    def _cube(self, qvars):
        key = qvars if isinstance(qvars, (tuple, frozenset)) else frozenset(qvars)
        c = self._cubes.get(key)
        if c is None:
            if len(self._cubes) > 256:
                self._cubes.clear()
            c = self._cubes[key] = self.bdd.cube(set(key))
        return c, key

    def _call(self, fn, *args, complement=False):
        """``fn(manager, *args)``'s node as a dd Function (complemented with
        ``complement``).

        CUDD returns its result unreferenced; ``_add_int`` references it.
        An exception between the two (Ctrl-C or an alarm handled as the C
        call returns) loses the result with its children's references
        counted, which CUDD cannot take back: the manager is then retired
        (:func:`retire`) instead of freed.
        """
        try:
            r = fn(self._mgr, *args)
            if not r:
                raise MemoryError("CUDD returned no result (out of memory)")
            return self.bdd._add_int((r ^ 1 if complement else r) + 2)
        except MemoryError:
            raise
        except BaseException:
            retire(self.bdd)
            raise

    def _mine(self, *us):
        # dd refuses operands of another manager; so does this (a node of
        # another manager would be read as one of this one).
        for u in us:
            if u.bdd is not self.bdd:
                raise ValueError("`u.manager != v.manager`")

    def and_exists(self, u, v, qvars):
        """``exists qvars. u & v``."""
        if u.bdd is not self.bdd or v.bdd is not self.bdd:
            self._mine(u, v)
        cube, qvars = self._cube(qvars)
        r = self._call(self._lib.Cudd_bddAndAbstract, int(u) - 2, int(v) - 2, int(cube) - 2)
        if CHECK:
            _same(r, self._mod.and_exists(u, v, set(qvars)), "and_exists")
        return r

    def or_forall(self, u, v, qvars):
        """``forall qvars. u | v`` = ``~ exists qvars. ~u & ~v``."""
        if u.bdd is not self.bdd or v.bdd is not self.bdd:
            self._mine(u, v)
        cube, qvars = self._cube(qvars)
        r = self._call(self._lib.Cudd_bddAndAbstract, (int(u) - 2) ^ 1, (int(v) - 2) ^ 1,
                       int(cube) - 2, complement=True)
        if CHECK:
            _same(r, self._mod.or_forall(u, v, set(qvars)), "or_forall")
        return r

    def exist(self, qvars, u):
        """``exists qvars. u``."""
        return self._abstract(self._lib.Cudd_bddExistAbstract, self.bdd.exist, qvars, u)

    def forall(self, qvars, u):
        """``forall qvars. u``."""
        return self._abstract(self._lib.Cudd_bddUnivAbstract, self.bdd.forall, qvars, u)

    def _abstract(self, fn, dd_fn, qvars, u):
        self._mine(u)
        cube, qvars = self._cube(qvars)
        r = self._call(fn, int(u) - 2, int(cube) - 2)
        if CHECK:
            _same(r, dd_fn(set(qvars), u), fn.__name__)
        return r

    def swap(self, u, mapping: dict, inverse: dict):
        """``u`` with each key of ``mapping`` and its value swapped.

        ``mapping`` and ``inverse`` are one bijection and its inverse
        (priming and unpriming share one registered map).  For ``u`` over
        the keys' side only, this is ``let(mapping, u)``.  The first
        mapping registers the map, and so does a mapping that extends it (a
        game grown by a region on a kept manager); any other mapping that is
        not exactly one of its two directions (another game's bits on the
        same manager, a part of the map) falls back to dd's renaming rather
        than register another map, which would clear CUDD's computed table.
        """
        self._mine(u)
        size = self._lib.Cudd_ReadSize(self._mgr)
        if id(mapping) not in self._known:
            pairs = frozenset(mapping.items())
            if self._sides is None or self._grows(pairs, frozenset(inverse.items())):
                # The first map, or a game over more bits than the registered
                # map's (a map grown by a region, on a manager kept for a run):
                # this map from now on; mappings seen before are checked again.
                self._sides = (pairs, frozenset(inverse.items()))
                self._forward = dict(mapping)
                self._known = {}
                self._register()
            elif pairs not in self._sides:
                # Not exactly one direction of the registered map (a subset
                # would be wrong: the map swaps every pair).
                return _let(self.bdd, mapping, u)
            self._known[id(mapping)] = mapping      # held, so that its id stays its own
        if size != self._map_size:                   # variables were added since
            self._register()
        r = self._call(self._lib.Cudd_bddVarMap, int(u) - 2)
        if CHECK:
            _same(r, _let(self.bdd, mapping, u), "swap (is the BDD over one side only?)")
        return r

    def export_dag(self, roots: dict, rename=None, memo=None, nodes=None):
        """:func:`~gr1kit.symbolic.backend.export_dag`, walking CUDD's nodes
        by their pointers (no dd object made per node).

        A pointer's low bit is CUDD's complement mark: the semantic children
        of a complemented node are its children complemented.  The BDDs in
        ``roots`` are referenced by their dd objects for the whole walk, so
        no node met can be freed meanwhile.  ``memo`` (pointer -> reference)
        and ``nodes``, from an earlier call, continue that call's DAG
        (:class:`~gr1kit.symbolic.backend.DagExport`, which holds the BDDs
        exported before so that the pointers in ``memo`` stay theirs).
        """
        lib = self._lib
        t_of, e_of, index_of = lib.Cudd_T, lib.Cudd_E, lib.Cudd_NodeReadIndex
        names = self.bdd._var_with_index
        if memo is None:
            memo, nodes = self.export_memo(), []
        for u in roots.values():
            self._mine(u)
        for root in roots.values():
            p0 = int(root) - 2
            if p0 in memo:
                continue
            stack = [p0]
            while stack:
                p = stack[-1]
                if p in memo:
                    stack.pop()
                    continue
                reg, neg = p & ~1, p & 1
                hi = (t_of(reg) or 0) ^ neg
                lo = (e_of(reg) or 0) ^ neg
                pending = [w for w in (lo, hi) if w not in memo]
                if pending:
                    stack.extend(pending)
                    continue
                stack.pop()
                name = names[index_of(reg)]
                nodes.append([name if rename is None else rename(name), memo[lo], memo[hi]])
                memo[p] = len(nodes) + 1
        return nodes, {name: memo[int(u) - 2] for name, u in roots.items()}

    def export_memo(self) -> dict:
        """A memo for :meth:`export_dag` that knows only the constants."""
        one = int(self.bdd.true) - 2          # the regular constant node
        return {one: 1, one ^ 1: 0}

    def _grows(self, pairs, inverse_pairs) -> bool:
        """Whether the mapping with ``pairs`` (and its ``inverse_pairs``) is a
        strict superset of one direction of the registered map."""
        forward, backward = self._sides
        return (forward < pairs and backward < inverse_pairs) or \
            (backward < pairs and forward < inverse_pairs)

    def _register(self):
        pairs = list(self._forward.items())
        xs = (_P * len(pairs))(*[int(self.bdd.var(a)) - 2 for a, _ in pairs])
        ys = (_P * len(pairs))(*[int(self.bdd.var(b)) - 2 for _, b in pairs])
        if not self._lib.Cudd_SetVarMap(self._mgr, xs, ys, len(pairs)):
            raise MemoryError("CUDD could not register the variable map")
        self._map_size = self._lib.Cudd_ReadSize(self._mgr)


_RETIRED = set()   # ids of the managers retire() kept


def retire(bdd) -> None:
    """Keep CUDD manager ``bdd`` (a ``dd.cudd.BDD``) from ever being freed.

    dd frees a manager only when CUDD counts no referenced node, and
    otherwise prints an AssertionError from ``__dealloc__`` and leaks it
    anyway.  A manager whose counts a lost result has left wrong is
    therefore kept, with one reference that nothing releases, until the
    process ends; its BDDs stay valid meanwhile.
    """
    if id(bdd) in _RETIRED:
        return
    _RETIRED.add(id(bdd))
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(bdd))


def is_retired(bdd) -> bool:
    """Whether :func:`retire` kept ``bdd``."""
    return id(bdd) in _RETIRED


def _let(bdd, mapping, u):
    # dd logs a warning for an empty substitution (a game without variables)
    return bdd.let(mapping, u) if mapping else u


def _same(fast, slow, what):
    if fast != slow:
        raise AssertionError(f"direct CUDD call {what} differs from dd's result")
