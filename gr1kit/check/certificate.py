"""Verify a symbolic certificate (``docs/formats/certificate.md``) with z3.

A certificate is an invariant ``Z``, per sys goal ``j`` an output function
``out_j(x, y, x')`` for every sys bit and rank layers ``y_r`` / ``x_r[i]``,
all as one shared if-then-else DAG over bits.  It defines a strategy
(memory: the goal ``j``; answer: ``y' = out_j(x, y, x')``; the goal moves
on to ``j + 1`` when ``J_j`` holds on the step) and this module proves with
z3, without enumerating anything, that this strategy wins:

``initial``
    robotics: ``types & env_init & sys_init -> Z``; standard: with the
    certificate's ``initial`` map ``y = init(x)``,
    ``types(x) & env_init(x, y) -> types(y) & sys_init(x, y) & Z(x, y)``;
    without it, z3 decides ``forall x. exists y`` with a quantifier.
``well-formed``, ``safety``, ``completeness`` (per goal ``j``)
    for every ``s`` in ``Z`` (in range) and every ``x'`` allowed by env
    safety (in range), with ``s' = (x', out_j(s, x'))``: ``s'`` is in range,
    meets every sys safety conjunct, and is in ``Z`` (closure: the strategy
    always has an answer).
``liveness`` (per goal ``j``)
    with ``r`` the least layer holding ``s`` and ``i`` the least index with
    ``s`` in ``x_r[i]``: ``J_j(s, s')``, or ``s'`` in ``y_(r-1)`` (the rank
    decreases), or ``not E_i(s, s')`` and ``s'`` in ``x_r[i]`` and in
    ``y_r`` (the rank stays, the env-justice index does not grow, and env
    liveness ``i`` is violated).

``proofs/certificate.md`` argues why these imply that every admissible run
satisfies the specification.  Every obligation is one satisfiability query
of z3 on "hypotheses and not conclusion", on one incremental solver per
goal; the DAG is translated node by node so its size is preserved (no
BDD-to-formula blow-up), and a failing safety query is split conjunct by
conjunct to name every violated conjunct.
"""
from __future__ import annotations

import multiprocessing
import os
import time

import z3

from ..errors import SchemaError
from ..logic.ast import top_conjuncts
from ..logic.printer import to_text
from ..logic.semantics import SEMANTICS
from ._solving import is_sat
from .z3_encoding import BitEncoding, int_width
from .explicit import resolve_semantics
from .journal import Journal, check_key
from .result import CheckResult, ConjunctRef, Failure, StateView, conjunct_ref
from .strategy_io import _json_type, _need, check_variables, load_json_document

__all__ = ["verify_certificate", "Certificate", "read_certificate"]


class Certificate:
    """A parsed certificate: bits, nodes and roots (references).

    Attributes
    ----------
    semantics : str or None
    bits : dict
        Variable name -> list of bit names.
    bit_owner : dict
        Bit name -> (variable, owner).
    nodes : list of tuple
        ``(bit, primed, low, high)``.
    invariant : int
    initial : dict or None
        Sys bit -> reference (function of unprimed env bits).
    goals : list of dict
        ``{"layers": [(y, [x_i ...]), ...], "outputs": {bit: ref}}``.
    """

    def __init__(self, semantics, bits, bit_owner, nodes, invariant, initial, goals):
        self.semantics = semantics
        self.bits = bits
        self.bit_owner = bit_owner
        self.nodes = nodes
        self.invariant = invariant
        self.initial = initial
        self.goals = goals


