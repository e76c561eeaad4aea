"""Lathe and spindle codes: G7/G8, G96/G97, G95 on the spindle, M19, G33, G33.1, G76 (numbers by hand, mm)."""
import math

import numpy as np
import pytest

from gcode import LINEAR, RAPID
from gcode.spindle import TAP, THREAD, css_law, css_law_derivatives
from gcode.threading import g76_moves, pass_depths

from .conftest import error_of

RPM = 2 * math.pi / 60


def xz(tp):
    """(kind, x mm, z mm) of every row's end."""
    return [(int(k), round(float(e[0]) * 1e3, 4), round(float(e[2]) * 1e3, 4)) for k, e in zip(tp.kind, tp.end)]


def test_g7_x_words_are_diameters_g8_radii(run):
    tp = run("G18 G7", "G0 X20 Z1", "G8", "G0 X20", "G7 G91", "G0 X-4").toolpath
    assert [e for _, e, _ in xz(tp)] == [10.0, 20.0, 18.0]   # 20 mm diameter = 10 radius; G91 X-4: 2 radius


def test_g7_applies_from_the_next_line_as_linuxcnc_reads_x(run):
    # read_x halves with the mode in force before the line
    tp = run("G18 G0 X20 G7", "G0 X20").toolpath
    assert [e for _, e, _ in xz(tp)] == [20.0, 10.0]


def test_spindle_state_of_rows(run):
    tp = run("G18 G0 X10", "S1200 M3", "G95 F0.1", "G1 Z-5", "M4", "G1 Z-6", "M5", "G0 X20").toolpath
    log = tp.spindle
    st = [log.state_at(r) for r in range(len(tp))]
    assert st[0].direction == 0
    assert st[1].direction == 1 and st[1].speed == pytest.approx(1200 * RPM) and st[1].per_rev == pytest.approx(1e-4)
    assert st[2].direction == -1
    assert st[3].direction == 0 and not st[3].turning
    # G95 feed: F x S = 0.1 mm/rev x 1200 rpm = 120 mm/min
    assert tp.feed[1] == pytest.approx(0.120 / 60)


def test_css_law_and_its_cap(run):
    # G96 S180 (m/min) D2000: ω = v/r below the cap, the cap near the axis, smooth between
    v, cap = 180 / 60, 2000 * RPM
    r = np.array([0.05, 0.03, v / cap, 1e-3])
    w = css_law(r, v, cap)
    assert w[0] == pytest.approx(v / 0.05, rel=1e-7)       # v/r = 60 rad/s, cap 209: within 1e-7
    assert w[3] == pytest.approx(cap, rel=1e-7)            # v/r = 3000 rad/s: capped
    assert np.all(w <= np.minimum(cap, v / r) + 1e-12)      # never above either
    # derivatives against central differences
    h = 1e-7
    for x in (0.004, 0.0143, 0.02):
        f, d1, d2 = css_law_derivatives(np.array([x]), v, cap)
        fp, fm = css_law(np.array([x + h]), v, cap), css_law(np.array([x - h]), v, cap)
        assert d1[0] == pytest.approx((fp - fm)[0] / (2 * h), rel=1e-5, abs=1e-4)   # (abs: rounding of f)
        assert d2[0] == pytest.approx((fp - 2 * f + fm)[0] / h ** 2, rel=1e-3, abs=1e4 * cap)


def test_g96_state_measures_x_from_program_x0(run):
    tp = run("G18 G21", "G10 L2 P1 X5", "G0 X30 Z1", "G96 S150 D2500 M3", "G1 X20 F100").toolpath
    st = tp.spindle.state_at(1)
    assert st.css == pytest.approx(150 / 60) and st.speed == pytest.approx(2500 * RPM)
    assert st.axis_x == pytest.approx(0.005)               # machine X of program X0 (G54 X5)
    assert float(st.omega(np.array([0.035]))[0]) == pytest.approx(2.5 / 0.030, rel=1e-7)


