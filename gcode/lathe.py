"""Lathe and spindle codes of the interpreter (a mixin): G7/G8 diameter and radius mode, G96/G97
constant surface speed, G95 timed against the spindle, M19 orientation, G33 spindle-synchronised
motion, G33.1 rigid tapping, the G76 threading cycle and the G70/G71/G72 turning cycles.

Semantics are LinuxCNC's (G-code reference: G7, G8, G33, G33.1, G70-G72, G76, G95, G96/G97,
M19); the spindle state of every toolpath row is logged in :mod:`gcode.spindle` so the planner
can time the spindle like a joint.  Refusals that LinuxCNC makes are made here with the word's
column; two are this project's own: G96 without D (the cap that keeps the spindle from racing
at X0) and a synchronised move under G96 (a pass needs one spindle speed).
"""
from __future__ import annotations

import math
from dataclasses import replace

from .errors import LineError
from .modal import LATHE, MM, SPINDLE_MODE, code_name
from .segments import NAN
from .spindle import FREE, RPM, TAP, THREAD, SpindleState
from .threading import RAPID as T_RAPID
from .threading import ThreadError, g76_moves
from .toolpath import LINEAR
from .words import take

#: motion codes handled here
SYNC_MOTION = frozenset((330, 331, 760))
TURNING_CYCLES = frozenset((700, 710, 711, 712, 720, 721, 722))
LATHE_MOTION = SYNC_MOTION | TURNING_CYCLES
#: G96 S is a surface speed in m/min (G21) or ft/min (G20): metres per second per unit of S
FOOT = 0.3048


