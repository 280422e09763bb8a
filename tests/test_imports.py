"""Imports point down the pipeline (../shared/STYLE.md and the README's
"Layout"): fail on one that points up, on dd or z3 imported outside their
packages, on the command line reaching past the library's public faces, on
a benchmark using a private name, on the test oracle importing what it
judges, and on a module that needs the optional matplotlib to be imported."""
import ast
import os
import subprocess
import sys

import gr1kit

ROOT = os.path.dirname(gr1kit.__file__)
REPO = os.path.dirname(ROOT)

# Each module's layer: a package, or a top-level module of the pipeline.
TOP_LEVEL = {"errors.py": "errors", "files.py": "errors", "limits.py": "errors", "synthesis.py": "pipeline", "explanation.py": "pipeline",
             "testing.py": "testing", "cli.py": "face", "__init__.py": "errors",
             "_on_use.py": "errors",
             "__main__.py": "face"}
PACKAGE_LAYER = {"commands": "face"}

_BELOW_TASKS = {"errors", "logic", "formats", "lang", "maps"}
_LIBRARY = _BELOW_TASKS | {"tasks", "symbolic", "check", "pipeline"}
# What each layer may import from gr1kit (besides itself).
ALLOWED = {
    "errors": set(),
    "logic": {"errors"},
    "formats": {"errors", "logic"},
    "lang": {"errors", "logic"},
    "maps": {"errors", "logic"},
    "tasks": _BELOW_TASKS,
    "symbolic": {"errors", "logic", "formats"},
    "check": {"errors", "logic", "formats"},
    "pipeline": _LIBRARY,
    "run": _LIBRARY,
    "sim": _LIBRARY | {"run"},
    "bench": _LIBRARY | {"run", "sim"},
    # testing draws maps, expansions and template tasks with bench's generators
    "testing": _LIBRARY | {"run", "sim", "bench"},
    "face": _LIBRARY | {"run", "sim", "bench", "testing", "face"},
}
# Packages whose insides the command line may not reach: their package
# face (``__init__``'s ``__all__``) only.
FACE_ONLY = {"symbolic", "check"}
THIRD_PARTY_HOME = {"dd": "symbolic", "z3": "check"}


def _layer_of_target(parts) -> str:
    """The layer of ``gr1kit.<parts...>``."""
    head = parts[0]
    if head.startswith("__"):          # gr1kit/__init__.py's own names (__version__)
        return "errors"
    if head + ".py" in TOP_LEVEL:
        return TOP_LEVEL[head + ".py"]
    return PACKAGE_LAYER.get(head, head)


def _modules(root):
    for dirpath, _, files in os.walk(root):
        for f in files:
            if f.endswith(".py"):
                path = os.path.join(dirpath, f)
                yield os.path.relpath(path, root), path


