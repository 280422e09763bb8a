"""BDD backends: ``dd.cudd`` (CUDD), with ``dd.autoref`` as fallback.

The solver uses only the operations of :class:`BDDManager`, which both
backends provide; ``tests/symbolic/test_symbolic_backends.py`` runs one
suite against each.  This package is the only place that imports ``dd``.
"""
from __future__ import annotations

import contextlib
import ctypes
import functools
import os
import sys
import time
import warnings
import weakref
from typing import Iterable, Protocol

from ..limits import memory_budget, recognise_exhaustion
from . import _cudd_direct
from ._dd_import import import_dd

__all__ = ["BACKENDS", "BDDManager", "make_manager", "available_backends", "export_dag",
           "DagExport",
           "import_dag", "let"]

BACKENDS = ("auto", "cudd", "autoref")


def let(bdd, mapping: dict, u):
    """``bdd.let(mapping, u)``; ``u`` itself when ``mapping`` is empty (a
    specification without env or sys variables), where dd would log a
    warning to stderr."""
    return bdd.let(mapping, u) if mapping else u


class BDDManager(Protocol):
    """What gr1kit needs of a BDD package (a subset of ``dd``'s BDD)."""

    true: object
    false: object

    def declare(self, *names: str) -> None: ...
    def var(self, name: str): ...
    def exist(self, qvars: Iterable[str], u): ...
    def forall(self, qvars: Iterable[str], u): ...
    def let(self, definitions: dict, u): ...
    def pick_iter(self, u, care_vars=None): ...
    def count(self, u, nvars=None): ...


