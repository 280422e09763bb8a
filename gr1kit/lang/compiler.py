"""Structured English -> GR(1) specification.

:func:`compile_program` turns a parsed :class:`~gr1kit.lang.parser.Program`
into a :class:`CompiledTask`: the :class:`~gr1kit.logic.spec.GR1Spec` with a
source (file, line, column, sentence) on every conjunct, the groups, the
re-synthesis triggers (which sensor adds to which group, paper Sec. IV-B)
and everything :func:`recompile` needs to rebuild the specification for a
changed map, groups, initial state or goal order (paper Algorithms 1, 2).

The translation follows LTLMoP's ``parseEnglishToLTL.writeSpec`` sentence by
sentence (see ``docs/structured-english.md`` for the table):

* a safety requirement ("always", "do", "always not") primes every
  proposition and belongs to the environment when it only names sensors;
* a liveness requirement ("visit", "go to", "infinitely often") is not
  primed and belongs to whoever owns its first proposition;
* in a condition, present tense ("you are sensing", "you are in") adds next
  in safety, past tense ("you were in", "you sensed") does not, nor does
  any tense in liveness; "start of p" is ``!p & p'``, "end of p" is
  ``p & !p'``;
* "any G" is the disjunction of G's regions, "all G" in a requirement one
  conjunct per region (and a conjunction in a condition);
* "p is set on A and reset on B", "p is toggled when E", "... at least
  once", "after each time C, visit R" are LTLMoP's memory macros.

The compiler knows proposition names and an adjacency relation
(:class:`Topology`), never geometry.
"""
from __future__ import annotations

import difflib
import itertools
from dataclasses import dataclass, field, replace
from typing import Mapping, Sequence

from lark import Token, Tree

from ..errors import SpecSemanticError
from ..logic.ast import (FALSE, TRUE, Const, Iff, Implies, Var, conj, disj, neg,
                         prime)
from ..logic.spec import Conjunct, Exploration, GR1Spec, Source, Variable, validate_spec
from .locations import ENCODINGS, make_encoding
from .model import (EXPLORATION_ORDERS, CompiledTask, CompileOptions, InitialState,
                    ResynthesisTrigger, Topology, Vocabulary, var_name)
from .parser import Program, Sentence, locative_name, parse_program

__all__ = ["compile_program", "compile_english", "RESYNTHESIZE"]

#: The variable of the special action "re-synthesize" (paper Sec. V-A).
RESYNTHESIZE = "re_synthesize"

# ------------------------------------------------------------------ helpers

def _kw(tok) -> str:
    return str(tok).lower()


def _simplify_and(*xs):
    xs = [x for x in xs if x != TRUE]
    if any(x == FALSE for x in xs):
        return FALSE
    return conj(*xs)


def _simplify_or(*xs):
    xs = [x for x in xs if x != FALSE]
    if any(x == TRUE for x in xs):
        return TRUE
    return disj(*xs)


_SAFETY = ("env_safety", "sys_safety")
_LIVE = ("env_liveness", "sys_liveness")