def _imports(path, pkg_parts):
    """``(module, names)`` of every import in ``path``: ``names`` is the
    tuple of names a ``from`` import takes (empty for ``import m``)."""
    tree = ast.parse(open(path, encoding="utf-8").read())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, ()
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg_parts[:len(pkg_parts) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
                if node.module is None:
                    for a in node.names:
                        yield mod + "." + a.name, ()
                    continue
                yield mod, tuple(a.name for a in node.names)
            else:
                yield node.module, tuple(a.name for a in node.names)


def _layer(rel) -> str:
    parts = rel.split(os.sep)
    if len(parts) == 1:
        return TOP_LEVEL.get(parts[0], "face")
    return PACKAGE_LAYER.get(parts[0], parts[0])


def _is_private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _violations(root) -> list:
    """What breaks the rules among the modules below ``root`` (a tree laid
    out as ``gr1kit/``)."""
    bad = []
    for rel, path in _modules(root):
        layer = _layer(rel)
        assert layer in ALLOWED, f"{rel}: no layer {layer!r} in ALLOWED; place it"
        pkg_parts = ["gr1kit"] + rel.split(os.sep)[:-1]
        for mod, names in _imports(path, pkg_parts):
            parts = mod.split(".")
            third = THIRD_PARTY_HOME.get(parts[0])
            if third is not None and layer != third:
                bad.append(f"{rel} imports {mod} (only gr1kit/{third}/ may)")
            if parts[0] != "gr1kit" or len(parts) < 2:
                continue
            target = _layer_of_target(parts[1:])
            if target == layer:
                continue
            if target not in ALLOWED[layer]:
                bad.append(f"{rel} imports {mod}: {layer} may not import {target}")
            if layer == "face":
                if target in FACE_ONLY and len(parts) > 2:
                    bad.append(f"{rel} imports {mod}: the command line uses"
                               f" gr1kit.{target}'s package face only")
                if any(_is_private(p) for p in parts[1:]) or any(map(_is_private, names)):
                    bad.append(f"{rel} imports a private name from {mod}: {names}")
    return bad


def test_imports_point_down():
    bad = _violations(ROOT)
    assert not bad, "\n".join(bad)


def test_benchmarks_use_no_private_names():
    bad = []
    bench = os.path.join(REPO, "benchmarks")
    for rel, path in _modules(bench):
        for mod, names in _imports(path, ["benchmarks"]):
            parts = mod.split(".")
            if parts[0] != "gr1kit":
                continue
            if any(_is_private(p) for p in parts) or any(map(_is_private, names)):
                bad.append(f"benchmarks/{rel} imports a private name from {mod}: {names}")
    assert not bad, "\n".join(bad)


def test_the_readme_describes_this_house():
    """The README's layout paragraph names every layer, in the order the
    imports allow (each may import only what comes before it)."""
    text = open(os.path.join(REPO, "README.md"), encoding="utf-8").read()
    layout = text[text.index("## Layout"):]
    layout = layout[:layout.index("\n## ", 4)] if "\n## " in layout[4:] else layout
    order = ["logic", "formats", "lang", "maps", "tasks", "symbolic", "check",
             "synthesis", "run", "commands"]
    where = [layout.find(f"gr1kit/{n}") for n in order]
    assert all(w >= 0 for w in where), dict(zip(order, where))
    assert where == sorted(where), dict(zip(order, where))
    for layer in ("logic", "formats", "lang", "maps", "tasks", "symbolic", "check"):
        # a layer may import only layers named before it in the paragraph
        before = set(order[:order.index(layer)]) | {"errors"}
        assert ALLOWED[layer] <= before, (layer, ALLOWED[layer] - before)


def test_the_rules_bite(tmp_path):
    """Each rule reports a module that breaks it."""
    for sub, text in {
        "commands/a.py": "from ..symbolic.solver import solve_gr1\n",
        "commands/b.py": "from ..tasks import _load\n",
        "logic/c.py": "from ..symbolic import solve_gr1\n",
        "formats/d.py": "from ..tasks import load_spec\n",
        "maps/e.py": "import z3\n",
        "check/f.py": "from ..symbolic import Game\n",
    }.items():
        f = tmp_path / sub
        f.parent.mkdir(exist_ok=True)
        f.write_text(text)
    bad = "\n".join(_violations(tmp_path))
    for sub in ("commands/a.py", "commands/b.py", "logic/c.py", "formats/d.py", "maps/e.py",
                "check/f.py"):
        assert sub.replace("/", os.sep) in bad, (sub, bad)


def test_the_oracle_shares_no_code_with_what_it_judges():
    """tests/oracle imports nothing of gr1kit but gr1kit.logic, and neither dd nor z3."""
    here = os.path.join(REPO, "tests", "oracle")
    bad = []
    for rel, path in _modules(here):
        for mod, _ in _imports(path, ["oracle"]):
            parts = mod.split(".")
            if parts[0] in THIRD_PARTY_HOME or (parts[0] == "gr1kit" and parts[1:2] != ["logic"]):
                bad.append(f"tests/oracle/{rel} imports {mod}")
    assert not bad, "\n".join(bad)


def test_every_module_imports_without_matplotlib():
    """The default run collects every module of gr1kit/ for its doctests:
    none may need the optional matplotlib to be imported."""
    code = ("import importlib, pkgutil, sys\n"
            "sys.modules['matplotlib'] = None\n"     # import matplotlib now fails
            "import gr1kit\n"
            "for m in pkgutil.walk_packages(gr1kit.__path__, 'gr1kit.'):\n"
            "    if m.name != 'gr1kit.__main__':\n"
            "        importlib.import_module(m.name)\n")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=REPO)


def test_the_test_folders_mirror_the_package():
    """Each folder of tests/ is named after a package or module of gr1kit
    (or is the oracle, or the benchmarks' tests)."""
    here = os.path.dirname(os.path.abspath(__file__))
    faces = {d for d in os.listdir(ROOT) if os.path.isdir(os.path.join(ROOT, d))
             and not d.startswith("__")}
    faces |= {f[:-3] for f in os.listdir(ROOT) if f.endswith(".py")}
    folders = {d for d in os.listdir(here) if os.path.isdir(os.path.join(here, d))
               and not d.startswith(("__", "."))}
    assert folders - faces <= {"oracle", "benchmarks", "fuzz_crashers"}, folders - faces