class Manager:
    """A BDD manager with the relational products the fixpoints use.

    Parameters
    ----------
    backend : {"auto", "cudd", "autoref"}
        ``auto`` takes ``dd.cudd`` when it imports, else ``dd.autoref``.
    reordering : bool
        Dynamic variable reordering (CUDD's sifting); on by default.
    """

    def __init__(self, backend: str = "auto", reordering: bool = True):
        self.name, self._mod = _load(backend)
        budget = memory_budget()
        self.max_memory = None if budget is None else budget * 2**20
        if self.name == "cudd":
            # CUDD's initial allocation grows with the memory estimate, and
            # its tables grow on demand anyway.  So create the manager with
            # a small estimate and then let the unique table grow without
            # collecting garbage up to what the large estimate would allow
            # (``loose_up_to``): a small game starts quickly, a large one
            # grows as before.  The computed table starts small too
            # (``_INITIAL_CACHE``; CUDD grows it while its hit rate is
            # high): allocating dd's default would dominate a tiny game.
            # The memory budget (gr1kit.limits) is CUDD's hard limit: an
            # operation that would pass it fails instead of growing on.
            #
            # Cudd_Init's own cost grows with the estimate too (it clears a
            # "death row" of estimate / 1280 pointers: 4 ms of a tiny game
            # at 1 GiB), so the manager starts from ``_SMALL_ESTIMATE`` and
            # is then given the soft memory target the full estimate sets
            # (:meth:`._cudd_direct.Direct.set_soft_memory`); where that
            # cannot be done it is made again with the full estimate.
            total = _memory_estimate()
            if self.max_memory is not None:
                total = min(total, self.max_memory)
            full = min(_INITIAL_MEMORY, total)
            self._direct = None
            for estimate in dict.fromkeys((min(_SMALL_ESTIMATE, full), full)):
                self._new_cudd(estimate, total, reordering)
                if self._direct is not None and (
                        estimate == full or self._direct.set_soft_memory(full)):
                    break
        else:
            self.bdd = self._mod.BDD()
            self.bdd.configure(reordering=reordering)
            self._direct = None
        self.true = self.bdd.true
        self.false = self.bdd.false
        if self._direct is not None:
            self._direct.pace_reordering(REORDERING_SHARE, REORDERING_ALLOWANCE_SECONDS,
                                         REORDERING_BACKOFF, REORDERING_FIRST_SHARE)
        self._started = time.perf_counter()
        self._next_budget_check = self._started + _BUDGET_CHECK_SECONDS
        self.reordering_stopped = None   # seconds into the solve, once stopped
        # What encode_spec leaves for a later game on this manager: the bits
        # it declared (and paired in a reordering group), and the BDD of each
        # conjunct by (formula, integer bit layout).
        self.grouped_bits = set()
        self.formulas = {}
        if self.max_memory is not None and self.name == "cudd":
            _LIMITED.add(self)
        if self.name == "cudd":
            _keep_at_exit()

    def _new_cudd(self, estimate: int, total: int, reordering: bool) -> None:
        self.bdd = self._mod.BDD(memory_estimate=estimate, initial_cache_size=_INITIAL_CACHE)
        self.bdd.configure(reordering=reordering, loose_up_to=_loose_up_to(total),
                           max_swaps=REORDERING_MAX_SWAPS)
        if self.max_memory is not None:
            self.bdd.configure(max_memory=self.max_memory)
        # CUDD's relational product and renaming called without dd's
        # per-call conversions, where the layout probe succeeds (else None).
        self._direct = _cudd_direct.probe(self._mod, self.bdd, estimate)

    def ran_out_of_memory(self) -> bool:
        """Whether CUDD refused an allocation (its memory limit, or malloc
        failing) since the last time this said so."""
        if self._direct is not None:
            read, clear = _error_code_calls(self._mod)
            if read(self._direct._mgr) in _CUDD_MEMORY_ERRORS:
                clear(self._direct._mgr)
                return True
            return False
        # Without the manager's pointer: in use within a node page of the limit.
        used = self.cudd_statistics().get("mem", 0)
        return self.max_memory is not None and used >= 0.95 * self.max_memory

    # reordering budget ---------------------------------------------------
    #: (pid, process CPU seconds, CUDD's sifting seconds) when this process
    #: first checked the budget: what the shares are counted from.
    _cpu_base = None

    def check_reordering_budget(self) -> None:
        """Turn dynamic reordering off for good once CUDD's sifting has
        taken at least ``REORDERING_BUDGET_MIN_SECONDS`` and more than
        ``REORDERING_BUDGET_FRACTION`` of this process's CPU time since it
        first checked (CUDD times its sifting in CPU time: on a busy
        machine the wall clock runs far ahead of both, and a forked process
        counts from the fork).  Cheap to call often: it reads CUDD's
        statistics at most every ``_BUDGET_CHECK_SECONDS``.  The encoding
        and the fixpoints call it; ``reordering_stopped`` records when it
        fired (wall seconds since the manager was made).
        """
        if self.name != "cudd" or self.reordering_stopped is not None:
            return
        base = self._cpu_base
        if base is None or base[0] != _pid:
            base = self._cpu_base = (_pid, time.process_time(),
                                     self.cudd_statistics()["reordering_time"])
        now = time.perf_counter()
        if now < self._next_budget_check:
            return
        self._next_budget_check = now + _BUDGET_CHECK_SECONDS
        if not self.reordering_enabled():
            return
        spent = self.cudd_statistics()["reordering_time"] - base[2]
        elapsed = time.process_time() - base[1]
        if spent >= REORDERING_BUDGET_MIN_SECONDS and spent > REORDERING_BUDGET_FRACTION * elapsed:
            self.bdd.configure(reordering=False)
            self.reordering_stopped = round(now - self._started, 3)

    # relational products -------------------------------------------------
    def and_exists(self, u, v, qvars):
        """``exists qvars. u & v`` in one pass where the backend can."""
        if self._direct is not None:
            return self._direct.and_exists(u, v, qvars)
        if self.name == "cudd":
            return self._mod.and_exists(u, v, set(qvars))
        return self.bdd.exist(qvars, u & v)

    def or_forall(self, u, v, qvars):
        """``forall qvars. u | v`` in one pass where the backend can."""
        if self._direct is not None:
            return self._direct.or_forall(u, v, qvars)
        if self.name == "cudd":
            return self._mod.or_forall(u, v, set(qvars))
        return self.bdd.forall(qvars, u | v)

    def restrict(self, u, care):
        """A small BDD equal to ``u`` wherever ``care`` holds (CUDD's
        generalized cofactor ``Cudd_bddRestrict``; ``u`` itself elsewhere)."""
        if self.name == "cudd":
            return self._mod.restrict(u, care)
        return u

    def exist(self, qvars, u):
        if not qvars:
            return u
        if self._direct is not None:
            return self._direct.exist(qvars, u)
        return self.bdd.exist(qvars, u)

    @contextlib.contextmanager
    def reordering_paused(self):
        """Dynamic reordering off inside the block, restored after.

        Sifting during strategy construction costs more than it saves: the
        strategy's BDDs are built once and not iterated on.
        """
        if self.name != "cudd":
            yield
            return
        was = self.reordering_enabled()
        self.bdd.configure(reordering=False)
        try:
            yield
        finally:
            self.bdd.configure(reordering=was)

    def forall(self, qvars, u):
        if not qvars:
            return u
        if self._direct is not None:
            return self._direct.forall(qvars, u)
        return self.bdd.forall(qvars, u)

    def rename(self, u, mapping: dict):
        return let(self.bdd, mapping, u)

    def swap(self, u, mapping: dict, inverse: dict):
        """``rename(u, mapping)`` for ``u`` over the keys' side only.

        ``mapping`` is a bijection between two disjoint sets of variables
        and ``inverse`` its inverse (a game's priming and unpriming maps;
        neither is changed afterwards).  On CUDD this is one cached
        ``Cudd_bddVarMap`` (see :mod:`._cudd_direct`); ``u`` must not
        mention the values' side, where the swap and the renaming differ.
        """
        if self._direct is not None:
            return self._direct.swap(u, mapping, inverse)
        return self.rename(u, mapping)

    def node_count(self) -> int:
        return len(self.bdd)

    def shared_size(self, us) -> int:
        """Nodes of the BDDs ``us`` together, shared nodes counted once
        (on ``dd.autoref``, an upper bound: each BDD's own count summed)."""
        us = list(us)
        if self.name == "cudd":
            return self._mod.count_nodes(us)
        return sum(len(u) for u in us)

    def cudd_statistics(self) -> dict:
        """CUDD's own statistics (``dd.cudd.BDD.statistics``), without the
        warning dd attaches to them (a unit change of ``mem``)."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return self.bdd.statistics()

    def reordering_enabled(self) -> bool:
        """Whether dynamic reordering is on (not paused, not stopped)."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return bool(self.bdd.configure().get("reordering", False))

    def reorder(self) -> None:
        """Sift the variable order once, now (CUDD's ``Cudd_ReduceHeap``)."""
        self._mod.reorder(self.bdd)

    def statistics(self) -> dict:
        """Backend statistics: nodes, peak nodes (live ones and all in the
        unique table, dead ones included), reorderings (when known)."""
        out = {"backend": self.name, "nodes": len(self.bdd)}
        if self.name == "cudd":
            s = self.cudd_statistics()
            out.update(peak_nodes=s.get("peak_nodes"),
                       peak_live_nodes=s.get("peak_live_nodes"),
                       reorderings=s.get("n_reorderings"),
                       memory_mb=round(s.get("mem", 0) / 2**20, 1),
                       reordering_seconds=s.get("reordering_time"),
                       reordering_stopped_at=self.reordering_stopped)
        return out