def test_g95_under_g96_times_the_move_at_the_spindle_speed_where_it_starts(run):
    # at X30 (radius), 120 m/min: ω = 2 / 0.03 rad/s = 636.6 rpm; F0.2 mm/rev -> 127.3 mm/min
    tp = run("G18 G21 G0 X30 Z1", "G96 S120 D3000 M3", "G95 F0.2", "G1 X10").toolpath
    assert tp.feed[1] * 60e3 == pytest.approx(0.2 * (2 / 0.03) / RPM, rel=1e-6)


def test_m19_orients(run):
    tp = run("S500 M3", "G0 X1", "M19 R90 P2", "G0 X2").toolpath
    st = tp.spindle.state_at(1)
    assert st.direction == 0 and st.orient == pytest.approx(math.pi / 2) and st.orient_dir == 2


def test_m2_stops_the_spindle(run):
    tp = run("S500 M3", "G0 X1", "M2").toolpath
    assert tp.spindle.final.direction == 0


def test_g33_row_lead_and_feed(run):
    tp = run("G18 G0 X10 Z2", "S600 M3", "G33 Z-20 K1.5", "G0 X12").toolpath
    st = tp.spindle.state_at(1)
    assert st.sync == THREAD and st.lead == pytest.approx(1.5e-3)
    assert tp.feed[1] == pytest.approx(1.5e-3 * 600 / 60)       # K x S along the move
    assert tp.spindle.state_at(2).sync == 0
    assert xz(tp)[1] == (LINEAR, 10.0, -20.0)


def test_g33_after_g33_continues_the_pass(run):
    tp = run("G18 G0 X10 Z2", "S600 M3", "G33 Z-10 K1", "G33 X11 Z-12 K1", "G0 X15", "G0 Z2",
             "G33 Z-10 K1").toolpath
    ids = [tp.spindle.state_at(r).pass_id for r in range(len(tp))]
    assert ids[1] == ids[2] >= 0 and ids[5] > ids[2]


def test_g33_1_rigid_tap_goes_in_and_out_reversed(run):
    tp = run("G0 X5 Y5 Z2", "S400 M3", "G33.1 Z-10 K1.25 I2").toolpath
    assert [(k, round(e[2] * 1e3, 6)) for k, e in zip(tp.kind, tp.end)][1:] == [(LINEAR, -10.0), (LINEAR, 2.0)]
    down, up = tp.spindle.state_at(1), tp.spindle.state_at(2)
    assert down.sync == up.sync == TAP and down.pass_id == up.pass_id
    assert down.direction == 1 and up.direction == -1 and up.speed == pytest.approx(2 * down.speed)
    assert tp.spindle.state_at(3).sync == 0 and tp.spindle.state_at(3).direction == 1


def test_g76_pass_depths_follow_linuxcnc():
    # |I| + J n^(1/R) while short of |I| + K, then H + 1 full passes
    d = pass_depths(-0.5, 0.2, 1.0, 2.0, 1)
    assert d[:3] == pytest.approx([0.7, 0.5 + 0.2 * math.sqrt(2), 0.5 + 0.2 * math.sqrt(3)])
    assert d[-2:] == [1.5, 1.5] and len(d) == 24 + 2   # 0.2 sqrt(n) < 1: n = 1..24


