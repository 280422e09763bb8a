"""The Python versions ``pyproject.toml`` claims are ones gr1kit installs and runs on.

``requires-python`` must admit the interpreter running the tests, and its
lowest version must be one the installed dd accepts (dd 0.6 needs 3.11:
a floor of 3.10 fails here).  The classifiers and the
README's install heading name the same versions.  The slow test installs
gr1kit with each interpreter in ``GR1KIT_TEST_PYTHONS`` and expects the
install to succeed exactly where ``requires-python`` says it should.
"""
from __future__ import annotations

import importlib.metadata as md
import os
import platform
import re
import shutil
import subprocess
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet

REPO = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]
REQUIRES = SpecifierSet(PROJECT["requires-python"])


def _floor(spec):
    """The lowest ``3.N`` that ``spec`` admits."""
    return next(f"3.{n}" for n in range(40) if spec.contains(f"3.{n}"))


def _classified():
    pat = re.compile(r"Programming Language :: Python :: (3\.\d+)$")
    return [m.group(1) for c in PROJECT.get("classifiers", []) if (m := pat.match(c))]


def test_the_running_interpreter_is_inside_requires_python():
    assert REQUIRES.contains(platform.python_version()), (
        f"Python {platform.python_version()} is outside requires-python"
        f" {PROJECT['requires-python']!r}")


def test_dd_accepts_the_lowest_python_claimed():
    """dd sets the floor: every release its pin admits (0.6.x) needs 3.11.
    (The other dependencies' newest releases may need more than their
    older ones, which pip picks on an older Python, so their installed
    metadata says nothing about the floor.)"""
    [pin] = [r for r in PROJECT["dependencies"] if Requirement(r).name == "dd"]
    assert Requirement(pin).specifier.contains(md.version("dd"))
    theirs = md.metadata("dd").get("Requires-Python")
    floor = _floor(REQUIRES)
    assert theirs and SpecifierSet(theirs).contains(floor), (
        f"requires-python {PROJECT['requires-python']!r} admits {floor}, which dd"
        f" {md.version('dd')} refuses (Requires-Python {theirs!r})")


def test_classifiers_and_readme_name_the_versions_claimed():
    versions = _classified()
    assert versions and versions[0] == _floor(REQUIRES)
    assert all(REQUIRES.contains(v) for v in versions)
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    heading = re.search(r"^## Install and run \(a new machine, Python (.*)\)$", readme, re.M)
    assert heading, "README has no install heading naming the Python versions"
    assert re.findall(r"3\.\d+", heading.group(1)) == versions


def _other_pythons():
    paths = [p for p in os.environ.get("GR1KIT_TEST_PYTHONS", "").split(os.pathsep) if p]
    if not paths:
        pytest.skip("no interpreters named in GR1KIT_TEST_PYTHONS")
    return paths


def _source_copy(dst):
    """What ``pip install`` needs of the repository, so the build writes
    nothing into the checkout."""
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, dst / name)
    shutil.copytree(REPO / "gr1kit", dst / "gr1kit",
                    ignore=shutil.ignore_patterns("__pycache__"))


@pytest.mark.slow
def test_installs_exactly_where_requires_python_says(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    _source_copy(src)
    example = REPO / "docs" / "examples" / "example2_classroom.task.json"
    for n, python in enumerate(_other_pythons()):
        version = subprocess.run([python, "-c", "import platform; print(platform.python_version())"],
                                 capture_output=True, text=True, check=True).stdout.strip()
        venv = tmp_path / f"venv{n}"
        subprocess.run([python, "-m", "venv", str(venv)], check=True)
        pip = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q",
                              str(src)], capture_output=True, text=True, timeout=1200)
        if not REQUIRES.contains(version):
            assert pip.returncode != 0, f"Python {version}: install worked outside the claim"
            assert "Requires-Python" in pip.stdout + pip.stderr, pip.stderr[-2000:]
            continue
        assert pip.returncode == 0, f"Python {version}: {pip.stderr[-2000:]}"
        cudd = subprocess.run([str(venv / "bin" / "python"), "-c", "import dd.cudd"],
                              capture_output=True, text=True)
        assert cudd.returncode == 0, f"Python {version}: no dd.cudd: {cudd.stderr}"
        run = subprocess.run([str(venv / "bin" / "gr1kit"), "check", str(example)],
                             capture_output=True, text=True, timeout=600)
        assert run.returncode == 0, f"Python {version}: {run.stdout}{run.stderr}"
        assert "verification (explicit): passed" in run.stdout, run.stdout