_LIMITED = weakref.WeakSet()   # the CUDD managers made under a memory budget


@functools.cache
def _keep_at_exit() -> None:
    """Once a CUDD manager exists: when the interpreter exits, keep every
    one still alive from being freed (:func:`_cudd_direct.retire`).

    At exit Python clears the modules' namespaces and collects what they
    held in no set order, and the collector may drop a function's hold on
    its manager (dd's ``Function``) before the function itself is freed:
    dd then frees the manager with nodes still referenced and prints an
    error from ``__dealloc__`` ("Error in sys.excepthook", or "nodes still
    referenced") after a script that did nothing wrong.  A manager kept to
    the end is freed by the operating system with the process instead.
    (The command line ends with ``os._exit`` and never gets here.)
    """
    import atexit
    atexit.register(_keep_managers)


def _keep_managers() -> None:
    import gc
    mod = sys.modules.get("dd.cudd")
    if mod is None:
        return
    for obj in gc.get_objects():
        if type(obj) is mod.BDD:
            _cudd_direct.retire(obj)


_CUDD_MEMORY_ERRORS = (1, 3)   # CUDD_MEMORY_OUT, CUDD_MAX_MEM_EXCEEDED


@functools.lru_cache(maxsize=None)
def _error_code_calls(mod):
    """CUDD's ``Cudd_ReadErrorCode`` and ``Cudd_ClearErrorCode`` from the
    library dd links (dd exposes neither)."""
    lib = ctypes.PyDLL(mod.__file__)
    read, clear = lib.Cudd_ReadErrorCode, lib.Cudd_ClearErrorCode
    read.argtypes, read.restype = [ctypes.c_void_p], ctypes.c_int
    clear.argtypes, clear.restype = [ctypes.c_void_p], None
    return read, clear


