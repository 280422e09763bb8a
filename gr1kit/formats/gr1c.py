"""gr1c's specification language (``.spc``): a writer, for running gr1c on gr1kit's games.

gr1c (tulip-control/gr1c) reads an infix language of its own: sections
``ENV: ..;`` and ``SYS: ..;`` declaring variables, ``ENVINIT:``,
``SYSINIT:``, ``ENVTRANS:`` / ``SYSTRANS:`` (``[] f & [] g ..``) and
``ENVGOAL:`` / ``SYSGOAL:`` (``[]<> f & ..``), operators ``! & | -> <->``,
``'`` for next, constants ``True`` and ``False``.  :func:`dump_gr1c`
writes any :class:`~gr1kit.logic.spec.GR1Spec` so that gr1c decides the
same game, and says which of gr1c's initial-condition readings (its
``-n``) to use.

What the translation changes, each without changing the verdict:

- Integer variables become bits (gr1kit's layout: ``v@0, v@1, ..``, value
  ``lo`` plus the bits' sum), with their range limits in the owner's init
  and safety; a slugsin file has only Booleans already, so gr1c, slugs and
  gr1kit solve one Boolean game.
- Names outside gr1c's identifiers (``[A-Za-z_][A-Za-z0-9_.]*``, not
  ``True``/``False``) are renamed (``x@0.0.5`` to ``x_0.0.5``, ``True``
  to ``True_1``);
  :attr:`Gr1cSpec.names` maps them back.
- Constants are folded, and ``^`` becomes ``!(a <-> b)``; a subformula
  shared by slugs' buffers is written out at each use (gr1c has no
  sharing).
- gr1c's goals are state formulas.  A liveness formula with primes (a
  transition goal) ``[]<> f(s, s')`` gets a fresh system variable ``g``
  with ``[](g' <-> f)`` in sys safety and the goal ``[]<> g``: ``g``
  holds in a state exactly when the step into it met ``f``, so ``g``
  holds infinitely often exactly when ``f`` does (``g``'s first value,
  which the system picks, is one position of an infinite run).  The
  system can always meet the added safety, since ``g'`` is free and
  nothing else mentions it, so no move is lost.

Semantics: ``standard`` (``forall x. exists y``, slugs' default) is gr1c's
``ALL_ENV_EXIST_SYS_INIT``, which requires ``ENVINIT`` over env and
``SYSINIT`` over sys variables (a specification that mixes them is
refused); ``robotics`` is gr1c's ``ALL_INIT``.

Examples
--------
>>> from gr1kit.formats.slugsin import parse_slugsin
>>> spec = parse_slugsin("[INPUT]\\na\\n[OUTPUT]\\nb\\n[SYS_TRANS]\\n! ^ b' a'\\n"
...                      "[SYS_LIVENESS]\\n& b b'\\n")
>>> out = dump_gr1c(spec)
>>> print(out.text)
ENV: a;
SYS: b _goal0;
ENVINIT: True;
SYSINIT: True;
ENVTRANS: [] True;
SYSTRANS: [] (b' <-> a') & [] (_goal0' <-> (b & b'));
ENVGOAL: []<> True;
SYSGOAL: []<> _goal0;
<BLANKLINE>
>>> out.init
'ALL_ENV_EXIST_SYS_INIT'
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import SpecSemanticError
from ..logic.ast import (And, Const, FALSE, Iff, Implies, Not, Or, TRUE, Var, Xor,
                         children, fold, has_primed, variables_of)
from ..logic.bitblast import IntLayout, bit_names, blast_formula, range_constraint
from ..logic.semantics import resolve_semantics
from ..logic.spec import GR1Spec

__all__ = ["Gr1cSpec", "dump_gr1c", "INIT_OPTION"]

#: gr1c's ``-n`` reading of the initial conditions for each semantics.
INIT_OPTION = {"standard": "ALL_ENV_EXIST_SYS_INIT", "robotics": "ALL_INIT"}

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_.]*\Z")
_RESERVED = {"True", "False"}


@dataclass(frozen=True)
class Gr1cSpec:
    """A specification in gr1c's language, and how gr1c must read it.

    Attributes
    ----------
    text : str
        The ``.spc`` text.
    init : str
        The value of gr1c's ``-n`` (:data:`INIT_OPTION`).
    names : dict
        gr1c's name of each variable of the text -> gr1kit's bit name (the
        same when it needed no renaming); the variables added for
        transition goals are absent.
    goal_vars : tuple of str
        The variables added for transition goals, in the order of their goals.
    """

    text: str
    init: str
    names: dict
    goal_vars: tuple


def _fold_constants(f):
    """``f`` with constants folded and ``^`` rewritten as ``!(a <-> b)``."""

    def negate(a):
        if isinstance(a, Const):
            return Const(not a.value)
        return a.arg if isinstance(a, Not) else Not(a)

    def combine(n, k):
        if isinstance(n, (Const, Var)):
            return n
        if isinstance(n, Not):
            return negate(k[0])
        if isinstance(n, (And, Or)):
            unit = isinstance(n, And)
            out = []
            for a in k:
                if isinstance(a, Const):
                    if a.value == unit:
                        continue
                    return Const(not unit)
                out.extend(a.args if type(a) is type(n) else (a,))
            if not out:
                return Const(unit)
            return out[0] if len(out) == 1 else type(n)(tuple(out))
        if isinstance(n, Implies):
            a, b = k
            if isinstance(a, Const):
                return b if a.value else TRUE
            if isinstance(b, Const):
                return TRUE if b.value else negate(a)
            return Implies(a, b)
        if isinstance(n, (Xor, Iff)):
            a, b = k
            if isinstance(a, Const):
                a, b = b, a
            same = isinstance(n, Iff)
            if isinstance(b, Const):
                if isinstance(a, Const):
                    return Const((a.value == b.value) == same)
                return a if b.value == same else negate(a)
            return Iff(a, b) if same else Not(Iff(a, b))
        raise ValueError(f"not a Boolean formula node: {type(n).__name__}")

    return fold(f, combine)


def _text(f, names) -> str:
    """Infix text of a Boolean formula, every compound operand in parentheses."""
    def wrap(node, s):
        return s if isinstance(node, (Var, Const, Not)) else f"({s})"

    def combine(n, k):
        if isinstance(n, Const):
            return "True" if n.value else "False"
        if isinstance(n, Var):
            return names[n.name] + ("'" if n.primed else "")
        if isinstance(n, Not):
            return "!" + wrap(n.arg, k[0])
        kids = [wrap(c, s) for c, s in zip(children(n), k)]
        if isinstance(n, (And, Or)):
            return (" & " if isinstance(n, And) else " | ").join(kids)
        return f"{kids[0]} {'->' if isinstance(n, Implies) else '<->'} {kids[1]}"

    return fold(f, combine)


def _wrapped(f, names) -> str:
    """:func:`_text` of ``f``, in parentheses unless it is a literal."""
    s = _text(f, names)
    return s if isinstance(f, (Var, Const, Not)) else f"({s})"


def _gr1c_names(bits) -> dict:
    """gr1kit bit name -> a distinct gr1c identifier for it."""
    out, taken = {}, set()
    for name in bits:
        base = name if _IDENT.match(name) else re.sub(r"[^A-Za-z0-9_.]", "_", name)
        if not re.match(r"[A-Za-z_]", base):
            base = "_" + base
        cand, k = base, 1
        while cand in taken or cand in _RESERVED:
            cand, k = f"{base}_{k}", k + 1
        taken.add(cand)
        out[name] = cand
    return out


def dump_gr1c(spec: GR1Spec, semantics: str | None = None) -> Gr1cSpec:
    """Write ``spec`` in gr1c's language.

    Parameters
    ----------
    spec : GR1Spec
    semantics : str or None
        The initial-condition semantics to decide (default: the
        specification's own, else ``standard``).

    Returns
    -------
    Gr1cSpec
        Guaranteed: gr1c run on ``text`` with ``-n init`` gives the verdict
        gr1kit gives ``spec`` under ``semantics`` (module docstring).

    Raises
    ------
    SpecSemanticError
        Under ``standard`` semantics, an env init conjunct that reads a sys
        variable or a sys init conjunct that reads an env variable (gr1c's
        ``ALL_ENV_EXIST_SYS_INIT`` has no such reading).
    """
    semantics = resolve_semantics(semantics, spec.semantics)
    layout = IntLayout(spec.variables)
    owner_bits = {"env": [], "sys": []}
    for v in spec.variables:
        owner_bits[v.owner].extend([v.name] if v.is_bool
                                   else bit_names(v.name, v.lo, v.hi))
    names = _gr1c_names(owner_bits["env"] + owner_bits["sys"])
    owner_of = {b: o for o, bs in owner_bits.items() for b in bs}
    parts = {}
    for part in ("env_init", "sys_init", "env_safety", "sys_safety",
                 "env_liveness", "sys_liveness"):
        formulas = []
        for c in spec.part(part):
            f = _fold_constants(blast_formula(c.formula, layout))
            if semantics == "standard" and part.endswith("_init"):
                side = part.split("_")[0]
                other = sorted(v.name for v in variables_of(f) if owner_of[v.name] != side)
                if other:
                    raise SpecSemanticError(
                        f"{c.id}: gr1c's reading of standard semantics"
                        f" (ALL_ENV_EXIST_SYS_INIT) needs {side} init over {side}"
                        f" variables only; this conjunct reads {', '.join(other)}",
                        c.source.file or spec.name, c.source.line, c.source.column)
            formulas.append(f)
        parts[part] = formulas
    for v in spec.variables:
        if v.is_bool:
            continue
        init, safety = ("env_init", "env_safety") if v.owner == "env" else ("sys_init",
                                                                            "sys_safety")
        for f in (range_constraint(v.name, v.lo, v.hi),
                  range_constraint(v.name, v.lo, v.hi, primed=True)):
            if f != TRUE:
                if not has_primed(f):
                    parts[init].append(_fold_constants(f))
                parts[safety].append(_fold_constants(f))
    goal_vars = []
    for part in ("env_liveness", "sys_liveness"):
        goals = []
        for f in parts[part]:
            if has_primed(f):
                g = _fresh(f"_goal{len(goal_vars)}", names)
                goal_vars.append(g)
                names[g] = g
                parts["sys_safety"].append(Iff(Var(g, True), f))
                f = Var(g)
            goals.append(f)
        parts[part] = goals

    def section(label, formulas, op, empty):
        body = [f for f in formulas if f != TRUE]
        if any(f == FALSE for f in body):
            body = [FALSE]
        texts = [_wrapped(f, names) for f in body] or [empty]
        if op:
            texts = [f"{op} {t}" for t in texts]
        return f"{label}: " + " & ".join(texts) + ";"

    lines = [
        "ENV: " + " ".join(names[b] for b in owner_bits["env"]) + ";",
        "SYS: " + " ".join([names[b] for b in owner_bits["sys"]] + goal_vars) + ";",
        section("ENVINIT", parts["env_init"], "", "True"),
        section("SYSINIT", parts["sys_init"], "", "True"),
        section("ENVTRANS", parts["env_safety"], "[]", "True"),
        section("SYSTRANS", parts["sys_safety"], "[]", "True"),
        section("ENVGOAL", parts["env_liveness"], "[]<>", "True"),
        section("SYSGOAL", parts["sys_liveness"], "[]<>", "True"),
    ]
    back = {g: b for b, g in names.items() if b not in goal_vars}
    return Gr1cSpec(text="\n".join(lines) + "\n", init=INIT_OPTION[semantics],
                    names=back, goal_vars=tuple(goal_vars))


def _fresh(base, names) -> str:
    taken = set(names.values())
    cand, k = base, 1
    while cand in taken:
        cand, k = f"{base}_{k}", k + 1
    return cand
