"""Independent z3 checks of what the solver emits.

This package is the only one that imports z3, and it never imports
:mod:`gr1kit.symbolic` (nor dd): it trusts the parsed specification and the
document it is given, nothing else.

- :func:`verify_strategy`: an explicit Mealy strategy (``docs/formats/strategy.md``).
- :func:`verify_certificate`: a symbolic certificate (``docs/formats/certificate.md``).
- :func:`verify_document`: either, by the document's ``format`` field.
- :func:`verify_history`: a run directory of the explorer, obligations
  H1-H5 of every re-synthesis (:mod:`.history`).

Each returns a frozen :class:`CheckResult`; the argument that the checked
obligations imply correctness is in ``proofs/``.
"""
from .certificate import verify_certificate
from .explicit import TruthMemo, resolve_semantics, verify_strategy
from .result import (OBLIGATIONS, CheckResult, ConjunctRef, ExtraObligations, Failure,
                     Lasso, StateView)
from .strategy_io import ExplicitStrategy, load_json_document, read_strategy
from .document import verify_document
from .history import HistoryResult, check_resynthesis, verify_history

__all__ = ["verify_strategy", "verify_certificate", "verify_document",
           "resolve_semantics", "read_strategy", "load_json_document",
           "ExplicitStrategy", "CheckResult", "Failure", "Lasso", "StateView",
           "ConjunctRef", "ExtraObligations", "OBLIGATIONS", "verify_history",
           "check_resynthesis", "HistoryResult", "TruthMemo"]
