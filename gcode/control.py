"""O-word control flow: a pre-scan that pairs every sub/if/while/do/repeat with its end,
and the runtime decisions (where the program counter goes next).

Labels may be reused by structures that do not overlap; nesting is checked
here so a mismatched ``endif`` is a line-numbered error before anything runs.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .errors import LineError
from .lexer import OWord

LOOPS = ("while", "do", "repeat")


@dataclass
class Structure:
    keyword: str
    label: str
    start: int
    end: int = -1
    branches: list[int] = field(default_factory=list)   # if: elseif/else line indices


class ControlFlow:
    """Pairs built from the O-word lines (line index -> OWord)."""

    def __init__(self, owords: dict[int, OWord]):
        self.owords = owords
        self.of: dict[int, Structure] = {}      # line index -> structure it belongs to
        self.subs: dict[str, Structure] = {}
        stack: list[Structure] = []
        for i in sorted(owords):
            self._scan(i, owords[i], stack)
        if stack:
            s = stack[-1]
            raise _at(s.start, owords[s.start].col,
                      f"o{s.label} {s.keyword} is never closed (missing "
                      f"{ {'sub': 'endsub', 'if': 'endif', 'while': 'endwhile', 'do': 'while', 'repeat': 'endrepeat'}[s.keyword] })")

    def _scan(self, i: int, o: OWord, stack: list[Structure]) -> None:
        kw, label = o.keyword, o.label

        def top(expected: str, closing: str) -> Structure:
            if not stack or stack[-1].keyword != expected or stack[-1].label != label:
                raise _at(i, o.col, f"o{label} {closing} does not match an open o{label} {expected}")
            return stack[-1]

        if kw == "sub":
            if any(s.keyword == "sub" for s in stack):
                raise _at(i, o.col, f"o{label} sub is defined inside another subroutine")
            if stack:
                raise _at(i, o.col, f"o{label} sub is defined inside an open o{stack[-1].label} {stack[-1].keyword}")
            if label in self.subs:
                raise _at(i, o.col, f"subroutine o{label} is defined twice")
            s = Structure("sub", label, i)
            self.subs[label] = s
            stack.append(s)
        elif kw in ("if", "repeat", "do"):
            s = Structure(kw, label, i)
            stack.append(s)
        elif kw == "while":
            if stack and stack[-1].keyword == "do" and stack[-1].label == label:
                s = stack.pop()
                s.end = i
            else:
                s = Structure("while", label, i)
                stack.append(s)
        elif kw in ("elseif", "else"):
            s = top("if", kw)
            if s.branches and self.owords[s.branches[-1]].keyword == "else":
                raise _at(i, o.col, f"o{label} {kw} after o{label} else")
            s.branches.append(i)
        elif kw in ("endsub", "endif", "endwhile", "endrepeat"):
            opener = {"endsub": "sub", "endif": "if", "endwhile": "while", "endrepeat": "repeat"}[kw]
            s = top(opener, kw)
            stack.pop()
            s.end = i
        elif kw in ("break", "continue"):
            s = next((s for s in reversed(stack) if s.keyword in LOOPS and s.label == label), None)
            if s is None:
                raise _at(i, o.col, f"o{label} {kw} is not inside an o{label} while/do/repeat loop")
        elif kw == "return":
            s = next((s for s in stack if s.keyword == "sub" and s.label == label), None)
            if s is None:
                raise _at(i, o.col, f"o{label} return is not inside subroutine o{label}")
        else:  # call
            return
        self.of[i] = s


def _at(index: int, col: int, message: str) -> LineError:
    e = LineError(message, col)
    e.index = index
    return e
