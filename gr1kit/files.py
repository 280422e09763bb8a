"""Reading and writing the user's files: one reader, one atomic writer.

Every file gr1kit reads (specifications, tasks, maps, events, strategies,
run directories) goes through :func:`read_text` or :func:`read_json`, so
that a missing file, a directory, bytes that are not UTF-8 or malformed
JSON end in one :class:`~gr1kit.errors.InputError` line naming the file
(and the line and column).  :func:`write_text_atomic` replaces a file only
once its whole new text is on disk.
"""
from __future__ import annotations

import json
import os

from .errors import InputError, SpecSyntaxError

__all__ = ["read_text", "read_json", "read_jsonl", "decode_json", "write_text_atomic"]


def read_text(path: str) -> str:
    """Read a UTF-8 text file.

    Raises
    ------
    InputError
        No such file, a directory, not UTF-8 (naming the byte), or the
        operating system's reason, with the path.
    """
    try:
        with open(path, encoding="utf-8") as fh:
            return fh.read()
    except FileNotFoundError:
        raise InputError("no such file", path) from None
    except IsADirectoryError:
        raise InputError("is a directory, not a file", path) from None
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start})", path) from None
    except OSError as exc:
        raise InputError(exc.strerror or str(exc), path) from None
    except ValueError:   # a NUL in the name: no file can have it
        raise InputError("no such file (its name holds a NUL byte)",
                         path.replace("\0", "\\0")) from None


#: The most digits of a whole number in JSON: any larger is no count, size
#: or coordinate, and a float cannot hold it.
MAX_JSON_DIGITS = 300


def decode_json(text: str, path: str):
    """``json.loads(text)``, with JSON's errors as one-line
    :class:`~gr1kit.errors.SpecSyntaxError` naming ``path``, line and
    column; ``NaN`` and ``Infinity`` (not JSON) refused, and so are
    numbers no float holds (``1e999``, more than :data:`MAX_JSON_DIGITS`
    digits), so that every number read is finite as a float too.

    >>> decode_json('{"a": [1, 2]}', "x.json")
    {'a': [1, 2]}
    >>> decode_json('{"a": }', "x.json")
    Traceback (most recent call last):
    ...
    gr1kit.errors.SpecSyntaxError: x.json:1:7: malformed JSON: Expecting value
    """
    def refuse_constant(name):
        raise _Refused(f"{name} is not a JSON value")

    def whole(digits):
        if len(digits.lstrip("-")) > MAX_JSON_DIGITS:
            raise _Refused(f"a number of {len(digits)} digits is too large")
        return int(digits)

    def real(digits):
        x = float(digits)
        if x in (float("inf"), float("-inf")):
            raise _Refused(f"the number {digits[:40]} is too large")
        return x

    try:
        return json.loads(text, parse_constant=refuse_constant, parse_int=whole,
                          parse_float=real)
    except json.JSONDecodeError as exc:
        raise SpecSyntaxError(f"malformed JSON: {exc.msg}", path, exc.lineno,
                              exc.colno) from None
    except _Refused as exc:
        raise SpecSyntaxError(f"malformed JSON: {exc}", path) from None
    except RecursionError:
        raise InputError("JSON nested too deeply", path) from None


class _Refused(ValueError):
    """A JSON number or constant :func:`decode_json` does not take."""


def read_json(path: str):
    """:func:`read_text` then :func:`decode_json`."""
    return decode_json(read_text(path), path)


def read_jsonl(path: str) -> list:
    """Every line of a JSON-lines file, parsed (blank lines skipped).

    Raises
    ------
    InputError
        Unreadable, not UTF-8, or a line that is not JSON (naming it).
    """
    out = []
    for n, line in enumerate(read_text(path).split("\n"), 1):
        if line.strip():
            try:
                out.append(json.loads(line))
            except ValueError:
                raise InputError("not a JSON line", path, n) from None
    return out


def write_text_atomic(path: str, text: str, mode: int | None = None) -> None:
    """Write ``text`` to ``path``, replacing it only when all is written.

    A reader (or a run killed meanwhile) sees the old file or the new one,
    never half of one.

    Raises
    ------
    InputError
        The directory cannot be written.
    """
    import tempfile     # here: a command that writes no file starts without it
    directory = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(prefix=".gr1kit-", suffix=".tmp", dir=directory)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
            if mode is not None:
                os.chmod(tmp, mode)
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
    except OSError as exc:
        raise InputError(f"cannot write: {exc.strerror or exc}", path) from None
