"""slugs' ``.slugsin`` format: prefix Boolean formulas with buffers.

Reading: each line of a formula section is one conjunct, with id
``SECTION:N`` (N from 1 within the section).  Operators ``! & | ^``,
constants ``0 1``, ``x'`` for next, and buffers: ``$ N f0 .. f(N-1)`` has
the value of its last formula, and ``? i`` inside it stands for ``fi``
(innermost buffer).  Buffer entries are shared, not copied, and an
operator applied to operands already met gives the node made before, so a
line costs the number of its distinct subformulas.  Every variable is
Boolean (slugs' compiler has already turned integers into bits named
``x@0.lo.hi, x@1, ..``).

Writing: :func:`dump_slugsin` prints any :class:`GR1Spec`; integer
variables become bits in slugs' layout, with slugs' "variable limits"
constraints, and a subformula used more than once is put in a buffer.
"""
from __future__ import annotations

import re

from ..errors import SpecSyntaxError
from ..logic.ast import (And, Const, FALSE, Iff, Implies, Not, Or, TRUE,
                         Temporal, Var, Xor, children, postorder)
from ..logic.bitblast import IntLayout, bit_names, blast_formula, range_constraint
from ..logic.spec import GR1Spec, SECTION_OF_PART, Variable, validate_spec, whole_number
from ._sections import read_parts, split_sections

__all__ = ["parse_slugsin", "parse_prefix", "dump_slugsin"]


_TOKEN = re.compile(r"\S+")   # \s is str.isspace for str patterns


def _count(tokens, k, err) -> int:
    digits = tokens[k]
    if len(digits) < 10 and digits.isascii() and digits.isdigit():
        return int(digits)   # what whole_number gives, without its checks
    try:
        return whole_number(digits)
    except ValueError as exc:
        raise err(str(exc), k) from None


_ARITY = {"!": 1, "&": 2, "|": 2, "^": 2}


def parse_prefix(line: str, path: str | None = None, line_no: int = 1, col0: int = 1):
    """Parse one prefix formula (a line of a ``.slugsin`` formula section).

    Raises
    ------
    SpecSyntaxError
        With the column of the offending token.
    """
    # Tokens as str.split() makes them (its whitespace is the regex's \s);
    # their columns are found only for an error message.
    tokens = line.split()

    def err(msg, k):
        """The error at token ``k`` (its index; ``len(tokens)``: the end)."""
        cols = [col0 + m.start() for m in _TOKEN.finditer(line)]
        return SpecSyntaxError(msg, path, line_no, cols[k] if k < len(cols) else col0)

    # Frames: (kind, operands needed, operands, token index); kind in
    # '!', '&', '|', '^', '$'.
    stack = []
    buffers = []    # stack of lists (entries of the open '$' buffers)
    variables = {}  # token -> its Var: one node per variable and line
    # One node per distinct subformula of the line, as for variables: an
    # operator applied to the same operand nodes gives the node made
    # before (generated files repeat a literal's whole pattern, slugs'
    # compiler writing ``! x`` as ``$ 1 ! | ^ x 0 | ^ 0 0 0``), so that the
    # encoding and the checks meet each subformula once.  The nodes are
    # immutable; the formula is the same tree.
    made = {}
    result = None
    n = len(tokens)
    i = 0
    arity = _ARITY
    while i < n:
        tok = tokens[i]
        at = i
        i += 1
        need = arity.get(tok)
        if need is not None:
            stack.append((tok, need, [], at))
            continue
        if tok == "$":
            if i >= n or not tokens[i].isdigit() or _count(tokens, i, err) < 1:
                raise err("'$' must be followed by a positive buffer size", at)
            size = _count(tokens, i, err)
            i += 1
            frame = ("$", size, [], at)
            stack.append(frame)
            buffers.append(frame[2])
            continue
        value = variables.get(tok)
        if value is None:
            if tok == "?":
                if i >= n or not tokens[i].isdigit():
                    raise err("'?' must be followed by a buffer index", at)
                idx = _count(tokens, i, err)
                i += 1
                if not buffers:
                    raise err(f"'? {idx}' outside any '$' buffer", at)
                if idx >= len(buffers[-1]):
                    raise err(f"'? {idx}' refers to buffer entry {idx}, but only"
                              f" {len(buffers[-1])} entries are complete here", at)
                value = buffers[-1][idx]
            elif tok == "0":
                value = FALSE
            elif tok == "1":
                value = TRUE
            else:
                name = tok[:-1] if tok.endswith("'") else tok
                if not name or "'" in name or not (name[0].isalpha() or name[0] == "_"):
                    raise err(f"unexpected token {tok!r}; expected an operator"
                              " (! & | ^ $ ?), 0, 1 or a variable name", at)
                value = variables[tok] = Var(name, tok.endswith("'"))
        # Reduce: hand the value to the open frames.
        while stack:
            kind, need, items, _ = stack[-1]
            items.append(value)
            if len(items) < need:
                break
            stack.pop()
            if kind == "$":
                buffers.pop()
                value = items[-1]
                continue
            key = (kind, id(items[0]), id(items[-1]))
            value = made.get(key)
            if value is None:
                if kind == "&":
                    value = And((items[0], items[1]))
                elif kind == "|":
                    value = Or((items[0], items[1]))
                elif kind == "!":
                    value = Not(items[0])
                else:
                    value = Xor(items[0], items[1])
                made[key] = value
        else:
            if result is not None:
                raise err(f"extra token {tok!r} after a complete formula", at)
            result = value
    if stack:
        kind, need, items, at = stack[-1]
        what = f"buffer '$ {need}'" if kind == "$" else f"operator {kind!r}"
        raise err(f"incomplete formula: {what} has {len(items)} of {need} operands", at)
    if result is None:
        raise err("empty formula", len(tokens))
    return result


