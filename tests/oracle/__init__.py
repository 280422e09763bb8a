"""The test suite's explicit-state oracle: every state of a small
specification enumerated and its GR(1) game solved with Python sets.

It shares no code with what it judges: nothing from ``gr1kit.symbolic``
(no BDDs) nor ``gr1kit.check`` (no z3); formulas are evaluated by a fold
over the syntax tree of ``gr1kit.logic``.

- :mod:`.formulas`: the evaluator and the domains of variables.
- :mod:`.game`: the game, its winning set, layers, rank rule, reachable
  states and verdict; :func:`realizable_spec` weakens a spec until it is
  realizable.
- :mod:`.documents`: a Mealy strategy and a certificate built from the
  fixpoints, and the strategy a certificate defines.
- :mod:`.judges`: verdicts on strategy and counter-strategy documents.
"""
from .documents import certificate_document, strategy_document, strategy_from_certificate
from .formulas import domain, evaluate, holds, valuations
from .game import Game, realizable_spec
from .judges import Judgement, judge_counterstrategy, judge_strategy

__all__ = ["Game", "realizable_spec", "evaluate", "domain", "holds", "valuations",
           "strategy_document", "certificate_document", "strategy_from_certificate",
           "Judgement", "judge_strategy", "judge_counterstrategy"]
