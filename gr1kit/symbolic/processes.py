"""Forked helper processes of the solver, and how BDDs travel between them.

- :class:`GoalSharer`: a forked process that takes over some goals of a
  solve for its remaining rounds (``SolveOptions(parallel="goals")``).
- :class:`OrderRace`: a forked process that solves the same specification
  from another variable order; the first to finish gives the result
  (``SolveOptions(parallel="orders")``).
- :func:`bdds_in_processes`, :func:`map_in_processes`: per-goal work of
  the strategy relations and of the certificate's output functions in
  forked workers.

BDDs cross as DDDMP files (CUDD's own format, written and read in C, which
names its variables) in a private directory per helper; a constant crosses
as a bool.  A helper whose loss the parent survives asks the kernel to pick
it first when memory runs out (:func:`prefer_for_oom_kill`).  Nothing here
changes a result (``proofs/gr1-fixpoint.md``, section 1 (g) and (h)).
"""
from __future__ import annotations

import os
import queue
import sys

__all__ = ["GoalSharer", "OrderRace", "bdds_in_processes", "map_in_processes",
           "goal_jobs", "no_children", "prefer_for_oom_kill", "MAX_BDD_JOBS"]

MAX_BDD_JOBS = 4
"""A forked process (strategy relations, certificate export) may come to
copy every BDD page it touches, so the default number of them does not
grow with the CPUs beyond this."""


def no_children() -> bool:
    """Whether this process may not fork workers: no ``fork``, or a
    daemonic process (multiprocessing refuses it children; such a process
    has imported multiprocessing)."""
    if not hasattr(os, "fork"):
        return True
    mp = sys.modules.get("multiprocessing")
    return mp is not None and mp.current_process().daemon


def _fork_context():
    """multiprocessing's ``fork`` context.  multiprocessing is imported on
    the first fork: a small solve, which never forks, does without it."""
    import multiprocessing
    return multiprocessing.get_context("fork")


def goal_jobs(jobs: int | None, n: int, big) -> int:
    """Processes for ``n`` per-goal BDD tasks: ``jobs`` if given, else one
    per CPU (at most ``MAX_BDD_JOBS``) when ``big()``, else 1; never more
    than ``n``, and 1 without the ``fork`` start method or in a daemonic
    process (a ``multiprocessing`` pool's worker)."""
    if n < 2 or no_children():
        return 1
    if jobs is None:
        jobs = min(os.cpu_count() or 1, MAX_BDD_JOBS) if big() else 1
    return max(1, min(int(jobs), n))


def prefer_for_oom_kill() -> None:
    """Ask the kernel to pick this process first when the machine runs out
    of memory (Linux's ``oom_score_adj``; elsewhere nothing).  For forked
    helpers whose loss the parent survives (a goal sharer, an order race,
    a strategy worker): racing holds two copies of a game, and the parent
    should not be the one lost."""
    try:
        with open("/proc/self/oom_score_adj", "w") as f:
            f.write("1000")
    except OSError:
        pass


# -- forking, stopping, and BDDs as messages ----------------------------------

def _fork(target, args, tmp, duplex=True):
    """Start a forked daemon process running ``target(its end, this end,
    *args, tmp)`` (it closes this end; a one-way pipe towards this process
    unless ``duplex``), and return ``(this end, process)``.  If it cannot
    start, the pipe is closed, the directory ``tmp`` removed and the error
    raised."""
    ctx = _fork_context()
    conn, child = ctx.Pipe(duplex)
    proc = ctx.Process(target=_helper_main, args=(target, child, conn, *args, tmp),
                       daemon=True)
    try:
        proc.start()
    except BaseException:
        child.close()
        conn.close()
        _remove(tmp)
        raise
    child.close()
    return conn, proc


def _helper_main(target, *args):
    prefer_for_oom_kill()
    target(*args)


def _stop(proc, conn, tmp, ask) -> None:
    """Stop forked process ``proc`` (None: already stopped) and close this
    end of its pipe: with ``ask``, send it ``("stop",)`` and give it a
    second to exit; then terminate it.  Remove its directory ``tmp``."""
    if proc is not None:
        if ask:
            try:
                conn.send(("stop",))
            except (OSError, EOFError, ValueError):
                pass
            proc.join(timeout=1.0)
        if proc.is_alive():
            proc.terminate()
        proc.join()
        conn.close()
    _remove(tmp)


def _remove(tmp) -> None:
    import shutil       # here: a solve that forks no helper does without it
    shutil.rmtree(tmp, ignore_errors=True)


