"""Adaptive densification: deviation measured from the programmed line or arc, refinement that
stops when it does not help."""
import numpy as np
import pytest

from gcode.toolpath import ARC, LINEAR, Toolpath
from planner.prepare.blend import blend_corners
from planner.densify import path_deviation, rows_to_refine
from gcode.geometry import SegmentGeometry

NAN3 = [np.nan] * 3


class _Along:
    """A 'trajectory' whose joints are the tool position: evaluate(t) = path(t)."""

    def __init__(self, path):
        self.path = path

    def evaluate(self, t):
        return self.path(np.asarray(t))


def quarter_circle(r=0.01):
    rows = dict(kind=[ARC], start=[[r, 0, 0]], end=[[0, r, 0]], center=[[0, 0, 0]], axis=[[0, 0, 1]],
                angle=[np.pi / 2], rotary_start=[[0] * 3], rotary_end=[[0] * 3], feed=[0.01],
                duration=[np.nan], tolerance=[1e-5], line=[3])
    return Toolpath.from_rows(rows)


def test_a_tool_on_the_arc_has_no_deviation_however_coarse_the_via_points():
    r = 0.01
    tp = quarter_circle(r)
    on_arc = _Along(lambda t: r * np.stack([np.cos(t), np.sin(t), 0 * t], axis=1))
    times = np.array([0.0, np.pi / 4, np.pi / 2])          # two chords with a 0.76 mm sagitta
    dev = path_deviation(on_arc, times, np.zeros(2, int), lambda q: q, SegmentGeometry(tp))
    assert dev == pytest.approx([0, 0], abs=1e-12)
    chord = _Along(lambda t: np.stack([r * (1 - t / (np.pi / 2)), r * t / (np.pi / 2), 0 * t], axis=1))
    dev = path_deviation(chord, times[[0, 2]], np.zeros(1, int), lambda q: q, SegmentGeometry(tp))
    # the chord's midpoint is r (1 - cos 45°) inside the arc, probed at 1/4, 1/2, 3/4 of the time
    assert dev[0] == pytest.approx(r * (1 - np.cos(np.pi / 4)), rel=1e-9)


def test_rows_over_their_tolerance_are_refined_until_refining_stops_helping():
    rows = np.array([0, 0, 1, 2, 2])
    tol = np.array([1e-5, 1e-5, 1e-5])
    over, worst = rows_to_refine(np.array([1e-6, 3e-5, 2e-5, 4e-6, 5e-6]), rows, tol, None)
    assert list(over) == [0, 1] and worst == pytest.approx([3e-5, 2e-5, 5e-6])
    # row 0 improved by more than a quarter: refine again; row 1 did not: leave it to the report;
    # row 2 was within tolerance before, so it is refined now that it is over
    over, _ = rows_to_refine(np.array([2e-5, 0, 1.9e-5, 2e-5, 0]), rows, tol, worst)
    assert list(over) == [0, 2]


def test_a_blend_row_keeps_what_its_corner_tolerance_leaves():
    c, s = np.cos(np.deg2rad(30)), np.sin(np.deg2rad(30))
    rows = dict(kind=[LINEAR, LINEAR], start=[[0, 0, 0], [0.01, 0, 0]],
                end=[[0.01, 0, 0], [0.01 + 0.01 * c, 0.01 * s, 0]],
                center=[NAN3, NAN3], axis=[NAN3, NAN3], angle=[0, 0], rotary_start=[[0] * 3] * 2,
                rotary_end=[[0] * 3] * 2, feed=[0.02, 0.02], duration=[np.nan] * 2, tolerance=[1e-4, 1e-4], line=[5, 6])
    tp = blend_corners(Toolpath.from_rows(rows), default_tolerance=0.0, reserve=2e-5)
    assert tp.kind[1] == ARC
    assert tp.tolerance[1] == pytest.approx(2e-5)                  # 1e-4 corner, the arc passes it at 8e-5
    big = blend_corners(Toolpath.from_rows({**rows, "tolerance": [1.0, 1.0]}), default_tolerance=0.0, reserve=2e-5)
    half = np.deg2rad(15)                                          # half a line: the arc stays well inside
    used = 0.005 / np.tan(half) * (1 / np.cos(half) - 1)
    assert big.tolerance[1] == pytest.approx(1.0 - used)


@pytest.mark.parametrize("threads", [True, False], ids=["threads", "serial"])
def test_chunked_deviation_equals_one_chunk(monkeypatch, threads):
    """The via segments are measured CHUNK at a time, side by side on threads (gcode.parallel) or
    one after another: each segment's deviation is the one of a single chunk, bit for bit."""
    import planner.densify as densify
    from gcode import parallel

    r = 0.01
    tp = quarter_circle(r)
    rng = np.random.default_rng(5)
    wobble = _Along(lambda t: (r + 1e-5 * np.sin(37 * t))[:, None] * np.stack([np.cos(t), np.sin(t), 0 * t], 1))
    times = np.sort(np.concatenate([[0.0, np.pi / 2], rng.uniform(0, np.pi / 2, 2_000)]))
    rows = np.zeros(times.size - 1, int)
    one = path_deviation(wobble, times, rows, lambda q: q, SegmentGeometry(tp))
    assert one.max() > 5e-6  # the wobble is measured
    monkeypatch.setattr(densify, "CHUNK", 97)
    monkeypatch.setattr(parallel, "THREADS", threads)
    monkeypatch.setattr(parallel, "workers", lambda: 2)
    assert np.array_equal(path_deviation(wobble, times, rows, lambda q: q, SegmentGeometry(tp)), one)
