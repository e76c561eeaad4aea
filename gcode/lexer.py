"""One source line to a :class:`Block` of words, parameter assignments and O-word.

Lexing follows LinuxCNC: ``( )`` comments (not nested) and ``;`` to end of
line, ``(MSG,...)`` messages, block delete ``/`` at the start, ``%`` delimiter
lines, spaces ignored everywhere outside comments (``G 1 X1 0`` is ``G1 X10``),
case-insensitive, numbers like ``100.``, ``.75``, ``-2.``, values that are
``#`` parameters, ``[ ]`` expressions or functions.  Values are compiled, not
evaluated: a line inside a loop is lexed once and evaluated each pass.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

from .errors import LineError
from .expressions import Cursor, Value, read_angle_name, read_expression, read_parameter_ref, read_real

_COMMENT_START = re.compile(r"[(;]")
_NONSPACE = re.compile(r"\S+")
_ALPHA = re.compile(r"[a-z]+")
_LINE_NUMBER = re.compile(r"n[0-9]+(\.[0-9]*)?")

OWORD_KEYWORDS = {
    "sub": 0, "endsub": 1, "call": -1, "if": 1, "elseif": 1, "else": 0, "endif": 0,
    "while": 1, "endwhile": 0, "do": 0, "repeat": 1, "endrepeat": 0,
    "break": 0, "continue": 0, "return": 1,
}
REQUIRED_ARG = {"if", "elseif", "while", "repeat"}
MESSAGE_PREFIXES = ("msg,", "debug,", "print,")
#: Longest line read (characters).  LinuxCNC refuses lines over 256 (rs274ngc's LINELEN); this is
#: far more, and bounds what one line costs: the lexer keeps a column per character, so a 50 MB
#: line took 2.4 GB and a 30 MB one 10 s.
MAX_LINE_LENGTH = 100_000


@dataclass(slots=True)
class OWord:
    """An O-word line.  ``keyword`` "program" is a bare Fanuc-style ``O1000`` (program number,
    the start of a numbered subprogram); ``computed`` is the label of ``o[expr] call`` /
    ``o#<sub> call``, evaluated when the call runs (``label`` is then "")."""

    label: str
    keyword: str
    args: list[Value]
    col: int
    computed: Value | None = None


@dataclass(slots=True)
class Block:
    """One line, lexed.  ``words`` maps a letter to (value, col) for all but G and M."""

    g: list[tuple[Value, int]] = field(default_factory=list)
    m: list[tuple[Value, int]] = field(default_factory=list)
    words: dict[str, tuple[Value, int]] = field(default_factory=dict)
    assigns: list[tuple[str, object, Value, int]] = field(default_factory=list)
    oword: OWord | None = None
    messages: list[tuple[str, int]] = field(default_factory=list)
    delete: bool = False
    percent: bool = False
    text_arg: str | None = None
    fanuc: int = 0          # 98 / 99: the block holds M98 (call) or M99 (return), Fanuc style
    #: the interpreter's own (Interpreter.execute): None before the block first runs, then 1, then
    #: from its second run on, when every value is a number, its evaluated words, codes and grouping
    prepared: object = field(default=None, compare=False, repr=False)


def split_comments(raw: str) -> tuple[list[tuple[str, int]], list[tuple[str, int]]]:
    """Code pieces and comments of a line, each with its 1-based start column."""
    code: list[tuple[str, int]] = []
    comments: list[tuple[str, int]] = []
    i, n = 0, len(raw)
    while i < n:
        m = _COMMENT_START.search(raw, i)
        if m is None:
            code.append((raw[i:], i + 1))
            break
        j = m.start()
        code.append((raw[i:j], i + 1))
        if raw[j] == ";":
            comments.append((raw[j + 1:], j + 2))
            break
        k = raw.find(")", j + 1)
        if k < 0:
            raise LineError("comment '(' is not closed on this line", j + 1)
        inner = raw[j + 1:k]
        nested = inner.find("(")
        if nested >= 0:
            raise LineError("nested comment: '(' inside a comment", j + 2 + nested)
        comments.append((inner, j + 2))
        i = k + 1
    return code, comments


def compact(code: list[tuple[str, int]]) -> tuple[str, list[int]]:
    """Code with all whitespace removed, lower-cased, and the source column of each char."""
    parts: list[str] = []
    cols: list[int] = []
    for piece, start in code:
        for m in _NONSPACE.finditer(piece):
            parts.append(m.group())
            cols.extend(range(start + m.start(), start + m.end()))
    return "".join(parts).lower(), cols