def _private_directory(prefix: str) -> str:
    import tempfile     # here: a solve that forks no helper does without it
    return tempfile.mkdtemp(prefix=prefix)


def _send_error(conn, e) -> None:
    """A forked process's last message: its error, if the pipe still takes it."""
    try:
        conn.send(("error", f"{type(e).__name__}: {e}"))
    except BaseException:  # noqa: BLE001 - exiting anyway
        pass


def _put(bdd, u, path):
    """``u`` as a message: a constant as a bool, else the DDDMP file ``path``."""
    if u == bdd.true or u == bdd.false:
        return u == bdd.true
    bdd.dump(path, [u], filetype="dddmp")
    return path


def _get(bdd, ref):
    """The BDD of message ``ref`` (:func:`_put`), loaded into ``bdd``; its
    file is removed."""
    if isinstance(ref, bool):
        return bdd.true if ref else bdd.false
    u = bdd.load(ref)[0]
    os.unlink(ref)
    return u


def _writer(bdd, tmp, prefix):
    """A function writing a BDD of ``bdd`` as a message (:func:`_put`) into
    ``tmp`` (files ``prefix0.dddmp``, ...), once however often it is sent."""
    names = {}

    def ref(u):
        if u not in names:
            names[u] = _put(bdd, u, os.path.join(tmp, f"{prefix}{len(names)}.dddmp"))
        return names[u]
    return ref


def _loader(bdd):
    """A function loading a message's BDD (:func:`_put`) into ``bdd``, once
    per file however often it is named."""
    loaded = {}

    def get(ref):
        if ref not in loaded:
            loaded[ref] = _get(bdd, ref)
        return loaded[ref]
    return get


def _load_layers(get, layer_refs):
    """Layers ``[(Y, [X ...]) ...]`` of messages, loaded with ``get``."""
    return tuple((get(y), [get(x) for x in xs]) for y, xs in layer_refs)


def _take(ends, side):
    """The next index for ``side`` (0 front, 1 back) of the shared
    ``ends``, or None once the two have met."""
    with ends.get_lock():
        lo, hi = ends[0], ends[1]
        if lo > hi:
            return None
        if side == 0:
            ends[0] = lo + 1
            return lo
        ends[1] = hi - 1
        return hi


# -- a second process sharing the goals ---------------------------------------

class GoalSharer:
    """A forked process (the partner) computing some goals for the rest of a solve.

    Forked at goal ``k`` of a round with ``goals.mine[k:]`` still to do
    (``goals`` is the solver's per-goal memory: its ``run``, ``keep_only``
    and ``layers``): in that round this process takes goals from the front
    of those (:meth:`share`) and the partner from the back (starting with
    the last, its own from the start), until they meet (a shared pair of
    counters), each tightening its own ``Z``; the partner keeps the goals it
    took (:attr:`goals`), with their hints, for the rest of the solve.  Then
    each round :meth:`start_round` sends the round's ``Z`` and
    :meth:`end_round` receives the partner's own tightened ``Z`` (None if it
    failed; the caller then computes its goals).  :meth:`layers` fetches
    the goals' layers at the end.  Messages go through a pipe, BDDs as
    DDDMP files in a private directory.
    """

    def __init__(self, goals, k, z):
        self.k = k
        self.left = list(goals.mine[k:])
        self.goals = []
        self.mgr = goals.game.mgr
        self.tmp = _private_directory("gr1kit-fixpoint-")
        self.alive = True
        self._rounds = 0
        ctx = _fork_context()
        # ends[0]: the next index this process takes; ends[1]: the next the
        # partner takes (counting down).  Done when they cross.  The last
        # goal is the partner's from the start, so that it has one even if
        # this process would be quicker to take them all.
        self.ends = ctx.Array("i", [0, len(self.left) - 2])
        self.conn, self.proc = _fork(_partner_main, (goals, self.left, self.ends, z),
                                     self.tmp)

    def share(self, goals, z, said):
        """This process's side of the round the partner was forked in."""
        taken = []
        while True:
            i = _take(self.ends, 0)
            if i is None:
                break
            j = self.left[i]
            z = goals.run(j, z)
            taken.append(j)
            said(j)
        mine = set(taken)
        self.goals = [j for j in self.left if j not in mine]
        goals.keep_only(goals.mine[:self.k] + taken)
        return z

    def _send(self, msg) -> None:
        try:
            self.conn.send(msg)
        except (OSError, EOFError, ValueError):
            self.close()

    def _receive(self):
        """The next reply, or None when the process failed or died."""
        if self.alive:
            try:
                got = self.conn.recv()
                if got[0] != "error":
                    return got
            except (OSError, EOFError):
                pass
            self.close()
        return None

    def start_round(self, z) -> None:
        if self.alive:
            self._rounds += 1
            path = os.path.join(self.tmp, f"z{self._rounds}.dddmp")
            self._send(("round", _put(self.mgr.bdd, z, path)))

    def end_round(self, iters):
        """The partner's ``Z`` at the end of the round; its iteration counts
        are added to ``iters``."""
        got = self._receive()
        if got is None:
            return None
        _, ref, counts = got
        for key, value in counts.items():
            iters[key] += value
        return _get(self.mgr.bdd, ref)

    def layers(self):
        """Goal -> layers, loaded here; None if the partner failed."""
        if self.alive:
            self._send(("layers",))
        got = self._receive()
        if got is None:
            return None
        get = _loader(self.mgr.bdd)
        with self.mgr.reordering_paused():
            return {j: _load_layers(get, ls) for j, ls in got[1].items()}

    def close(self) -> None:
        """Stop the process (asked first, if still answering) and remove its
        directory."""
        proc, self.proc = self.proc, None
        _stop(proc, self.conn, self.tmp, ask=self.alive)
        self.alive = False


