"""docs/ says what the explorer does: the schema copy is the code's, and
the custom binding in docs/running.md runs as printed."""
import json
import os
import re

from gr1kit.run import EVENTS_SCHEMA, Binding

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")


def test_the_documented_events_schema_is_the_one_in_the_code():
    with open(os.path.join(ROOT, "docs", "schemas", "events.schema.json")) as fh:
        assert json.load(fh) == EVENTS_SCHEMA


def test_the_custom_binding_in_the_docs_runs(tmp_path, monkeypatch, capsys):
    text = open(os.path.join(ROOT, "docs", "running.md"), encoding="utf-8").read()
    (code,) = [b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "class Patrol" in b]
    monkeypatch.chdir(ROOT)
    code = code.replace('"patrol-run"', repr(str(tmp_path / "patrol-run")))
    scope = {}
    exec(compile(code, "docs/running.md", "exec"), scope)
    assert isinstance(scope["Patrol"](), Binding)
    e = scope["result"].summary["resyntheses"][0]
    assert e["region"] == "danger1" and e["history"]["passed"]
    assert "L7[danger1]" in capsys.readouterr().out