class _Compiler:
    def __init__(self, program: Program, vocab: Vocabulary, topo: Topology,
                 options: CompileOptions, group_overrides: Mapping | None = None,
                 initial_state: InitialState | None = None):
        self.program = program
        self.file = program.file
        self.vocab = vocab
        self.topo = topo
        self.options = options
        self.group_overrides = dict(group_overrides or {})
        self.initial_state = initial_state
        if options.encoding not in ENCODINGS:
            raise SpecSemanticError(f"unknown region encoding {options.encoding!r};"
                                    f" expected one of {', '.join(ENCODINGS)}", self.file)
        if options.exploration not in EXPLORATION_ORDERS:
            raise SpecSemanticError(f"unknown exploration order {options.exploration!r};"
                                    " expected dfs or bfs", self.file)
        self.kind = {}
        for kind, words in (("sensor", vocab.sensors), ("action", vocab.actions),
                            ("custom", vocab.customs)):
            for w in words:
                if w in self.kind:
                    raise SpecSemanticError(f"proposition {w!r} is declared twice", self.file)
                self.kind[w] = kind
        self.covering = topo.covering()
        for r in self.covering:
            if r in self.kind:
                raise SpecSemanticError(f"{r!r} is both a region and a {self.kind[r]}",
                                        self.file)
            self.kind[r] = "region"
        vars_seen = {}
        for w in list(self.kind):
            v = var_name(w)
            if v in vars_seen and vars_seen[v] != w:
                raise SpecSemanticError(f"propositions {vars_seen[v]!r} and {w!r} map to"
                                        f" the same variable {v!r}", self.file)
            vars_seen[v] = w
        taken = {var_name(w) for w in self.kind}
        self.enc = make_encoding(options.encoding, topo.locations, taken)
        self.groups = {}          # name -> tuple of members (plural and singular)
        self.defined_groups = []  # plural names in order
        self.memory = []
        self.triggers = []
        self.warnings = []
        self.parts = {p: [] for p in ("env_init", "sys_init", "env_safety", "sys_safety",
                                      "env_liveness", "sys_liveness")}
        self.region_init_given = False

    # -- errors --------------------------------------------------------
    def err(self, msg, s: Sentence, tok=None):
        col = s.column
        if tok is not None and getattr(tok, "column", None) is not None:
            col = s.column + tok.column - 1
        elif isinstance(tok, Tree) and tok.meta and not tok.meta.empty:
            col = s.column + tok.meta.column - 1
        return SpecSemanticError(msg, self.file, s.line, col)

    def unknown(self, word, s, tok):
        known = list(self.kind) + list(self.groups)
        close = difflib.get_close_matches(word, known, n=3, cutoff=0.5)
        hint = ("; did you mean " + " or ".join(repr(c) for c in close) + "?") if close else ""
        return self.err(f"{word!r} is not a sensor, action, custom proposition, region or"
                        f" group{hint}", s, tok)

    # -- names and expressions ------------------------------------------
    def atom(self, word, primed, s, tok):
        k = self.kind.get(word)
        if k is None:
            if word in self.groups:
                raise self.err(f"{word!r} is a group; say 'any {word}' or 'all {word}'", s, tok)
            raise self.unknown(word, s, tok)
        if k == "region":
            return _simplify_or(*[self.enc.at(l, primed) for l in self.covering[word]])
        return Var(var_name(word), primed)

    def names_in(self, tree, s):
        """(word, kind, token) of every name in ``tree``, in order; groups expanded."""
        out = []
        for word, tok in _iter_names(tree):
            if word == "\0loc":
                out.append(("<locative>", "region", tok))
                continue
            if word.startswith("\0group:"):
                g = word[7:]
                members = self.group_members(g, s, tok)
                out.extend((m, self.kind.get(m, "region"), tok) for m in members)
                if not members:
                    out.append((g, "region", tok))
                continue
            k = self.kind.get(word)
            if k is None:
                if word in self.groups:
                    raise self.err(f"{word!r} is a group; say 'any {word}' or 'all {word}'",
                                   s, tok)
                raise self.unknown(word, s, tok)
            out.append((word, k, tok))
        return out

    def group_members(self, g, s, tok):
        if g not in self.groups:
            raise self.err(f"no group {g!r} is defined before this sentence"
                           + _hint(g, self.groups), s, tok)
        return self.groups[g]

    def expr(self, tree, primed_of, s, binding):
        """Translate a Boolean expression; ``primed_of(kind)`` says what gets next."""
        d = tree.data
        if d in ("or_", "and_"):
            kids = [self.expr(c, primed_of, s, binding) for c in tree.children
                    if isinstance(c, Tree)]
            return (disj if d == "or_" else conj)(*kids)
        if d == "not_":
            return neg(self.expr(tree.children[-1], primed_of, s, binding))
        if d == "name":
            word = str(tree.children[0])
            return self.atom(word, primed_of(self.kind.get(word, "?")), s, tree.children[0])
        if d == "true_":
            return TRUE
        if d == "false_":
            return FALSE
        if d == "quant":
            q, gtok = _kw(tree.children[0]), tree.children[1]
            g = str(gtok)
            members = self.group_members(g, s, gtok)
            if q == "all" and g in binding:
                m = binding[g]
                return self.atom(m, primed_of(self.kind.get(m, "?")), s, gtok)
            if not members:
                return FALSE        # LTLMoP: in no region of an empty group
            fs = [self.atom(m, primed_of(self.kind.get(m, "?")), s, gtok) for m in members]
            return disj(*fs) if q == "any" else conj(*fs)
        if d in ("near", "within", "between"):
            return self.locative(tree, primed_of, s)
        raise AssertionError(d)  # pragma: no cover

    def locative(self, tree, primed_of, s):
        return self.atom(self.locative_name(tree, s), primed_of("region"), s, tree.children[0])

    def locative_name(self, tree, s):
        """The region proposition of a locative phrase, checked against the map."""
        ch = tree.children
        if tree.data == "near":
            args = (str(ch[1]),)
            refs = [ch[1]]
        elif tree.data == "within":
            args = (float(ch[1]), str(ch[3]))
            refs = [ch[3]]
        else:
            args = (str(ch[1]), str(ch[3]))
            refs = [ch[1], ch[3]]
        name = locative_name(tree.data, args)
        if name in self.covering:
            # The map made it, so its references were regions or obstacles there.
            return name
        for r in refs:
            if self.kind.get(str(r)) != "region":
                if str(r) in self.kind:
                    raise self.err(f"{str(r)!r} is a {self.kind[str(r)]}, not a region", s, r)
                raise self.unknown(str(r), s, r)
        if name not in self.covering:
            raise self.err(f"the locative region {name!r} is not in the map: compile the"
                           " text with its map so the region can be made", s, tree)
        return name

    # -- conditions ----------------------------------------------------
    def cond(self, tree, part, s, binding):
        """A condition for a requirement in ``part``: and/or of segments."""
        items = tree.children
        segs, conns = [items[0]], []
        for i in range(1, len(items), 2):
            conns.append(str(items[i].children[0]).lower())
            segs.append(items[i + 1])
        fs = [self.segment(g, part, s, binding) for g in segs]
        # 'and' binds tighter than 'or' (the JTLV precedence LTLMoP relies on).
        ors, cur = [], [fs[0]]
        for c, f in zip(conns, fs[1:]):
            if c == "and":
                cur.append(f)
            else:
                ors.append(conj(*cur))
                cur = [f]
        ors.append(conj(*cur))
        return disj(*ors)

    def segment(self, seg, part, s, binding):
        live = part in _LIVE
        if seg.data == "bare_seg":
            return self.expr(seg.children[0], lambda k: False, s, binding)
        if seg.data == "phrase_seg":
            phrase = " ".join(str(seg.children[0]).lower().split())
            negated = " not " in f" {phrase} "
            past = any(w in phrase.split() for w in ("was", "were", "sensed", "activated",
                                                     "did"))
            current = not past and not live

            def primed_of(kind):
                if not current:
                    return False
                if part == "env_safety" and kind in ("action", "custom", "region", "memory"):
                    self.warnings.append(
                        f"{self.file or ''}:{s.line}: a robot proposition in the present"
                        " tense in an environment assumption is not primed (LTLMoP)")
                    return False
                return True
            f = self.expr(seg.children[1], primed_of, s, binding)
            return neg(f) if negated else f
        # edge_seg: [PHRASE] EDGE NAME
        edge, ntok = seg.children[-2], seg.children[-1]
        if live:
            raise self.err("'start of' / 'end of' cannot be used in a liveness condition",
                           s, edge)
        word = str(ntok)
        k = self.kind.get(word)
        if k is None:
            raise self.unknown(word, s, ntok)
        if part == "env_safety" and k != "sensor":
            raise self.err(f"{word!r} is a robot proposition and cannot be used in an edge"
                           " condition of an environment assumption", s, ntok)
        now, nxt = self.atom(word, False, s, ntok), self.atom(word, True, s, ntok)
        if _kw(edge).startswith("end"):
            return conj(now, neg(nxt))
        return conj(neg(now), nxt)

    # -- requirements --------------------------------------------------
    def part_of_safety(self, bexpr, s):
        names = self.names_in(bexpr, s)
        robot = [n for n in names if n[1] != "sensor"]
        return "sys_safety" if robot or not names else "env_safety"

    def part_of_liveness(self, bexpr, s):
        names = self.names_in(bexpr, s)
        if names and names[0][1] == "sensor":
            return "env_liveness"
        return "sys_liveness"

    def quant_all_groups(self, tree, s):
        gs = []
        for t in tree.iter_subtrees_topdown():
            if t.data == "quant" and _kw(t.children[0]) == "all":
                g = str(t.children[1])
                self.group_members(g, s, t.children[1])
                if g not in gs:
                    gs.append(g)
        return gs

    def bindings(self, tree, s):
        gs = self.quant_all_groups(tree, s)
        if not gs:
            return [({}, None)]
        lists = [self.groups[g] for g in gs]
        out = []
        for combo in itertools.product(*lists):
            out.append((dict(zip(gs, combo)), "_".join(combo)))
        return out

    # -- emission ------------------------------------------------------
    def emit(self, s, items):
        """Add ``items`` [(part, formula, member)] with sentence-based ids."""
        bases = [f"L{s.line}" + (f"[{m}]" if m else "") for _, _, m in items]
        counts = {b: bases.count(b) for b in bases}
        seen = {}
        src = Source(self.file, s.line, s.column, s.text, s.text)
        for (part, f, _), b in zip(items, bases):
            if counts[b] > 1:
                seen[b] = seen.get(b, 0) + 1
                cid = f"{b}.{seen[b]}"
            else:
                cid = b
            self.parts[part].append(Conjunct(cid, f, src))

    def new_memory(self, base):
        name = base
        while name in self.kind or name in self.memory or name in self.enc.locations:
            name += "_"
        self.memory.append(name)
        self.kind[name] = "memory"
        return name

    # -- sentences -----------------------------------------------------
    def run(self):
        for s in self.program.sentences:
            t = s.tree.children[0] if s.tree.data == "start" else s.tree
            getattr(self, "s_" + t.data)(t, s)
        return self.finish()

    def s_group_def(self, t, s):
        gtok = t.children[1]
        g = str(gtok)
        members = []
        for item in t.children[3:]:
            if not isinstance(item, Tree):
                continue
            tok = item.children[0]
            if isinstance(tok, Tree):
                members.append(self.locative_name(tok, s))
                continue
            if tok.type == "EMPTY":
                continue
            w = str(tok)
            if w not in self.kind:
                raise self.unknown(w, s, tok)
            members.append(w)
        if g in self.kind:
            raise self.err(f"group name {g!r} is already a {self.kind[g]}", s, gtok)
        if g in self.group_overrides:
            members = list(self.group_overrides[g])
            for w in members:
                if w not in self.kind:
                    raise self.err(f"group {g!r}: {w!r} is not a region or proposition", s, gtok)
        self.groups[g] = tuple(members)
        if g not in self.defined_groups:
            self.defined_groups.append(g)
        # LTLMoP: "Corners" may also be said "Corner".
        if g.endswith("s") and g[:-1] and g[:-1] not in self.kind:
            self.groups[g[:-1]] = tuple(members)

    def s_env_init(self, t, s):
        body = t.children[-1]
        f = self.init_value(body, s, ("sensor",), self.vocab.sensors, "environment")
        if f is not None:
            self.emit(s, [("env_init", f, None)])

    def init_value(self, body, s, kinds, props, who):
        lit = _literal(body)
        if lit is not None:
            if not props:
                return None
            vs = [Var(var_name(p)) for p in props]
            return conj(*(vs if lit else [neg(v) for v in vs]))
        for w, k, tok in self.names_in(body, s):
            if k not in kinds:
                raise self.err(f"{w!r} is a {k}; the {who} initial condition may only name"
                               f" {' or '.join(kinds)}s", s, tok)
        return self.expr(body, lambda k: False, s, {})

    def s_sys_init_in(self, t, s):
        exprs = [c for c in t.children if isinstance(c, Tree)]
        reg = exprs[0]
        for w, k, tok in self.names_in(reg, s):
            if k != "region":
                raise self.err(f"{w!r} is a {k}, not a region: 'starts in' takes regions",
                               s, tok)
        items = [("sys_init", self.expr(reg, lambda k: False, s, {}), None)]
        self.region_init_given = True
        if len(exprs) > 1:
            f = self.init_value(exprs[1], s, ("action", "custom"),
                                self.vocab.actions + self.vocab.customs, "robot")
            if f is not None:
                items.append(("sys_init", f, None))
        self.emit(s, items)

    def s_sys_init_with(self, t, s):
        f = self.init_value(t.children[-1], s, ("action", "custom"),
                            self.vocab.actions + self.vocab.customs, "robot")
        if f is not None:
            self.emit(s, [("sys_init", f, None)])

    def s_event_def(self, t, s):
        ptok = t.children[0]
        p = str(ptok)
        k = self.kind.get(p)
        if k == "sensor":
            raise self.err(f"{p!r} is a sensor; only actions and custom propositions can be"
                           " set and reset", s, ptok)
        if k not in ("action", "custom"):
            raise self.unknown(p, s, ptok) if k is None else self.err(
                f"{p!r} is a {k}; only actions and custom propositions can be set", s, ptok)
        exprs = [c for c in t.children if isinstance(c, Tree)]
        # LTLMoP: in set/reset events sensors get next, robot propositions do not.
        pr = (lambda kind: kind == "sensor")
        set_ = self.expr(exprs[0], pr, s, {})
        reset = self.expr(exprs[1], pr, s, {})
        v, v1 = Var(var_name(p)), Var(var_name(p), True)
        items = [
            ("sys_safety", Implies(_simplify_and(set_, neg(reset)), v1), None),
            ("sys_safety", Implies(reset, neg(v1)), None),
            ("sys_safety", Implies(_simplify_and(v, neg(reset)), v1), None),
            ("sys_safety", Implies(_simplify_and(neg(v), neg(set_)), neg(v1)), None),
        ]
        self.emit(s, [i for i in items if i[1].left != FALSE])

    def s_toggle_def(self, t, s):
        ptok = t.children[0]
        p = str(ptok)
        if self.kind.get(p) not in ("action", "custom"):
            raise self.unknown(p, s, ptok) if p not in self.kind else self.err(
                f"{p!r} is a {self.kind[p]}; only actions and custom propositions toggle",
                s, ptok)
        e = self.cond(t.children[-1], "sys_safety", s, {})
        v, v1 = Var(var_name(p)), Var(var_name(p), True)
        self.emit(s, [
            ("sys_safety", Implies(conj(v, e), neg(v1)), None),
            ("sys_safety", Implies(conj(neg(v), e), v1), None),
            ("sys_safety", Implies(conj(v, neg(e)), v1), None),
            ("sys_safety", Implies(conj(neg(v), neg(e)), neg(v1)), None),
        ])

    def s_after_each(self, t, s):
        cond_t, req = t.children[3], t.children[-1]
        bexpr = req.children[-1]
        if self.quant_all_groups(bexpr, s):
            raise self.err("'all' is not supported inside 'after each time'", s, bexpr)
        if self.part_of_liveness(bexpr, s) != "sys_liveness":
            raise self.err("only system goals can follow 'after each time'", s, bexpr)
        c = self.cond(cond_t, "sys_liveness", s, {})
        r = self.expr(bexpr, lambda k: False, s, {})
        m = self.new_memory(f"m_L{s.line}")
        mv, mv1 = Var(m), Var(m, True)
        self.emit(s, [
            ("sys_safety", Iff(mv1, conj(disj(prime(c), mv), neg(prime(r)))), None),
            ("sys_safety", Implies(conj(neg(mv), mv1), self.enc.stay()), None),
            ("sys_liveness", Implies(mv, r), None),
            ("sys_init", neg(mv), None),
        ])

    def s_if_then(self, t, s):
        self.conditional(t.children[3], t.children[1], "if", s)

    def s_unless(self, t, s):
        self.conditional(t.children[0], t.children[-1], "unless", s)

    def s_iff(self, t, s):
        self.conditional(t.children[0], t.children[-1], "iff", s)

    def s_safety(self, t, s):
        self.conditional(t, None, None, s)

    s_live_req = s_live_stay = s_live_once = s_stay = s_resynth = s_safety

    def is_resynthesis(self, bexpr) -> bool:
        """Whether ``bexpr`` is the bare re-synthesize action (paper Sec.
        V-A: the special action whose controller breaks the execution)."""
        while isinstance(bexpr, Tree) and bexpr.data in ("or_", "and_") \
                and len(bexpr.children) == 1:
            bexpr = bexpr.children[0]
        if not (isinstance(bexpr, Tree) and bexpr.data == "name"):
            return False
        word = str(bexpr.children[0])
        return self.kind.get(word) == "action" and var_name(word) == RESYNTHESIZE

    def combine(self, how, c, r):
        if how == "if":
            return Implies(c, r)
        if how == "unless":
            return disj(r, c)
        return Iff(c, r)

    def conditional(self, req, cond_t, how, s):
        d = req.data
        items = []
        if d == "safety":
            bexpr = req.children[-1]
            part = self.part_of_safety(bexpr, s)
            for binding, tag in self.bindings(bexpr, s):
                r = self.expr(bexpr, lambda k: True, s, binding)
                f = r if cond_t is None else self.combine(how, self.cond(cond_t, part, s, binding), r)
                items.append((part, f, tag))
            if how == "if" and self.is_resynthesis(bexpr):
                # "If you are sensing S then do re-synthesize" (Sec. IV-B):
                # the region S finds is added to the map, to no group.
                action = str(next(bexpr.find_data("name")).children[0])
                for sensor in dict.fromkeys(n[0] for n in self.names_in(cond_t, s)
                                            if n[1] == "sensor"):
                    self.triggers.append(ResynthesisTrigger(sensor, action, None, s.line))
        elif d == "live_req":
            bexpr = req.children[-1]
            part = self.part_of_liveness(bexpr, s)
            for binding, tag in self.bindings(bexpr, s):
                r = self.expr(bexpr, lambda k: False, s, binding)
                f = r if cond_t is None else self.combine(how, self.cond(cond_t, part, s, binding), r)
                items.append((part, f, tag))
        elif d in ("live_stay", "live_once"):
            if how == "iff":
                raise self.err(f"'if and only if' cannot be used with"
                               f" {'stay there' if d == 'live_stay' else 'at least once'}",
                               s, req)
            bexpr = req.children[0].children[-1]
            if self.part_of_liveness(bexpr, s) != "sys_liveness":
                raise self.err("the requirement is not a system goal", s, bexpr)
            for binding, tag in self.bindings(bexpr, s):
                r = self.expr(bexpr, lambda k: False, s, binding)
                c = TRUE if cond_t is None else self.cond(cond_t, "sys_liveness", s, binding)
                guard = (lambda f: f) if cond_t is None else (
                    lambda f: self.combine(how, c, f))
                if d == "live_stay":
                    items.append(("sys_liveness", guard(r), tag))
                    items.append(("sys_safety", guard(Implies(r, self.enc.stay())), tag))
                else:
                    base = f"m_L{s.line}" + (f"_{tag}" if tag else "")
                    m = self.new_memory(base)
                    items.append(("sys_safety", Iff(Var(m, True), disj(Var(m), prime(r))), tag))
                    items.append(("sys_liveness", guard(Var(m)), tag))
                    items.append(("sys_init", neg(Var(m)), tag))
        elif d == "stay":
            f = self.enc.stay()
            if cond_t is not None:
                f = self.combine(how, self.cond(cond_t, "sys_safety", s, {}), f)
            items.append(("sys_safety", f, None))
        elif d == "resynth":
            atok, gtok = req.children[1], req.children[-1]
            a, g = str(atok), str(gtok)
            if self.kind.get(a) != "action":
                raise (self.unknown(a, s, atok) if a not in self.kind else
                       self.err(f"{a!r} is a {self.kind[a]}, not an action", s, atok))
            self.group_members(g, s, gtok)
            if cond_t is None:
                raise self.err("'do ... and add to' needs a condition naming the new-region"
                               " sensor: 'if you are sensing S then ...'", s, req)
            sensors = [n for n in self.names_in(cond_t, s) if n[1] == "sensor"]
            if len({n[0] for n in sensors}) != 1:
                raise self.err("the condition of 'do re-synthesize and add to' must name"
                               f" exactly one sensor (found {len(sensors)})", s, cond_t)
            f = self.combine(how, self.cond(cond_t, "sys_safety", s, {}), Var(var_name(a), True))
            items.append(("sys_safety", f, None))
            self.triggers.append(ResynthesisTrigger(sensors[0][0], a, g, s.line))
        else:  # pragma: no cover
            raise AssertionError(d)
        self.emit(s, items)

    # -- assembly ------------------------------------------------------
    def finish(self) -> CompiledTask:
        enc = self.enc
        topo_src = self.topo.source
        variables = [Variable(var_name(w), "env") for w in self.vocab.sensors]
        variables += list(enc.variables())
        variables += [Variable(var_name(w), "sys") for w in self.vocab.actions + self.vocab.customs]
        variables += [Variable(m, "sys") for m in self.memory]
        pre_init, pre_safety = [], []
        one = enc.exactly_one(False)
        if one != TRUE:
            pre_init.append(Conjunct("location:init", one,
                                     Source(topo_src, text="the robot is in exactly one location")))
            pre_safety.append(Conjunct("location:mutex", enc.exactly_one(True),
                                       Source(topo_src, text="the robot is in exactly one location")))
        nb = self.topo.neighbours()
        for l in self.topo.locations:
            f = Implies(enc.at(l), disj(enc.at(l, True), *[enc.at(n, True) for n in nb[l]]))
            pre_safety.append(Conjunct(f"topology:{l}", f, Source(
                topo_src, text=f"from {l} the robot can stay or move to: "
                + (", ".join(nb[l]) or "nowhere else"))))
        if self.options.initial_region is not None:
            r = self.options.initial_region
            if r not in self.covering:
                raise SpecSemanticError(f"initial region {r!r} is not a region of the map"
                                        + _hint(r, self.covering), self.file)
            if self.region_init_given:
                raise SpecSemanticError(
                    f"the initial region is given twice: the task says {r!r} and the text"
                    " has 'robot starts in ...'; keep one", self.file)
            pre_init.append(Conjunct("location:start", disj(*[enc.at(x) for x in self.covering[r]]),
                                     Source(self.file, text=f"the robot starts in {r}")))
            start = (self.covering[r], f"initial region {r!r}")
        else:
            start = None
        env_init = self.parts["env_init"]
        sys_init = pre_init + self.parts["sys_init"]
        if self.initial_state is not None:
            env_init, sys_init = self.state_init(pre_init[:1])
            loc = self.initial_state.location
            # The run goes on from the state at re-synthesis: reach is from there.
            start = ([loc], f"location {loc!r} at re-synthesis") if loc is not None else None
        if start is not None:
            lost = _unreachable(self.topo, start[0], nb)
            if lost:
                self.warnings.append(
                    (f"{self.file}: " if self.file else "")
                    + f"the robot cannot reach {_listed(lost)} from its {start[1]}:"
                    " no chain of adjacent regions leads there")
        spec = GR1Spec(
            variables=tuple(variables),
            env_init=tuple(env_init),
            sys_init=tuple(sys_init),
            env_safety=tuple(self.parts["env_safety"]),
            sys_safety=tuple(pre_safety + self.parts["sys_safety"]),
            env_liveness=tuple(self.parts["env_liveness"]),
            sys_liveness=tuple(self.parts["sys_liveness"]),
            name=self.file or "<english>",
            semantics=self.options.semantics,
        )
        validate_spec(spec)
        groups = tuple((g, self.groups[g]) for g in self.defined_groups)
        spec = replace(spec, exploration=Exploration(
            tuple((g, tuple(members)) for g, members in groups),
            tuple((var_name(t.sensor), var_name(t.action), t.group) for t in self.triggers),
            self.options.exploration))
        return CompiledTask(spec, groups, tuple(self.triggers), self.options.encoding,
                            self.options.exploration, self.options.semantics, self.topo,
                            self.vocab, self.program, self.options, tuple(self.memory),
                            tuple(dict.fromkeys(self.warnings)),
                            tuple(sorted((k, tuple(v)) for k, v in self.group_overrides.items())),
                            self.initial_state)

    def state_init(self, loc_init):
        st = self.initial_state
        values = dict(st.values)
        env, sys_ = [], list(loc_init)
        src = Source(self.file, text="the state at re-synthesis")
        for w in self.vocab.sensors:
            v = var_name(w)
            if w in values or v in values:
                val = values.get(w, values.get(v))
                env.append(Conjunct(f"state:{v}", Var(v) if val else neg(Var(v)), src))
        if st.location is not None:
            if st.location not in self.enc.locations:
                raise SpecSemanticError(f"initial state: {st.location!r} is not a location"
                                        + _hint(st.location, self.enc.locations), self.file)
            sys_.append(Conjunct("state:location", self.enc.at(st.location), src))
        for w in list(self.vocab.actions + self.vocab.customs) + list(self.memory):
            v = var_name(w)
            if w in values or v in values:
                val = values.get(w, values.get(v))
                sys_.append(Conjunct(f"state:{v}", Var(v) if val else neg(Var(v)), src))
            elif w in self.memory:
                # A memory proposition the state does not know (made for a
                # group member just added) starts false, as every macro's does.
                sys_.append(Conjunct(f"state:{v}", neg(Var(v)), Source(
                    self.file, text="a new memory proposition starts false")))
        known = {var_name(w) for w in self.vocab.sensors + self.vocab.actions
                 + self.vocab.customs} | set(self.memory) | set(self.vocab.sensors) \
            | set(self.vocab.actions) | set(self.vocab.customs)
        for k in values:
            if k not in known:
                raise SpecSemanticError(f"initial state: unknown proposition {k!r}", self.file)
        return env, sys_


