"""G70/G71/G72 turning cycles on a subroutine profile: the move sequences, coordinates by hand (mm)."""
import math

import numpy as np
import pytest

from gcode import ARC, LINEAR, RAPID

from .conftest import error_of

HEAD = ("G18 G21 G8 G90", "S1000 M3 G95 F0.2")


def moves(run, *lines):
    tp = run(*HEAD, *lines).toolpath
    return [(int(k), round(float(e[0]) * 1e3, 4), round(float(e[2]) * 1e3, 4)) for k, e in zip(tp.kind, tp.end)], tp


# a shaft: dive to X5 at Z2, X5 to Z-10, 45° up to X10 at Z-15, X10 to Z-25, up to X15
SHAFT = ("o100 sub", "G1 X5", "G1 Z-10", "G1 X10 Z-15", "G1 Z-25", "G1 X15", "o100 endsub")


def test_g71_layers_escapes_and_last_pass_by_hand(run):
    m, _ = moves(run, "G0 X15 Z2", *SHAFT, "G71 Q100 D0.5 I2 R0.5")
    # D0.5: the profile moved 0.5 towards the start: X5.5 to the 45° line x + z = -5 + 0.5 √2, an arc
    # of radius 0.5 round the convex corner at X10 Z-15, X10.5 to the wall at Z-24.5
    c = -5 + 0.5 * math.sqrt(2)
    layers = [(13, -24.5), (11, -24.5), (9, round(c - 9, 4)), (7, round(c - 7, 4))]   # X15 - 2k
    expect = []
    for x, z_end in layers:
        expect += [(LINEAR, x, 2.0), (LINEAR, x, z_end),             # in along the dive, cut along -Z
                   (RAPID, x + 0.5, round(z_end + 0.5, 4)),           # escape 45° by R
                   (RAPID, x + 0.5, 2.0)]                             # back to the dive
    expect += [(RAPID, 15.0, 2.0), (LINEAR, 5.5, 2.0), (LINEAR, 5.5, round(c - 5.5, 4)),
               (LINEAR, round(10 + 0.5 / math.sqrt(2), 4), round(-15 + 0.5 / math.sqrt(2), 4)),
               (ARC, 10.5, -15.0), (LINEAR, 10.5, -24.5), (LINEAR, 15.0, -24.5)]
    assert m[1:] == expect


def test_g71_leaves_d_to_the_profile_everywhere(run):
    m, tp = moves(run, "G0 X15 Z2", *SHAFT, "G71 Q100 D0.5 I2 R0.5")
    # every cut's end is at least D (0.5 mm) from the profile
    prof = np.array([[5, 2], [5, -10], [10, -15], [10, -25], [15, -25]], float)
    cuts = [(e[0] * 1e3, e[2] * 1e3) for k, e in zip(tp.kind, tp.end) if k == LINEAR]

    def dist(p):
        best = np.inf
        for a, b in zip(prof[:-1], prof[1:]):
            d = b - a
            f = np.clip(np.dot(p - a, d) / np.dot(d, d), 0, 1)
            best = min(best, np.linalg.norm(p - (a + f * d)))
        return best
    assert min(dist(np.array(c)) for c in cuts) == pytest.approx(0.5, abs=1e-9)


def test_g72_faces_in_layers_along_x(run):
    # facing: dive to Z-2 at X11, face to X6, down to Z-4, face to the axis
    sub = ("o4 sub", "G1 Z-2", "G1 X6", "G1 Z-4", "G1 X0", "o4 endsub")
    m, _ = moves(run, "G0 X11 Z1", *sub, "G72 Q4 I1.5 R0.25")
    assert m[1:6] == [(LINEAR, 11.0, -0.5), (LINEAR, 0.0, -0.5), (RAPID, 0.25, -0.25),
                      (RAPID, 11.0, -0.25), (RAPID, 11.0, 1.25)]
    # the layers below the first face start at the step (X6): cut as a pocket, from above
    assert m[6:9] == [(RAPID, 6.0, 1.25), (LINEAR, 6.0, -2.0), (LINEAR, 0.0, -2.0)]
    assert m[-4:] == [(LINEAR, 11.0, -2.0), (LINEAR, 6.0, -2.0), (LINEAR, 6.0, -4.0), (LINEAR, 0.0, -4.0)]


