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

from ..files import read_text

__all__ = ["read_text"]
