"""G70 finishing and G71/G72 roughing cycles (and .1, .2) on a profile given by a subroutine.

As LinuxCNC's G-code reference documents them (G70, G71 G72): ``Q`` names the subroutine
(``o<Q> sub`` ... ``o<Q> endsub`` in the same file) whose G0/G1/G2/G3 moves (X Z absolute, U W
incremental, I K or R arcs, A fillets and C chamfers at a move's end) are the profile, starting
at the cycle's start point; everything else in it is ignored.  ``X``/``Z`` on the cycle line: a
rapid to that start first.

G71 removes layers ``I`` deep at constant X, cutting along Z (G72: at constant Z, along X),
leaving ``D`` to the profile; each layer feeds in along the profile's first move, cuts to the
(offset) profile, escapes 45° by ``R`` and rapids back; a last pass follows the offset profile
to its end, where the tool stays.  G7x.1 cuts no pockets (the profile's dips are only traced by
the last pass); G7x cuts them; G7x.2 cuts only the pockets.  G70 follows the profile ``P``
times, at distances (pass − 1)(D − E)/P + E from it, from the start point each time.

Our own code: the layering is computed on the offset profile (gcode.lathe_profile).
"""
from __future__ import annotations

import math

from . import arcs
from .errors import LineError
from .expressions import evaluate
from .lathe_profile import ProfileError, Seg, monotonic, offset, round_corners, side_of
from .modal import code_name, code_number
from .toolpath import ARC

#: Profile moves the cycles read (code10)
PROFILE_MOTION = (0, 10, 20, 30)


