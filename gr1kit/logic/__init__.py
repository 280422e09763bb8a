"""Formulas and GR(1) specifications: no BDDs, no z3."""
from .ast import *  # noqa: F401,F403
from .ast import __all__ as _ast_all
from .parser import RESERVED_WORDS, is_name, parse_formula
from .printer import to_text
from .spec import *  # noqa: F401,F403
from .spec import __all__ as _spec_all

__all__ = list(_ast_all) + ["parse_formula", "RESERVED_WORDS", "is_name", "to_text"] + list(_spec_all)