class Lathe:
    _spindle_last = None        # (what _spindle_state read, the state then in force): _mark_spindle
    # ------------------------------------------------------------------ modes
    def _lathe_modes(self, s, off, words, used, modes, mmodes) -> None:
        """G7/G8, G96/G97 (with S and D) and M19 (with R and P) of one block."""
        if LATHE in modes:
            s.diameter = modes[LATHE][0] == 70
        sm = modes.get(SPINDLE_MODE)
        if sm:
            if sm[0] == 960:
                if "s" not in words:
                    raise LineError("G96 needs S (the surface speed, m/min under G21, ft/min under G20)", sm[1])
                if "d" not in words:
                    raise LineError("G96 needs D (the highest spindle speed, rpm): constant surface speed "
                                    "speeds the spindle up without bound as the tool nears X0", sm[1])
                d = take(words, used, "d", "G96 maximum spindle speed")
                if d <= 0:
                    raise LineError(f"G96 D{d:g} must be a positive spindle speed (rpm)", words["d"][1])
                s.css, s.css_max = True, d
            else:
                s.css = False
        for code, c in mmodes.get("spindle (group 7)", []):
            if code == 190:
                r = take(words, used, "r", "M19 orientation angle") if "r" in words else 0.0
                p = take(words, used, "p", "M19 direction", integer=True) if "p" in words else 0
                if p not in (0, 1, 2):
                    raise LineError(f"M19 P{p} must be 0 (shorter way), 1 (forward) or 2 (backward)", words["p"][1])
                if "q" in words:
                    used.add("q")                     # the timeout of a live machine: nothing to time here
                s.orient, s.orient_dir = math.radians(r), p

    def _spindle_state(self, s, off, **changes) -> SpindleState:
        """The spindle state the block's moves run under (what the planner times)."""
        direction = {3: 1, 4: -1}.get(s.spindle, 0) if s.speed > 0 else 0
        per_rev = s.feed * s.units if s.feed_mode == 950 else NAN
        if s.css:
            css = s.speed * (1.0 if s.units == MM else FOOT) / 60.0
            st = SpindleState(direction, s.css_max * RPM, css, off.to_machine([0.0] * 6, s.coord)[0], per_rev)
        else:
            st = SpindleState(direction, s.speed * RPM, NAN, NAN, per_rev)
        if s.spindle == 19:
            st = replace(st, direction=0, orient=s.orient, orient_dir=s.orient_dir)
        return replace(st, **changes) if changes else st

    def _next_row(self) -> int:
        return len(self.buf) + len(self.pending)

    def _mark_spindle(self, s, off, **changes) -> None:
        """Log the spindle state of the block's moves from the next row on (every motion block
        calls this, so a block that leaves the spindle words as they were costs one tuple):
        the state last built is reused while everything :meth:`_spindle_state` reads is
        unchanged (G96 reads the offsets too, so it always builds) and it is still the state
        in force, where building it anew would only find it equal and log nothing."""
        rec = self.spindle_rec
        if not changes and not s.css:
            key = (s.spindle, s.speed, s.feed, s.feed_mode, s.units, s.orient, s.orient_dir)
            last = self._spindle_last
            if last is not None and last[0] == key and last[1] is rec.pending_current:
                return
            st = self._spindle_state(s, off)
            rec.set(self._next_row(), st)
            self._spindle_last = (key, rec.pending_current)
            return
        rec.set(self._next_row(), self._spindle_state(s, off, **changes))

    def _g95_per_min(self, s, col) -> float:
        """Feed in program units per minute of a G95 move starting where the tool is: F times
        the commanded spindle speed (rpm) there, which G96 makes a function of X."""
        st = self.spindle_rec.pending_current
        if not st.turning:
            raise LineError("feed per revolution (G95) with the spindle stopped: the tool would not move "
                            "(start the spindle with M3 or M4 first)", col)
        return s.feed * abs(float(st.omega(self.pos[0]) if not math.isnan(st.css) else st.omega())) / RPM

    # ----------------------------------------------------------------- motion
    def _lathe_motion(self, s, off, words, used, line, col) -> None:
        code = s.motion
        if code in TURNING_CYCLES:
            from .lathe_cycles import turning_cycle
            turning_cycle(self, s, off, words, used, col)
            return
        st = self._sync_spindle(s, code, col)
        if code == 760:
            self._g76(s, off, words, used, st, col)
            return
        k = self._need(words, "k", f"{code_name('G', code)} needs K (the distance per spindle revolution)", col)
        if k <= 0:
            raise LineError(f"{code_name('G', code)} K{k:g} must be a positive distance per revolution", words["k"][1])
        used.add("k")
        _, _, mach = self._target(s, off, words, False)
        if mach[:3] == self.pos[:3]:
            raise LineError(f"{code_name('G', code)} moves nowhere: give an end point the tool is not at", col)
        if any(mach[k_] != self.pos[k_] for k_ in range(3, 6)):
            raise LineError(f"{code_name('G', code)} cannot move rotary axes", col)
        lead = k * s.units
        if code == 330:
            self._sync_row(s, off, st, mach, lead, self._thread_pass(), THREAD)
        else:
            back = take(words, used, "i", "G33.1 return speed multiplier") if "i" in words else 1.0
            if back <= 0:
                raise LineError(f"G33.1 I{back:g} must be a positive spindle speed multiplier", words["i"][1])
            start = list(self.pos)
            pid = self.spindle_rec.new_pass()
            self._sync_row(s, off, st, mach, lead, pid, TAP)
            reverse = replace(st, direction=-st.direction, speed=st.speed * back)
            self._sync_row(s, off, reverse, start, lead, pid, TAP)
        self._mark_spindle(s, off)

    def _sync_spindle(self, s, code, col) -> SpindleState:
        st = self.spindle_rec.pending_current
        name = code_name("G", code)
        if not st.turning:
            raise LineError(f"{name} needs the spindle turning (M3 or M4 with S): it is "
                            + ("oriented (M19)" if not math.isnan(st.orient) else "stopped"), col)
        if not math.isnan(st.css):
            raise LineError(f"{name} needs one spindle speed for the whole pass: constant surface speed "
                            "(G96) is on; switch to G97 first", col)
        return st

    def _thread_pass(self) -> int:
        """The pass of a G33 move: a G33 straight after another continues its helix (LinuxCNC)."""
        chain = getattr(self, "_sync_chain", None)
        if chain is not None and chain[0] == self._next_row() and chain[1] == tuple(self.pos[:3]):
            return chain[2]
        return self.spindle_rec.new_pass()

    def _sync_row(self, s, off, st: SpindleState, mach, lead: float, pass_id: int, sync: int) -> None:
        """One synchronised move to ``mach`` at ``lead`` per revolution of the spindle ``st``."""
        self.spindle_rec.set(self._next_row(), replace(st, lead=lead, sync=sync, pass_id=pass_id,
                                                       per_rev=NAN))
        p = self.pos
        feed = lead * st.speed / (2.0 * math.pi)
        self._row(LINEAR, p, mach, p[3:], mach[3:], feed, NAN, s.tolerance, self._line)
        self.pos = list(mach)
        self._sync_chain = (self._next_row(), tuple(self.pos[:3]), pass_id)

    def _g76(self, s, off, words, used, st: SpindleState, col) -> None:
        if s.plane != 180:
            raise LineError("G76 threads in the ZX plane: select it with G18", col)
        for letter in ("x", "y"):
            if letter in words:
                raise LineError(f"G76 takes no {letter.upper()} word: the drive line is the X the tool "
                                "stands at when the cycle starts", words[letter][1])
        missing = [w.upper() for w in ("p", "z", "i", "j", "k") if w not in words]
        if missing:
            raise LineError(f"G76 needs {', '.join(missing)} (P pitch, Z thread end, I crest offset, "
                            "J first cut depth, K thread depth)", col)
        u = s.units
        half = 0.5 if s.diameter else 1.0          # LinuxCNC: I, J, K are diameters under G7
        pitch = words["p"][0] * u
        i, j, k = (words[w][0] * u * half for w in ("i", "j", "k"))
        degression = words["r"][0] if "r" in words else 1.0
        compound = words["q"][0] if "q" in words else 0.0
        spring = take(words, used, "h", "G76 spring passes", integer=True) if "h" in words else 0
        taper = words["e"][0] * u if "e" in words else 0.0
        ends = take(words, used, "l", "G76 taper ends", integer=True) if "l" in words else 0
        used.update(k_ for k_ in ("p", "i", "j", "k", "r", "q", "e") if k_ in words)
        cur, prog, _ = self._target(s, off, {"z": words["z"]}, False)
        try:
            moves = g76_moves(cur[0], cur[2], prog[2], pitch, i, j, k, degression, compound, spring, taper, ends,
                              max_moves=self.opt.max_segments - self._segments())
        except ThreadError as e:
            raise LineError(str(e), words[e.letter][1] if e.letter in words else col) from None
        base = {}
        for m in moves:
            target = off.to_machine([m.x, cur[1], m.z] + cur[3:], s.coord)
            if m.kind == T_RAPID:
                self._mark_spindle(s, off)
                self._rapid_to(s, target)
            else:
                if m.pass_index not in base:
                    base[m.pass_index] = self.spindle_rec.new_pass()
                self._sync_row(s, off, st, target, m.lead, base[m.pass_index], THREAD)
        self._mark_spindle(s, off)


def sync_state_kinds() -> dict[int, str]:
    """Names of the sync modes, for reports."""
    return {FREE: "free", THREAD: "thread", TAP: "rigid tap"}