def _hint(word, names) -> str:
    close = difflib.get_close_matches(word, list(names), n=3, cutoff=0.6)
    return ("; did you mean " + " or ".join(repr(c) for c in close) + "?") if close else ""


def _literal(body):
    """True/False if ``body`` is just the word true/false, else None."""
    t = body
    while isinstance(t, Tree) and t.data in ("or_", "and_") and len(t.children) == 1:
        t = t.children[0]
    if isinstance(t, Tree) and t.data == "true_":
        return True
    if isinstance(t, Tree) and t.data == "false_":
        return False
    return None


def _iter_names(tree):
    for t in tree.iter_subtrees_topdown():
        if t.data == "name":
            yield str(t.children[0]), t.children[0]
        elif t.data == "quant":
            yield "\0group:" + str(t.children[1]), t.children[1]
        elif t.data in ("near", "within", "between"):
            yield "\0loc", None
    return


def _unreachable(topo, start, nb) -> list:
    """The locations of ``topo`` no path of neighbours ``nb`` reaches from
    the locations ``start``, in encoding order."""
    seen, todo = set(start), list(start)
    while todo:
        for n in nb[todo.pop()]:
            if n not in seen:
                seen.add(n)
                todo.append(n)
    return [l for l in topo.locations if l not in seen]


