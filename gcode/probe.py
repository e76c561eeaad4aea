"""G38.2-G38.5 straight probes (a mixin of the interpreter).

LinuxCNC's G-code reference, G38.n: the controlled point moves in a straight line at the
current feed (in G93 the whole move takes the given time) toward the programmed point, and
stops there or when the probe input changes.  Contact is not simulated: the move runs to the
programmed point, an event says so, and #5061-#5069 are set to that point in the current work
coordinates (X Y Z A B C U V W, program units) with #5070 = 1, so that programs that read
them run on.  Errors as LinuxCNC's: no axis word, the target equal to the current point, a
zero feed.
"""
from __future__ import annotations

from .errors import LineError
from .modal import DEG, code_name

PROBES = frozenset((382, 383, 384, 385))
_TARGET = {382: "toward the work, stop on contact", 383: "toward the work, stop on contact",
           384: "away from the work, stop on loss of contact", 385: "away from the work, stop on loss of contact"}


class ProbeMoves:
    def _probe(self, s, off, words, col) -> None:
        name = code_name("G", s.motion)
        if not any(k in words for k in "xyzabcuvw"):
            raise LineError(f"{name} needs an axis word (the point to probe toward)", col)
        cur, prog, mach = self._target(s, off, words, False)
        if mach == self.pos:
            raise LineError(f"{name}: the programmed point is the current point", col)
        if s.feed_mode != 930 and s.feed <= 0:
            raise LineError(f"{name} needs a feed rate: the feed is zero (no F word yet, or F0)", col)
        self._event(self._line, name, None, f"probe move ({_TARGET[s.motion]}), contact not simulated: "
                    "runs to the programmed point, #5061-#5069 = that point, #5070 = 1", pending=True)
        self._linear_to(s, mach, words, col)
        conv = [s.units] * 3 + [DEG] * 3
        for k in range(6):
            self.pending_params.append((5061 + k, prog[k] / conv[k]))
        for k in range(3):                  # U V W stay where they are (the toolpath carries none)
            self.pending_params.append((5067 + k, self.uvw[k] / s.units))
        self.pending_params.append((5070, 1.0))