def test_g71_1_leaves_pockets_g71_cuts_them_g71_2_only_them(run):
    # a groove: X5 to Z-4, down to X3 at Z-6, X3 to Z-8, back up to X5 at Z-10
    sub = ("o2 sub", "G1 X5", "G1 Z-4", "G1 X3 Z-6", "G1 Z-8", "G1 X5 Z-10", "G1 Z-12", "G1 X10", "o2 endsub")
    one, _ = moves(run, "G0 X10 Z2", *sub, "G71.1 Q2 I1 R0.2")
    full, _ = moves(run, "G0 X10 Z2", *sub, "G71 Q2 I1 R0.2")
    only, _ = moves(run, "G0 X10 Z2", *sub, "G71.2 Q2 I1 R0.2")
    deepest = lambda mv: min(x for k, x, z in mv if k == LINEAR and -8 < z < -5)  # noqa: E731
    assert deepest(one) == 3.0          # only the last pass along the profile reaches the groove
    pocket = [(x, z) for k, x, z in full if k == LINEAR and x == 4.0]
    assert pocket == [(4.0, -5.0), (4.0, -9.0)]   # the layer at X4 inside the groove: its walls at Z-5, Z-9
    assert [(k, x, z) for k, x, z in only if k == LINEAR and x > 5] == [(LINEAR, 10.0, -12.0)]  # no layer above X5


def test_g70_passes_at_shrinking_distances_with_chamfer_and_fillet(run):
    # C1 chamfer at the end of Z-4, A0.5 fillet at the end of X8
    sub = ("o3 sub", "G1 X5", "G1 Z-4 C1", "G1 X8 A0.5", "G1 Z-8", "o3 endsub")
    m, tp = moves(run, "G0 X10 Z2", *sub, "G70 Q3 D0.4 E0.1 P2")
    # pass 2 at (2-1)(0.4-0.1)/2 + 0.1 = 0.25, pass 1 at 0.1
    expect = []
    for d in (0.25, 0.1):
        c = 2 + d * math.sqrt(2)               # the chamfer line x + z = 2 moved by d along its normal
        expect += [(RAPID, 10.0, 2.0), (RAPID, 5 + d, 2.0), (LINEAR, 5 + d, round(c - 5 - d, 4)),
                   (LINEAR, round(c + 4 - d, 4), round(-4 + d, 4)), (LINEAR, 7.5, round(-4 + d, 4)),
                   (ARC, round(8 + d, 4), -4.5), (LINEAR, round(8 + d, 4), -8.0)]
    assert m[1:] == expect[1:]                 # (the tool starts at the start: no first rapid)
    arcs = np.flatnonzero(tp.kind == ARC)
    np.testing.assert_allclose(tp.center[arcs][:, [0, 2]] * 1e3, [[7.5, -4.5]] * 2, atol=1e-12)


def test_g7x_in_diameter_mode_reads_profile_diameters(run):
    a, _ = moves(run, "G0 X15 Z2", *SHAFT, "G71 Q100 I2")
    b, _ = moves(run, "G7", "G0 X30 Z2", "o100 sub", "G1 X10", "G1 Z-10", "G1 X20 Z-15", "G1 Z-25", "G1 X30",
                 "o100 endsub", "G71 Q100 I2")
    assert a == b


@pytest.mark.parametrize("lines, text", [
    (("G0 X15 Z2", "G71 Q7 I1"), "subroutine o7"),
    (("G0 X15 Z2", "G71 I1"), "needs Q"),
    (("G17 G0 X15 Z2", *SHAFT, "G71 Q100 I1"), "ZX plane"),
    (("G0 X15 Z2", "G91", *SHAFT, "G71 Q100 I1"), "absolute distance"),
    (("G0 X15 Z2", "o1 sub", "G1 X5", "G1 Z-5", "G1 Z-2", "o1 endsub", "G71 Q1 I1"), "not monotonic in Z"),
    (("G0 X15 Z2", *SHAFT, "G71 Q100 I-1"), "must be positive"),
])
def test_cycle_refusals(lines, text):
    e = error_of(*HEAD, *lines)
    assert e.line == len(HEAD) + len(lines) and text in e.message, str(e)


@pytest.mark.parametrize("cycle, text", [
    # the shaft from X15 down to X5: 10 mm in layers of 1e-7 mm, (10 - 1e-6) / 1e-7 of them
    ("G71 Q100 I0.0000001", "G71: layers of I1e-07 mm through the profile's 10 mm would be 99,999,990, more than "
                            "the 9,999,999 toolpath segments left of the motion budget"),
    # four profile moves and the two rapids onto it, 10^8 times
    ("G70 Q100 P100000000", "G70: P100000000 passes of 6 moves would make 600,000,000 toolpath segments, more than "
                            "the 9,999,999 left of the motion budget"),
])
def test_a_cycle_past_the_motion_budget_is_refused_before_its_moves_are_made(cycle, text):
    # (was 20 s and more, 0.8-2 GB, making the layers or passes of the one block)
    e = error_of(*HEAD, "G0 X15 Z2", *SHAFT, cycle)
    assert e.line == len(HEAD) + 2 + len(SHAFT) and text in e.message and "--max-segments" in e.message, str(e)
