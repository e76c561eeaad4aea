"""The G76 threading cycle as moves, following LinuxCNC's G-code reference (G76) and its
interpreter's pass sequence (rs274ngc ``threading_pass``): our own code, same geometry.

All lengths are program coordinates in metres; X is the radius (the caller has already halved
diameter-mode I, J, K).  The drive line is the start X; ``I`` offsets the thread crest from it
(negative: external thread, positive: internal), ``J`` is the first cut's depth beyond the
crest and ``K`` the full thread depth.  Pass n (n = 1, 2, ...) cuts at depth |I| + J·n^(1/R)
below the drive line while that is short of |I| + K, then H + 1 passes cut at full depth; each
pass is shifted along Z by (depth − |I|)·tan Q towards the thread start (the compound infeed),
and retracts to (depth-independent) |I| + K above the cut.  Entry (L1) and exit (L2) tapers run
over E along the drive line at the lead that keeps Z advancing P per revolution.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

#: move kinds of a threading cycle
RAPID, SYNC = "rapid", "sync"


@dataclass(frozen=True)
class ThreadMove:
    kind: str               # RAPID or SYNC
    x: float
    z: float
    lead: float = math.nan  # SYNC: distance per revolution along the move (m)
    pass_index: int = -1    # SYNC: which pass (0-based) it belongs to


class ThreadError(ValueError):
    """Words that make no thread; ``letter`` names the word at fault (its column is reported)."""

    def __init__(self, message: str, letter: str | None = None):
        super().__init__(message)
        self.letter = letter


def pass_depths(i: float, j: float, k: float, degression: float, spring: int) -> list[float]:
    """Cut depths below the drive line, pass by pass (LinuxCNC's sequence)."""
    full, end = abs(i), abs(i) + abs(k)
    depths = []
    depth, n = full + abs(j), 1
    while depth < end * (1.0 - 1e-12):   # (units: a depth equal to K up to rounding is the full depth)
        depths.append(depth)
        n += 1
        depth = full + abs(j) * n ** (1.0 / degression)
    depths.extend([end] * (spring + 1))
    return depths


def pass_count(i: float, j: float, k: float, degression: float, spring: int) -> float:
    """How many passes :func:`pass_depths` cuts, at least, without making them: the depth passes
    n = 1, 2, ... with J·n^(1/R) short of K are about (K/J)^R of them (less one), then H + 1 at
    full depth.  A float: ``J`` 1e-9 of ``K`` or a large R makes more than any list could hold."""
    if not (j > 0 and abs(k) > j and degression >= 1.0):
        return float(spring + 1)     # (check_g76 refuses these words)
    log_n = degression * math.log(abs(k) / j)
    depth_passes = max(math.exp(log_n) - 1.0, 0.0) if log_n < 700 else math.inf
    return math.floor(depth_passes) + spring + 1.0 if math.isfinite(depth_passes) else math.inf


#: Fewest toolpath segments a G76 pass makes (rapid out to the start, in, the thread, rapid out).
MOVES_PER_PASS = 4


def g76_moves(x0: float, z0: float, z_end: float, pitch: float, i: float, j: float, k: float,
              degression: float = 1.0, compound_deg: float = 0.0, spring: int = 0,
              taper: float = 0.0, taper_ends: int = 0, max_moves: float = math.inf) -> list[ThreadMove]:
    """The moves of ``G76 P<pitch> Z<z_end> I J K R Q H E L`` from the tool at (x0, z0).  More
    than ``max_moves`` (what is left of the motion budget) is a ThreadError before any is made."""
    check_g76(x0, z0, z_end, pitch, i, j, k, degression, spring, taper, taper_ends)
    passes = pass_count(i, j, k, degression, spring)
    if passes * MOVES_PER_PASS > max_moves:
        depth = passes - spring - 1
        letter = "h" if spring + 1 >= depth else "r" if degression > 1 and (abs(k) / j) < depth else "j"
        why = {"h": f"H{spring} spring passes", "r": f"depth degression R{degression:g}",
               "j": f"a first cut J of {j * 1e3:g} mm into a {abs(k) * 1e3:g} mm thread"}[letter]
        count = f"{passes:,.0f}" if math.isfinite(passes) else "more than 10^300"
        raise ThreadError(f"G76 would cut {count} passes ({why}), at least {MOVES_PER_PASS} toolpath "
                          f"segments each, more than the {max_moves:,.0f} left of the motion budget: program "
                          "fewer passes, or raise the budget with --max-segments N", letter)
    boring = i > 0
    sign = 1.0 if boring else -1.0          # direction from the drive line into the material
    full = abs(i)
    height = abs(k)
    end_depth = abs(k) + abs(i)
    angle = math.radians(compound_deg)
    if z_end > z0:
        angle = -angle
    taper_dist = max(taper, 0.0)
    taper_lead = pitch * math.hypot(taper_dist, height) / taper_dist if taper_dist > 0 else pitch
    if z_end > z0:
        taper_dist = -taper_dist
    entry, exit_ = bool(taper_ends & 1), bool(taper_ends & 2)
    target_z = z_end + height * math.tan(angle)
    moves: list[ThreadMove] = []

    def at(depth: float) -> float:
        return x0 + sign * depth

    for n, depth in enumerate(pass_depths(i, j, k, degression, spring)):
        zoff = (depth - full) * math.tan(angle)
        back = at(depth - end_depth)
        moves.append(ThreadMove(RAPID, back, z0 - zoff))
        if taper_dist and entry:
            moves.append(ThreadMove(SYNC, at(depth - height), z0 - zoff, taper_lead, n))
            moves.append(ThreadMove(SYNC, at(depth), z0 - zoff - taper_dist, taper_lead, n))
        else:
            moves.append(ThreadMove(RAPID, at(depth), z0 - zoff))
        if taper_dist and exit_:
            moves.append(ThreadMove(SYNC, at(depth), target_z - zoff + taper_dist, pitch, n))
            moves.append(ThreadMove(SYNC, at(depth - height), target_z - zoff, taper_lead, n))
        else:
            moves.append(ThreadMove(SYNC, at(depth), target_z - zoff, pitch, n))
        moves.append(ThreadMove(RAPID, back, target_z - zoff))
    moves.append(ThreadMove(RAPID, x0, z_end))
    return moves


def check_g76(x0, z0, z_end, pitch, i, j, k, degression, spring, taper, taper_ends) -> None:
    """The G76 words LinuxCNC refuses, and depths no thread can have (ThreadError naming the word)."""
    if not pitch > 0:
        raise ThreadError(f"G76 pitch P must be positive, got {pitch * 1e3:g} mm", "p")
    if i == 0:
        raise ThreadError("G76 I (the thread crest's offset from the drive line) must not be 0", "i")
    if not j > 0:
        raise ThreadError(f"G76 J (the first cut's depth) must be positive, got {j * 1e3:g} mm", "j")
    if not abs(k) > j:
        raise ThreadError(f"G76 K (full thread depth, {abs(k) * 1e3:g} mm) must be greater than J "
                          f"(first cut depth, {j * 1e3:g} mm)", "k")
    if degression < 1.0:
        raise ThreadError(f"G76 R (depth degression) must be at least 1.0, got {degression:g}", "r")
    if spring < 0:
        raise ThreadError("G76 H (spring passes) must not be negative", "h")
    if taper < 0:
        raise ThreadError("G76 E (taper length) must not be negative", "e")
    if taper > 0.5 * abs(z_end - z0):
        raise ThreadError(f"G76 E{taper * 1e3:g} mm is more than half the drive line's "
                          f"{abs(z_end - z0) * 1e3:g} mm", "e")
    if taper_ends not in (0, 1, 2, 3):
        raise ThreadError(f"G76 L must be 0 (no taper), 1 (entry), 2 (exit) or 3 (both), got {taper_ends}", "l")
    if z_end == z0:
        raise ThreadError("G76 Z is where the tool already is: the thread has no length", "z")
    root = x0 + (1.0 if i > 0 else -1.0) * (abs(i) + abs(k))
    if root * (1.0 if x0 >= 0 else -1.0) < 0:
        raise ThreadError(f"G76 depths reach past the spindle axis: drive line X{x0 * 1e3:g} mm, "
                          f"thread root at X{root * 1e3:g} mm (|I| + K = {(abs(i) + abs(k)) * 1e3:g} mm)", "k")