def test_g76_moves_by_hand():
    # drive line X5, start Z-25, thread to Z-30, I-0.5 J0.2 K1 Q29.5 L2 E1 (external)
    m = g76_moves(5.0, -25.0, -30.0, 1.5, -0.5, 0.2, 1.0, 1.0, 29.5, 1, 1.0, 2)
    t = math.tan(math.radians(29.5))
    zoff = 0.2 * t                                   # (0.7 - 0.5) tan Q
    target = -30.0 + 1.0 * t                         # the last pass ends at Z-30
    first = m[:5]
    assert [(x.kind, round(x.x, 9), round(x.z, 9)) for x in first] == [
        ("rapid", round(5.8, 9), round(-25 - zoff, 9)),            # back: 5 - 0.7 + 1.5
        ("rapid", round(4.3, 9), round(-25 - zoff, 9)),            # in: 5 - 0.7
        ("sync", round(4.3, 9), round(target - zoff + 1.0, 9)),    # over, to the exit taper
        ("sync", round(5.3, 9), round(target - zoff, 9)),          # angled out: up by K over E
        ("rapid", round(5.8, 9), round(target - zoff, 9))]         # out
    assert first[2].lead == 1.5 and first[3].lead == pytest.approx(1.5 * math.hypot(1, 1) / 1)
    assert m[-1].kind == "rapid" and (m[-1].x, m[-1].z) == (5.0, -30.0)
    full = [x for x in m if x.kind == "sync" and abs(x.x - 3.5) < 1e-12]
    assert full and abs(full[-1].z - (-29.0)) < 1e-12       # full depth: ends E before Z-30


def test_g76_in_the_interpreter(run):
    tp = run("G18 G21 G8 G0 X10 Z2", "S500 M3", "G76 P1.5 Z-20 I-1 J0.3 K0.9").toolpath
    sync = [r for r in range(len(tp)) if tp.spindle.state_at(r).sync == THREAD]
    ids = {tp.spindle.state_at(r).pass_id for r in sync}
    assert len(ids) == len(pass_depths(-1, 0.3, 0.9, 1.0, 0))   # one pass id per pass
    assert xz(tp)[-1] == (RAPID, 10.0, -20.0)
    assert {round(float(tp.end[r, 0]) * 1e3, 6) for r in sync} == {8.7, 8.4, 8.1}


def test_g76_diameter_mode_halves_i_j_k(run):
    a = run("G18 G8 G0 X10 Z2", "S500 M3", "G76 P1 Z-5 I-1 J0.3 K0.9").toolpath
    b = run("G18 G7", "G0 X20 Z2", "S500 M3", "G76 P1 Z-5 I-2 J0.6 K1.8").toolpath
    np.testing.assert_allclose(a.end, b.end, atol=1e-15)


@pytest.mark.parametrize("lines, word, text", [
    (("G18 G0 X10", "G33 Z-5 K1"), "G33", "G33 needs the spindle turning"),
    (("G18 G0 X10", "S500 M5", "G76 P1 Z-5 I-1 J0.3 K0.9"), "G76", "G76 needs the spindle turning"),
    (("G18 G0 X10", "S500 M3", "G33 Z-5"), "G33", "G33 needs K"),
    (("G18 G0 X10", "S500 M3", "G76 P1 Z-5 I-1 J0.3 K0.2"), "K0.2", "must be greater than J"),
    (("G18 G0 X1", "S500 M3", "G76 P1 Z-5 I-0.5 J0.3 K0.9"), "K0.9", "past the spindle axis"),
    (("G18 G0 X10", "S500 M3", "G76 P1 Z-5 I-1 J0.3 K0.9 E3 L2"), "E3", "more than half"),
    (("G18 G0 X10", "S500 M3", "G76 P1 Z-5 I-1 J0.3 K0.9 R0.5"), "R0.5", "degression"),
    (("G18 G0 X10", "S500 M3", "G76 P1 Z-5 I0 J0.3 K0.9"), "I0", "I (the thread crest"),
    (("G18 G0 X10", "S500 M3", "G76 P1 Z-5 J0.3 K0.9"), "G76", "G76 needs I"),
    (("G18 G0 X10", "S500 M3", "G76 X5 P1 Z-5 I-1 J0.3 K0.9"), "X5", "no X word"),
    (("G17 G0 X10", "S500 M3", "G76 P1 Z-5 I-1 J0.3 K0.9"), "G76", "G18"),
    (("G18 G0 X10", "G96 S100 M3"), "G96", "G96 needs D"),
    (("G18 G0 X10", "G96 D2000 M3"), "G96", "G96 needs S"),
    (("G18 G0 X10", "G96 S100 D2000 M3", "G33 Z-5 K1"), "G33", "G97"),
    (("G18 G0 X10", "S500 G95 F0.1", "G1 Z-5"), "G1", "spindle stopped"),
    (("G18 G0 X10", "S500 M3", "M19 P3"), "P3", "M19 P3"),
    (("G18 G0 X10 Z2", "S500 M3", "G41.1 D2", "G33 Z-5 K1"), "G33", "cutter radius compensation on"),
    (("G18 G0 X10 Z2", "S500 M3", "G41.1 D2 F100", "G1 Z0", "G1 Z-1", "G40", "G33 Z-5 K1"), "G33",
     "ends cutter radius compensation"),
])
def test_refusals_name_line_and_column(lines, word, text):
    e = error_of(*lines)
    assert (e.line, e.col) == (len(lines), lines[-1].index(word) + 1) and text in e.message, str(e)