def turning_cycle(it, s, off, words, used, col) -> None:
    code = s.motion
    name = code_name("G", code)
    if s.plane != 180:
        raise LineError(f"{name} works in the ZX plane: select it with G18", col)
    if not s.absolute:
        raise LineError(f"{name} works in absolute distance mode only (G90)", col)
    if "q" not in words:
        raise LineError(f"{name} needs Q (the number of the profile's subroutine)", col)
    q = words["q"][0]
    used.add("q")
    u = s.units
    for k in ("y",):
        if k in words:
            raise LineError(f"{name} takes no {k.upper()} word", words[k][1])
    # preliminary rapid to X/Z
    cur = off.to_program(it.pos, s.coord)
    start = list(cur)
    if "x" in words:
        start[0] = words["x"][0] * u
    if "z" in words:
        start[2] = words["z"][0] * u
    used.update(k for k in ("x", "z") if k in words)
    profile = read_profile(it, s, q, (start[2], start[0]), col)

    def value(letter, default):
        if letter in words:
            used.add(letter)
            return words[letter][0]
        return default

    d = value("d", 0.0) * u
    left = it.opt.max_segments - it._segments()   # (the motion budget, not yet spent)
    try:
        if code == 700:
            e = value("e", 0.0) * u
            passes = value("p", 1)
            if passes < 1 or passes != int(passes):
                raise LineError(f"G70 P{passes:g} must be a whole number of passes, at least 1", words["p"][1])
            moves = g70_moves(profile, (start[2], start[0]), d, e, int(passes), left)
        else:
            inc = value("i", 1.0) * u
            r = value("r", 0.5) * u
            if inc <= 0:
                raise LineError(f"{name} I (the depth of each layer) must be positive", words["i"][1])
            if d < 0 or r < 0:
                bad = "d" if d < 0 else "r"
                raise LineError(f"{name} {bad.upper()} must not be negative", words[bad][1])
            moves = rough_moves(profile, (start[2], start[0]), d, inc, r, code // 10 == 72, code % 10, left)
    except ProfileError as err:
        raise LineError(f"{name}: {err}", col) from None
    emit(it, s, off, cur, start, moves, words, col)


def read_profile(it, s, q: float, start, col) -> list[Seg]:
    """The profile moves of subroutine o<q>, as segments from ``start`` (z, x)."""
    flow = getattr(it, "flow", None)
    label = str(int(q)) if q == int(q) else None
    sub = flow.subs.get(label) if (flow is not None and label is not None) else None
    if sub is None:
        raise LineError(f"subroutine o{label if label is not None else q} (the profile Q) is not defined "
                        "in this file", col)
    P = it.params
    pos = list(start)
    motion = None
    segs: list[Seg] = []
    fillets: list[float] = []
    chamfers: list[float] = []
    u = s.units
    for i in range(sub.start + 1, sub.end):
        b = it.block(i)
        if b.oword is not None:
            raise LineError("a profile subroutine may hold moves only (no O-word control flow)", b.oword.col)
        codes = [code_number(evaluate(v, P), "G", c) for v, c in b.g]
        for c10 in codes:
            if c10 in PROFILE_MOTION:
                motion = c10
        w = {k: evaluate(v, P) for k, (v, _) in b.words.items()}
        if not any(k in w for k in ("x", "z", "u", "w")):
            continue
        if motion is None:
            raise it.error("a profile move needs G0, G1, G2 or G3", i + 1)
        end = list(pos)
        half = 0.5 if s.diameter else 1.0
        if "x" in w and "u" in w or "z" in w and "w" in w:
            raise it.error("a profile move gives X and U (or Z and W) together", i + 1)
        if "x" in w:
            end[1] = w["x"] * u * half
        if "u" in w:
            end[1] = pos[1] + w["u"] * u * half
        if "z" in w:
            end[0] = w["z"] * u
        if "w" in w:
            end[0] = pos[0] + w["w"] * u
        if math.dist(end, pos) == 0:
            continue
        line = i + 1 + it.base
        if motion in (20, 30):
            ccw = motion == 30
            if "r" in w:
                c = arcs.center_from_radius(pos, end, w["r"] * u, ccw, True, 1)
            else:
                if "i" not in w and "k" not in w:
                    raise it.error("a profile arc needs I/K (centre) or R (radius)", i + 1)
                ck = w.get("k", 0.0) * u
                ci = w.get("i", 0.0) * u
                c = (ck, ci) if s.arc_absolute else (pos[0] + ck, pos[1] + ci)
            segs.append(Seg(tuple(pos), tuple(end), tuple(c), ccw, False, line))
        else:
            segs.append(Seg(tuple(pos), tuple(end), None, False, motion == 0, line))
        fillets.append(w.get("a", 0.0) * u)
        chamfers.append(w.get("c", 0.0) * u)
        pos = end
    if len(segs) < 2:
        raise LineError(f"profile o{label} needs a move onto the profile and at least one move along it", col)
    try:
        return round_corners(segs, fillets, chamfers)
    except ProfileError as err:
        raise LineError(f"profile o{label}: {err}", col) from None


# ---------------------------------------------------------------- G70
def g70_moves(profile: list[Seg], start, d: float, e: float, passes: int,
              max_moves: float = math.inf) -> list[tuple]:
    """Rapid to the start, rapid onto the profile offset by the pass's distance, follow it.
    Passes past ``max_moves`` (what is left of the motion budget) are a ProfileError first."""
    contour = profile[1:]
    per_pass = 2 + len(contour)
    if passes * per_pass > max_moves:
        raise ProfileError(f"P{passes} passes of {per_pass} moves would make {passes * per_pass:,} toolpath "
                           f"segments, more than the {max_moves:,.0f} left of the motion budget: program fewer "
                           "passes, or raise the budget with --max-segments N")
    left = side_of(contour, start)
    moves = []
    for n in range(passes, 0, -1):
        dist = (n - 1) * (d - e) / passes + e
        path = offset(contour, dist, left)
        moves.append(("rapid", start, None))
        moves.append(("rapid", path[0].p0, None))
        moves += [("arc" if sg.is_arc else "feed", sg.p1, sg) for sg in path]
    return moves


# ---------------------------------------------------------------- G71 / G72
def rough_moves(profile: list[Seg], start, d: float, inc: float, retract: float, facing: bool,
                variant: int, max_moves: float = math.inf) -> list[tuple]:
    """Moves of G71 (``facing`` False: layers of constant X, cut along Z) or G72, variant 0 (cut
    pockets), 1 (no pockets) or 2 (pockets only), leaving ``d`` to the profile.  More layers
    than ``max_moves`` (what is left of the motion budget; a layer through material cuts in, along
    and out) are a ProfileError before the first is made."""
    cut_axis = 1 if facing else 0           # coordinate the layers cut along (0 z, 1 x)
    lay = 1 - cut_axis                       # coordinate constant on a layer
    dive, contour = profile[0], profile[1:]
    bad = monotonic(contour, cut_axis)
    if bad >= 0:
        raise ProfileError(f"the profile is not monotonic in {'X' if facing else 'Z'} "
                           f"(line {contour[bad].line}), as {'G72' if facing else 'G71'} needs")
    left = side_of(contour, start)
    path = offset(contour, d, left)
    entry = path[0].p0
    # depth below the start level, positive into the material
    into = 1.0 if entry[lay] < start[lay] else -1.0
    depth = lambda p: into * (start[lay] - p[lay])  # noqa: E731
    level = lambda v: start[lay] - into * v        # noqa: E731
    sweep = 1.0 if path[-1].p1[cut_axis] > entry[cut_axis] else -1.0   # direction of the cut
    deepest = max(depth(p) for sg in path for p in _extremes(sg, lay))
    rapid_dive = dive.rapid
    moves: list[tuple] = [("rapid", start, None)]
    # the layers: material at a level lies where the offset profile is deeper than it
    dive_line = Seg(start, entry)
    first_cuts: list[tuple] = []
    pocket_cuts: list[tuple] = []
    layers = (deepest - 1e-9) / inc
    if layers > max_moves:
        raise ProfileError(f"layers of I{inc * 1e3:g} mm through the profile's {deepest * 1e3:g} mm would be "
                           f"{layers:,.0f}, more than the {max_moves:,.0f} toolpath segments left of the motion "
                           "budget: program a deeper I, or raise the budget with --max-segments N")
    v = inc
    while v < deepest - 1e-9:
        x = level(v)
        hit = dive_line.crossings(lay, x)
        begin = hit[0][cut_axis] if hit and depth(entry) > v + 1e-12 else None
        for k, (a, b) in enumerate(_material(path, cut_axis, lay, x, depth, v, sweep, begin, entry)):
            (first_cuts if (k == 0 and begin is not None) else pocket_cuts).append((x, a, b))
        v += inc
    esc = retract
    here = start
    if variant in (0, 1):
        for x, a, b in first_cuts:
            p_in = _point(cut_axis, a, x)
            moves.append(("rapid" if rapid_dive else "feed", p_in, None))
            p_end = _point(cut_axis, b, x)
            moves.append(("feed", p_end, None))
            length = abs(b - a)
            e = min(esc, length / 2)
            back = -sweep * e                  # the escape: back along the cut and out of the material
            out = into * e
            moves.append(("rapid", _point(cut_axis, b + back, x + out), None))
            moves.append(("rapid", _point(cut_axis, a, x + out), None))
            here = _point(cut_axis, a, x + out)
    if variant in (0, 2):
        safe = start[lay] + into * esc      # outside the stock, beyond the start level
        for group in _pockets_by_position(pocket_cuts, sweep):
            for x, a, b in group:
                moves.append(("rapid", _point(cut_axis, here[cut_axis], safe), None))
                moves.append(("rapid", _point(cut_axis, a, safe), None))
                moves.append(("feed", _point(cut_axis, a, x), None))
                moves.append(("feed", _point(cut_axis, b, x), None))
                e = min(esc, abs(b - a) / 2)
                moves.append(("rapid", _point(cut_axis, b - sweep * e, x + into * e), None))
                here = _point(cut_axis, b - sweep * e, safe)
                moves.append(("rapid", here, None))
    # the last pass: onto the offset profile along the first move, then along it to its end
    if here != start:
        moves.append(("rapid", _point(cut_axis, here[cut_axis], start[lay]), None))
        moves.append(("rapid", start, None))
    moves.append(("rapid" if rapid_dive else "feed", entry, None))
    moves += [("arc" if sg.is_arc else "feed", sg.p1, sg) for sg in path]
    return moves


def _extremes(sg: Seg, axis: int):
    lo, hi = sg.extent(axis)
    p0 = [0.0, 0.0]
    p0[axis] = lo
    p1 = [0.0, 0.0]
    p1[axis] = hi
    return (tuple(p0), tuple(p1), sg.p0, sg.p1)


def _point(cut_axis: int, along: float, level: float) -> tuple[float, float]:
    p = [0.0, 0.0]
    p[cut_axis] = along
    p[1 - cut_axis] = level
    return tuple(p)


def _material(path, cut_axis, lay, x, depth, v, sweep, begin, entry):
    """Intervals (a, b) along the cut axis, in cut order, where the layer at ``x`` meets material
    (the offset profile deeper than the layer); the first starts at ``begin`` (on the profile's
    first move) when the layer is reached from there."""
    first = entry[cut_axis] if begin is None else begin
    pts = sorted({round(p[cut_axis], 12) for sg in path for p in sg.crossings(lay, x)
                  if sweep * (p[cut_axis] - first) > 1e-12}, key=lambda c: sweep * c)
    ends = [first] + pts + [path[-1].p1[cut_axis]]
    lo, hi = sorted((entry[cut_axis], path[-1].p1[cut_axis]))
    out = []
    for a, b in zip(ends[:-1], ends[1:]):
        if sweep * (b - a) <= 1e-9:
            continue
        mid = 0.5 * (a + b)
        if not lo - 1e-12 <= mid <= hi + 1e-12:
            inside = True                       # between the first move and the profile's start
        else:
            y = _value(path, cut_axis, mid)
            inside = y is not None and depth(_point(cut_axis, mid, y)) > v + 1e-12
        if inside:
            if out and abs(out[-1][1] - a) < 1e-12:
                out[-1] = (out[-1][0], b)
            else:
                out.append((a, b))
    return out


def _value(path, axis, u):
    for sg in path:
        lo, hi = sg.extent(axis)
        if lo - 1e-12 <= u <= hi + 1e-12:
            pts = sg.crossings(axis, u)
            if pts:
                return pts[0][1 - axis]
    return None


def _pockets_by_position(cuts: list[tuple], sweep: float) -> list[list[tuple]]:
    """Pocket cuts grouped by pocket (the same stretch along the cut axis), shallow layers first."""
    groups: list[list[tuple]] = []
    for c in cuts:
        for g in groups:
            ga, gb = min(g[0][1], g[0][2]), max(g[0][1], g[0][2])
            if min(c[1], c[2]) < gb and max(c[1], c[2]) > ga:
                g.append(c)
                break
        else:
            groups.append([c])
    groups.sort(key=lambda g: sweep * g[0][1])
    return groups


# ---------------------------------------------------------------- rows
def emit(it, s, off, cur, start, moves, words, col) -> None:
    """Toolpath rows of the moves (program (z, x) points, Y and rotary axes where they are)."""
    line = it._line
    for kind, p, sg in moves:
        target = off.to_machine([p[1], cur[1], p[0]] + cur[3:], s.coord)
        if kind == "rapid":
            it._rapid_to(s, target)
        elif kind == "feed":
            it._linear_to(s, target, words, col)
        else:
            _arc_row(it, s, off, cur, sg, target, words, col, line)


def _arc_row(it, s, off, cur, sg: Seg, target, words, col, line) -> None:
    p = it.pos
    angle = arcs.sweep(sg.p0, sg.p1, sg.center, sg.ccw, 1)
    center = off.to_machine([sg.center[1], cur[1], sg.center[0]] + cur[3:], s.coord)[:3]
    axis = off.rotate_vector((0.0, 1.0 if sg.ccw else -1.0, 0.0), s.coord)
    r0 = math.dist(sg.p0, sg.center)
    r1 = math.dist(sg.p1, sg.center)
    length = 0.5 * (r0 + r1) * angle
    feed, dur = it._feed(s, words, length, 0.0, col)
    it._row(ARC, p, target, p[3:], target[3:], feed, dur, s.tolerance, line, center, axis, angle)
    it.pos = list(target)