def read_certificate(source, spec) -> Certificate:
    """Parse and structurally validate a certificate for ``spec``.

    Raises
    ------
    SchemaError
        With the JSON path of the first problem.
    """
    doc, file = load_json_document(source, "certificate")
    if doc.get("format") != "gr1kit-certificate":
        raise SchemaError(f"$.format: expected 'gr1kit-certificate',"
                          f" got {doc.get('format')!r}", file)
    if _need(doc, "version", (int,), "$", file) != 1:
        raise SchemaError(f"$.version: this gr1kit reads version 1, got {doc['version']}",
                          file)
    sem = doc.get("semantics")
    if sem is not None and sem not in SEMANTICS:
        raise SchemaError(f"$.semantics: expected one of {', '.join(SEMANTICS)}, got {sem!r}",
                          file)
    check_variables(doc, spec, file)
    given = doc.get("bits", {})
    if not isinstance(given, dict):
        raise SchemaError(f"$.bits: expected an object, got {_json_type(given)}", file)
    bits, owner = {}, {}
    for v in spec.variables:
        want = 1 if v.is_bool else int_width(v.lo, v.hi)
        names = given.get(v.name)
        if names is None:
            names = [v.name] if v.is_bool else [f"{v.name}@{k}" for k in range(want)]
        if not isinstance(names, list) or not all(isinstance(b, str) for b in names):
            raise SchemaError(f"$.bits.{v.name}: expected an array of bit names", file)
        if len(names) != want:
            raise SchemaError(f"$.bits.{v.name}: {v.describe()} has {want} bit(s),"
                              f" not {len(names)}", file)
        for b in names:
            if b in owner:
                raise SchemaError(f"$.bits.{v.name}: bit name {b!r} is used twice", file)
            owner[b] = (v.name, v.owner)
        bits[v.name] = names
    extra = [k for k in given if k not in bits]
    if extra:
        raise SchemaError(f"$.bits.{extra[0]}: not a variable of the specification", file)
    raw = _need(doc, "nodes", (list,), "$", file)
    nodes = []
    for k, nd in enumerate(raw):
        p = f"$.nodes[{k}]"
        if not (isinstance(nd, list) and len(nd) == 4):
            raise SchemaError(f"{p}: expected [bit, primed, low, high]", file)
        b, primed, lo, hi = nd
        if b not in owner:
            raise SchemaError(f"{p}[0]: unknown bit {b!r}", file)
        if not isinstance(primed, bool):
            raise SchemaError(f"{p}[1]: expected a Boolean, got {_json_type(primed)}", file)
        for m, r in ((2, lo), (3, hi)):
            if not _is_ref(r) or r >= k + 2:
                raise SchemaError(f"{p}[{m}]: expected a reference to an earlier node"
                                  f" (0, 1 or 2..{k + 1}), got {r!r}", file)
        nodes.append((b, primed, lo, hi))
    top = len(nodes) + 2

    def ref(val, path):
        if not _is_ref(val) or val >= top:
            raise SchemaError(f"{path}: expected a node reference 0..{top - 1},"
                              f" got {val!r}", file)
        return val

    invariant = ref(doc.get("invariant"), "$.invariant")
    sys_bits = [b for v in spec.sys_vars for b in bits[v.name]]

    def bitmap(obj, path):
        if not isinstance(obj, dict):
            raise SchemaError(f"{path}: expected an object, got {_json_type(obj)}", file)
        for b in sys_bits:
            if b not in obj:
                raise SchemaError(f"{path}: missing sys bit {b!r}", file)
        for b in obj:
            if b not in sys_bits:
                raise SchemaError(f"{path}.{b}: not a sys bit", file)
        return {b: ref(obj[b], f"{path}.{b}") for b in sys_bits}

    initial = doc.get("initial")
    if initial is not None:
        initial = bitmap(initial, "$.initial")
    goals = []
    for j, g in enumerate(_need(doc, "goals", (list,), "$", file)):
        p = f"$.goals[{j}]"
        if not isinstance(g, dict):
            raise SchemaError(f"{p}: expected an object", file)
        layers = []
        for r, lay in enumerate(_need(g, "layers", (list,), p, file)):
            q = f"{p}.layers[{r}]"
            if not isinstance(lay, dict):
                raise SchemaError(f"{q}: expected an object", file)
            y = ref(lay.get("y"), f"{q}.y")
            xs = _need(lay, "x", (list,), q, file)
            layers.append((y, [ref(x, f"{q}.x[{i}]") for i, x in enumerate(xs)]))
        outputs = bitmap(_need(g, "outputs", (dict,), p, file), f"{p}.outputs")
        goals.append({"layers": layers, "outputs": outputs})
    return Certificate(sem, bits, owner, nodes, invariant, initial, goals)


def _clip(text: str, width: int = 80) -> str:
    return text if len(text) <= width else text[:width - 3] + "..."


