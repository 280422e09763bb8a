"""Import dd's modules without networkx.

dd imports networkx when it is first imported (``dd._utils``), for one
thing gr1kit never asks of it: ``dd.bdd.to_nx``, a BDD as a networkx graph.
networkx takes most of the time of ``import dd.cudd`` (about 0.1 s of a
tiny game's 0.2 s whole process), so dd is imported here with networkx
made unimportable for that moment, and dd's reference to it is then given
a stand-in that imports networkx when first used: ``to_nx`` still works.
"""
from __future__ import annotations

import importlib
import sys
import threading

__all__ = ["import_dd"]

_LOCK = threading.Lock()


class _NetworkxOnUse:
    """Stands for the networkx module; imports it at the first attribute."""

    def __getattr__(self, name):
        return getattr(importlib.import_module("networkx"), name)


def import_dd(name: str):
    """Return dd's module ``name`` (``"dd.cudd"``, ``"dd.autoref"``).

    Guaranteed: the module is the one ``import name`` gives; networkx is
    imported only if something already had (or later has) imported it.

    Raises
    ------
    ImportError
        As ``import name`` would.
    """
    if name in sys.modules or "networkx" in sys.modules or "dd._utils" in sys.modules:
        return importlib.import_module(name)
    with _LOCK:
        hidden = "networkx" not in sys.modules
        if hidden:
            sys.modules["networkx"] = None   # ``import networkx`` raises ImportError
        try:
            module = importlib.import_module(name)
        finally:
            if hidden and sys.modules.get("networkx", 0) is None:
                del sys.modules["networkx"]
        utils = sys.modules.get("dd._utils")
        if hidden and utils is not None and getattr(utils, "_nx", 0) is None:
            utils._nx = _NetworkxOnUse()
    return module
