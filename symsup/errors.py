"""Error types with the exit statuses the command line maps them to.

* :class:`InputError`   – bad input (a file, a model); exit status 2, printed as ``file:line:col: message``.
* :class:`BudgetExceeded` – a resource limit (BDD nodes, time) was hit; exit status 3.
Anything else that escapes is an internal failure (exit status 1).
"""
from __future__ import annotations


class SymsupError(Exception):
    """Base class of every error this package raises on purpose."""

    exit_status = 1


class InputError(SymsupError):
    """Bad input: names the file, line and column where known."""

    exit_status = 2

    def __init__(self, message: str, file: str | None = None, line: int | None = None,
                 column: int | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.column = column

    def located(self, file: str | None = None) -> InputError:
        """Return this error with ``file`` filled in where it was unknown."""
        if self.file is None and file is not None:
            self.file = file
        return self

    def __str__(self) -> str:
        where = [str(p) for p in (self.file, self.line, self.column) if p is not None]
        return f"{':'.join(where)}: {self.message}" if where else self.message


class BudgetExceeded(SymsupError):
    """A resource budget (``--max-nodes``, ``--time-limit``) ran out; exit status 3."""

    exit_status = 3
