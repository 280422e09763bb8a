"""Symbolic GR(1) games on BDDs: the only package that imports ``dd``."""
from .backend import available_backends, make_manager
from .game import Game, encode_spec
from .fixpoint import SEMANTICS, Solution, cpre, goal_layers, solve_game, solve_gr1
from .unrealizable import Diagnosis, diagnose, quickxplain, subgame
from .counter import (CounterRun, CounterStrategy, counter_run, counter_strategy,
                      extract_counter)
from .strategy import (ExplicitStrategy, SymbolicStrategy, certificate,
                       dump_symbolic_strategy, extract_explicit,
                       load_symbolic_strategy, reachable_states,
                       synthesize_strategy)

__all__ = ["available_backends", "make_manager", "Game", "encode_spec", "SEMANTICS",
           "Solution", "cpre", "goal_layers", "solve_game", "solve_gr1",
           "ExplicitStrategy", "SymbolicStrategy", "certificate",
           "dump_symbolic_strategy", "extract_explicit", "load_symbolic_strategy",
           "reachable_states", "synthesize_strategy", "Diagnosis", "diagnose",
           "quickxplain", "subgame",
           "CounterRun", "CounterStrategy", "counter_run", "counter_strategy",
           "extract_counter"]
