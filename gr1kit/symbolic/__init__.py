"""Symbolic GR(1) games on BDDs: the only package that imports ``dd``.

``backend`` (BDD managers), ``game`` (a specification as BDDs),
``fixpoint`` (Cpre and the GR(1) fixpoints), ``solver`` (solving a game:
options and result), ``processes`` (the solver's forked helpers),
``strategy`` (strategy relations), ``explicit`` (the explicit automaton),
``certificates`` (the checker's certificate), ``unrealizable`` (why a
specification fails: cores) and ``counter`` (the environment's side).
"""
from __future__ import annotations

import importlib

from ..logic.semantics import SEMANTICS

#: Each public name -> the module that defines it.  A name is imported
#: when first used, so that a command loads only the modules it needs (a
#: realizability check never imports the counter-strategy or the cores).
_HOME = {
    "available_backends": "backend", "make_manager": "backend",
    "FUNCTION_KINDS": "certificates", "certificate": "certificates",
    "function_kind": "certificates",
    "CounterRun": "counter", "CounterStrategy": "counter", "counter_run": "counter",
    "counter_strategy": "counter", "extract_counter": "counter",
    "ExplicitStrategy": "explicit", "extract_explicit": "explicit",
    "cpre": "fixpoint", "goal_layers": "fixpoint",
    "Game": "game", "encode_spec": "game",
    "Solution": "solver", "SolveOptions": "solver", "solve_game": "solver",
    "solve_gr1": "solver",
    "SymbolicStrategy": "strategy", "dump_symbolic_strategy": "strategy",
    "load_symbolic_strategy": "strategy", "reachable_states": "strategy",
    "synthesize_strategy": "strategy",
    "Diagnosis": "unrealizable", "diagnose": "unrealizable", "quickxplain": "unrealizable",
    "subgame": "unrealizable",
}

__all__ = ["available_backends", "make_manager", "Game", "encode_spec", "SEMANTICS",
           "Solution", "SolveOptions", "cpre", "goal_layers", "solve_game", "solve_gr1",
           "ExplicitStrategy", "SymbolicStrategy", "certificate", "function_kind",
           "FUNCTION_KINDS", "dump_symbolic_strategy", "extract_explicit",
           "load_symbolic_strategy", "reachable_states", "synthesize_strategy", "Diagnosis",
           "diagnose", "quickxplain", "subgame",
           "CounterRun", "CounterStrategy", "counter_run", "counter_strategy",
           "extract_counter"]


def __getattr__(name):
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{home}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
