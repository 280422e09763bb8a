"""What a command imports: only what it uses (start-up is most of a small
game's whole process)."""
import json
import subprocess
import sys

import pytest

GAME = "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n! ^ b' a'\n[SYS_LIVENESS]\nb\n[ENV_LIVENESS]\na\n"
WATCHED = ("networkx", "numpy", "z3", "lark", "shapely", "jsonschema", "multiprocessing",
           "gr1kit.symbolic.counter", "gr1kit.symbolic.unrealizable", "gr1kit.check",
           "gr1kit.lang", "gr1kit.maps", "gr1kit.run", "gr1kit.sim",
           "gr1kit.commands.run", "gr1kit.commands.simulate", "gr1kit.commands.explain",
           # what dataclasses and dd.cudd import for what a check does not do
           # (gr1kit/_on_use.py): a docstring for a class without one, dd's
           # expression parser, pure-Python BDDs, file copies and pickling,
           # dd._utils's graphviz call and error texts, and logging for
           # dd.cudd's logger (its info messages dropped, as by default)
           "inspect", "ply", "dd._parser", "dd.autoref", "dd._copy", "shelve",
           "pickle", "pprint", "subprocess", "shlex", "textwrap", "logging")


def _loaded(*argv, watch=()) -> set:
    code = ("import json, sys\n"
            "from gr1kit.cli import main\n"
            f"code = main({list(argv)!r})\n"
            f"print(json.dumps([code, [m for m in {WATCHED + watch!r} if m in sys.modules]]))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    code, mods = json.loads(r.stdout.strip().splitlines()[-1])
    assert code == 0
    return set(mods)


def test_a_realizability_check_imports_the_solver_only(tmp_path):
    spec = tmp_path / "g.slugsin"
    spec.write_text(GAME)
    assert _loaded("check", str(spec), "--realizability-only", "--no-verify", "-q",
                   watch=("dd.bdd", "tempfile", "shutil")) == set()


def test_a_small_controller_is_written_without_numpy(tmp_path):
    spec = tmp_path / "g.slugsin"
    spec.write_text(GAME)
    out = tmp_path / "s.json"
    assert _loaded("check", str(spec), "--no-verify", "-q", "--strategy", str(out)) == set()
    assert json.loads(out.read_text())["format"] == "gr1kit-strategy"


@pytest.mark.parametrize("argv", [["--version"], ["--help"]])
def test_help_and_version_import_no_solver(argv):
    code = ("import sys\nfrom gr1kit.cli import main\n"
            f"try:\n    main({argv!r})\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in sys.modules if m.startswith(('dd', 'gr1kit.symbolic'))))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0 and r.stdout.strip().splitlines()[-1] == "[]", r


def test_the_program_ends_at_once_after_running_the_exit_handlers(tmp_path):
    """The console script's process skips the interpreter's teardown, yet
    its output is all there, its exit code kept and atexit's handlers run
    (multiprocessing and tempfile clean up in them)."""
    spec = tmp_path / "g.slugsin"
    spec.write_text(GAME.replace("[ENV_LIVENESS]\na\n", ""))   # unrealizable: exit 1
    code = ("import atexit, sys\n"
            "atexit.register(lambda: print('handler ran', flush=True))\n"
            "from gr1kit.cli import entry\n"
            f"sys.argv = ['gr1kit', 'check', {str(spec)!r}, '--json', '-q']\n"
            "entry()\n"
            "print('not reached')\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 1, r.stderr
    report, _, rest = r.stdout.rpartition("}")
    assert json.loads(report + "}")["realizable"] is False
    assert rest.strip() == "handler ran"


@pytest.mark.parametrize("columns", [50, 200])
def test_help_is_formatted_for_the_width_of_the_terminal(columns, monkeypatch):
    # The parser's formatters find the width as shutil.get_terminal_size
    # does: the help is argparse's own for that width.
    import argparse

    from gr1kit import cli
    monkeypatch.setenv("COLUMNS", str(columns))
    cli._columns.cache_clear()
    try:
        check = cli.build_parser("check")._subparsers._group_actions[0].choices["check"]
        ours = check.format_help()
        check.formatter_class = argparse.HelpFormatter
        assert ours == check.format_help()
    finally:
        cli._columns.cache_clear()
    assert (max(len(line) for line in ours.splitlines()) > 100) == (columns > 100)