def test_streaming_chunks_carry_the_spindle_state(tmp_path):
    import gcode

    lines = ["G18 G0 X10 Z2", "S800 M3", "G95 F0.1"] + [f"G1 Z{-k}" for k in range(1, 40)] + ["M5", "G0 X20"]
    path = tmp_path / "p.ngc"
    path.write_text("\n".join(lines) + "\n")
    whole = gcode.parse_file(path).toolpath
    chunks = list(gcode.parse_chunks(path, chunk_lines=7))
    states = [c.toolpath.spindle.state_at(r) for c in chunks for r in range(len(c.toolpath))]
    assert states == [whole.spindle.state_at(r) for r in range(len(whole))]
    assert states[-1].direction == 0 and states[5].speed == pytest.approx(800 * RPM)


def test_g76_pass_count_is_the_pass_depths_count_without_making_them():
    # a seeded campaign: (K/J)^R depth passes less one, then H + 1, never more than pass_depths cuts
    # (the budget check must not refuse a thread it would cut) and short by at most one
    from gcode.threading import pass_count
    rng = np.random.default_rng(76)
    for _ in range(300):
        j = rng.uniform(0.01, 0.5)
        k, r, h = j * rng.uniform(1.01, 60), rng.choice([1.0, rng.uniform(1, 3)]), int(rng.integers(0, 4))
        n = len(pass_depths(-rng.uniform(0.1, 1), j, k, r, h))
        assert n - 1 <= pass_count(-0.5, j, k, r, h) <= n, (j, k, r, h)


@pytest.mark.parametrize("cut, word, text", [
    # (radius mode) J0.3 n < K0.9: 2 depth passes, then H + 1 = 10^8 + 1 at full depth
    ("G76 P1 Z-5 I-1 J0.3 K0.9 H100000000", "H", "G76 would cut 100,000,003 passes (H100000000 spring passes)"),
    # 0.9 / 0.00000009 = 10^7 depth passes of 4 segments or more each
    ("G76 P1 Z-5 I-1 J0.00000009 K0.9", "J", "passes (a first cut J of 9e-08 mm into a 0.9 mm thread)"),
    # (K/J)^R = 3^1000 passes
    ("G76 P1 Z-5 I-1 J0.3 K0.9 R1000", "R", "G76 would cut more than 10^300 passes (depth degression R1000)"),
])
def test_g76_past_the_motion_budget_is_refused_before_a_pass_is_made(cut, word, text):
    # (was 20 s and more, 2.4 GB, making the passes' moves; R1000 hangs in pass_depths' loop)
    e = error_of("G18 G8 G0 X10 Z2", "S500 M3", cut)
    assert (e.line, e.col) == (3, cut.index(word) + 1) and text in e.message and "--max-segments" in e.message, str(e)
