"""Imports point down the pipeline (../shared/STYLE.md): fail on one that
points up, or on dd/z3 imported outside their packages."""
import ast
import os

import gr1kit

ROOT = os.path.dirname(gr1kit.__file__)

# What each package may import from gr1kit (besides itself and errors).
ALLOWED = {
    "logic": set(),
    "formats": {"logic", "lang", "maps"},
    "lang": {"logic", "maps"},
    "maps": {"logic"},
    "symbolic": {"logic", "formats"},
    "check": {"logic", "formats"},
    "run": {"logic", "formats", "lang", "maps", "symbolic", "check"},
    "commands": None,  # the CLI layer may import anything
}
THIRD_PARTY_HOME = {"dd": "symbolic", "z3": "check"}


def _modules():
    for dirpath, _, files in os.walk(ROOT):
        for f in files:
            if f.endswith(".py"):
                path = os.path.join(dirpath, f)
                rel = os.path.relpath(path, ROOT)
                yield rel, path


def _imports(path, rel):
    tree = ast.parse(open(path, encoding="utf-8").read())
    pkg_parts = ["gr1kit"] + rel.split(os.sep)[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg_parts[:len(pkg_parts) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
                if node.module is None:
                    for a in node.names:
                        yield mod + "." + a.name
                    continue
                yield mod
            else:
                yield node.module


def test_imports_point_down():
    bad = []
    for rel, path in _modules():
        top = rel.split(os.sep)[0]
        layer = top if os.sep in rel else None
        for mod in _imports(path, rel):
            parts = mod.split(".")
            third = THIRD_PARTY_HOME.get(parts[0])
            if third is not None and layer != third:
                bad.append(f"{rel} imports {mod} (only gr1kit/{third}/ may)")
            if parts[0] != "gr1kit" or len(parts) < 2 or layer is None:
                continue
            target = parts[1]
            allowed = ALLOWED.get(layer)
            if allowed is None or target in (layer, "errors", "__init__") or target.endswith("testing"):
                continue
            if target in ALLOWED and target not in allowed:
                bad.append(f"{rel} imports {mod}: {layer}/ may not import {target}/")
    assert not bad, "\n".join(bad)
