"""The gr1kit exception hierarchy.

Every error a user can cause derives from :class:`Gr1kitError`; the command
line prints ``str(error)`` as one line and exits with :attr:`exit_code`.
This module imports nothing from gr1kit.
"""
from __future__ import annotations

__all__ = [
    "Gr1kitError",
    "InputError",
    "SpecSyntaxError",
    "SpecSemanticError",
    "FragmentError",
    "SchemaError",
    "BudgetExceeded",
    "VerificationFailed",
]


class Gr1kitError(Exception):
    """Root of all gr1kit errors."""

    exit_code = 2


class InputError(Gr1kitError, ValueError):
    """Bad user input: a file that cannot be read or does not make sense.

    Parameters
    ----------
    message : str
        What is wrong, in one line.
    file, line, column : optional
        Where it is wrong (1-based line and column).
    """

    def __init__(self, message: str, file: str | None = None,
                 line: int | None = None, column: int | None = None):
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        super().__init__(self._render())

    def _render(self) -> str:
        where = []
        if self.file is not None:
            where.append(str(self.file))
        if self.line is not None:
            where.append(str(self.line))
            if self.column is not None:
                where.append(str(self.column))
        prefix = ":".join(where)
        return f"{prefix}: {self.message}" if prefix else self.message

    def located(self, file: str | None = None, line: int | None = None,
                column: int | None = None) -> "InputError":
        """Return a copy of this error with missing location fields filled in."""
        err = type(self).__new__(type(self))
        err.__dict__.update(self.__dict__)
        err.file = self.file if self.file is not None else file
        err.line = self.line if self.line is not None else line
        err.column = self.column if self.column is not None else column
        Exception.__init__(err, err._render())
        return err


class SpecSyntaxError(InputError):
    """A formula or file that does not parse."""


class SpecSemanticError(InputError):
    """Parses, but names undeclared variables, mixes types, or similar."""


class FragmentError(InputError):
    """A formula outside the GR(1) fragment for the part it is in."""


class SchemaError(InputError):
    """A JSON document that does not follow its schema (names the JSON path)."""


class BudgetExceeded(Gr1kitError):
    """The time or memory budget ran out before an answer."""

    exit_code = 3


class VerificationFailed(Gr1kitError):
    """A strategy gr1kit produced failed independent verification (our bug)."""

    exit_code = 4
