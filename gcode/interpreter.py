"""The block interpreter: runs lexed blocks against the modal state and emits segments.

Per block (grbl's gcode.c discipline): evaluate every value with the
parameters as they were before the line, copy the state, validate the words
(one code per modal group, every word used by something), execute in
LinuxCNC's order of execution, and commit the state, the segments and the
parameter assignments only if nothing failed.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

from . import arcs, cycles
from .control import ControlFlow
from .errors import GCodeError, LineError
from .expressions import evaluate
from .lexer import Block, lex_line
from .modal import (ARC_DISTANCE, ARCS, AXIS_USING_NONMODAL, COORD, CUTTER, CYCLES, DISTANCE,
                    FEED_MODE, G_GROUPS, G_UNSUPPORTED, INCH, LATHE, M_GROUPS, M_UNSUPPORTED, MM,
                    MOTION, NONMODAL, PATH, PLANE, PLANES, RETRACT, SPINDLE_MODE, TOOL_LENGTH, UNITS,
                    ModalState, code_name, code_number)
from .offsets import Offsets
from .segments import NAN, NAN3, SegmentBuffer
from .toolpath import ARC, DWELL, LINEAR, RAPID

DEG = math.pi / 180.0
AXES = "xyzabc"
LINEAR_AXES = "xyz"
UVW = "uvw"
MAX_CALL_DEPTH = 100
_OWORD_START = re.compile(r"^[ \t]*(?:/[ \t]*)?(?:n[ \t]*[0-9.]+[ \t]*)?o", re.I | re.M)
SUPPORTED_MOTION = {0, 10, 20, 30, 800} | set(CYCLES)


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


class _Frame:
    __slots__ = ("ret", "label", "repeats")

    def __init__(self, ret: int, label: str):
        self.ret, self.label, self.repeats = ret, label, {}


class Interpreter:
    def __init__(self, lines: list[str], filename: str, options, dialect):
        self.lines = lines
        self.filename = filename
        self.opt = options
        self.d = dialect
        self.state = ModalState(dialect.initial_motion, INCH if options.units == "inch" else MM)
        self.off = Offsets()
        for cs, vec in options.work_offsets.items():
            self.off.g5x[cs][:len(vec)] = [float(x) for x in vec]
        self.pos = [0.0] * 6          # machine X Y Z (m), A B C (rad)
        self.uvw = [0.0] * 3
        self.tools = dict(options.tool_table)
        from .parameters import Parameters
        self.params = Parameters()
        self.buf = SegmentBuffer()
        self.events: list[Event] = []
        self.uses_rotary = False
        self.blocks: dict[int, Block] = {}
        self.ended = False
        self.executed = 0
        self.top_repeats: dict[int, int] = {}
        self._mirror_offsets()

    # ------------------------------------------------------------------ running
    def block(self, i: int) -> Block:
        b = self.blocks.get(i)
        if b is None:
            try:
                b = lex_line(self.lines[i], self.d.letters, self.d.text_mcodes,
                             None if self.d.programming else self.d.name, self.d.flag_words)
            except LineError as e:
                raise self.error(e.message, i + 1, e.col) from None
            except RecursionError:
                raise self.error("expression nested too deeply", i + 1) from None
            self.blocks[i] = b
        return b

    def error(self, message: str, line: int, col: int = 1) -> GCodeError:
        return GCodeError(message, line, col, self.filename)

    def run(self, fast=None) -> None:
        """Execute the program; ``fast`` (optional) runs runs of plain lines vectorised."""
        lines = self.lines
        owords = {}
        if self.d.programming:
            for i in self._oword_lines():
                b = self.block(i)
                if b.oword is not None:
                    owords[i] = b.oword
        try:
            flow = ControlFlow(owords) if owords else None
        except LineError as e:
            raise self.error(e.message, e.index + 1, e.col) from None
        frames: list[_Frame] = []
        opened = False
        pc, n = 0, len(lines)
        max_blocks = self.opt.max_blocks
        while pc < n and not self.ended:
            if fast is not None and flow is None:
                nxt = fast.try_run(self, pc)
                if nxt != pc:
                    pc = nxt
                    continue
            b = self.block(pc)
            self.executed += 1
            if self.executed > max_blocks:
                raise self.error(f"more than {max_blocks} blocks executed (endless loop?)", pc + 1)
            if b.percent:
                if opened:
                    break
                opened = True
                pc += 1
                continue
            if b.delete and self.opt.block_delete:
                pc += 1
                continue
            try:
                if b.oword is not None:
                    pc = self._control(flow, frames, pc, b.oword)
                    continue
                self.execute(b, pc + 1)
            except LineError as e:
                raise self.error(e.message, pc + 1, e.col) from None
            except (ArithmeticError, ValueError, RecursionError) as e:
                # a number out of any sensible range (e.g. 1e308 * 25.4): report, never crash
                raise self.error(f"cannot evaluate this block: {type(e).__name__}: {e}", pc + 1) from None
            pc += 1
        if frames and not self.ended:
            raise self.error("program ended inside a subroutine", n)

    def _oword_lines(self) -> list[int]:
        """Indices of lines that may start with an O-word (found by one regex over the text)."""
        text = "\n".join(self.lines)
        if "o" not in text and "O" not in text:
            return []
        out, line, last = [], 0, 0
        for m in _OWORD_START.finditer(text):
            line += text.count("\n", last, m.start())
            last = m.start()
            out.append(line)
        return out

    # ------------------------------------------------------------ control flow
    def _control(self, flow: ControlFlow, frames: list[_Frame], pc: int, o) -> int:
        P = self.params
        kw = o.keyword
        s = flow.of.get(pc)
        if kw == "sub":
            return s.end + 1
        if kw == "call":
            sub = flow.subs.get(o.label)
            if sub is None:
                raise LineError(f"subroutine o{o.label} is not defined in this file "
                                "(subroutine files are not supported)", o.col)
            if len(frames) >= MAX_CALL_DEPTH:
                raise LineError(f"subroutine calls nested deeper than {MAX_CALL_DEPTH}", o.col)
            args = [evaluate(a, P) for a in o.args]
            P.push_call(args)
            frames.append(_Frame(pc + 1, o.label))
            return sub.start + 1
        if kw in ("endsub", "return"):
            if not frames or frames[-1].label != o.label:
                raise LineError(f"o{o.label} {kw} reached without a call of o{o.label}", o.col)
            if o.args:
                P.set_named("_value", evaluate(o.args[0], P))
                P.set_named("_value_returned", 1.0)
            P.pop_call()
            return frames.pop().ret
        repeats = frames[-1].repeats if frames else self.top_repeats
        if kw == "if":
            return self._branch(flow, s, pc, evaluate(o.args[0], P))
        if kw in ("elseif", "else"):
            return s.end + 1                        # reached after a taken branch
        if kw == "endif":
            return pc + 1
        if kw == "while":
            if s.keyword == "do":                   # the closing while of a do loop
                return s.start + 1 if evaluate(o.args[0], P) != 0 else pc + 1
            return pc + 1 if evaluate(o.args[0], P) != 0 else s.end + 1
        if kw == "endwhile":
            return s.start
        if kw == "do":
            return pc + 1
        if kw == "repeat":
            count = evaluate(o.args[0], P)
            if count < 1:
                return s.end + 1
            repeats[pc] = int(count)
            return pc + 1
        if kw == "endrepeat":
            left = repeats.get(s.start, 1) - 1
            if left > 0:
                repeats[s.start] = left
                return s.start + 1
            repeats.pop(s.start, None)
            return pc + 1
        if kw == "break":
            repeats.pop(s.start, None)
            return s.end + 1
        if kw == "continue":
            if s.keyword == "while":
                return s.start
            return s.end                           # do: its closing while; repeat: endrepeat
        raise LineError(f"unhandled O-word {kw}", o.col)

    def _branch(self, flow, s, pc: int, cond: float) -> int:
        if cond != 0:
            return pc + 1
        for j in s.branches:
            if j <= pc:
                continue
            o = flow.owords[j]
            if o.keyword == "else":
                return j + 1
            if evaluate(o.args[0], self.params) != 0:
                return j + 1
            return self._branch(flow, s, j, 0.0)
        return s.end + 1

    # ----------------------------------------------------------------- a block
    def execute(self, b: Block, line: int) -> None:
        P = self.params
        self._line = line
        words = {k: (evaluate(v, P), c) for k, (v, c) in b.words.items()}
        gcodes = [(code_number(evaluate(v, P), "G", c), c) for v, c in b.g]
        mcodes = [(code_number(evaluate(v, P), "M", c), c) for v, c in b.m]
        assigns = []
        for kind, key, v, c in b.assigns:
            if kind == "numbered":
                key = P.index(evaluate(key, P), c)
            assigns.append((kind, key, evaluate(v, P), c))
        for msg, c in b.messages:
            self._event(line, "MSG", None, msg)
        if not (gcodes or mcodes or words):
            self._assign(assigns)
            return
        for k, (v, c) in words.items():
            if math.isinf(v) or (math.isnan(v) and not self.d.flag_words):
                raise LineError(f"{k.upper()} value is not a finite number", c)
        self.pending: list[tuple] = []
        self.pending_events: list[Event] = []
        s = self.state.copy()
        off = self.off.copy()
        modes = self._group_g(gcodes)
        mmodes = self._group_m(mcodes)
        self._block(b, line, s, off, words, modes, mmodes)
        # commit
        self.state, self.off = s, off
        self.buf.extend_rows(self.pending)
        self.events.extend(self.pending_events)
        self._assign(assigns)
        self._mirror_offsets()

    def _assign(self, assigns) -> None:
        for kind, key, v, c in assigns:
            if kind == "named":
                self.params.set_named(key, v)
            else:
                self.params.set(key, v, c)

    def _mirror_offsets(self) -> None:
        """Keep #5161-#5390, #5400 in step with the state (program units as LinuxCNC shows them)."""
        P, off, u = self.params, self.off, self.state.units
        conv = [u, u, u, DEG, DEG, DEG]
        for base, vec in ((5161, off.g28), (5181, off.g30), (5211, off.g92_saved)):
            for k in range(6):
                P.mirror(base + k, vec[k] / conv[k])
        P.mirror(5220, float(self.state.coord))
        for cs in range(1, 10):
            base = 5201 + 20 * cs
            for k in range(6):
                P.mirror(base + k, off.g5x[cs][k] / conv[k])
            P.mirror(base + 9, off.rotation[cs])
        P.mirror(5400, float(self.state.tool))

    def _group_g(self, gcodes) -> dict[str, tuple[int, int]]:
        modes: dict[str, tuple[int, int]] = {}
        allowed = self.d.g_codes
        for code, col in gcodes:
            if code in self.d.event_g_codes:
                self._event(0, code_name("G", code), None, "", pending=True, col=col)
                continue
            group = G_GROUPS.get(code)
            if group is None:
                raise LineError(f"{code_name('G', code)} is not a G code this interpreter knows", col)
            if allowed is not None and code not in allowed:
                raise LineError(f"{code_name('G', code)} is not part of the {self.d.name} dialect", col)
            if code in G_UNSUPPORTED:
                raise LineError(G_UNSUPPORTED[code], col)
            if group == MOTION and group in modes and 800 in (code, modes[group][0]):
                if code != 800:                    # LinuxCNC: G80 yields to the other motion code
                    modes[group] = (code, col)
                continue
            if group in modes:
                raise LineError(f"{code_name('G', modes[group][0])} and {code_name('G', code)} are "
                                f"both in the {group} modal group; use one per block", col)
            modes[group] = (code, col)
        return modes

    def _group_m(self, mcodes) -> dict[str, list[tuple[int, int]]]:
        groups: dict[str, list[tuple[int, int]]] = {}
        if len(mcodes) > 4:
            raise LineError("more than four M words in one block", mcodes[4][1])
        for code, col in mcodes:
            if code % 10:
                raise LineError(f"{code_name('M', code)} is not an M code (M numbers are integers)", col)
            m = code // 10
            if m in M_UNSUPPORTED:
                raise LineError(M_UNSUPPORTED[m], col)
            group = M_GROUPS.get(m)
            if group is None:
                if 100 <= m <= 199 or self.d.any_m_code or m in self.opt.extra_mcodes:
                    group = f"user M{m}"
                else:
                    raise LineError(f"M{m} is not an M code the {self.d.name} dialect knows "
                                    "(user M codes are M100-M199; remapped codes are not supported)", col)
            if group in groups and not (group.startswith("coolant") and {m, groups[group][0][0] // 10} == {7, 8}):
                raise LineError(f"M{groups[group][0][0] // 10} and M{m} are both in the {group} "
                                "modal group; use one per block", col)
            groups.setdefault(group, []).append((m * 10, col))
        return groups

    def _event(self, line, code, value, text, pending=False, col=1):
        seg = len(self.buf) + (len(self.pending) if pending else 0)
        ev = Event(line or self._line, code, value, text, seg)
        (self.pending_events if pending else self.events).append(ev)

    def _block(self, b, line, s: ModalState, off: Offsets, words, modes, mmodes) -> None:
        self._line = line
        d = self.d
        used: set[str] = set()
        motion_given = modes.get(MOTION)
        nonmodal = modes.get(NONMODAL)
        nm = nonmodal[0] if nonmodal else None
        axis_letters = [k for k in words if k in "xyzabcuvw@^"]
        if d.any_m_code and mmodes and not modes:
            axis_letters = []                      # Marlin: words of an M-code line are its arguments
            used.update(words)
        elif nm != 280:
            flag = next((k for k, (v, _) in words.items() if v != v), None)
            if flag:
                raise LineError(f"{flag.upper()} word needs a number", words[flag][1])
        if any(k in "abc" for k in words):
            self.uses_rotary = True

        # who takes the axis words
        nm_axes = nm in AXIS_USING_NONMODAL
        tl = modes.get(TOOL_LENGTH)
        if tl and tl[0] == 431:
            nm_axes = True
        if nm_axes and motion_given and motion_given[0] != 800 and axis_letters:
            raise LineError(f"{code_name('G', nm)} and {code_name('G', motion_given[0])} both use "
                            "axis words; put them on separate lines", motion_given[1])
        if motion_given:
            if motion_given[0] not in SUPPORTED_MOTION:
                raise LineError(G_UNSUPPORTED.get(motion_given[0], f"{code_name('G', motion_given[0])} is not supported"),
                                motion_given[1])
            s.motion = motion_given[0]
        full_circle = (not axis_letters and not nm_axes and s.motion in ARCS
                       and any(k in words for k in "ijkr"))  # centre words, no end point

        # 1-2 feed mode, F
        fm = modes.get(FEED_MODE)
        if fm:
            if fm[0] == 930 and s.feed_mode != 930:
                s.feed = 0.0
            s.feed_mode = fm[0]
        if "f" in words:
            f, c = words["f"]
            if f < 0:
                raise LineError(f"feed rate F{f:g} is negative", c)
            s.feed = f
            used.add("f")
        # 3 S
        if "s" in words:
            v, c = words["s"]
            if v < 0:
                raise LineError(f"spindle speed S{v:g} is negative", c)
            s.speed = v
            used.add("s")
        # 4 T
        if "t" in words:
            v, c = words["t"]
            if v < 0 or v != int(v):
                raise LineError(f"tool number T{v:g} must be a non-negative integer", c)
            s.selected_tool = int(v)
            self._event(line, "T", v, "", pending=True)
            used.add("t")
        # 5 M6 / M61
        for code, c in mmodes.get("tool change (group 6)", []):
            if code == 60:
                s.tool = s.selected_tool
                self._event(line, "M6", float(s.tool), "", pending=True)
            else:
                q = self._need(words, "q", "M61 needs Q (the tool number now in the spindle)", c)
                if q < 0 or q != int(q):
                    raise LineError(f"M61 Q{q:g} must be a non-negative integer", words["q"][1])
                s.tool = s.selected_tool = int(q)
                self._event(line, "M61", q, "", pending=True)
                used.add("q")
        # 6 spindle, 7 coolant, 8 overrides, I/O, user codes
        for group, codes in mmodes.items():
            if group.startswith("stopping") or group.startswith("tool change"):
                continue
            for code, c in codes:
                m = code // 10
                if group.startswith("spindle"):
                    s.spindle = m
                elif m in (7, 8, 9):
                    s.mist = m == 7 or (s.mist and m == 8)
                    s.flood = m == 8 or (s.flood and m == 7)
                    if m == 9:
                        s.mist = s.flood = False
                value = None
                if m in (3, 4):
                    value = s.speed
                elif group == "I/O" or group.startswith("user"):
                    for letter in ("p", "q", "s", "e"):
                        if letter in words:
                            used.add(letter)
                    arg = next((k for k in ("p", "s", "q") if k in words), None)
                    if arg is not None:
                        value = words[arg][0]
                    if group.startswith("user") and d.any_m_code:
                        used.update(k for k in words if k not in "gm")
                self._event(line, f"M{m}", value, b.text_arg or "", pending=True)
        # 9 dwell
        if nm == 40:
            self._dwell(s, words, used, nonmodal[1])
        # 10 plane, 11 units
        if PLANE in modes:
            s.plane = modes[PLANE][0]
        if UNITS in modes:
            s.units = INCH if modes[UNITS][0] == 200 else MM
        # 12 cutter compensation (G40 only)
        # 13 tool length
        if tl:
            self._tool_length(s, off, tl, words, used)
        # 14 coordinate system
        if COORD in modes:
            s.coord = [540, 550, 560, 570, 580, 590, 591, 592, 593].index(modes[COORD][0]) + 1
        # 15 path control
        if PATH in modes:
            s.path_code = modes[PATH][0]
            if s.path_code == 640:
                s.path_tol = NAN
                if "p" in words:
                    p, c = words["p"]
                    if p < 0:
                        raise LineError(f"G64 P{p:g} tolerance is negative", c)
                    s.path_tol = p * s.units
                    used.add("p")
                if "q" in words:
                    used.add("q")
        # 16 distance, arc distance, retract
        if DISTANCE in modes:
            s.absolute = modes[DISTANCE][0] == 900
        if ARC_DISTANCE in modes:
            s.arc_absolute = modes[ARC_DISTANCE][0] == 901
        if RETRACT in modes:
            s.retract = modes[RETRACT][0]
        # 17 non-modal codes using axes or setting offsets
        g53 = nm == 530
        if nm is not None and nm not in (40, 530):
            self._nonmodal(s, off, nm, nonmodal[1], words, used)
        # 18 motion
        if (axis_letters and not nm_axes) or full_circle:
            if s.motion == 800:
                c = words[axis_letters[0]][1]
                raise LineError(("G80 cancels motion: " if motion_given else "")
                                + f"axis word {axis_letters[0].upper()} has no motion to use it "
                                "(give G0, G1, G2, G3 or a canned cycle)", c)
            self._motion(s, off, words, used, line, g53, motion_given)
        elif motion_given and motion_given[0] in CYCLES:
            raise LineError(f"{code_name('G', s.motion)} canned cycle needs axis words", motion_given[1])
        elif g53:
            raise LineError("G53 needs G0 or G1 with axis words", nonmodal[1])
        # 19 stops
        for code, c in mmodes.get("stopping (group 4)", []):
            m = code // 10
            self._event(line, f"M{m}", None, "", pending=True)
            if m == 2 or (m == 30 and d.m30_ends):
                self.ended = True
        # every word used by something
        for k, (v, c) in words.items():
            if k in used or k in "xyzabcuvw@^efst":
                continue
            raise LineError(f"{k.upper()} word is not used by any code in this block", c)

    # ----------------------------------------------------------------- helpers
    @staticmethod
    def _need(words, letter, message, col) -> float:
        if letter not in words:
            raise LineError(message, col)
        return words[letter][0]

    def _row(self, kind, p0, p1, rot0, rot1, feed, duration, tol, line,
             center=NAN3, axis=NAN3, angle=NAN) -> None:
        self.pending.append((kind, p0[0], p0[1], p0[2], p1[0], p1[1], p1[2],
                             center[0], center[1], center[2], axis[0], axis[1], axis[2], angle,
                             rot0[0], rot0[1], rot0[2], rot1[0], rot1[1], rot1[2],
                             feed, duration, tol, line))

    def _dwell(self, s, words, used, col) -> None:
        d = self.d
        if "p" in words:
            t = words["p"][0] * d.dwell_p_scale
            used.add("p")
        elif d.dwell_s and "s" in words:
            t = words["s"][0]
        else:
            raise LineError("G4 dwell needs P (seconds" + (", or S seconds; P is milliseconds" if d.dwell_s else "") + ")", col)
        if t < 0:
            raise LineError(f"G4 dwell time {t:g} s is negative", col)
        p = self.pos
        self._row(DWELL, p, p, p[3:], p[3:], NAN, t, s.tolerance, self._line)

    def _tool_length(self, s, off, tl, words, used) -> None:
        code, col = tl
        if code == 490:
            off.tlo = [0.0, 0.0, 0.0]
        elif code == 430:
            h = s.tool
            if "h" in words:
                h, c = words["h"]
                if h < 0 or h != int(h):
                    raise LineError(f"H{h:g} must be a non-negative integer tool number", c)
                used.add("h")
            h = int(h)
            if h == 0:
                off.tlo = [0.0, 0.0, 0.0]
            elif not self.tools:
                off.tlo = [0.0, 0.0, 0.0]          # no tool table: tools measured at the gauge line
                self._event(self._line, "G43", float(h), "no tool table: length offset 0", pending=True)
            elif h not in self.tools:
                raise LineError(f"G43 H{h}: tool {h} is not in the tool table "
                                f"(known: {sorted(self.tools) or 'none'})", col)
            else:
                off.tlo = [0.0, 0.0, float(self.tools[h][0])]
        else:  # G43.1 dynamic: axis words give the offsets
            t = [0.0, 0.0, 0.0]
            for k, letter in enumerate(LINEAR_AXES):
                if letter in words:
                    t[k] = words[letter][0] * s.units
                    used.add(letter)
            off.tlo = t
            for letter in LINEAR_AXES:
                words.pop(letter, None)
        s.tool_length = code

    def _nonmodal(self, s, off, nm, col, words, used) -> None:
        u = s.units
        conv = [u, u, u, DEG, DEG, DEG]
        given = [k for k in range(6) if AXES[k] in words]
        values = {k: words[AXES[k]][0] * conv[k] for k in given}
        if nm == 100:
            self._g10(s, off, col, words, used, values)
        elif nm in (280, 300):
            stored = off.g28 if nm == 280 else off.g30
            if self.d.g28_homes and nm == 280:
                target = list(self.pos)
                for k in (given or range(6)):
                    target[k] = 0.0
                self._event(self._line, "G28", None, "homing", pending=True)
                self._rapid_to(s, target)
                return
            if given:
                prog = off.to_program(self.pos, s.coord)
                for k, v in values.items():
                    prog[k] = v if s.absolute else prog[k] + v
                self._rapid_to(s, off.to_machine(prog, s.coord))
            target = list(self.pos)
            for k in (given or range(6)):
                target[k] = stored[k]
            self._rapid_to(s, target)
        elif nm in (281, 301):
            if given:
                raise LineError(f"{code_name('G', nm)} stores the current position and takes no axis words",
                                words[AXES[given[0]]][1])
            (off.g28 if nm == 281 else off.g30)[:] = self.pos
        elif nm == 920:
            if not given and "e" not in words:       # Marlin: G92 E0 resets the extruder only
                raise LineError("G92 needs at least one axis word", col)
            base = off.to_program(self.pos, s.coord)
            for k in given:
                base_k = base[k] + off.g92[k]
                off.g92[k] = base_k - values[k]
            off.g92_saved = off.g92[:]
        elif nm == 921:
            off.g92 = [0.0] * 6
            off.g92_saved = [0.0] * 6
        elif nm == 922:
            off.g92 = [0.0] * 6
        elif nm == 923:
            off.g92 = off.g92_saved[:]
        elif nm == 520:
            if not given:
                raise LineError("G52 needs at least one axis word", col)
            for k in given:
                off.g92[k] = values[k]

    def _g10(self, s, off, col, words, used, values) -> None:
        l_ = self._need(words, "l", "G10 needs an L word (L1 tool table, L2 or L20 offsets)", col)
        used.add("l")
        p = self._need(words, "p", f"G10 L{l_:g} needs a P word", col)
        used.add("p")
        if p != int(p):
            raise LineError(f"G10 P{p:g} must be an integer", words["p"][1])
        p = int(p)
        if l_ == 1:
            if p < 1:
                raise LineError("G10 L1 P must be a tool number of at least 1", words["p"][1])
            length = values.get(2, self.tools.get(p, (0.0, 0.0))[0])
            dia = self.tools.get(p, (0.0, 0.0))[1]
            if "r" in words:
                dia = 2 * words["r"][0] * s.units
                used.add("r")
            self.tools[p] = (length, dia)
            return
        if l_ not in (2, 20):
            raise LineError(f"G10 L{l_:g} is not supported (L1, L2 and L20 are)", words["l"][1])
        if not 0 <= p <= 9:
            raise LineError(f"G10 L{l_:g} P{p} must be 0 (active) or 1-9 (G54-G59.3)", words["p"][1])
        cs = p or s.coord
        if "r" in words:
            off.rotation[cs] = words["r"][0]
            used.add("r")
        if l_ == 2:
            for k, v in values.items():
                off.g5x[cs][k] = v
            return
        # L20: choose the origin so that the current position reads the given values
        probe = off.copy()
        prog = probe.to_program(self.pos, cs)
        for k, v in values.items():
            prog[k] = v
        probe.g5x[cs] = [0.0] * 6
        at_zero = probe.to_machine(prog, cs)
        for k in values:
            off.g5x[cs][k] = self.pos[k] - at_zero[k]

    # ------------------------------------------------------------------ motion
    def _target(self, s, off, words, g53):
        """Target of a move: (program position, machine position), from axis and polar words."""
        u = s.units
        cur = list(self.pos) if g53 else off.to_program(self.pos, s.coord)
        prog = list(cur)
        for k in range(6):
            letter = AXES[k]
            if letter in words:
                v = words[letter][0] * (u if k < 3 else DEG)
                prog[k] = v if (s.absolute or g53) else cur[k] + v
        if "@" in words or "^" in words:
            if "x" in words or "y" in words:
                raise LineError("polar words @ ^ cannot be mixed with X or Y",
                                (words.get("@") or words.get("^"))[1])
            if s.plane != 170:
                raise LineError("polar words @ ^ work in the XY plane (G17) only",
                                (words.get("@") or words.get("^"))[1])
            r0, a0 = math.hypot(cur[0], cur[1]), math.atan2(cur[1], cur[0])
            r = words["@"][0] * u if "@" in words else (0.0 if s.absolute else r0)
            a = words["^"][0] * DEG if "^" in words else (0.0 if s.absolute else a0)
            if s.absolute:
                r = r if "@" in words else r0
                a = a if "^" in words else a0
            else:
                r, a = r0 + r if "@" in words else r0, a0 + a if "^" in words else a0
            prog[0], prog[1] = r * math.cos(a), r * math.sin(a)
        for k, letter in enumerate(UVW):
            if letter in words:
                v = words[letter][0] * u
                new = v if (s.absolute or g53) else self.uvw[k] + v
                if abs(new - self.uvw[k]) > 1e-12:
                    raise LineError(f"{letter.upper()} axis motion is not supported "
                                    "(the toolpath carries X Y Z A B C)", words[letter][1])
        mach = prog if g53 else off.to_machine(prog, s.coord)
        return cur, prog, mach

    def _feed(self, s, words, length: float, rot_len: float, col: int):
        """(feed m/s or rad/s, duration s or nan) of a feed move of the given length."""
        if s.feed_mode == 930:
            if "f" not in words:
                raise LineError("inverse time mode (G93) needs an F word on every feed move", col)
            f = s.feed
            if f <= 0:
                raise LineError("inverse time feed F must be positive", words["f"][1])
            duration = 60.0 / f
            return ((length if length > 0 else rot_len) / duration, duration)
        if s.feed <= 0:
            raise LineError(f"{code_name('G', s.motion)} needs a feed rate: no F word has been given"
                            if s.feed == 0 else "feed rate must be positive", col)
        if s.feed_mode == 950:
            if s.speed <= 0:
                raise LineError("feed per revolution (G95) needs a spindle speed S", col)
            per_min = s.feed * s.speed
        else:
            per_min = s.feed
        scale = s.units if length > 0 else DEG
        return (per_min * scale / 60.0, NAN)

    def _rapid_to(self, s, mach) -> None:
        p = self.pos
        if mach != p:
            self._row(RAPID, p, mach, p[3:], mach[3:], NAN, NAN, s.tolerance, self._line)
            self.pos = list(mach)

    def _linear_to(self, s, mach, words, col) -> None:
        p = self.pos
        if mach == p:
            return
        length = math.dist(p[:3], mach[:3])
        rot_len = math.dist(p[3:], mach[3:])
        feed, dur = self._feed(s, words, length, rot_len, col)
        self._row(LINEAR, p, mach, p[3:], mach[3:], feed, dur, s.tolerance, self._line)
        self.pos = list(mach)

    def _motion(self, s, off, words, used, line, g53, motion_given) -> None:
        code = s.motion
        col = motion_given[1] if motion_given else min(c for _, c in words.values())
        if g53 and code not in (0, 10):
            raise LineError("G53 works with G0 or G1 only", col)
        if g53 and not s.absolute:
            raise LineError("G53 cannot be used in incremental mode (G91)", col)
        if code in CYCLES:
            self._cycle(s, off, words, used, col)
            return
        cur, prog, mach = self._target(s, off, words, g53)
        if code == 0:
            self._rapid_to(s, mach)
        elif code == 10:
            self._linear_to(s, mach, words, col)
        else:
            self._arc(s, off, words, used, cur, prog, mach, col, motion_given is not None)

    def _arc(self, s, off, words, used, cur, prog, mach, col, explicit: bool) -> None:
        (i0, i1, n), (lu, lv), ln = PLANES[s.plane]
        u = s.units
        unit_mm = u == MM
        ccw = s.motion == 30
        p0 = (cur[i0], cur[i1])
        in_plane = AXES[i0] in words or AXES[i1] in words or "@" in words or "^" in words
        if not in_plane and not self.d.full_circle_without_end:
            raise LineError(f"an arc needs an end point ({AXES[i0].upper()}/{AXES[i1].upper()} words) "
                            f"in the {self.d.name} dialect", col)
        p1 = (prog[i0], prog[i1])
        if ln in words:
            raise LineError(f"{ln.upper()} word given for an arc in the "
                            f"{AXES[i0].upper()}{AXES[i1].upper()} plane", words[ln][1])
        if "r" in words:
            if lu in words or lv in words:
                raise LineError("an arc takes either R or I/J/K centre words, not both", words["r"][1])
            r = words["r"][0] * u
            c = arcs.center_from_radius([x / u for x in p0], [x / u for x in p1], r / u, ccw,
                                        unit_mm, words["r"][1])
            c = (c[0] * u, c[1] * u)
            used.add("r")
        else:
            if lu not in words and lv not in words:
                raise LineError(f"an arc in the {AXES[i0].upper()}{AXES[i1].upper()} plane needs "
                                f"{lu.upper()} or {lv.upper()} (centre) or R (radius)"
                                + ("" if explicit else
                                   f"; {code_name('G', s.motion)} is still the active motion mode"), col)
            if s.arc_absolute:
                if lu not in words or lv not in words:
                    raise LineError(f"G90.1 absolute arc centres need both {lu.upper()} and {lv.upper()}", col)
                c = (words[lu][0] * u, words[lv][0] * u)
            else:
                c = (p0[0] + (words[lu][0] * u if lu in words else 0.0),
                     p0[1] + (words[lv][0] * u if lv in words else 0.0))
            used.update((lu, lv))
            arcs.check_radius([x / u for x in p0], [x / u for x in p1], [x / u for x in c],
                              unit_mm, self.d.radius_rule, col)
        turns = 1
        if "p" in words:
            pv, pc = words["p"]
            if pv < 1 or pv != int(pv):
                raise LineError(f"arc turns P{pv:g} must be a positive integer", pc)
            turns = int(pv)
            used.add("p")
        angle = arcs.sweep(p0, p1, c, ccw, turns)
        c3 = list(cur)
        c3[i0], c3[i1] = c
        center = off.to_machine(c3, s.coord)[:3]
        normal = [0.0, 0.0, 0.0]
        normal[n] = 1.0 if ccw else -1.0
        axis = off.rotate_vector(tuple(normal), s.coord)
        r0 = math.hypot(p0[0] - c[0], p0[1] - c[1])
        r1 = math.hypot(p1[0] - c[0], p1[1] - c[1])
        length = math.hypot(0.5 * (r0 + r1) * angle, prog[n] - cur[n])
        rot_len = math.dist(cur[3:], prog[3:])
        feed, dur = self._feed(s, words, length, rot_len, col)
        p = self.pos
        self._row(ARC, p, mach, p[3:], mach[3:], feed, dur, s.tolerance, self._line,
                  center, axis, angle)
        self.pos = list(mach)

    def _cycle(self, s, off, words, used, col) -> None:
        code = s.motion
        (i0, i1, n), _, _ = PLANES[s.plane]
        u = s.units
        if any(k in words for k in "abc"):
            raise LineError("rotary axis words are not allowed in a canned cycle",
                            next(words[k][1] for k in "abc" if k in words))
        entering = self.state.motion != code
        nletter = AXES[n]
        if "r" in words:
            s.cycle_r = words["r"][0] * u
        elif entering or s.cycle_r is None:
            raise LineError(f"{code_name('G', code)} needs R (the retract plane)", col)
        if nletter in words:
            s.cycle_z = words[nletter][0] * u
        elif entering or s.cycle_z is None:
            raise LineError(f"{code_name('G', code)} needs {nletter.upper()} (the hole bottom)", col)
        used.update(("r", nletter))
        dwell = 0.0
        if code in (820, 860, 880, 890):
            if "p" in words:
                s.cycle_p = words["p"][0]
            if s.cycle_p is None:
                raise LineError(f"{code_name('G', code)} needs P (the dwell in seconds)", col)
            dwell = s.cycle_p
            used.add("p")
        peck = 0.0
        if code in (730, 830):
            if "q" in words:
                if words["q"][0] <= 0:
                    raise LineError(f"{code_name('G', code)} peck Q must be positive", words["q"][1])
                s.cycle_q = words["q"][0] * u
            if s.cycle_q is None:
                raise LineError(f"{code_name('G', code)} needs Q (the peck depth)", col)
            peck = s.cycle_q
            used.add("q")
        repeats = 1
        if "l" in words:
            lv, lc = words["l"]
            if lv < 1 or lv != int(lv):
                raise LineError(f"canned cycle repeat L{lv:g} must be a positive integer", lc)
            repeats = int(lv)
            used.add("l")
        cur = off.to_program(self.pos, s.coord)
        old = cur[n]
        if s.absolute:
            r, bottom = s.cycle_r, s.cycle_z
        else:
            r = old + s.cycle_r
            bottom = r + s.cycle_z
        if bottom > r:
            raise LineError(f"canned cycle bottom {nletter.upper()}{bottom / u:g} is above the "
                            f"R plane {r / u:g}", col)
        clear = r if s.retract == 990 else max(r, old)
        holes = []
        probe = list(cur)
        step_words = {k: v for k, v in words.items() if k in (AXES[i0], AXES[i1], "@", "^")}
        probe_pos = self.pos
        for _ in range(repeats):
            _, prog, mach = self._target(s, off, step_words, False)
            holes.append((prog[i0], prog[i1]))
            probe[i0], probe[i1] = prog[i0], prog[i1]
            self.pos = off.to_machine(probe, s.coord)
        self.pos = probe_pos
        moves = cycles.cycle_moves(code, (i0, i1, n), cur[:3], holes, r, bottom, clear, dwell, peck)
        rot = cur[3:]
        for kind, arg in moves:
            if kind == "dwell":
                p = self.pos
                self._row(DWELL, p, p, p[3:], p[3:], NAN, arg, s.tolerance, self._line)
            elif kind == "event":
                self._event(self._line, arg, None, code_name("G", code), pending=True)
            else:
                mach = off.to_machine(list(arg) + rot, s.coord)
                if kind == "rapid":
                    self._rapid_to(s, mach)
                else:
                    self._linear_to(s, mach, words, col)
