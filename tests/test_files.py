"""gr1kit.files: the one reader and the atomic writer."""
import os

import pytest

from gr1kit.errors import InputError, SpecSyntaxError
from gr1kit.files import decode_json, read_json, read_jsonl, read_text, write_text_atomic


def test_every_unreadable_file_is_one_line_naming_it(tmp_path):
    (tmp_path / "latin1.txt").write_bytes(b"caf\xe9")
    for name, message in (("none.txt", "no such file"), (".", "is a directory"),
                          ("latin1.txt", "not UTF-8 text (byte 3)")):
        with pytest.raises(InputError) as e:
            read_text(str(tmp_path / name))
        assert message in str(e.value) and "\n" not in str(e.value)


def test_json_errors_name_the_line_and_column(tmp_path):
    p = tmp_path / "x.json"
    p.write_text('{"a": 1,\n "b": NaN}')
    with pytest.raises(SpecSyntaxError, match="x.json: malformed JSON: NaN is not a JSON"):
        read_json(str(p))
    with pytest.raises(SpecSyntaxError, match=r"y.json:1:7"):
        decode_json('{"a": }', "y.json")
    with pytest.raises(InputError, match="nested too deeply"):
        decode_json("[" * 100000, "deep.json")


def test_json_lines_skip_blank_lines_and_name_a_bad_one(tmp_path):
    p = tmp_path / "t.jsonl"
    p.write_text('{"a": 1}\n\n{"b": 2}\n')
    assert read_jsonl(str(p)) == [{"a": 1}, {"b": 2}]
    p.write_text('{"a": 1}\n{"b": \n')
    with pytest.raises(InputError, match="t.jsonl:2: not a JSON line"):
        read_jsonl(str(p))


def test_the_atomic_writer_replaces_only_a_whole_file(tmp_path, monkeypatch):
    p = tmp_path / "out.json"
    p.write_text("old")
    write_text_atomic(str(p), "new", 0o600)
    assert p.read_text() == "new" and (os.stat(p).st_mode & 0o777) == 0o600

    def broken_replace(a, b):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(InputError, match="cannot write: No space left on device"):
        write_text_atomic(str(p), "newer")
    assert p.read_text() == "new" and os.listdir(tmp_path) == ["out.json"]
