"""The tool table: LinuxCNC's ``.tbl`` format, the machine file's ``[[tool]]`` entries, and
the interpreter's use of them (T, M6, M61, G43/G43.1/G43.2/G49, G10 L1/L10/L11).

A ``.tbl`` line (LinuxCNC's tool table format, ``tool_parse.cc``) is a set of
words in any order, then an optional ``;`` comment::

    T1 P1 X0 Y0 Z+25.4 D6.35 I0 J0 Q0 ; 1/4 end mill

T tool number, P pocket, X Y Z A B C U V W offsets, D diameter, I front angle,
J back angle (degrees), Q lathe orientation 0-9.  Lengths are in the
machine's units (LinuxCNC's ``[TRAJ] LINEAR_UNITS``: the caller says which);
A B C in degrees.  Blank lines and lines starting with ``;`` are comments.
LinuxCNC's older column formats are read too: ``T P Z D [comment]`` (mill) and
``T P Z X D frontangle backangle orientation [comment]`` (lathe).
LinuxCNC skips a malformed line with a warning; here it is an error naming
the file, line and column, because a skipped tool would silently change
every G43 that names it.

Inside, a :class:`Tool` holds SI values (m, rad); a :class:`ToolTable` maps tool
number -> Tool.  LinuxCNC semantics used by the interpreter:

* ``G43 H<n>`` applies tool n's offsets (all of X Y Z A B C); ``G43`` alone and
  ``H0`` use the tool in the spindle (LinuxCNC's pocket 0); a tool that is not
  in the table is an error (``Requested tool n not found in the tool table``).
* ``G43.1`` sets the offsets of the axes it names and keeps the others.
* ``G43.2 H<n>`` adds tool n's offsets to those in effect, and axis words add
  their values.
* ``G49`` cancels them.
* ``G10 L1 P<n>`` sets the named offsets (and R radius, I J Q) of tool n;
  ``G10 L10`` sets them so that the current position, with this tool's offset,
  reads the given values in the active system; ``G10 L11`` the same in G59.3
  (without G92).  The changes hold for the rest of the program.
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, replace

from .errors import InputError


class ToolTableError(InputError):
    """A tool table the interpreter refuses (file, line and column of the bad word)."""

#: metres per machine length unit of a tool table
UNITS = {"mm": 0.001, "inch": 0.0254}
DEG = math.pi / 180.0
OFFSET_AXES = "xyzabcuvw"


@dataclass(frozen=True)
class Tool:
    """One tool table entry, SI: offsets x y z (m) a b c (rad) u v w (m), diameter (m)."""

    number: int
    pocket: int = 0
    offset: tuple = (0.0,) * 9
    diameter: float = 0.0
    frontangle: float = 0.0       # degrees, as LinuxCNC keeps them (lathe tools)
    backangle: float = 0.0
    orientation: int = 0
    comment: str = ""

    @property
    def length(self) -> float:
        return self.offset[2]


class ToolTable(dict):
    """Tool number -> :class:`Tool`; ``source`` names where it came from (for messages)."""

    def __init__(self, tools=(), source: str = ""):
        super().__init__((t.number, t) for t in tools)
        self.source = source

    @classmethod
    def coerce(cls, value) -> "ToolTable":
        """A ToolTable from a ToolTable, or from ``{number: (length m, diameter m)}`` (the
        older ParseOptions form), or an empty one from None."""
        if isinstance(value, ToolTable):
            return value
        out = cls(source="ParseOptions.tool_table")
        for k, v in (value or {}).items():
            if isinstance(v, Tool):
                out[int(k)] = v
            else:
                length, diameter = (float(x) for x in v)
                out[int(k)] = Tool(int(k), offset=(0.0, 0.0, length) + (0.0,) * 6, diameter=diameter)
        return out

    def copy(self) -> "ToolTable":
        return ToolTable(self.values(), self.source)

    def with_tool(self, tool: Tool) -> "ToolTable":
        new = self.copy()
        new[tool.number] = tool
        return new


_WORD = re.compile(r"\S+")
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
_INTEGER = re.compile(r"[+-]?\d+$")


def parse_tool_table(text: str, filename: str = "<tool table>", units: str = "mm") -> ToolTable:
    """Read LinuxCNC ``.tbl`` text; lengths in ``units`` ("mm" or "inch")."""
    if units not in UNITS:
        raise ToolTableError(f"tool table units must be 'mm' or 'inch', not {units!r}", file=filename)
    scale = UNITS[units]
    table = ToolTable(source=filename)
    first_line: dict[int, int] = {}
    for n, raw in enumerate(text.replace("\r\n", "\n").replace("\r", "\n").split("\n"), start=1):
        old = _old_style(raw)
        code, _, comment = raw.partition(";")
        if old is not None:
            values, comment = old
        elif not code.strip():
            continue
        else:
            values = _words(code, n, filename)
        if "T" not in values:
            raise ToolTableError("tool table: the line has no T (tool number)", line=n, col=1, file=filename)
        number = int(values["T"])
        if number < 1:
            raise ToolTableError(f"tool table: T{number} must be a tool number of at least 1",
                                 line=n, col=1, file=filename)
        if number in table:
            raise ToolTableError(f"tool table: tool {number} is listed twice (first on line "
                             f"{first_line[number]})", line=n, col=1, file=filename)
        first_line[number] = n
        q = int(values.get("Q", 0))
        if not 0 <= q <= 9:
            raise ToolTableError(f"tool table: orientation Q{q} must be 0-9", line=n, col=1, file=filename)
        offset = tuple(values.get(a.upper(), 0.0) * (DEG if a in "abc" else scale) for a in OFFSET_AXES)
        table[number] = Tool(number, int(values.get("P", number)), offset, values.get("D", 0.0) * scale,
                             values.get("I", 0.0), values.get("J", 0.0), q, comment.strip())
    return table


#: LinuxCNC's older formats (tool_parse.cc scan_old_style): "T P Z D [comment]" for mills and
#: "T P Z X D frontangle backangle orientation [comment]" for lathes, plain numbers.
_OLD_MILL = re.compile(r"\s*(\d+)\s+(\d+)\s+(\S+)\s+(\S+)(?:\s+(.*))?$")
_OLD_LATHE = re.compile(r"\s*(\d+)\s+(\d+)" + r"\s+(\S+)" * 5 + r"\s+(\d+)(?:\s+(.*))?$")


def _old_style(raw: str):
    """(values, comment) of a line in an old format, or None."""
    for pattern, keys in ((_OLD_LATHE, "TPZXDIJQ"), (_OLD_MILL, "TPZD")):
        m = pattern.match(raw)
        if m and all(_NUMBER.match(g) for g in m.groups()[2:len(keys)]):
            return {k: float(g) for k, g in zip(keys, m.groups())}, m.groups()[len(keys)] or ""
    return None


def _words(code: str, n: int, filename: str) -> dict[str, float]:
    values: dict[str, float] = {}
    for m in _WORD.finditer(code):
            word, col = m.group(), m.start() + 1
            letter, number = word[0].upper(), word[1:]
            if letter not in "TPXYZABCUVWDIJQ":
                raise ToolTableError(f"tool table: {word!r} is not a tool table word "
                                 "(T P X Y Z A B C U V W D I J Q, then ; comment; or LinuxCNC's old "
                                 "'T P Z D' columns)", line=n, col=col, file=filename)
            if letter in values:
                raise ToolTableError(f"tool table: {letter} given twice", line=n, col=col, file=filename)
            integer = letter in "TPQ"
            if not (_INTEGER if integer else _NUMBER).match(number):
                raise ToolTableError(f"tool table: {letter} needs {'an integer' if integer else 'a number'}, "
                                 f"got {number!r}", line=n, col=col, file=filename)
            values[letter] = float(number)
    return values


def read_tool_table(path, units: str = "mm") -> ToolTable:
    name = os.fspath(path)
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            text = fh.read()
    except OSError as e:
        raise ToolTableError(f"cannot read the tool table: {e.strerror}", file=name) from None
    return parse_tool_table(text, name, units)


def tools_from_entries(entries, source: str) -> ToolTable:
    """A ToolTable from a machine file's ``[[tool]]`` entries (dicts; SI: m and rad)::

        [[tool]]
        number = 3            # T
        pocket = 3            # optional
        z = 0.0254            # length offset (m); also x y a b c u v w
        diameter = 0.00635    # m
        orientation = 0       # optional, lathe
        comment = "1/4 end mill"

    Raises ValueError with a message naming the entry and the key."""
    table = ToolTable(source=source)
    known = set(OFFSET_AXES) | {"number", "pocket", "diameter", "frontangle", "backangle", "orientation",
                                "comment"}
    for i, e in enumerate(entries, start=1):
        where = f"[[tool]] number {i}"
        if not isinstance(e, dict):
            raise ValueError(f"{where} must be a table")
        bad = set(e) - known
        if bad:
            raise ValueError(f"{where}: unknown key(s) {', '.join(sorted(bad))}; keys are {', '.join(sorted(known))}")

        def num(key, default=0.0):
            v = e.get(key, default)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{where}: {key} must be a finite number, got {v!r}")
            return float(v)

        def integer(key, default, lo, hi):
            v = e.get(key, default)
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
                raise ValueError(f"{where}: {key} must be an integer {lo}-{hi}, got {v!r}")
            return v

        number = integer("number", None, 1, 10**9) if "number" in e else None
        if number is None:
            raise ValueError(f"{where} needs number = <tool number>")
        if number in table:
            raise ValueError(f"{where}: tool {number} is listed twice")
        table[number] = Tool(number, integer("pocket", number, 0, 10**9), tuple(num(a) for a in OFFSET_AXES),
                             num("diameter"), num("frontangle"), num("backangle"),
                             integer("orientation", 0, 0, 9), str(e.get("comment", "")))
    return table


def set_offsets(tool: Tool, values: dict[int, float]) -> Tool:
    """``tool`` with offset k (index into x y z a b c u v w) set to values[k]."""
    off = list(tool.offset)
    for k, v in values.items():
        off[k] = v
    return replace(tool, offset=tuple(off))


# ---------------------------------------------------------------- the interpreter's side
def entry(it, number: int, what: str, col: int) -> Tool:
    """Tool ``number`` of the interpreter's table (tool 0, no tool, has zero offsets), or a
    LineError that says what is missing and how to give it."""
    if number == 0:
        return Tool(0)
    tool = it.tools.get(number)
    if tool is not None:
        return tool
    from .errors import LineError
    if not it.tool_table_given:
        raise LineError(f"{what}: tool {number} has no entry in the tool table; pass --tool-table FILE "
                        "(or [[tool]] entries in the machine file)", col)
    known = ", ".join(str(k) for k in sorted(it.tools)) or "none"
    raise LineError(f"{what}: tool {number} is not in the tool table {it.tools.source} "
                    f"(LinuxCNC: requested tool not found; the table has {known})", col)


#: The largest tool number: LinuxCNC keeps them as C ints, and so does the toolpath's tool column.
MAX_TOOL = 2**31 - 1


def check_selectable(it, number: int, what: str, col: int) -> None:
    """T and M61 Q name a tool that must be in the table, when there is one (LinuxCNC's
    find_tool_pocket); without a table any number up to MAX_TOOL is accepted: only its offsets
    are unknown."""
    if number > MAX_TOOL:
        from .errors import LineError
        raise LineError(f"{what}: tool numbers go up to {MAX_TOOL} (LinuxCNC keeps them as C ints)", col)
    if it.tool_table_given and number != 0:
        entry(it, number, what, col)


def tool_length(it, s, off, tl, words, used) -> None:
    """G43 [H], G43.1 <axes>, G43.2 [H] [<axes>], G49 (LinuxCNC convert_tool_length_offset)."""
    from .errors import LineError
    from .modal import AXES
    from .words import take
    code, col = tl
    conv = [s.units] * 3 + [DEG] * 3
    if code == 490:
        off.tlo = [0.0] * 6
    elif code == 430:
        h = take(words, used, "h", "tool length offset number", integer=True)
        number = s.tool if h is None or h == 0 else h
        what = f"G43 H{h}" if h is not None else "G43"
        if h is None or h == 0:
            what += f" (tool {s.tool} in the spindle)" if s.tool else ""
        off.tlo = list(entry(it, number, what, col).offset[:6])
    elif code == 431:
        t = list(off.tlo)
        for k, letter in enumerate(AXES):
            if letter in words:
                t[k] = words[letter][0] * conv[k]
                used.add(letter)
        off.tlo = t
        for letter in AXES:
            words.pop(letter, None)
    else:  # G43.2: add a tool's offsets and/or the axis words' values to those in effect
        t = list(off.tlo)
        h = take(words, used, "h", "tool length offset number", integer=True)
        given = [k for k, letter in enumerate(AXES) if letter in words]
        if h is None and not given:
            raise LineError("G43.2 needs H (a tool whose offsets to add) or axis words", col)
        if h is not None:
            extra = entry(it, h if h else s.tool, f"G43.2 H{h}", col).offset
            t = [a + b for a, b in zip(t, extra)]
        for k in given:
            t[k] += words[AXES[k]][0] * conv[k]
            used.add(AXES[k])
        off.tlo = t
        for letter in AXES:
            words.pop(letter, None)
    s.tool_length = code


def g10_tool(it, s, off, l_: int, p: int, col: int, words, used, values) -> None:
    """G10 L1 / L10 / L11 P<tool>: edit tool p's entry for the rest of the program."""
    from .errors import LineError
    if p < 1:
        raise LineError(f"G10 L{l_} P must be a tool number of at least 1", words["p"][1])
    tool = entry(it, p, f"G10 L{l_} P{p}", words["p"][1])
    if not (values or any(k in words for k in "rqij")):
        raise LineError(f"G10 L{l_} without offsets has no effect", col)
    new = dict()
    if l_ == 1:
        new = dict(values)
    else:
        # the position, in the target system, the tool would read with no length offset
        cs = 9 if l_ == 11 else s.coord
        probe = off.copy()
        probe.tlo = [0.0] * 6
        cur = probe.to_program(it.pos, cs)
        if l_ == 11:
            cur = [c + g for c, g in zip(cur, off.g92)]      # G59.3 without G92 (LinuxCNC)
        rot = math.radians(off.rotation[cs])
        c, sn = math.cos(rot), math.sin(rot)
        ox, oy = tool.offset[0], tool.offset[1]
        if 0 in values or 1 in values:
            # offsets along the (rotated) X and Y of the system; an axis not named keeps the
            # component of the tool's offset along it
            kx, ky = c * ox + sn * oy, -sn * ox + c * oy
            dx = cur[0] - values[0] if 0 in values else kx
            dy = cur[1] - values[1] if 1 in values else ky
            new[0], new[1] = c * dx - sn * dy, sn * dx + c * dy
        for k in (2, 3, 4, 5):
            if k in values:
                new[k] = cur[k] - values[k]
    tool = set_offsets(tool, new)
    if "r" in words:
        tool = replace(tool, diameter=2.0 * words["r"][0] * s.units)
        used.add("r")
    if "i" in words:
        tool = replace(tool, frontangle=words["i"][0])
        used.add("i")
    if "j" in words:
        tool = replace(tool, backangle=words["j"][0])
        used.add("j")
    if "q" in words:
        q, qc = words["q"]
        if q != int(q) or not 0 <= q <= 9:
            raise LineError(f"G10 L{l_} Q{q:g}: the tool orientation must be an integer 0-9", qc)
        tool = replace(tool, orientation=int(q))
        used.add("q")
    it.tools = it.tools.with_tool(tool)
