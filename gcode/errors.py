"""The one exception the interpreter raises for bad input: located at file:line:col."""
from __future__ import annotations


class GCodeError(Exception):
    """A program the interpreter refuses, with where and why.

    ``line`` and ``col`` are 1-based (col 1 when the whole line is at fault);
    ``str(err)`` is the compiler-style ``file:line:col: error: message``.
    """

    def __init__(self, message: str, line: int = 0, col: int = 1, filename: str = "<string>"):
        self.filename = filename
        self.line = int(line)
        self.col = int(col)
        self.message = message
        super().__init__(str(self))

    def __str__(self) -> str:
        return f"{self.filename}:{self.line}:{self.col}: error: {self.message}"

    def __reduce__(self):
        return (GCodeError, (self.message, self.line, self.col, self.filename))


class LineError(Exception):
    """Raised inside one line's processing (column known, line and file not yet)."""

    def __init__(self, message: str, col: int = 1):
        super().__init__(message)
        self.message = message
        self.col = col
