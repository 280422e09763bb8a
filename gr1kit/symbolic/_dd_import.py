"""Import dd's modules without networkx, and dd.cudd without what a solve never uses.

dd imports networkx when it is first imported (``dd._utils``), for one
thing gr1kit never asks of it: ``dd.bdd.to_nx``, a BDD as a networkx graph.
networkx takes most of the time of ``import dd.cudd`` (about 0.1 s of a
tiny game's 0.2 s whole process), so dd is imported here with networkx
made unimportable for that moment, and dd's reference to it is then given
a stand-in that imports networkx when first used: ``to_nx`` still works.

``dd.cudd`` also imports dd's expression parser (``dd._parser``, with ply),
its pure-Python BDDs (``dd.bdd``, ``dd.autoref``) and its copying between
files and managers (``dd._copy``), for methods gr1kit's solves do not call;
they are imported when one is called (:func:`gr1kit._on_use.importing`),
which keeps their imports (ply, inspect, shelve; about 15 ms with
dataclasses' ``inspect``, gr1kit/__init__.py) out of a small game's start.
"""
from __future__ import annotations

import importlib
import sys
import threading

from .._on_use import OnUse, importing

__all__ = ["import_dd"]

_LOCK = threading.Lock()


# What dd.cudd imports for methods a solve does not call (with dd._utils's
# subprocess, shlex and textwrap, for drawing a BDD with graphviz and for
# the text of some errors), and what dd.bdd (whose minterm enumeration
# dd.cudd's pick_iter uses) imports for its parser and for warnings about
# leaked references.  dd.cudd's logger drops its info message (one per
# manager) without importing logging while nothing has (QuietLogging).
_LATER = {"dd.cudd": ("dd._parser", "dd.bdd", "dd.autoref", "dd._copy", "pickle", "pprint",
                      "subprocess", "shlex", "textwrap", "logging"),
          "dd.bdd": ("dd._parser", "inspect", "pickle", "pprint", "logging")}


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
            module = importing(lambda: importlib.import_module(name),
                               _LATER.get(name, ()), _LATER)
        finally:
            if hidden and sys.modules.get("networkx", 0) is None:
                del sys.modules["networkx"]
        utils = sys.modules.get("dd._utils")
        if hidden and utils is not None and getattr(utils, "_nx", 0) is None:
            utils._nx = OnUse("networkx")
    return module
