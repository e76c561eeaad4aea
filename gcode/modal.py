"""G- and M-code tables (modal groups as in LinuxCNC) and the modal state of the machine.

Codes are keyed by ten times their number (``G92.1`` -> 921) so decimal codes
are exact integers.  A block may hold at most one code of each group; the
state is copied before a block runs and committed only when the block is
valid (grbl's gcode.c discipline), so a bad block leaves the state untouched.
"""
from __future__ import annotations

import math
import operator

from .errors import LineError

# group names (LinuxCNC's group numbers in the comments)
NONMODAL, MOTION, PLANE, DISTANCE, ARC_DISTANCE, FEED_MODE, UNITS = (
    "non-modal (group 0)", "motion (group 1)", "plane (group 2)", "distance (group 3)",
    "arc distance (group 4)", "feed rate mode (group 5)", "units (group 6)")
CUTTER, TOOL_LENGTH, RETRACT, COORD, PATH, SPINDLE_MODE, LATHE = (
    "cutter compensation (group 7)", "tool length offset (group 8)",
    "canned cycle return (group 10)", "coordinate system (group 12)",
    "path control (group 13)", "spindle speed mode (group 14)", "lathe diameter mode (group 15)")

MODAL_STATE = "modal state save/restore (M70-M73)"

G_GROUPS: dict[int, str] = {}
for _codes, _group in (
    ((40, 100, 280, 281, 300, 301, 520, 530, 920, 921, 922, 923), NONMODAL),
    ((0, 10, 20, 30, 50, 51, 52, 53, 330, 331, 382, 383, 384, 385, 700, 710, 711, 712, 720, 721, 722,
      730, 760, 800, 810, 820, 830, 840, 850, 860, 870, 880, 890), MOTION),
    ((170, 180, 190, 171, 181, 191), PLANE),
    ((900, 910), DISTANCE),
    ((901, 911), ARC_DISTANCE),
    ((930, 940, 950), FEED_MODE),
    ((200, 210), UNITS),
    ((400, 410, 420, 411, 421), CUTTER),
    ((430, 431, 432, 490), TOOL_LENGTH),
    ((980, 990), RETRACT),
    ((540, 550, 560, 570, 580, 590, 591, 592, 593), COORD),
    ((610, 611, 640), PATH),
    ((960, 970), SPINDLE_MODE),
    ((70, 80), LATHE),
):
    for _c in _codes:
        G_GROUPS[_c] = _group
G_GROUPS[740] = MOTION        # G74 left-hand tapping

#: Codes LinuxCNC has that this interpreter refuses, with the reason a machinist can act on.
G_UNSUPPORTED = {
}

CYCLES = frozenset((730, 740, 810, 820, 830, 840, 850, 860, 870, 880, 890))
ARCS = frozenset((20, 30))
AXIS_USING_NONMODAL = frozenset((100, 280, 300, 520, 920))

M_GROUPS = {
    0: "stopping (group 4)", 1: "stopping (group 4)", 2: "stopping (group 4)",
    30: "stopping (group 4)", 60: "stopping (group 4)",
    6: "tool change (group 6)", 61: "tool change (group 6)",
    3: "spindle (group 7)", 4: "spindle (group 7)", 5: "spindle (group 7)", 19: "spindle (group 7)",
    7: "coolant (group 8)", 8: "coolant (group 8)", 9: "coolant (group 8)",
    48: "override (group 9)", 49: "override (group 9)", 50: "override (group 9)",
    51: "override (group 9)", 52: "override (group 9)", 53: "override (group 9)",
    62: "I/O", 63: "I/O", 64: "I/O", 65: "I/O", 66: "I/O", 67: "I/O", 68: "I/O",
    70: MODAL_STATE, 71: MODAL_STATE, 72: MODAL_STATE, 73: MODAL_STATE,
}
M_UNSUPPORTED = {
    98: "M98 must be written as a plain number (M98 P- L-) at the start of its block",
    99: "M99 must be written as a plain number on a block of its own",
}

