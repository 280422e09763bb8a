"""The imperative English of LTLMoP's ``slurp`` parser, to LTLMoP's LTL.

LTLMoP projects with ``parser: slurp`` are read by SLURP (PennNLP/SLURP):
a statistical parser finds the command of each line and
``ltlbroom/specgeneration.py`` writes its LTL.  Here the command forms
those projects use have a grammar of their own (``slurp.lark``), and
:func:`generate_slurp` writes the LTL SLURP's generator writes for them,
as LTLMoP's LTL dialect text (``s.``/``e.`` names, ``next``, the macros
``STAY_THERE``, ``TARGET_IS_STATIONARY`` and ``FOLLOW_SENSOR_CONSTRAINTS``),
for the project reader to resolve with :mod:`gr1kit.lang.ltlmop_ltl`.

The forms (``R`` a region, or ``all T rooms`` / ``any T rooms`` with ``T``
a region tag of the project's configuration; several joined by ``and``):

``go to R`` / ``visit R``
    a memory ``mem_visit_R``: ``!mem``, ``[](next(mem) <-> (mem | next(R)))``,
    ``[]<>(mem)``
``avoid R`` / ``don't go to R`` / ``never visit R``
    ``[](!R)`` and ``!R``
``patrol R``
    ``[]<>(R)``
``search R``
    ``mem_sweep_R`` set by ``sweep & next(sweep_done) & R``; the
    environment completes searches: ``[]<>(sweep_done)``
``start in R``
    ``R`` initially
``follow me``
    the target's region (sensors ``sbit0..``) moves as the map allows;
    ``[]<>((env_stationary & e.R) -> R)`` for each region
``stay there``
    ``[]<>(STAY_THERE)``
``carry X from A to B``
    ``pickup``/``drop`` with ``holding`` and a memory ``mem_deliver_B``
``activate X [in R]`` / ``deactivate X [in R]``
    ``[](X)`` or ``[](R -> X)`` (negated for deactivate or ``don't``)
``if you see S, C`` / ``if you are in R, C``
    C a go, avoid, stay, activate or deactivate: a reaction proposition
    ``react_S`` (goals become ``[]<>(react_S | ...)``, as SLURP writes them)

and a leading ``always`` is ignored.  ``all T`` is every member of tag
``T`` (sorted); ``any T`` only in a negated command (as SLURP: elsewhere
it is no place).  With more than one action and custom proposition, the
robot does at most one at a time.  A line outside these forms is an
error naming its line and the forms.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedInput

from ..errors import SpecSemanticError, SpecSyntaxError

__all__ = ["SlurpChunk", "SlurpSpec", "SlurpContext", "generate_slurp", "SLURP_FORMS"]

_GRAMMAR = resources.files(__package__).joinpath("slurp.lark").read_text("utf-8")
# Reserved: never names.  The articles are not, so that a region may be
# called "a" ("go to a"; "go to the a" also parses).
_KEYWORDS = sorted({m.group(1).lower() for m in re.finditer(
    r"^[A-Z]+\.2: /([a-z]+)\(", _GRAMMAR, re.M)} | {"all", "any", "don", "do", "not",
                                                   "never"}, key=lambda w: (-len(w), w))

#: The sentence forms, for the message of a line outside them.
SLURP_FORMS = ("go to R, visit R, avoid R, don't go to R, patrol R, search R, start in R,"
               " follow me, stay there, carry X from R to R, activate X [in R],"
               " deactivate X [in R], if you see S / if you are in R, <command>")


@lru_cache(maxsize=1)
def _parser() -> Lark:
    words = "|".join(re.escape(k) for k in _KEYWORDS)
    return Lark(_GRAMMAR.replace("RESERVED", words), parser="earley", lexer="dynamic",
                propagate_positions=True, maybe_placeholders=False)


@dataclass(frozen=True)
class SlurpContext:
    """What SLURP's generator is given: the project's names and region tags."""

    sensors: tuple
    regions: tuple          # the map's regions (no boundary, no obstacles)
    props: tuple            # enabled actions and custom propositions
    tags: tuple = ()        # ((tag, (region, ...)), ...)


@dataclass(frozen=True)
class SlurpChunk:
    """LTL lines SLURP writes for one command, with why."""

    side: str               # "sys" or "env"
    lines: tuple
    explanation: str
    line: int
    column: int
    sentence: str


@dataclass(frozen=True)
class SlurpSpec:
    """What :func:`generate_slurp` returns."""

    chunks: tuple
    internal_props: tuple   # new robot propositions (memories, holding, ...)
    internal_sensors: tuple  # new sensors (sweep_done)


# LTL text as SLURP's ltlbroom.ltl writes it.
def _par(t):
    return f"({t})"


def _and(xs):
    return _par(" & ".join(xs))


def _or(xs):
    return _par(" | ".join(xs))


def _always(t):
    return _par("[]" + _par(t))


def _always_eventually(t):
    return _par("[]<>" + _par(t))


def _iff(a, b):
    return _par(f"{a} <-> {b}")


def _implies(a, b):
    return _par(f"{a} -> {b}")


def _next(t):
    return "next" + _par(t)


def _not(t):
    return "!" + t


def _s(t):
    return "s." + t


def _e(t):
    return "e." + t


def _at_least_once(mem, frag):
    return [_always(_iff(_next(_s(mem)), _or((_s(mem), frag)))), _always_eventually(_s(mem))]


def _mutex(items):
    one = [_and([a] + [_not(b) for b in items if b != a]) for a in items]
    return _or(one + [_and([_not(a) for a in items])])


@dataclass
class _Command:
    """One command of a sentence: its verb, places, theme and condition."""

    verb: str
    negated: bool
    places: list = field(default_factory=list)      # [(name or None, quant, tag, token)]
    theme: str | None = None
    source: tuple | None = None
    condition: tuple | None = None                   # ("see", sensor) or ("in", region)


class _Generator:
    def __init__(self, ctx: SlurpContext, file):
        self.ctx, self.file = ctx, file
        self.tags = dict(ctx.tags)
        self.react_props = []
        self.props, self.sensors = [], []

    def err(self, msg, s, tok=None):
        col = s[1] + (tok.column - 1 if getattr(tok, "column", None) else 0)
        return SpecSemanticError(msg, self.file, s[0], col)

    def name(self, word, names, what, s, tok):
        """``word`` among ``names``, case-insensitively (SLURP's parser lowercases)."""
        if word in names:
            return word
        found = [n for n in names if n.lower() == word.lower()]
        if len(found) == 1:
            return found[0]
        if found:
            raise self.err(f"{word!r} could be any of {found}; SLURP does not tell case", s,
                           tok)
        raise self.err(f"{word!r} is not {what}" + (f" (known: {', '.join(names)})"
                                                     if names else ""), s, tok)

    def region(self, word, s, tok):
        return self.name(word, self.ctx.regions, "a region of the map", s, tok)

    def expand(self, cmd, s):
        """The regions of a command's places (SLURP's ``_expand_argument``)."""
        out = []
        for word, quant, tag, tok in cmd.places:
            if quant is None:
                out.append(self.region(word, s, tok))
                continue
            if quant == "any" and not cmd.negated:
                raise self.err(f"'any {tag}': SLURP reads 'any' as one place only in a negated"
                               f" command; say 'all {tag}'", s, tok)
            t = self.name(tag, tuple(self.tags), "a region tag of the configuration", s, tok)
            out.extend(sorted(self.tags[t]))
        return out

    # -- commands (SLURP's _gen_*) ----------------------------------------
    def go(self, cmd, s):
        if cmd.negated:
            return self.avoid(cmd, s)
        chunks = []
        for r in self.expand(cmd, s):
            mem = f"mem_visit_{r}"
            chunks.append(("sys", [_not(_s(mem))], f"Initially, {r!r} has not been visited."))
            chunks.append(("sys", _at_least_once(mem, _next(_s(r))), f"Visit {r!r}."))
            self.props.append(mem)
        return chunks

    def avoid(self, cmd, s):
        chunks = []
        for r in self.expand(cmd, s):
            chunks.append(("sys", [_always(_not(_s(r)))], f"Do not go to {r!r}."))
            chunks.append(("sys", [_not(_s(r))], f"The robot does not begin in {r!r}."))
        return chunks

    def patrol(self, cmd, s):
        return [("sys", [_always_eventually(_s(r))], f"Continuously visit {r!r}.")
                for r in self.expand(cmd, s)]

    def search(self, cmd, s):
        self.need_action("sweep", "search", s)
        chunks = []
        done = "sweep_done"
        for r in self.expand(cmd, s):
            mem = f"mem_sweep_{r}"
            chunks.append(("sys", [_not(_s(mem))], f"Initially, {r!r} has not been searched."))
            frag = _and((_s("sweep"), _next(_e(done)), _s(r)))
            chunks.append(("sys", _at_least_once(mem, frag), f"Complete a search in {r!r}."))
            self.props.append(mem)
        chunks.append(("env", [_always_eventually(_e(done))],
                       "Assume that searches eventually complete."))
        self.sensors.append(done)
        return chunks

    def begin(self, cmd, s):
        r = self.expand(cmd, s)
        if len(r) != 1:
            raise self.err("start in one region", s)
        return [("sys", [_s(r[0])], f"The robot begins in {r[0]!r}.")]

    def follow(self, cmd, s):
        st = "env_stationary"
        chunks = [("sys", [_always(_iff(_next(_s(st)), "TARGET_IS_STATIONARY"))],
                   "Definition of when the target is moving."),
                  ("sys", [_always(_implies(_not(_next(_s(st))), "STAY_THERE"))],
                   "React immediately to the target moving.")]
        chunks += [("sys", [_always_eventually(_implies(_and((_s(st), _e(r))), _s(r)))],
                    f"Follow the target to {r!r}.") for r in self.ctx.regions]
        chunks.append(("env", ["FOLLOW_SENSOR_CONSTRAINTS"], "Target must obey map topology."))
        self.props.append(st)
        return chunks

    def stay(self, cmd, s):
        return [("sys", [_always_eventually("STAY_THERE")], "Stay in the same place.")]

    def carry(self, cmd, s):
        for a in ("pickup", "drop"):
            self.need_action(a, "carry", s)
        item = cmd.theme
        src = self.region(cmd.source[0], s, cmd.source[1])
        dests = self.expand(cmd, s)
        mems = [f"mem_deliver_{d}" for d in dests]
        chunks = [
            ("sys", [_and([_not(_s(p)) for p in ["pickup", "drop"] + mems + ["holding"]])],
             "Nothing is carried or delivered at the start."),
            ("sys", [_always(_implies(_next(_s("holding")), _not(_next(_s("pickup")))))],
             "Only pick up if you can carry more."),
            ("sys", [_always(_implies(_not(_next(_s("holding"))), _not(_next(_s("drop")))))],
             "Only drop if you are carrying something."),
            ("sys", [_always(_implies(_or([_s("pickup"), _s("drop")]), "STAY_THERE"))],
             "Stay where you are when picking up and dropping."),
            ("sys", [_always(_iff(_and([_or([_and([_s(src), _s("pickup")]), _s("holding")]),
                                        _not(_s("drop"))]), _next(_s("holding"))))],
             f"Pick up {item!r} in {src!r}."),
        ]
        chunks += [("sys", _at_least_once(m, _and([_next(_s(d)), _next(_s("drop"))])),
                    f"Deliver {item!r} to {d!r}.") for d, m in zip(dests, mems)]
        self.props.extend(mems + ["holding"])
        return chunks

    def activate(self, cmd, s, negated=None):
        x = self.actuator(cmd, s)
        neg = cmd.negated if negated is None else negated
        frag = _not(_s(x)) if neg else _s(x)
        when = "Never" if neg else "Always"
        if not cmd.places:
            return [("sys", [_always(frag)], f"{when} activate {x!r}.")]
        return [("sys", [_always(_implies(_s(r), frag))], f"{when} activate {x!r} in {r!r}.")
                for r in self.expand(cmd, s)]

    def deactivate(self, cmd, s):
        return self.activate(cmd, s, not cmd.negated)

    def actuator(self, cmd, s):
        return self.name(cmd.theme[0], self.ctx.props, "an enabled action", s, cmd.theme[1])

    def need_action(self, a, verb, s):
        if a not in self.ctx.props:
            raise self.err(f"'{verb}' needs the action {a!r}; enable it in Actions", s)

    def conditional(self, cmd, s):
        kind, (word, quant, tag, tok) = cmd.condition
        if quant is not None:
            raise self.err(f"'if you are in' takes one region, not '{quant} {tag}'", s, tok)
        if kind == "see":
            cond = self.name(word, self.ctx.sensors, "an enabled sensor", s, tok)
            frag, why = _e(cond), f"To react to {cond!r},"
        else:
            cond = self.region(word, s, tok)
            frag, why = _s(cond), f"When in {cond!r},"
        if cmd.verb not in ("go", "avoid", "stay", "activate", "deactivate"):
            raise self.err(f"SLURP has no reaction '{cmd.verb}': a condition takes go, avoid,"
                           " stay, activate or deactivate", s)
        react_name = f"react_{cond}"
        react = _s(react_name)
        self.props.append(react_name)
        if react_name not in self.react_props:
            self.react_props.append(react_name)
        lines = []
        if cmd.verb in ("go", "avoid"):
            if len(cmd.places) != 1 or cmd.places[0][1] is not None:
                raise self.err("a reaction goes to (or avoids) one region", s)
            dest = self.region(cmd.places[0][0], s, cmd.places[0][3])
            if (cmd.verb == "go") == cmd.negated:
                lines.append(_always(_implies(_next(frag), _not(_next(_s(dest))))))
                why += f" avoid {dest!r}."
            else:
                lines += [_always_eventually(_implies(react, _s(dest))),
                          _always(_iff(_next(react), _or([react, _next(frag)]))),
                          _always(_implies(_and((_not(react), _next(react))), "STAY_THERE"))]
                why += f" go to {dest!r}."
        elif cmd.verb == "stay":
            lines += [_always(_iff(_next(frag), _next(react))),
                      _always(_implies(_or([react, _next(react)]), "STAY_THERE"))]
            why += " stay there."
        else:
            x = self.actuator(cmd, s)
            on = (cmd.verb == "activate") != cmd.negated
            act = _next(_s(x)) if on else _not(_next(_s(x)))
            lines += [_always(_iff(_next(frag), _next(react))),
                      _always(_implies(_next(react), act)),
                      _always(_implies(_or([react, _next(react)]), "STAY_THERE"))]
            why += (" " if not cmd.negated else " do not ") + f"{cmd.verb} {x!r}."
        return [("sys", lines, why)]


def _command(tree: Tree) -> _Command:
    """The command of a parsed line."""
    if tree.data == "start":
        return _command(next(c for c in tree.children if isinstance(c, Tree)))
    if tree.data == "conditional":
        cond_t, cmd_t = [c for c in tree.children if isinstance(c, Tree)]
        cmd = _command(cmd_t)
        if cond_t.data == "sees":
            word = cond_t.children[-1]
            cmd.condition = ("see", _place_of(word))
        else:
            cmd.condition = ("in", _place(next(c for c in cond_t.children
                                               if isinstance(c, Tree))))
        return cmd
    toks = [c for c in tree.children if isinstance(c, Token)]
    negated = any(t.type == "NEGATION" for t in toks)
    cmd = _Command(tree.data, negated)
    for c in tree.children:
        if not isinstance(c, Tree):
            continue
        if c.data == "places":
            cmd.places.extend(_place(p) for p in c.children if isinstance(p, Tree))
        elif c.data in ("region", "tagged"):
            if tree.data == "carry" and cmd.source is None:
                w = c.children[-1]
                cmd.source = (str(w), w)
            else:
                cmd.places.append(_place(c))
        elif c.data == "actuator":
            w = c.children[-1]
            cmd.theme = (str(w), w)
        elif c.data == "item":
            cmd.theme = " ".join(str(w) for w in c.children if w.type == "NAME")
    return cmd


def _place_of(word: Token):
    return (str(word), None, None, word)


def _place(p: Tree):
    if p.data == "region":
        w = p.children[-1]
        return (str(w), None, None, w)
    q, tag = p.children[0], p.children[1]
    return (None, str(q).lower(), str(tag), tag)


def _clean(raw: str):
    code = raw.split("#", 1)[0].rstrip()
    if not code.strip():
        return None
    body = code.strip()
    if body.endswith((".", "!")):
        body = body[:-1].rstrip()
    return body, len(code) - len(code.lstrip()) + 1


def generate_slurp(text: str, ctx: SlurpContext, file: str | None = None,
                   first_line: int = 1) -> SlurpSpec:
    """Write the LTL SLURP's generator writes for ``text``, one command a line.

    Parameters
    ----------
    text : str
        The project's specification text (``#`` starts a comment).
    ctx : SlurpContext
    file : str, optional
    first_line : int
        The line of ``file`` the text starts on.

    Raises
    ------
    SpecSyntaxError
        A line outside the forms (:data:`SLURP_FORMS`), with its line.
    SpecSemanticError
        A name that is no region, tag, sensor or action; a form that needs
        an action the project does not enable.
    """
    gen = _Generator(ctx, file)
    chunks = []
    if len(ctx.props) > 1:
        m = _mutex([_s(p) for p in ctx.props])
        chunks.append(SlurpChunk("sys", (m, _always(m)),
                                 "Robot can perform only one action at a time.", 0, 0,
                                 "(SLURP: one action at a time)"))
    for k, raw in enumerate(text.splitlines()):
        cleaned = _clean(raw)
        if cleaned is None:
            continue
        body, col = cleaned
        no = first_line + k
        try:
            tree = _parser().parse(body)
        except UnexpectedInput as exc:
            c = max(getattr(exc, "column", 1) or 1, 1)
            raise SpecSyntaxError(f"not a sentence of the slurp parser: {body!r}; the forms"
                                  f" are: {SLURP_FORMS}", file, no, col + c - 1) from None
        cmd = _command(tree)
        s = (no, col)
        made = gen.conditional(cmd, s) if cmd.condition else getattr(gen, cmd.verb)(cmd, s)
        chunks += [SlurpChunk(side, tuple(lines), why, no, col, body)
                   for side, lines, why in made]
    seen = set()
    for k, c in enumerate(chunks):
        if c.side == "env":
            # SLURP keeps each environment line once.
            chunks[k] = SlurpChunk(c.side, tuple(l for l in c.lines if l not in seen),
                                   c.explanation, c.line, c.column, c.sentence)
            seen.update(c.lines)
    if gen.react_props:
        # SLURP lets a reaction in progress excuse every other goal.
        excuse = _or([_s(p) for p in gen.react_props])
        chunks = [c if c.side != "sys" else SlurpChunk(
            c.side, tuple(l.replace("[]<>(", "[]<>(" + excuse + " | ")
                          if "[]<>" in l and "react" not in l else l for l in c.lines),
            c.explanation, c.line, c.column, c.sentence) for c in chunks]
    return SlurpSpec(tuple(chunks), tuple(dict.fromkeys(gen.props)),
                     tuple(dict.fromkeys(gen.sensors)))