def _listed(names, most: int = 5) -> str:
    shown = ", ".join(repr(n) for n in names[:most])
    more = len(names) - most
    return shown + (f" and {more} more" if more > 0 else "")


def compile_program(program: Program, vocabulary: Vocabulary, topology: Topology,
                    options: CompileOptions = CompileOptions(), *,
                    groups: Mapping | None = None,
                    initial_state: InitialState | None = None,
                    goal_order: Sequence[str] | None = None) -> CompiledTask:
    """Compile a parsed program into a :class:`CompiledTask`.

    Parameters
    ----------
    program : Program
    vocabulary : Vocabulary
    topology : Topology
        Locations, adjacency and region coverage (from a map).
    options : CompileOptions
    groups : mapping, optional
        Group name -> members, replacing the text's definitions (re-synthesis
        adds a new region to a group this way).
    initial_state : InitialState, optional
        Replaces the initial conditions by this state (Algorithm 1).
    goal_order : sequence of str, optional
        System-goal ids in the order to pursue them (Algorithm 2; see
        :func:`order_goals`); goals not listed follow in text order.

    Raises
    ------
    SpecSemanticError
        A name that is not declared (with a "did you mean"), a misuse of a
        group, an unknown option; with file, line and column.
    """
    task = _Compiler(program, vocabulary, topology, options, groups, initial_state).run()
    if goal_order is not None:
        from .resynthesis import reorder_goals
        task = reorder_goals(task, goal_order)
    return task


def compile_english(text: str, vocabulary: Vocabulary, topology: Topology,
                    options: CompileOptions = CompileOptions(), file: str | None = None,
                    first_line: int = 1) -> CompiledTask:
    """Parse and compile ``text`` (see :func:`compile_program`)."""
    return compile_program(parse_program(text, file, first_line), vocabulary, topology,
                           options)


