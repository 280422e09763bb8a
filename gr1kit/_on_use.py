"""Modules imported where they are first used, not where they are named.

Start-up is most of a small game's whole process (docs/performance.md).
Some modules a gr1kit command imports name modules they use only now and
then: ``dataclasses`` imports ``inspect`` to write a docstring for a class
that has none (every gr1kit dataclass has one); ``dd.cudd`` imports dd's
expression parser (with ply), its pure-Python BDDs (``dd.bdd``,
``dd.autoref``), its file copying (``dd._copy``), pickle and others, for
methods a solve does not call (gr1kit/symbolic/_dd_import.py).
:func:`importing` runs such an import with a stand-in (:class:`OnUse`)
for each of those modules: the importer keeps the
stand-in, which imports the real module at the first attribute asked of
it and reads every attribute from that module, so the importer works as
before, a moment later where it needs the module and never where it does
not.  The stand-ins leave ``sys.modules`` when the import is done, so
``import NAME`` anywhere gives the real module as always.

``logging`` is the one module named at import and used at once: dd.cudd
makes its logger when it is imported and logs an info message for every
manager.  Its stand-in (:class:`QuietLogging`) hands out loggers
(:class:`QuietLogger`) that drop debug and info messages for as long as
nothing has imported ``logging``: until then nothing can have configured
a handler or a level, so Python's default holds (the level WARNING), under
which those messages are dropped anyway.  Every other call, and every call
once ``logging`` is imported, goes to the real logger of the same name.
"""
from __future__ import annotations

import importlib
import sys
import threading
import types

__all__ = ["OnUse", "QuietLogging", "QuietLogger", "importing"]

_LOCK = threading.RLock()


class OnUse(types.ModuleType):
    """Stands for the module of its name; imports it at the first attribute.

    ``later`` maps a module's name to the modules its own import may leave
    for later in the same way (:func:`importing`)."""

    def __init__(self, name: str, later: dict | None = None):
        super().__init__(name)
        self._later = later or {}

    def __getattr__(self, attr):
        name = self.__name__
        module = sys.modules.get(name)
        if module is None or module is self or _initializing(module):
            # (import_module waits for another thread importing it)
            with _LOCK:
                if sys.modules.get(name) is self:
                    del sys.modules[name]   # asked for while its importer runs
                module = importing(lambda: importlib.import_module(name),
                                   self._later.get(name, ()), self._later)
        return getattr(module, attr)


class QuietLogging(OnUse):
    """Stands for ``logging``; its ``getLogger`` imports nothing."""

    def getLogger(self, name=None):
        return QuietLogger(name)


def _dropped(*args, **kwargs) -> None:
    return None


class QuietLogger:
    """The logger ``name`` of ``logging``, made when a message needs it.

    Guaranteed: every message is handled as the real logger would handle
    it: debug and info are dropped while ``logging`` is not imported (no
    configuration can exist, and the default level is WARNING); anything
    else is the real logger's.
    """

    __slots__ = ("_name", "_real")

    def __init__(self, name=None):
        self._name = name
        self._real = None

    def __getattr__(self, attr):
        real = self._real
        if real is None:
            if attr in ("debug", "info") and "logging" not in sys.modules:
                return _dropped
            real = self._real = importlib.import_module("logging").getLogger(self._name)
        return getattr(real, attr)


_STAND_INS = {"logging": QuietLogging}


def _initializing(module) -> bool:
    return getattr(getattr(module, "__spec__", None), "_initializing", False)


def importing(load, names, later: dict | None = None):
    """Return ``load()``, run with :class:`OnUse` stand-ins for the modules
    of ``names`` that are not imported yet (each imported, when it is, with
    stand-ins for ``later``'s modules of its name).

    Guaranteed: ``sys.modules`` afterwards holds no stand-in; a module of
    ``names`` is imported if and when something reads an attribute of it.
    """
    with _LOCK:
        stand = {name: _STAND_INS.get(name, OnUse)(name, later)
                 for name in names if name not in sys.modules}
        sys.modules.update(stand)
        try:
            return load()
        finally:
            for name, module in stand.items():
                if sys.modules.get(name) is module:
                    del sys.modules[name]
