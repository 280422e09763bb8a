"""Structured English -> GR(1) (knows proposition names, not geometry).

Parse with :func:`parse_program`, compile with :func:`compile_program`
against a :class:`Vocabulary` and a :class:`Topology`; the result is a
frozen :class:`CompiledTask`.  :func:`recompile` and :func:`order_goals`
serve re-synthesis (paper Algorithms 1 and 2).
"""
from .compiler import compile_english, compile_program
from .locations import ENCODINGS, IntegerEncoding, OneHot, make_encoding
from .model import (EXPLORATION_ORDERS, CompiledTask, CompileOptions, InitialState,
                    ResynthesisTrigger, Topology, Vocabulary, var_name)
from .parser import KEYWORDS, Locative, Program, Sentence, parse_program, parse_sentence
from .resynthesis import order_goals, recompile, reorder_goals

__all__ = [
    "CompiledTask", "CompileOptions", "EXPLORATION_ORDERS", "InitialState",
    "ResynthesisTrigger", "Topology", "Vocabulary", "compile_english",
    "compile_program", "order_goals", "recompile", "reorder_goals", "var_name",
    "ENCODINGS", "IntegerEncoding", "OneHot", "make_encoding",
    "KEYWORDS", "Locative", "Program", "Sentence", "parse_program", "parse_sentence",
]
