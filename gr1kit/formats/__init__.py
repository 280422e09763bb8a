"""Readers and writers of specification and strategy files.

One module per format: :mod:`.slugsin` and :mod:`.structuredslugs`
(slugs'), :mod:`.jsonspec` (gr1kit's specification JSON), :mod:`.dot`
(Graphviz), :mod:`.lint` (warnings on a read specification).  This
package knows no English and no geometry: task files and LTLMoP projects
are compiled by :mod:`gr1kit.tasks`, whose :func:`~gr1kit.tasks.load_spec`
reads any specification file.  Every file gr1kit reads goes through
:func:`read_text`.
"""
from __future__ import annotations

from ..errors import InputError

__all__ = ["read_text"]


def read_text(path: str) -> str:
    """Read a UTF-8 text file; a missing or unreadable file is an InputError.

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