MM, INCH = 0.001, 0.0254
DEG = math.pi / 180.0
AXES = "xyzabc"
LINEAR_AXES = "xyz"
UVW = "uvw"

#: plane code -> (first, second, normal) axis indices and the letters of the centre offsets
PLANES = {170: ((0, 1, 2), ("i", "j"), "k"), 180: ((2, 0, 1), ("k", "i"), "j"),
          190: ((1, 2, 0), ("j", "k"), "i")}


def code_number(value: float, letter: str, col: int) -> int:
    """A G/M number as ten times its value, checked to have at most one decimal."""
    k = round(value * 10)
    if abs(value * 10 - k) > 1e-6 or math.isnan(value):
        raise LineError(f"{letter}{value:g} is not a valid {letter} code number", col)
    return k


def code_name(letter: str, code10: int) -> str:
    return f"{letter}{code10 // 10}" + (f".{code10 % 10}" if code10 % 10 else "")


class ModalState:
    """Everything a block can change except positions and offsets; SI where it is a length."""

    __slots__ = ("motion", "plane", "absolute", "arc_absolute", "feed_mode", "units",
                 "coord", "tool_length", "path_code", "path_tol", "retract", "feed",
                 "speed", "spindle", "mist", "flood", "tool", "selected_tool",
                 "cycle_r", "cycle_z", "cycle_p", "cycle_q", "cycle_ijk", "cycle_il", "cutter",
                 "diameter", "css", "css_max", "orient", "orient_dir")

    def __init__(self, motion: int, units: float):
        self.motion = motion
        self.plane = 170
        self.absolute = True
        self.arc_absolute = False
        self.feed_mode = 940
        self.units = units            # metres per program length unit
        self.coord = 1                # 1..9 = G54..G59.3
        self.tool_length = 490
        self.path_code = 640
        self.path_tol = math.nan
        self.retract = 980
        self.feed = 0.0               # F as programmed (units/min, 1/min in G93, units/rev in G95)
        self.speed = 0.0
        self.spindle = 5
        self.mist = self.flood = False
        self.tool = 0
        self.selected_tool = 0
        self.cycle_r = self.cycle_z = self.cycle_p = self.cycle_q = None
        self.cycle_ijk = {}           # G87 I J K (m), replaced (never changed in place) when set
        self.cycle_il = None          # canned cycles' initial level (m), kept until a non-cycle motion
        self.cutter = 400             # G40, G41, G42, G41.1, G42.1 (gcode.cutter_comp holds the rest)
        self.diameter = False         # G7 (X words are diameters) / G8
        self.css = False              # G96 (S is a surface speed) / G97
        self.css_max = 0.0            # G96 D (rpm)
        self.orient, self.orient_dir = 0.0, 0   # M19 R (rad), P

    def copy(self) -> "ModalState":
        """A shallow copy (every block works on one and commits it): the slots' values are
        read and written in one go by attrgetter/_SET, not one getattr/setattr pair each."""
        new = ModalState.__new__(ModalState)
        _SET(new, _GET(self))
        return new

    @property
    def tolerance(self) -> float:
        """Path tolerance for segments: 0 exact stop, nan machine default, else G64 P (m)."""
        return 0.0 if self.path_code in (610, 611) else self.path_tol


_GET = operator.attrgetter(*ModalState.__slots__)


def _setter(names):
    """new, values -> sets every slot of ``names`` on ``new`` from ``values`` in order (one
    tuple unpacking into the slots, compiled once from the slot names)."""
    code = f"def set_all(new, values):\n    ({''.join(f'new.{n}, ' for n in names)}) = values\n"
    scope: dict = {}
    exec(code, scope)  # noqa: S102 - the text is built from the class's own slot names
    return scope["set_all"]


_SET = _setter(ModalState.__slots__)
