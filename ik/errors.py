"""The two ways the IK stage refuses: a bad machine file, or a program the machine cannot follow."""
from __future__ import annotations


class MachineError(Exception):
    """A machine file (TOML or URDF) that cannot be used: ``file`` names it, the message says what is wrong."""

    def __init__(self, file, message: str):
        self.file = str(file)
        self.message = message
        super().__init__(f"{self.file}: {message}")


class IKError(Exception):
    """A via point the machine cannot reach or follow; ``line`` is its 1-based G-code line."""

    def __init__(self, line: int, message: str):
        self.line = int(line)
        self.message = message
        super().__init__(message)


class PointError(Exception):
    """Raised inside the IK stage for via point ``index``; the Machine turns it into an IKError with the line."""

    def __init__(self, index: int, message: str):
        self.index = int(index)
        self.message = message
        super().__init__(message)