def _cudd_exhaustion(exc) -> str | None:
    """``"CUDD"`` when a manager under a budget refused an allocation
    (dd then raises ValueError or RuntimeError on the NULL result)."""
    if isinstance(exc, (ValueError, RuntimeError, MemoryError)) \
            and any(m.ran_out_of_memory() for m in list(_LIMITED)):
        return "CUDD"
    return None


recognise_exhaustion(_cudd_exhaustion)


REORDERING_BUDGET_MIN_SECONDS = 5.0
REORDERING_BUDGET_FRACTION = 0.75
"""See :meth:`Manager.check_reordering_budget`: past this share of the time,
sifting has stopped paying for itself."""
_BUDGET_CHECK_SECONDS = 0.5

# This process's id, kept current across forks: the budget is checked after
# every conjunction and fixpoint step, and os.getpid() is a system call.
_pid = os.getpid()


def _forked() -> None:
    global _pid
    _pid = os.getpid()


os.register_at_fork(after_in_child=_forked)

REORDERING_MAX_SWAPS = 50_000
"""Variable swaps one sifting may make (CUDD's default: 2,000,000).  A game
of many bits (a one-hot grid's 257) costs sifting its square in swaps, for
orders no better than the first ones found; the AMBA and GenBuf games,
whose orders sifting must find, need far fewer."""
REORDERING_SHARE, REORDERING_ALLOWANCE_SECONDS, REORDERING_BACKOFF = 1.0, 0.02, 4.0
REORDERING_FIRST_SHARE = 1.75
"""Pacing (:meth:`._cudd_direct.Direct.pace_reordering`): once sifting has
taken more CPU time than everything else plus 0.02 s, or the first one
more than 1.75 times everything before it, the next sifting waits for
four times the live nodes the last one left, instead of CUDD's twice, or
four times what it found where it shrank the game fourfold or more.
Where sifting pays, each one shrinks the game and the work between them
grows; where it does not, they come less and less often."""

_INITIAL_MEMORY = 2**30   # dd's own default estimate
_SMALL_ESTIMATE = 2**26   # what the manager is made with (see Manager.__init__)
_INITIAL_CACHE = 2**14    # computed-table slots at start (dd's default: 2**18)
_NODE_BYTES = 32          # sizeof(DdNode) on 64-bit platforms
_LOOSE_FRACTION = 5       # CUDD's DD_MAX_LOOSE_FRACTION


