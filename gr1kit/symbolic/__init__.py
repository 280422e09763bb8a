"""Symbolic GR(1) games on BDDs: the only package that imports ``dd``.

``backend`` (BDD managers), ``game`` (a specification as BDDs),
``fixpoint`` (Cpre and the GR(1) fixpoints), ``solver`` (solving a game:
options and result), ``processes`` (the solver's forked helpers),
``strategy`` (strategy relations), ``explicit`` (the explicit automaton),
``certificates`` (the checker's certificate), ``unrealizable`` (why a
specification fails: cores) and ``counter`` (the environment's side).
"""
from ..logic.semantics import SEMANTICS
from .backend import available_backends, make_manager
from .certificates import FUNCTION_KINDS, certificate, function_kind
from .counter import (CounterRun, CounterStrategy, counter_run, counter_strategy,
                      extract_counter)
from .explicit import ExplicitStrategy, extract_explicit
from .fixpoint import cpre, goal_layers
from .game import Game, encode_spec
from .solver import Solution, SolveOptions, solve_game, solve_gr1
from .strategy import (SymbolicStrategy, dump_symbolic_strategy, load_symbolic_strategy,
                       reachable_states, synthesize_strategy)
from .unrealizable import Diagnosis, diagnose, quickxplain, subgame

__all__ = ["available_backends", "make_manager", "Game", "encode_spec", "SEMANTICS",
           "Solution", "SolveOptions", "cpre", "goal_layers", "solve_game", "solve_gr1",
           "ExplicitStrategy", "SymbolicStrategy", "certificate", "function_kind",
           "FUNCTION_KINDS", "dump_symbolic_strategy", "extract_explicit",
           "load_symbolic_strategy", "reachable_states", "synthesize_strategy", "Diagnosis",
           "diagnose", "quickxplain", "subgame",
           "CounterRun", "CounterStrategy", "counter_run", "counter_strategy",
           "extract_counter"]
