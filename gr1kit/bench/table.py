"""The batch's table: one row per expansion step, as Parquet or CSV.

Parquet goes through pyarrow with a fixed schema (:data:`COLUMNS`'s
types, every column nullable), so that tables of different batches have
the same columns and types whatever their rows hold; CSV writes the same
columns, an empty field for a missing value.  :func:`read_table` reads
either back as a list of row dicts.
"""
from __future__ import annotations

import csv
import os

from ..errors import InputError
from .columns import COLUMNS

__all__ = ["write_table", "read_table", "table_path", "require_pyarrow", "TABLE_NAME"]

TABLE_NAME = "expansions"

_ARROW = {"int": "int64", "float": "float64", "str": "string", "bool": "bool_"}


def require_pyarrow():
    """Return the ``pyarrow`` module.

    Raises
    ------
    InputError
        pyarrow is not installed (naming the extra, and ``--format csv``).
    """
    try:
        import pyarrow
        import pyarrow.parquet  # noqa: F401 - the submodule the writer needs
    except ImportError:
        raise InputError("Parquet needs pyarrow: pip install 'gr1kit[bench]', or give"
                         " --format csv") from None
    return pyarrow


def table_path(out: str, table_format: str) -> str:
    """Return where the table of the batch in ``out`` goes."""
    return os.path.join(out, f"{TABLE_NAME}.{table_format}")


def write_table(rows, path: str) -> None:
    """Write ``rows`` (dicts with :data:`COLUMNS`) to ``path``: Parquet
    when it ends in ``.parquet``, else CSV.  Written to a temporary file
    and renamed, so that the table is whole or absent."""
    tmp = path + ".tmp"
    if path.endswith(".parquet"):
        pa = require_pyarrow()
        schema = pa.schema([(name, getattr(pa, _ARROW[kind])()) for name, kind in COLUMNS])
        table = pa.Table.from_pylist([{n: r.get(n) for n, _ in COLUMNS} for r in rows],
                                     schema=schema)
        pa.parquet.write_table(table, tmp)
    else:
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow([n for n, _ in COLUMNS])
            for r in rows:
                w.writerow(["" if r.get(n) is None else r[n] for n, _ in COLUMNS])
    os.replace(tmp, path)


def read_table(path: str) -> list:
    """Read a table :func:`write_table` wrote; return its rows (typed as
    :data:`COLUMNS` says, None for a missing value)."""
    if path.endswith(".parquet"):
        pa = require_pyarrow()
        return pa.parquet.read_table(path).to_pylist()
    kinds = dict(COLUMNS)
    cast = {"int": int, "float": float, "str": str, "bool": lambda v: v == "True"}
    with open(path, newline="", encoding="utf-8") as fh:
        return [{n: None if v == "" else cast[kinds[n]](v) for n, v in row.items()}
                for row in csv.DictReader(fh)]