def parse_slugsin(text: str, path: str = "<slugsin>") -> GR1Spec:
    """Read a ``.slugsin`` document into a validated :class:`GR1Spec`."""
    sections = split_sections(text, path)
    variables = []
    for section, owner in (("INPUT", "env"), ("OUTPUT", "sys")):
        for no, col, line in sections.get(section, []):
            name = line.split()[0]
            if len(line.split()) != 1 or name.endswith("'"):
                raise SpecSyntaxError(f"a variable name, got {line!r}", path, no, col)
            variables.append(Variable(name, owner))
    parts = read_parts(sections, path, parse_prefix)
    spec = GR1Spec(variables=tuple(variables), name=path, **parts)
    return validate_spec(spec)


# -- writing --------------------------------------------------------------

def _prefix(f) -> str:
    """Prefix text of a Boolean formula; shared subformulas go in a buffer."""
    parents = {}
    for node in postorder(f):
        for k in children(node):
            parents[id(k)] = parents.get(id(k), 0) + 1
    order = [n for n in postorder(f)
             if parents.get(id(n), 0) > 1 and not isinstance(n, (Var, Const))]
    index = {}

    def emit(node, top):
        # Builds the text of `node`, referring to buffer entries made so far.
        out = []
        stack = [node]
        while stack:
            n = stack.pop()
            if isinstance(n, str):
                out.append(n)
                continue
            if n is not top and id(n) in index:
                out.append(f"? {index[id(n)]}")
                continue
            if isinstance(n, Const):
                out.append("1" if n.value else "0")
            elif isinstance(n, Var):
                out.append(n.name + ("'" if n.primed else ""))
            elif isinstance(n, Not):
                out.append("!")
                stack.append(n.arg)
            elif isinstance(n, (And, Or)):
                op = "&" if isinstance(n, And) else "|"
                args = n.args
                out.extend([op] * (len(args) - 1))
                stack.extend(reversed(args))
            elif isinstance(n, Xor):
                out.append("^")
                stack.extend((n.right, n.left))
            elif isinstance(n, Implies):
                out.extend(["|", "!"])
                stack.extend((n.right, n.left))
            elif isinstance(n, Iff):
                out.extend(["!", "^"])
                stack.extend((n.right, n.left))
            elif isinstance(n, Temporal):
                raise ValueError("temporal operators cannot be written to slugsin")
            else:
                raise ValueError(f"not a Boolean formula node: {type(n).__name__}")
        return " ".join(out)

    if not order:
        return emit(f, None)
    entries = []
    for n in order:
        entries.append(emit(n, n))
        index[id(n)] = len(entries) - 1
    if id(f) not in index:
        entries.append(emit(f, None))
        size = len(entries)
    else:
        size = len(entries)
        entries.append(f"? {index[id(f)]}")
        size += 1
    return f"$ {size} " + " ".join(entries)


def dump_slugsin(spec: GR1Spec) -> str:
    """Write ``spec`` as ``.slugsin`` text (slugs' bit layout for integers).

    Guaranteed: reading the result gives a specification with the same
    realizability under either semantics; conjunct order is kept, and each
    part's integer range limits come after its own conjuncts, as slugs does.
    """
    layout = IntLayout(spec.variables, raw=True)
    lines = []
    for section, owner in (("INPUT", "env"), ("OUTPUT", "sys")):
        lines.append(f"[{section}]")
        for v in spec.variables:
            if v.owner != owner:
                continue
            lines.extend(bit_names(v.name, v.lo, v.hi, raw=True) if not v.is_bool else [v.name])
        lines.append("")
    limits = {"env_init": [], "sys_init": [], "env_safety": [], "sys_safety": []}
    for v in spec.variables:
        if v.is_bool:
            continue
        c0 = range_constraint(v.name, v.lo, v.hi, raw=True)
        c1 = range_constraint(v.name, v.lo, v.hi, raw=True, primed=True)
        if c0 == TRUE:
            continue
        init, safety = ("env_init", "env_safety") if v.owner == "env" else ("sys_init", "sys_safety")
        limits[init].append((f"## Variable limits: {v.lo}<={v.name}<={v.hi}", c0))
        limits[safety].append((f"## Variable limits: {v.lo}<={v.name}<={v.hi}", c0))
        limits[safety].append((f"## Variable limits: {v.lo}<={v.name}'<={v.hi}", c1))
    for part, section in SECTION_OF_PART.items():
        lines.append(f"[{section}]")
        for c in spec.part(part):
            lines.append(f"# {c.id}" + (f" ({c.source.where()})" if c.source.line else ""))
            lines.append(_prefix(blast_formula(c.formula, layout)))
        for comment, f in limits.get(part, []):
            lines.append(comment)
            lines.append(_prefix(f))
        lines.append("")
    return "\n".join(lines)
