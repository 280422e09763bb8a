"""Formulas and GR(1) specifications: no BDDs, no z3."""
from .ast import *  # noqa: F401,F403
from .ast import __all__ as _ast_all
from .printer import to_text
from .semantics import DEFAULT_SEMANTICS, SEMANTICS, check_semantics, resolve_semantics
from .spec import *  # noqa: F401,F403
from .spec import __all__ as _spec_all

__all__ = list(_ast_all) + ["parse_formula", "RESERVED_WORDS", "is_name", "to_text",
                            "SEMANTICS", "DEFAULT_SEMANTICS", "check_semantics",
                            "resolve_semantics"] + list(_spec_all)


_FROM_PARSER = ("parse_formula", "RESERVED_WORDS", "is_name")


def __getattr__(name):
    # The formula parser (and lark, 25-30 ms to import) is loaded on first
    # use: reading slugsin, for one, never needs it.
    if name in _FROM_PARSER:
        from . import parser
        return getattr(parser, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