def _loose_up_to(memory: int) -> int:
    # What Cudd_Init derives from a memory estimate of ``memory`` bytes.
    return int(memory // _NODE_BYTES // _LOOSE_FRACTION)


def _memory_estimate() -> int:
    # The memory CUDD may plan for: a third of RAM at most, 8 GiB cap.
    try:
        import os
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        total = 4 * 2**30
    return int(min(total // 3, 8 * 2**30))


_M_MMAP_THRESHOLD = -3          # glibc's mallopt parameter
_MMAP_THRESHOLD = 128 * 1024    # glibc's initial threshold


@functools.lru_cache(maxsize=None)
def _fix_mmap_threshold() -> bool:
    """Keep glibc's mmap threshold where it starts, 128 KiB.

    glibc raises the threshold to the size of each large block freed, up to
    32 MiB, so the next managers' tables come from the heap, where freed
    tables of several MB stay resident in the arena's gaps: a process that
    makes one manager after another (the explorer, a batch run, the tests)
    grows in steps of 8 to 16 MB with nothing leaked.  Fixed, every large
    block is its own mapping and goes back to the system when freed.
    Returns whether it was set (glibc only)."""
    try:
        libc = ctypes.CDLL(None)
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    return bool(mallopt(_M_MMAP_THRESHOLD, _MMAP_THRESHOLD))


def _load(backend: str):
    _fix_mmap_threshold()
    if backend not in BACKENDS:
        raise ValueError(f"unknown BDD backend {backend!r}; choose one of {', '.join(BACKENDS)}")
    if backend in ("auto", "cudd"):
        try:
            return "cudd", import_dd("dd.cudd")
        except ImportError:
            if backend == "cudd":
                raise
    return "autoref", import_dd("dd.autoref")


def available_backends() -> list:
    """Backends that import on this machine, best first."""
    out = []
    try:
        import_dd("dd.cudd")
        out.append("cudd")
    except ImportError:
        pass
    out.append("autoref")
    return out


def make_manager(backend: str = "auto", reordering: bool = True) -> Manager:
    return Manager(backend, reordering)


def export_dag(bdd, roots: dict, rename=None):
    """Write BDDs as one shared if-then-else DAG without complement edges.

    Returns ``(nodes, refs)``: ``nodes`` a list of ``[var, low, high]``
    (references: 0 false, 1 true, k >= 2 means ``nodes[k - 2]``; children
    come first), ``refs`` maps each root name to its reference.  ``rename``
    maps a BDD variable name to what to write (e.g. ``x@1'`` to
    ``("x@1", True)``).  Iterative: any depth.
    """
    direct = _cudd_direct.direct_of(bdd)
    if direct is not None:
        nodes, refs = direct.export_dag(roots, rename)
        if _cudd_direct.CHECK:
            if (nodes, refs) != _export_dag(bdd, roots, rename):
                raise AssertionError("direct CUDD export_dag differs from dd's walk")
        return nodes, refs
    return _export_dag(bdd, roots, rename)


class DagExport:
    """:func:`export_dag` of BDDs given over time, into one growing DAG.

    Each :meth:`add` walks only the nodes no earlier one met and appends
    them to :attr:`nodes` (children first, as :func:`export_dag` lists
    them); the references it returns point into that list, which only
    grows.  BDDs that share most of their nodes, as the output functions
    of a strategy's goals do, are so walked once between them.  Every BDD
    added is held until this object goes, so that no node met can be freed
    and its pointer given to another node meanwhile.
    """

    def __init__(self, bdd):
        self.bdd = bdd
        self.nodes = []
        self._direct = _cudd_direct.direct_of(bdd)
        self._memo = self._direct.export_memo() if self._direct is not None else {}
        self._held = []
        self._rebuilt = None    # ref -> BDD, where CHECK asks

    def add(self, roots: dict) -> dict:
        """Export ``roots`` (name -> BDD); their references into :attr:`nodes`."""
        self._held.extend(roots.values())
        if self._direct is not None:
            _, refs = self._direct.export_dag(roots, None, self._memo, self.nodes)
        else:
            _, refs = _export_dag(self.bdd, roots, None, self._memo, self.nodes)
        if _cudd_direct.CHECK:
            # Each node rebuilt once, as it is added.
            if self._rebuilt is None:
                self._rebuilt = [self.bdd.false, self.bdd.true]
            rebuilt = self._rebuilt
            for name, lo, hi in self.nodes[len(rebuilt) - 2:]:
                rebuilt.append(self.bdd.ite(self.bdd.var(name), rebuilt[hi], rebuilt[lo]))
            if any(rebuilt[refs[name]] != u for name, u in roots.items()):
                raise AssertionError("DagExport's DAG differs from the BDDs added")
        return refs


def _export_dag(bdd, roots: dict, rename=None, memo=None, nodes=None):
    if memo is None:
        memo, nodes = {}, []
    true, false = bdd.true, bdd.false

    def semantic(u):
        lo, hi = u.low, u.high
        if u.negated:
            lo, hi = ~lo, ~hi
        return lo, hi

    def ref_of(root):
        if root == true:
            return 1
        if root == false:
            return 0
        stack = [root]
        while stack:
            u = stack[-1]
            if u in memo:
                stack.pop()
                continue
            lo, hi = semantic(u)
            pending = [w for w in (lo, hi) if w != true and w != false and w not in memo]
            if pending:
                stack.extend(pending)
                continue
            stack.pop()
            r = lambda w: 1 if w == true else 0 if w == false else memo[w]  # noqa: E731
            name = u.var if rename is None else rename(u.var)
            nodes.append([name, r(lo), r(hi)])
            memo[u] = len(nodes) + 1
        return memo[root]

    refs = {name: ref_of(u) for name, u in roots.items()}
    return nodes, refs


def import_dag(bdd, nodes, var_of=None):
    """Rebuild the BDDs of :func:`export_dag`; returns a list ref -> BDD."""
    out = [bdd.false, bdd.true]
    for name, lo, hi in nodes:
        v = bdd.var(name if var_of is None else var_of(name))
        out.append(bdd.ite(v, out[hi], out[lo]))
    return out
