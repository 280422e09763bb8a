"""Warnings about a specification that is valid but likely not what was meant.

Every reader's specification passes through :func:`spec_warnings` when a
command asks for warnings (``load_spec(path, warn=...)``).  Nothing is
changed: a warning only says what the formula means.

- An integer variable compared with a constant outside its range by ``=``
  or ``!=`` (``a = 7`` for ``a: 0...3``): always false, or always true.
- An ordering comparison of an integer variable with a constant that can
  never hold (``a > 5`` for ``a: 0...3``).  One that always holds is not
  reported: ``a < 4`` is a plain way to write a bound.
- A specification with no variables and no conjuncts at all (an empty
  file, or sections misspelt): realizable, trivially.
"""
from __future__ import annotations

from ..errors import SpecSemanticError
from ..logic.ast import Compare, Num, Var, postorder
from ..logic.printer import to_text
from ..logic.spec import _err

__all__ = ["spec_warnings"]

_FLIP = {"=": "=", "!=": "!=", "<": ">", "<=": ">=", ">": "<", ">=": "<="}


def _outcome(op, lo, hi, n):
    """True / False when ``v op n`` is constant over ``lo..hi``, else None."""
    if op in ("=", "!="):
        return None if lo <= n <= hi else op == "!="
    holds = {"<": lambda v: v < n, "<=": lambda v: v <= n,
             ">": lambda v: v > n, ">=": lambda v: v >= n}[op]
    # Monotone in v: constant iff both ends of the range agree.
    return holds(lo) if holds(lo) == holds(hi) else None


def spec_warnings(spec) -> list:
    """One message per comparison that is constant because of a constant
    outside the compared variable's range (see the module docstring)."""
    ints = {v.name: v for v in spec.variables if not v.is_bool}
    out = []
    if not spec.variables and not any(True for _ in spec.conjuncts()):
        out.append(f"{spec.name}: no variables and no conjuncts: the specification is empty"
                   " and realizable trivially; are the section headers right?")
    if not ints:
        return out   # a comparison needs an integer variable to be constant
    for _, conj in spec.conjuncts():
        found = []
        for node in postorder(conj.formula):
            if not isinstance(node, Compare):
                continue
            var, op, num = node.left, node.op, node.right
            if isinstance(var, Num) and isinstance(num, Var):
                var, op, num = num, _FLIP[op], var
            if isinstance(var, Var) and isinstance(num, Num) and var.name in ints:
                v = ints[var.name]
                got = _outcome(op, v.lo, v.hi, num.value)
                if op in ("=", "!=") and got is not None:
                    found.append(
                        f"'{to_text(node)}' compares {var.name} ({v.lo}...{v.hi}) with"
                        f" {num.value}, outside its range: it is always"
                        f" {'true' if got else 'false'}")
                elif got is False:
                    found.append(f"'{to_text(node)}' never holds: {var.name} is in"
                                 f" {v.lo}...{v.hi}")
        for message in sorted(set(found)):
            out.append(str(_err(SpecSemanticError, message, conj, spec.name)))
    return out