def _partner_main(conn, parent_end, goals, left, ends, z, tmp):
    """The forked side of :class:`GoalSharer`."""
    parent_end.close()
    code = 0
    try:
        bdd = goals.game.mgr.bdd
        goals.iters = {"Y": 0, "X": 0, "goals_reused": 0}
        goals.on_step = None    # the parent reports the progress
        mine = [left[-1]]
        z = goals.run(left[-1], z)
        while True:
            i = _take(ends, 1)
            if i is None:
                break
            z = goals.run(left[i], z)
            mine.append(left[i])
        mine.reverse()
        goals.keep_only(mine)
        rounds = 0
        while True:
            rounds += 1
            counts, goals.iters = goals.iters, {"Y": 0, "X": 0, "goals_reused": 0}
            conn.send(("z", _put(bdd, z, os.path.join(tmp, f"c{rounds}.dddmp")), counts))
            msg = conn.recv()
            if msg[0] != "round":
                break
            z = _get(bdd, msg[1])
            for j in mine:
                z = goals.run(j, z)
        if msg[0] == "layers":
            refs, ref = {}, _writer(bdd, tmp, "l")

            for j, ls in goals.layers().items():
                refs[j] = [(ref(y), [ref(x) for x in xs]) for y, xs in ls]
            conn.send(("layers", refs))
            conn.recv()   # "stop"
    except (EOFError, KeyboardInterrupt):
        code = 1
    except BaseException as e:  # noqa: BLE001 - reported; the parent takes the goals over
        code = 1
        _send_error(conn, e)
    finally:
        os._exit(code)


# -- a second process racing another variable order ---------------------------

class OrderRace:
    """A forked process (the rival) solving the same specification from
    another variable order.

    It runs ``solve()`` (the solver passes a one-process solve in a manager
    of its own, with the variables declared in reverse) and, when done,
    sends ``Z``, the layers (if kept), its variable order and its iteration
    counts back, BDDs as DDDMP files in a private directory.  The parent
    asks for the answer between goals (:meth:`answer`) and, when there is
    one, takes it with :meth:`adopt`.
    """

    def __init__(self, solve):
        self.tmp = _private_directory("gr1kit-rival-")
        self.alive = True
        self.got = None
        self.conn, self.proc = _fork(_rival_main, (solve,), self.tmp, duplex=False)

    def answer(self, wait: bool = False):
        """The rival's answer if it has finished (None while it runs, and
        for good once it failed).  With ``wait``, block until it has one
        (``SolveOptions(wait_for_rival=True)``: tests make the rival win)."""
        if self.got is None and self.alive:
            try:
                if wait or self.conn.poll():
                    got = self.conn.recv()
                    if got[0] == "done":
                        self.got = got
                    else:
                        self.close()
            except (OSError, EOFError):
                self.close()
        return self.got

    def adopt(self, game):
        """``(Z, layers or None, iteration counts)`` of the answer, loaded
        into ``game``'s manager after it takes on the rival's order."""
        _, z_ref, layer_refs, order, counts = self.got
        mgr = game.mgr
        bdd = mgr.bdd
        if sorted(order) == sorted(bdd.vars):
            mgr._mod.reorder(bdd, {v: k for k, v in enumerate(order)})
        get = _loader(bdd)
        with mgr.reordering_paused():
            z = get(z_ref)
            layers = None
            if layer_refs is not None:
                layers = tuple(_load_layers(get, ls) for ls in layer_refs)
        return z, layers, counts

    def close(self) -> None:
        """Stop the process (if still running) and remove its directory."""
        proc, self.proc = self.proc, None
        _stop(proc, self.conn, self.tmp, ask=False)
        self.alive = False