def lex_line(raw: str, letters: frozenset[str], text_mcodes: frozenset[int] = frozenset(),
             no_programming: str | None = None, flags: bool = False) -> Block:
    """Lex one line (no newline).  ``letters``: word letters the dialect accepts besides G, M, N;
    ``no_programming``: name of a dialect without parameters, expressions and O-words;
    ``flags``: a letter without a number is a flag word (Marlin's ``M84 X Y``), value nan."""
    if len(raw) > MAX_LINE_LENGTH:
        raise LineError(f"the line is {len(raw):,} characters long, more than the {MAX_LINE_LENGTH:,} nctraj "
                        "reads (LinuxCNC reads at most 256): split it into blocks", MAX_LINE_LENGTH + 1)
    b = Block()
    stripped = raw.lstrip()
    if stripped.startswith("/"):
        b.delete = True
        off = len(raw) - len(stripped)
        raw = " " * (off + 1) + stripped[1:]
    code, comments = split_comments(raw)
    for text, col in comments:
        low = text.lstrip().lower()
        if low.startswith(MESSAGE_PREFIXES):
            b.messages.append((text.split(",", 1)[1].strip(), col))
    s, cols = compact(code)
    if not s:
        return b
    if s == "%":
        b.percent = True
        return b
    c = Cursor(s, cols)
    m = _LINE_NUMBER.match(s)
    if m:
        c.pos = m.end()
    if no_programming:
        bad = min((k for k in (s.find("#"), s.find("["), c.pos if c.peek() == "o" else -1) if k >= 0),
                  default=-1)
        if bad >= 0:
            c.fail(f"parameters, expressions and O-words are not part of the {no_programming} dialect", bad)
    if c.peek() == "o":
        _read_oword(c, b)
        return b
    while not c.at_end():
        ch = c.peek()
        col = c.col()
        if ch == "#":
            kind, key, _ = read_parameter_ref(c)
            if c.peek() != "=":
                c.fail("expected '=' after the parameter (a parameter alone is not a word)")
            c.pos += 1
            b.assigns.append((kind, key, read_real(c), col))
            continue
        if ch == "g" or ch == "m":
            c.pos += 1
            value = read_real(c)
            (b.g if ch == "g" else b.m).append((value, col))
            if ch == "m" and (value == 98.0 or value == 99.0):
                b.fanuc = int(value)
            if ch == "m" and text_mcodes and isinstance(value, float) and int(value) in text_mcodes:
                b.text_arg = raw[cols[c.pos - 1]:].strip() if c.pos < len(s) else ""
                return b
            continue
        if ch in letters:
            c.pos += 1
            if ch in b.words:
                c.fail(f"two {ch.upper()} words in one block", c.pos - 1)
            if flags and (c.at_end() or c.peek() not in "+-.0123456789"):
                b.words[ch] = (float("nan"), col)
                continue
            b.words[ch] = (read_real(c), col)
            continue
        if ch == "n":
            c.fail("an N line number must start the block")
        if ch.isalpha():
            hint = " (slicer output? E is Marlin's extruder axis: use --dialect marlin)" if ch == "e" else ""
            c.fail(f"unknown word letter '{ch.upper()}'{hint}")
        c.fail(f"unexpected character '{ch}'")
    return b


def _read_oword(c: Cursor, b: Block) -> None:
    col = c.col()
    c.pos += 1
    computed = None
    if c.peek() == "<":
        label = read_angle_name(c, "O-word name")
    elif c.peek() in ("[", "#"):
        # indirection: o[#101+2] call, o#<sub> call (LinuxCNC reads the number with read_integer_value)
        computed = read_real(c)
        label = ""
        if isinstance(computed, float):
            label, computed = _computed_label(computed, col), None
    else:
        m = re.match(r"[0-9]+", c.s[c.pos:])
        if not m:
            c.fail("O-word needs a number, a <name> or an [expression]")
        label = str(int(m.group()))
        c.pos += m.end()
    if c.at_end() and computed is None:
        # Fanuc-style program number "O1000": the start of a numbered (M98) subprogram
        b.oword = OWord(label, "program", [], col)
        return
    m = _ALPHA.match(c.s, c.pos)
    kw = m.group() if m else ""
    if kw not in OWORD_KEYWORDS:
        c.fail(f"unknown O-word keyword '{kw}'" if kw else "O-word needs a keyword (sub, call, if, while, ...)")
    if computed is not None and kw != "call":
        c.fail(f"a computed O-word label works with call only, not with '{kw}'", None)
    c.pos = m.end()
    args: list[Value] = []
    while c.peek() == "[":
        args.append(read_expression(c))
    if not c.at_end():
        c.fail(f"unexpected '{c.s[c.pos:]}' after O-word '{kw}'")
    n = OWORD_KEYWORDS[kw]
    if kw in REQUIRED_ARG and len(args) != 1:
        c.fail(f"O-word '{kw}' needs one [condition] expression", c.pos if args else None)
    if n >= 0 and len(args) > max(n, 0):
        c.fail(f"O-word '{kw}' takes {'no' if n == 0 else 'one'} expression")
    if kw == "call" and len(args) > 30:
        c.fail("O-word call takes at most 30 arguments")
    b.oword = OWord(label, kw, args, col, computed)


def _computed_label(v: float, col: int) -> str:
    """The label a computed O number names: an integer, as LinuxCNC's read_integer_value."""
    n = round(v)
    if abs(v - n) > 1e-4 or not -1e15 < v < 1e15:
        raise LineError(f"O-word number {v:g} is not an integer", col)
    return str(int(n))
