"""Dispatch a strategy or certificate document to its checker."""
from __future__ import annotations

from ..errors import InputError, SchemaError
from .certificate import verify_certificate
from .explicit import verify_strategy
from .strategy_io import load_json_document

__all__ = ["verify_document"]


def verify_document(spec, source, semantics: str | None = None, **options):
    """Verify a ``gr1kit-strategy`` or ``gr1kit-certificate`` document.

    Parameters
    ----------
    spec : GR1Spec
    source : dict, str or path
    semantics : {"standard", "robotics"}, optional
    **options
        Passed to :func:`~gr1kit.check.verify_strategy` or
        :func:`~gr1kit.check.verify_certificate` (``jobs`` and ``journal``
        to the latter only).

    Returns
    -------
    CheckResult

    Raises
    ------
    SchemaError
        Neither format, or malformed.
    InputError
        A ``journal`` with an explicit strategy.
    """
    doc, path = load_json_document(source, "strategy or certificate")
    fmt = doc.get("format")
    if fmt == "gr1kit-strategy":
        options.pop("jobs", None)       # an explicit check runs in one process
        if options.pop("journal", None) is not None:
            raise InputError("a journal is kept for certificates only; this is an explicit"
                             " strategy, checked in one run", path)
        return verify_strategy(spec, doc, semantics, **options)
    if fmt == "gr1kit-certificate":
        return verify_certificate(spec, doc, semantics, **options)
    raise SchemaError(f"$.format: expected 'gr1kit-strategy' or 'gr1kit-certificate',"
                      f" got {fmt!r}", path)