def _duration(seconds: float) -> str:
    """``seconds`` for a person: "40 s", "12 min", "2 h 5 min".

    >>> _duration(39.6), _duration(725), _duration(7500)
    ('40 s', '12 min', '2 h 5 min')
    """
    if seconds < 60:
        return f"{seconds:.0f} s"
    minutes = round(seconds / 60)
    if minutes < 60:
        return f"{minutes} min"
    return f"{minutes // 60} h {minutes % 60} min"


def _is_ref(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def verify_certificate(spec, certificate, semantics: str | None = None, *,
                       max_failures: int = 10, extra=None, jobs: int | None = None,
                       progress=None, journal=None) -> CheckResult:
    """Prove with z3 that a certificate's strategy wins ``spec``.

    Parameters
    ----------
    spec : GR1Spec
    certificate : dict, str, path or Certificate
    semantics : {"standard", "robotics"}, optional
        Default: the certificate's, else standard.
    max_failures : int
        Failures listed per obligation.
    extra : ExtraObligations, optional
        Its ``initial`` valuations must lie in the invariant (the goal
        order is not used: a certificate's goals are the spec's order).
    jobs : int, optional
        Goals checked in this many processes at once (each goal's queries
        are independent of the others').  Default: one per CPU when the
        certificate has at least ``PARALLEL_NODES`` nodes and more than one
        goal, else 1.  Needs the ``fork`` start method; without it, 1.
    progress : callable, optional
        Called as ``progress(message)`` after each goal.
    journal : str or path, optional
        A journal file (``gr1kit.check.journal``): each goal verified is
        written to it when done, and the goals it already records for this
        check (same specification, certificate and checker) are not
        checked again.  Created if missing.

    Returns
    -------
    CheckResult
        ``kind="certificate"``.

    Raises
    ------
    SchemaError
        A malformed certificate (exit 2).
    InputError
        ``journal`` is not a journal of this check, or cannot be written.
    """
    cert = certificate if isinstance(certificate, Certificate) \
        else read_certificate(certificate, spec)
    sem = resolve_semantics(semantics, cert.semantics)
    if jobs is None:
        jobs = (os.cpu_count() or 1) if len(cert.nodes) >= PARALLEL_NODES else 1
    if "fork" not in multiprocessing.get_all_start_methods() \
            or multiprocessing.current_process().daemon:  # a pool worker has no children
        jobs = 1
    jobs = max(1, min(int(jobs), len(cert.goals)))
    chk = _CertChecker(spec, cert, sem, max_failures, extra, jobs, progress)
    if journal is not None:
        chk.journal = chk.timed("journal", lambda: Journal(
            journal, check_key(spec, cert), len(cert.goals), spec.name))
    return chk.run()


PARALLEL_NODES = 4_000
"""Certificates with fewer nodes are checked in one process by default: below,
a fork and the workers' own z3 contexts cost more than the second process
saves."""

_FORKED = None  # the checker a forked worker inherits (see _CertChecker.run_goals)


def _goal_in_worker(j):
    return _goal_in_worker_state(_FORKED, j)


def _goal_in_worker_state(chk, j):
    """Check goal ``j`` on ``chk`` with fresh counters; return what it found.

    Run in a forked worker (``_FORKED``) or, with one process, in place:
    the caller merges the returned failures and counts back.
    """
    keep = chk.failures, chk.omitted, chk.queries, chk.z3_seconds
    chk.failures = {o: [] for o in chk.failures}
    chk.omitted = chk.queries = 0
    chk.z3_seconds = {}
    t = time.perf_counter()
    try:
        chk.check_goal(j)
        return (j, chk.failures, chk.omitted, chk.queries, chk.z3_seconds,
                time.perf_counter() - t)
    finally:
        chk.failures, chk.omitted, chk.queries, chk.z3_seconds = keep


class _CertChecker:
    def __init__(self, spec, cert, semantics, max_failures, extra, jobs=1, progress=None):
        self.jobs = jobs
        self.progress = progress
        self.z3_seconds = {}
        self.spec = spec
        self.cert = cert
        self.semantics = semantics
        self.max_failures = max_failures
        self.extra = extra
        self.enc = BitEncoding(spec, cert.bits)
        self.failures = {o: [] for o in ("initial", "safety", "completeness",
                                         "liveness", "well-formed")}
        self.omitted = 0
        self.queries = 0
        self.timings = []
        self.journal = None
        self.reused = ()      # goals an earlier run verified (journal)

    # ------------------------------------------------------------ the DAG
    def build_nodes(self):
        """z3 expressions of all nodes, now and shifted to the next state.

        ``cur[k]`` reads bits as written; ``nxt[k]`` reads every unprimed
        bit as primed (defined only for nodes without primed bits, the
        sets).  Flags per node: reads a primed bit, a primed sys bit, an
        unprimed sys bit.
        """
        ctx = z3.main_ctx()
        enc, owner = self.enc, self.cert.bit_owner
        f, t = z3.BoolVal(False), z3.BoolVal(True)
        cur, nxt = [f, t], [f, t]
        primed_any, primed_sys, unprimed_sys = [False, False], [False, False], [False, False]
        mk = z3.Z3_mk_ite
        for (b, primed, lo, hi) in self.cert.nodes:
            is_sys = owner[b][1] == "sys"
            primed_any.append(primed or primed_any[lo] or primed_any[hi])
            primed_sys.append((primed and is_sys) or primed_sys[lo] or primed_sys[hi])
            unprimed_sys.append((not primed and is_sys) or unprimed_sys[lo]
                                or unprimed_sys[hi])
            c = enc.bit(b, primed)
            cur.append(z3.BoolRef(mk(ctx.ref(), c.as_ast(), cur[hi].as_ast(),
                                     cur[lo].as_ast()), ctx))
            if primed_any[-1]:
                nxt.append(None)
            else:
                c2 = enc.bit(b, True)
                nxt.append(z3.BoolRef(mk(ctx.ref(), c2.as_ast(), nxt[hi].as_ast(),
                                         nxt[lo].as_ast()), ctx))
        self.cur, self.nxt = cur, nxt
        self.primed_any, self.primed_sys, self.unprimed_sys = primed_any, primed_sys, unprimed_sys

    def fail(self, obligation, message, states=(), input=None, conjuncts=()):
        self.keep(Failure(obligation, message, tuple(states), input, None,
                          tuple(c if isinstance(c, ConjunctRef) else conjunct_ref(c)
                                for c in conjuncts)))

    def keep(self, failure) -> None:
        """List ``failure``, or count it as omitted past ``max_failures``."""
        bucket = self.failures[failure.obligation]
        if len(bucket) >= self.max_failures:
            self.omitted += 1
        else:
            bucket.append(failure)

    def decode(self, model, primed, owners=("env", "sys")):
        """The valuation of the state in ``model`` (bits decoded to values)."""
        out = []
        for v in self.spec.variables:
            if v.owner not in owners:
                continue
            bs = [z3.is_true(model.eval(self.enc.bit(b, primed), model_completion=True))
                  for b in self.cert.bits[v.name]]
            if v.is_bool:
                out.append((v.name, bs[0]))
            else:
                out.append((v.name, v.lo + sum(1 << k for k, x in enumerate(bs) if x)))
        return tuple(out)

    def timed(self, name, fn):
        t = time.perf_counter()
        out = fn()
        self.timings.append((name, time.perf_counter() - t))
        return out

    # ------------------------------------------------------------- checking
    def run(self) -> CheckResult:
        self.timed("translate", self.build_nodes)
        n_sys = len(self.spec.sys_liveness)
        n_env = len(self.spec.env_liveness)
        ok_shape = self.timed("shape", lambda: self.check_shape(max(1, n_sys), max(1, n_env)))
        if ok_shape:
            self.timed("initial", self.check_initial)
            self.timed("goals", self.run_goals)
        failures = tuple(f for o in self.failures.values() for f in o)
        layers = sum(len(g["layers"]) for g in self.cert.goals)
        stats = (("nodes", len(self.cert.nodes)), ("goals", len(self.cert.goals)),
                 ("layers", layers), ("z3 queries", self.queries), ("jobs", self.jobs))
        journal = None
        if self.journal is not None:
            journal = {"path": self.journal.path, "goals_from_journal": list(self.reused),
                       "goals_recorded": sorted(set(self.journal.done) - set(self.reused))}
        return CheckResult(ok=not failures and not self.omitted, kind="certificate",
                           journal=journal,
                           semantics=self.semantics, failures=failures,
                           omitted=self.omitted,
                           checked=("initial", "safety", "completeness", "liveness",
                                    "well-formed"),
                           stats=stats, timings=tuple(self.timings),
                           z3_seconds=tuple(sorted(self.z3_seconds.items())))

    def run_goals(self) -> None:
        """Obligations 2-4 of every goal, in ``self.jobs`` processes.

        With a journal, the goals it records are skipped and every goal
        verified here is recorded as soon as its result is in.
        """
        n = len(self.cert.goals)
        say = self.progress or (lambda msg: None)
        self.reused = tuple(sorted(self.journal.done)) if self.journal is not None else ()
        todo = [j for j in range(n) if j not in self.reused]
        first = len(self.reused)
        from_journal = f", {first} from the journal" if first else ""

        results = []
        start = time.perf_counter()

        def finished(got):
            results.append(got)
            j, failures, omitted, queries, z3s, seconds = got
            if self.journal is not None and not omitted and not any(failures.values()):
                self.journal.record(j, queries, z3s, seconds)
            left = len(todo) - len(results)
            eta = ""
            if left:
                rate = len(results) / max(time.perf_counter() - start, 1e-9)
                eta = f"; about {_duration(left / rate)} left"
            return eta

        if self.jobs <= 1 or len(todo) <= 1:
            for k, j in enumerate(todo):
                eta = finished(_goal_in_worker_state(self, j))
                say(f"certificate: goal {first + k + 1}/{n} checked{from_journal}{eta}")
        else:
            global _FORKED
            # Workers are forked with this checker (its z3 DAG included) as
            # their state; nothing is pickled but goal numbers and failures.
            _FORKED = self
            try:
                ctx = multiprocessing.get_context("fork")
                with ctx.Pool(min(self.jobs, len(todo))) as pool:
                    for k, got in enumerate(pool.imap_unordered(_goal_in_worker, todo)):
                        eta = finished(got)
                        say(f"certificate: goal {first + k + 1}/{n} checked"
                            f" ({self.jobs} processes{from_journal}){eta}")
            finally:
                _FORKED = None
        # Merged in goal order, whatever order the workers answered in, so
        # that the failures listed are the same with any number of processes.
        for j, failures, omitted, queries, z3s, _ in sorted(results, key=lambda t: t[0]):
            self.omitted += omitted
            self.queries += queries
            for name, secs in z3s.items():
                self.z3_seconds[name] = self.z3_seconds.get(name, 0.0) + secs
            for fs in failures.values():
                for f in fs:
                    self.keep(f)

    def check_shape(self, n_goals, n_just) -> bool:
        cert = self.cert
        ok = True
        if len(cert.goals) != n_goals:
            self.fail("well-formed", f"certificate has {len(cert.goals)} goals, the"
                      f" specification {n_goals} (max(1, number of sys liveness conjuncts))")
            return False
        sets = [("invariant", cert.invariant)]
        for j, g in enumerate(cert.goals):
            for r, (y, xs) in enumerate(g["layers"]):
                sets.append((f"goals[{j}].layers[{r}].y", y))
                if len(xs) != n_just:
                    self.fail("well-formed", f"goals[{j}].layers[{r}].x has {len(xs)} entries,"
                              f" not {n_just} (max(1, number of env liveness conjuncts))")
                    ok = False
                sets.extend((f"goals[{j}].layers[{r}].x[{i}]", x) for i, x in enumerate(xs))
            for b, u in g["outputs"].items():
                if self.primed_sys[u]:
                    self.fail("well-formed", f"goals[{j}].outputs.{b} reads a primed sys bit;"
                              " outputs may read the current state and the next env input only")
                    ok = False
        for name, u in sets:
            if self.primed_any[u]:
                self.fail("well-formed", f"{name} reads a primed bit; sets of states are"
                          " over unprimed bits")
                ok = False
        if cert.initial is not None:
            for b, u in cert.initial.items():
                if self.primed_any[u] or self.unprimed_sys[u]:
                    self.fail("well-formed", f"initial.{b} must read unprimed env bits only")
                    ok = False
        return ok

    def safety_claims(self):
        """``(conjunct, part, z3 expression)`` per top-level conjunct ``part``
        of each sys safety conjunct (a slugsin section is often one big
        conjunction); ``part`` is None when the conjunct is not one."""
        out = []
        for c in self.spec.sys_safety:
            parts = top_conjuncts(c.formula)
            for f in parts:
                out.append((c, f if len(parts) > 1 else None, self.enc.formula(f)))
        return out

    def spec_exprs(self, part):
        return [(c, self.enc.formula(c.formula)) for c in self.spec.part(part)]

    def check_initial(self) -> None:
        enc, cert = self.enc, self.cert
        env_init = self.spec_exprs("env_init")
        sys_init = self.spec_exprs("sys_init")
        inv = self.cur[cert.invariant]
        for k, want in enumerate(self.extra.initial if self.extra else ()):
            s = z3.Solver()
            s.add(*self._state_equals(want, primed=False))
            s.add(z3.Not(inv))
            self.queries += 1
            if is_sat(s):
                self.fail("initial", f"required initial state (extra obligation {k}) is not"
                          " in the invariant",
                          [StateView(None, None, tuple((v.name, want[v.name])
                                                       for v in self.spec.variables))])
        s = z3.Solver()
        s.add(enc.types("env"))
        s.add(*[e for _, e in env_init])
        if self.semantics == "robotics":
            s.add(enc.types("sys"))
            s.add(*[e for _, e in sys_init])
            s.add(z3.Not(inv))
            self.queries += 1
            if is_sat(s):
                m = s.model()
                self.fail("initial", "a state meeting env init and sys init is outside the"
                          " invariant (robotics semantics)",
                          [StateView(None, None, self.decode(m, False))],
                          conjuncts=[c for c, _ in env_init + sys_init])
            return
        concl = [enc.types("sys")] + [e for _, e in sys_init] + [inv]
        if cert.initial is not None:
            for b, u in cert.initial.items():
                s.add(enc.bit(b) == self.cur[u])
            s.add(z3.Not(z3.And(*concl)))
            self.queries += 1
            if is_sat(s):
                m = s.model()
                viol = [c for c, e in sys_init if z3.is_false(m.eval(e, model_completion=True))]
                self.fail("initial", "the certificate's initial choice for an env valuation"
                          " allowed by env init violates sys init, the ranges or the invariant",
                          [StateView(None, None, self.decode(m, False))],
                          conjuncts=viol or [c for c, _ in env_init])
            return
        # No initial map: forall x. (exists y. env_init) -> exists y. (env_init -> concl).
        sys_bits = [enc.bit(b) for v in self.spec.sys_vars for b in cert.bits[v.name]]
        s = z3.Solver()
        s.add(enc.types("env"))
        s.add(z3.Exists(sys_bits, z3.And(enc.types("sys"), *[e for _, e in env_init]))
              if sys_bits else z3.And(*[e for _, e in env_init]))
        good = z3.And(enc.types("sys"),
                      z3.Implies(z3.And(*[e for _, e in env_init]), z3.And(*concl)))
        s.add(z3.Not(z3.Exists(sys_bits, good)) if sys_bits else z3.Not(good))
        self.queries += 1
        if is_sat(s):
            m = s.model()
            self.fail("initial", "an env valuation allowed by env init has no sys valuation"
                      " meeting sys init inside the invariant (standard semantics)",
                      input=self.decode(m, False, ("env",)),
                      conjuncts=[c for c, _ in env_init + sys_init])

    def _state_equals(self, valuation, primed):
        out = []
        for v in self.spec.variables:
            x = valuation[v.name]
            bs = self.enc.var_bits(v.name, primed)
            if v.is_bool:
                out.append(bs[0] == bool(x))
            else:
                u = x - v.lo
                out.extend(b == bool((u >> k) & 1) for k, b in enumerate(bs))
        return out

    def check_goal(self, j) -> None:
        """Obligations 2-4 for goal ``j`` on one incremental solver."""
        enc, cert, spec = self.enc, self.cert, self.spec
        goal = cert.goals[j]
        cur, nxt = self.cur, self.nxt
        # One incremental solver per goal: the hypotheses H_j are asserted once
        # and each claim is refuted under its own assumption literal, so clauses
        # learnt about the DAG carry over from claim to claim.  Everything is
        # Boolean or bit-vector, so the finite-domain solver applies.
        s = z3.SolverFor("QF_FD")
        s.add(enc.types(), cur[cert.invariant])
        s.add(enc.types("env", primed=True))
        env_safety = self.spec_exprs("env_safety")
        s.add(*[e for _, e in env_safety])
        for b, u in goal["outputs"].items():
            s.add(enc.bit(b, True) == cur[u])

        def query(claim, obligation):
            self.queries += 1
            lit = z3.Bool(f"__claim_{j}_{self.queries}")
            s.add(z3.Implies(lit, z3.Not(claim)))
            t = time.perf_counter()
            got = is_sat(s, lit)
            self.z3_seconds[obligation] = (self.z3_seconds.get(obligation, 0.0)
                                           + time.perf_counter() - t)
            return s.model() if got else None

        def views(m):
            return [StateView(None, j, self.decode(m, False)),
                    StateView(None, None, self.decode(m, True))]

        m = query(enc.types("sys", primed=True), "well-formed")
        if m is not None:
            self.fail("well-formed", f"goal {j}: the strategy answers with a value out of range",
                      views(m), input=self.decode(m, True, ("env",)))
        # Sys safety conjunct by conjunct: each z3 query stays small, and
        # each violated conjunct is found and named with its own step.
        for c, part, e in self.safety_claims():
            m = query(e, "safety")
            if m is not None:
                what = c.id if part is None else f"{c.id} (its part {_clip(to_text(part))})"
                self.fail("safety", f"goal {j}: a step of the strategy from the invariant"
                          f" violates sys safety {what}", views(m),
                          input=self.decode(m, True, ("env",)), conjuncts=[c])
        m = query(nxt[cert.invariant], "completeness")
        if m is not None:
            self.fail("completeness", f"goal {j}: a step of the strategy leaves the invariant"
                      " (the invariant is not closed)", views(m),
                      input=self.decode(m, True, ("env",)))
        else:
            # (C) holds for this goal, so H_j implies Z(s'): the progress claim
            # may assume it (proofs/certificate.md), which lets the solver give
            # the layers simplified against Z.
            s.add(nxt[cert.invariant])
        # Progress.
        sys_live = spec.sys_liveness
        j_conj = sys_live[j] if sys_live else None
        reach = enc.formula(j_conj.formula) if j_conj is not None else z3.BoolVal(True)
        env_live = [enc.formula(c.formula) for c in spec.env_liveness] or [z3.BoolVal(True)]
        cases = [reach]
        none_before = z3.BoolVal(True)
        for r, (y, xs) in enumerate(goal["layers"]):
            rank_r = z3.And(none_before, cur[y])
            stay = []
            if r > 0:
                stay.append(nxt[goal["layers"][r - 1][0]])
            none_lower = z3.BoolVal(True)
            for i, x in enumerate(xs):
                least = z3.And(none_lower, cur[x])
                stay.append(z3.And(least, z3.Not(env_live[i]), nxt[x], nxt[y]))
                none_lower = z3.And(none_lower, z3.Not(cur[x]))
            cases.append(z3.And(rank_r, z3.Or(*stay)) if stay else z3.BoolVal(False))
            none_before = z3.And(none_before, z3.Not(cur[y]))
        m = query(z3.Or(*cases), "liveness")
        if m is not None:
            rank = next((r for r, (y, _) in enumerate(goal["layers"])
                         if z3.is_true(m.eval(cur[y], model_completion=True))), None)
            where = f"rank {rank}" if rank is not None else "no rank layer"
            self.fail("liveness", f"goal {j}: a step from a state of {where} neither meets the"
                      " goal, nor lowers the rank, nor stays in an env-justice layer while"
                      " violating its env liveness", views(m),
                      input=self.decode(m, True, ("env",)),
                      conjuncts=([j_conj] if j_conj is not None else [])
                      + list(spec.env_liveness))