def _rival_main(conn, parent_end, solve, tmp):
    """The forked side of :class:`OrderRace`."""
    parent_end.close()
    code = 0
    try:
        sol = solve()
        bdd = sol.game.mgr.bdd
        ref = _writer(bdd, tmp, "r")
        layers = None
        if sol.layers is not None:
            layers = [[(ref(y), [ref(x) for x in xs]) for y, xs in ls] for ls in sol.layers]
        order = sorted(bdd.vars, key=bdd.level_of_var)
        counts = {k: v for k, v in sol.iterations.items() if k != "processes"}
        conn.send(("done", ref(sol.winning), layers, order, counts))
    except BaseException as e:  # noqa: BLE001 - reported; the parent goes on alone
        code = 1
        _send_error(conn, e)
    finally:
        os._exit(code)


# -- per-goal workers ----------------------------------------------------------

def bdds_in_processes(bdd, n: int, compute, jobs: int, done=None) -> list:
    """``[compute(j) for j in range(n)]``, BDDs of ``bdd``, computed in this
    process and ``jobs - 1`` forked ones sharing a goal counter.

    A forked worker writes each BDD it computes to a DDDMP file (a constant
    is sent as such) and reports its index; any index whose BDD did not
    arrive (a worker that failed or died) is computed here after the others,
    so the result is the same functions as in one process.  ``done(k)`` is
    called after each BDD this process computes or receives, ``k`` counting
    them.
    """
    done = done or (lambda k: None)
    ctx = _fork_context()
    counter = ctx.Value("i", 0)
    finished = ctx.Queue()
    out = [None] * n

    def take():
        with counter.get_lock():
            j = counter.value
            counter.value = j + 1
        return j

    import tempfile
    with tempfile.TemporaryDirectory(prefix="gr1kit-strategy-") as tmp:
        def work():
            prefer_for_oom_kill()
            code = 0
            try:
                j = take()
                while j < n:
                    u = compute(j)
                    if u == bdd.false or u == bdd.true:
                        finished.put((j, u == bdd.true))
                    else:
                        path = os.path.join(tmp, f"goal{j}.dddmp")
                        bdd.dump(path, [u], filetype="dddmp")
                        finished.put((j, path))
                    j = take()
            except BaseException:  # this process computes the goals left
                code = 1
            finally:
                finished.close()
                finished.join_thread()
            os._exit(code)

        procs = [ctx.Process(target=work, daemon=True) for _ in range(jobs - 1)]
        try:
            for p in procs:
                p.start()
            k = 0
            j = take()
            while j < n:
                out[j] = compute(j)
                k += 1
                done(k)
                j = take()
            while any(u is None for u in out):
                try:
                    j, got = finished.get(timeout=0.5)
                except queue.Empty:
                    if not any(p.is_alive() for p in procs) and finished.empty():
                        break
                    continue
                if isinstance(got, bool):
                    out[j] = bdd.true if got else bdd.false
                else:
                    out[j] = bdd.load(got)[0]
                    os.unlink(got)
                k += 1
                done(k)
        finally:
            for p in procs:
                if p.is_alive():
                    p.terminate()
                p.join()
    for j in range(n):
        if out[j] is None:  # a forked worker failed or died
            out[j] = compute(j)
    return out


_FORKED_TASK = None   # the function a forked pool worker inherits (never pickled)


def _run_forked_task(j):
    return _FORKED_TASK(j)


def map_in_processes(fn, n: int, jobs: int):
    """Yield ``fn(j)`` for ``j`` in ``range(n)``, in the order they finish,
    from a pool of ``jobs`` forked workers that inherit ``fn`` (so it need
    not pickle; its results must).  The workers keep the default
    out-of-memory score: a pool whose worker is killed waits for it for
    ever, so there losing this process is the better failure."""
    global _FORKED_TASK
    _FORKED_TASK = fn
    try:
        ctx = _fork_context()
        with ctx.Pool(jobs) as pool:
            yield from pool.imap_unordered(_run_forked_task, range(n))
    finally:
        _FORKED_TASK = None
