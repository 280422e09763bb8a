"""Modules imported where first used (gr1kit/_on_use.py): the importer works
as before, the module comes when asked for, and ``import NAME`` anywhere
still gives the real module."""
import subprocess
import sys


def _python_run(code: str):
    """Run ``code`` in a new interpreter: the words it printed, and its stderr."""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    return r.stdout.split(), r.stderr


def _python(code: str) -> list:
    return _python_run(code)[0]


def _modules(tmp_path, **sources):
    for name, text in sources.items():
        (tmp_path / f"{name}.py").write_text(text)
    return str(tmp_path)


def _importing_user(tmp_path, modules: dict, names, then: str, before: str = "",
                    later=None) -> list:
    """Write ``modules``, import ``user`` with stand-ins for ``names``, run
    ``then``; what it printed."""
    path = _modules(tmp_path, **modules)
    return _python(
        f"import sys; sys.path.insert(0, {path!r})\n{before}"
        "import importlib\n"
        "from gr1kit._on_use import OnUse, importing\n"
        f"user = importing(lambda: importlib.import_module('user'), {list(names)!r},"
        f" {later!r})\n" + then)


def test_a_stand_in_imports_its_module_at_the_first_attribute(tmp_path):
    out = _importing_user(
        tmp_path, {"user": "import used\n\ndef call():\n    return used.VALUE\n",
                   "used": "VALUE = 42\n"}, ["used"],
        "print('used' in sys.modules, isinstance(user.used, OnUse))\n"
        "print(user.call(), 'used' in sys.modules)\n"
        "import used\n"
        "print(type(used).__name__, user.used.VALUE is used.VALUE)\n")
    assert out == ["False", "True", "42", "True", "module", "True"]


def test_a_module_asked_for_while_its_importer_runs_is_the_real_one(tmp_path):
    # The importer reads an attribute at import time: the stand-in leaves
    # sys.modules then, and the real module is what stays there.
    out = _importing_user(
        tmp_path, {"user": "import used\nX = used.VALUE\n", "used": "VALUE = 7\n"},
        ["used"], "print(user.X, type(sys.modules['used']).__name__)\n")
    assert out == ["7", "module"]


def test_a_module_imported_already_is_used_as_it_is(tmp_path):
    out = _importing_user(
        tmp_path, {"user": "import used\n", "used": "VALUE = 1\n"}, ["used"],
        "print(user.used is used)\n", before="import used\n")
    assert out == ["True"]


def test_a_module_loaded_later_leaves_its_own_imports_for_later(tmp_path):
    out = _importing_user(
        tmp_path, {"user": "import mid\n", "mid": "import deep\nVALUE = 3\n",
                   "deep": "VALUE = 4\n"}, ["mid"],
        "print(user.mid.VALUE, 'deep' in sys.modules, sys.modules['mid'].deep.VALUE,"
        " 'deep' in sys.modules)\n", later={"mid": ("deep",)})
    assert out == ["3", "False", "4", "True"]


def test_an_import_that_fails_raises_as_the_import_would(tmp_path):
    path = _modules(tmp_path, user="import missing_module_x\n")
    r = subprocess.run(
        [sys.executable, "-c",
         f"import sys; sys.path.insert(0, {path!r})\n"
         "from gr1kit._on_use import importing\n"
         "import importlib\n"
         "user = importing(lambda: importlib.import_module('user'), ['missing_module_x'])\n"
         "print('missing_module_x' in sys.modules)\n"
         "user.missing_module_x.anything\n"],
        capture_output=True, text=True, timeout=120)
    assert r.stdout.split() == ["False"]     # the import did not fail yet
    assert r.returncode == 1 and "ModuleNotFoundError" in r.stderr


def test_dataclasses_still_write_a_docstring_where_a_class_has_none():
    # gr1kit has dataclasses import inspect on use: a class without a
    # docstring gets its generated one, and inspect is then imported.
    out = _python("import sys, gr1kit, dataclasses\n"
                  "print('inspect' in sys.modules)\n"
                  "@dataclasses.dataclass\n"
                  "class A:\n"
                  "    x: int\n"
                  "print(repr(A.__doc__), 'inspect' in sys.modules)\n")
    assert out == ["False", "'A(x:", "int)'", "True"]


def test_every_gr1kit_dataclass_has_a_docstring():
    # Else making it imports inspect (and its ast, dis, tokenize) at start-up.
    import dataclasses
    import importlib
    import pkgutil

    import gr1kit
    missing = []
    for m in pkgutil.walk_packages(gr1kit.__path__, "gr1kit."):
        if m.name.endswith("__main__"):
            continue
        try:
            mod = importlib.import_module(m.name)
        except ImportError:      # an optional extra (matplotlib, dask) not installed
            continue
        for name, obj in vars(mod).items():
            if isinstance(obj, type) and dataclasses.is_dataclass(obj) \
                    and obj.__module__ == m.name \
                    and (obj.__doc__ or "").startswith(obj.__name__ + "("):
                missing.append(f"{m.name}.{name}")
    assert missing == []


def test_a_quiet_logger_drops_debug_and_info_without_importing_logging():
    out, err = _python_run(
        "import sys\n"
        "from gr1kit._on_use import QuietLogger\n"
        "log = QuietLogger('dd.cudd')\n"
        "log.debug('d'); log.info('i %s', 1)\n"
        "print('logging' in sys.modules)\n"
        "log.warning('w %s', 2)\n"     # as the real logger: the last-resort handler
        "print('logging' in sys.modules)\n")
    assert (out, err) == (["False", "True"], "w 2\n")


def test_a_quiet_logger_logs_as_configured_once_logging_is_imported():
    # The user configures logging after dd.cudd made its logger: the info
    # message of a new manager is then written, as dd's own logger would.
    out, err = _python_run(
        "import sys\n"
        "from gr1kit.symbolic._dd_import import import_dd\n"
        "cudd = import_dd('dd.cudd')\n"
        "print(type(cudd.logger).__name__, 'logging' in sys.modules)\n"
        "cudd.BDD()\n"
        "print('logging' in sys.modules)\n"
        "import logging\n"
        "logging.basicConfig(level=logging.INFO, format='%(name)s:%(message)s')\n"
        "cudd.BDD()\n")
    assert out == ["QuietLogger", "False", "False"]
    assert err.startswith("dd.cudd:Using CUDD v") and err.count("\n") == 1


def test_a_quiet_logger_leaves_a_logger_configured_before_it_alone():
    out, err = _python_run(
        "import logging\n"
        "logging.basicConfig(level=logging.DEBUG, format='%(levelname)s:%(message)s')\n"
        "from gr1kit._on_use import QuietLogger\n"
        "log = QuietLogger('x')\n"
        "log.debug('d'); log.info('i')\n"
        "print(log.getEffectiveLevel() == logging.DEBUG)\n")
    assert (out, err) == (["True"], "DEBUG:d\nINFO:i\n")
