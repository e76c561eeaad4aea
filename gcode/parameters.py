"""Parameter store: numbered ``#1``, local named ``#<x>``, global named ``#<_x>``.

LinuxCNC semantics: unset numbered parameters read 0; named parameters must be
assigned before they are read; ``#1``-``#30`` and named locals belong to the
current subroutine call (saved on call, restored on return); names starting
with ``_`` are global.  Parameters 5161-5390 and 5400 mirror the machine state
(G28/G30 positions, G92 and G54-G59.3 offsets, tool) and are read-only here:
offsets change through G10/G92, so they cannot drift from what the motion uses.
"""
from __future__ import annotations

import itertools

from .errors import LineError

NUMBERED_MAX = 5602
#: LinuxCNC's RS274NGC_MAX_PARAMETERS: EXISTS[#n] is 1 for 1 <= n < this (interp_read.cc read_parameter).
EXISTS_LIMIT = 5602
#: Predefined global named parameters that read 0 before anything sets them (LinuxCNC clears
#: them before each call and sets them on a return with a value).
PREDEFINED = ("_value", "_value_returned")
LOCAL_NUMBERED = 30
MIRRORED = range(5161, 5401)
_LOCALS = range(1, LOCAL_NUMBERED + 1)
_ZEROS = itertools.repeat(0.0)


class Parameters:
    def __init__(self) -> None:
        self.numbered: dict[int, float] = {}
        self.globals: dict[str, float] = {name: 0.0 for name in PREDEFINED}
        self.frames: list[dict[str, float]] = [{}]
        self.saved: list[dict[int, float]] = []

    # numbered -------------------------------------------------------------
    @staticmethod
    def index(value: float, col: int) -> int:
        n = round(value)
        if abs(value - n) > 1e-4:
            raise LineError(f"parameter number {value:g} is not an integer", col)
        if not 1 <= n <= NUMBERED_MAX:
            raise LineError(f"parameter number {n} out of range 1-{NUMBERED_MAX}", col)
        return n

    def get(self, n: int) -> float:
        return self.numbered.get(n, 0.0)

    def set(self, n: int, value: float, col: int) -> None:
        if n in MIRRORED:
            raise LineError(f"parameter #{n} mirrors the machine state and is read-only "
                            "(set offsets with G10 L2/L20 or G92)", col)
        self.numbered[n] = value

    def mirror(self, n: int, value: float) -> None:
        """Record a machine-state value (offsets, stored positions) for programs to read."""
        self.numbered[n] = value

    # named ----------------------------------------------------------------
    def _scope(self, name: str) -> dict[str, float]:
        return self.globals if name.startswith("_") else self.frames[-1]

    def get_named(self, name: str, col: int) -> float:
        scope = self._scope(name)
        if name not in scope:
            raise LineError(f"named parameter #<{name}> is not defined", col)
        return scope[name]

    def exists(self, name: str) -> bool:
        return name in self._scope(name)

    def set_named(self, name: str, value: float) -> None:
        self._scope(name)[name] = value

    # subroutine frames ------------------------------------------------------
    def push_call(self, args: list[float]) -> None:
        """Enter a subroutine: #1-#30 saved, then set to the call's arguments."""
        num = self.numbered
        self.saved.append(dict(zip(_LOCALS, map(num.get, _LOCALS, _ZEROS))))
        num.update(zip(_LOCALS, itertools.chain(args, _ZEROS)))   # (args past #30 are dropped)
        self.frames.append({})

    def pop_call(self) -> None:
        self.numbered.update(self.saved.pop())
        self.frames.pop()

    def push_frame(self) -> None:
        """Enter a Fanuc-style M98 subprogram: a new scope for named locals only; #1-#30 stay
        global (LinuxCNC's O-codes chapter, Fanuc-style numbered programs)."""
        self.saved.append(None)
        self.frames.append({})

    def pop_frame(self) -> None:
        self.saved.pop()
        self.frames.pop()

    @staticmethod
    def exists_numbered(value: float) -> float:
        """EXISTS[#n]: 1 when n is a parameter number LinuxCNC has (1 <= n < 5602), else 0."""
        n = round(value)
        return float(1 <= n < EXISTS_LIMIT)
