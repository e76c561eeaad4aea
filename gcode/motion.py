"""Motion blocks: targets from axis/polar words, feeds, rapid/linear/arc rows, dwells and
canned cycles, all emitted as toolpath rows in the machine frame (a mixin of the interpreter)."""
from __future__ import annotations

import math

from . import arcs, cutter_comp, cycles
from .errors import LineError
from .lathe import LATHE_MOTION
from .modal import ARCS, AXES, CYCLES, DEG, MM, PLANES, UVW, code_name
from .segments import NAN, NAN3
from .toolpath import ARC, DWELL, LINEAR, RAPID
from .words import take


class Motion:
    def _row(self, kind, p0, p1, rot0, rot1, feed, duration, tol, line,
             center=NAN3, axis=NAN3, angle=NAN, tool=None) -> None:
        self.pending.append((kind, p0[0], p0[1], p0[2], p1[0], p1[1], p1[2],
                             center[0], center[1], center[2], axis[0], axis[1], axis[2], angle,
                             rot0[0], rot0[1], rot0[2], rot1[0], rot1[1], rot1[2],
                             feed, duration, tol, line, self.row_tool if tool is None else tool))

    def _dwell(self, s, words, used, col) -> None:
        d = self.d
        if "p" in words:
            t = words["p"][0] * d.dwell_p_scale
            used.add("p")
        elif d.dwell_s and "s" in words:
            t = words["s"][0]
        else:
            seconds = ", or S seconds; P is milliseconds" if d.dwell_s else ""
            raise LineError("G4 dwell needs P (seconds" + seconds + ")", col)
        if t < 0:
            raise LineError(f"G4 dwell time {t:g} s is negative", col)
        if cutter_comp.queue_dwell(self, s, t):
            return
        p = self.pos
        self._row(DWELL, p, p, p[3:], p[3:], NAN, t, s.tolerance, self._line)

    def _current_program(self, s, off):
        """Where moves count from (program coordinates): the tool's position, except under cutter
        compensation and just after it, where it is the last programmed point (LinuxCNC)."""
        base = self.comp.base(off, s.coord)
        return list(base) if base is not None else off.to_program(self.pos, s.coord)

    def _target(self, s, off, words, g53):
        """Target of a move: (program position, machine position), from axis and polar words."""
        u = s.units
        cur = list(self.pos) if g53 else self._current_program(s, off)
        prog = list(cur)
        for k in range(6):
            letter = AXES[k]
            if letter in words:
                v = words[letter][0] * (u if k < 3 else DEG)
                prog[k] = v if (s.absolute or g53) else cur[k] + v
                if k >= 3 and (s.absolute or g53) and letter.upper() in self.opt.wrapped_axes.upper():
                    prog[k] = cur[k] + math.remainder(v - cur[k], 2 * math.pi)  # the shortest way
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
                    raise LineError(f"{letter.upper()} axis motion: no machine of this tool has U, V or W "
                                    "joints (the toolpath carries X Y Z A B C); program U V W only at "
                                    "their current position", words[letter][1])
        mach = prog if g53 else off.to_machine(prog, s.coord)
        if not g53 and self.comp.base(off, s.coord) is None:
            mach = self._stay(mach, cur, prog, off.rotation[s.coord])
        return cur, prog, mach

    def _stay(self, mach, cur, prog, rotation):
        """``mach`` with the axes the block leaves where they are kept exactly at the current
        machine position: the round trip through the program frame may move them by an ulp
        (a pure C move in a rotated system would get a 1e-20 m tool-tip length and feed)."""
        pos = self.pos
        if rotation:                        # X and Y move together in a rotated system
            if prog[0] == cur[0] and prog[1] == cur[1]:
                mach[0], mach[1] = pos[0], pos[1]
            first = 2
        else:
            first = 0
        for k in range(first, 6):
            if prog[k] == cur[k]:
                mach[k] = pos[k]
        return mach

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
            raise LineError(f"{code_name('G', s.motion)} needs a feed rate: the feed is zero (no F word yet, or F0)"
                            if s.feed == 0 else "feed rate must be positive", col)
        if s.feed_mode == 950:
            if s.speed <= 0:
                raise LineError("feed per revolution (G95) needs a spindle speed S", col)
            per_min = self._g95_per_min(s, col)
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
        s.cycle_il = None                  # a motion that is not a cycle ends a run of cycles
        comp = self.comp
        if code in ARCS and comp.arc_not_allowed:
            raise LineError("the move just after turning cutter compensation off (G40) must be a line, "
                            "not an arc (LinuxCNC)", col)
        if code in LATHE_MOTION:
            if g53:
                raise LineError(f"G53 cannot be used with {code_name('G', code)}", col)
            if comp.active:     # (LinuxCNC refuses threading with cutter radius compensation too)
                raise LineError(f"{code_name('G', code)} cannot be used with cutter radius compensation "
                                "on: G40 first", col)
            if comp.exit_machine is not None:   # (the tool is not yet where the program says)
                raise LineError(f"{code_name('G', code)} cannot be the move that ends cutter radius "
                                "compensation: a G0 or G1 first", col)
            self._lathe_motion(s, off, words, used, line, col)
            return
        if code in (50, 51):
            if comp.active:
                raise LineError("splines cannot be programmed with cutter compensation on (LinuxCNC: "
                                "\"Cannot convert spline with cutter radius compensation\")", col)
            self._spline(s, off, words, used, col)
            return
        if code in (382, 383, 384, 385):
            self._probe(s, off, words, col)
            return
        if s.plane not in PLANES and code in (20, 30):
            raise LineError("arcs cannot be programmed in the UV, WU or VW planes (G17.1, G18.1, "
                            "G19.1), as in LinuxCNC", col)
        cur, prog, mach = self._target(s, off, words, g53)
        comp.arc_not_allowed = False
        comp.exit_machine = None
        if comp.active:
            center, turns = (self._arc_center(s, words, used, cur, prog, col, motion_given is not None)
                             if code in ARCS else (None, 1))
            cutter_comp.move(self, s, off, words, used, col, code, cur, prog, center, turns)
            return
        if code == 0:
            self._rapid_to(s, mach)
        elif code == 10:
            self._linear_to(s, mach, words, col)
        else:
            self._arc(s, off, words, used, cur, prog, mach, col, motion_given is not None)

    def _arc(self, s, off, words, used, cur, prog, mach, col, explicit: bool) -> None:
        (i0, i1, n), _, _ = PLANES[s.plane]
        ccw = s.motion == 30
        c, turns = self._arc_center(s, words, used, cur, prog, col, explicit)
        p0, p1 = (cur[i0], cur[i1]), (prog[i0], prog[i1])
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

    def _arc_center(self, s, words, used, cur, prog, col, explicit: bool):
        """The programmed centre (plane coordinates, m) of an arc from ``cur`` to ``prog`` (program
        coordinates) and its turns, every word checked as LinuxCNC checks it."""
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
        turns = take(words, used, "p", "arc turns", integer=True, least=1) or 1
        return c, turns

    def _cycle(self, s, off, words, used, col) -> None:
        if s.plane not in PLANES:
            raise LineError(f"{code_name('G', s.motion)} in the {({171: 'UV', 181: 'WU', 191: 'VW'})[s.plane]} "
                            "plane drills along U, V or W, which the toolpath does not carry", col)
        cycles.execute(self, s, off, words, used, col)
