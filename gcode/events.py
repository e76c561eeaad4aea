"""Events: what a program asks for besides motion, each with its source line."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Event:
    """Something the program asks for besides motion: M codes, tool changes, messages.

    code: e.g. "M3", "T2", "M6", "MSG", "G28" (Marlin homing); value: S, T, P or Q
    number where one applies; segment: index of the first toolpath row after it.
    """

    line: int
    code: str
    value: float | None
    text: str
    segment: int
