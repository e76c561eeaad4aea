"""planner.guard's nominal time of each row: the row's joint travel summed step by step,
against a plain loop over the via points (the same additions in the same order)."""
import math

import numpy as np
import pytest

import nctraj
from ik import load_machine
from planner.guard import nominal_times
from planner.plan import path_positions


def test_nominal_times_sum_each_rows_joint_travel_in_order():
    ur5 = load_machine("ur5")
    rng = np.random.default_rng(11)
    moves = "\n".join(f"G1 X{x:.3f} Y{y:.3f} Z{z:.3f}" for x, y, z in rng.uniform([-20, -20, 0], [20, 20, 10], (40, 3)))
    jp = nctraj.compile(f"G21 G90 G64 P0.01\nG0 X0 Y0 Z10\nG1 F1200\n{moves}\nM2\n", ur5, topp_bound=False).joint_path
    lim = ur5.limits
    row, step = jp.via.segment[1:], np.abs(np.diff(jp.q, axis=0))
    travel = np.zeros((int(row.max()) + 1, jp.q.shape[1]))
    for r, d in zip(row.tolist(), step.tolist()):  # one addition at a time, in the via points' order
        for j, x in enumerate(d):
            travel[r, j] = travel[r, j] + x
    joint = np.zeros(travel.shape[0])
    for r in range(travel.shape[0]):
        for j, x in enumerate(travel[r]):
            joint[r] = max(joint[r], x / lim.velocity[j], 2 * math.sqrt(x / lim.acceleration[j]),
                           4 * math.cbrt(x / (2 * lim.jerk[j])))
    s = path_positions(jp)
    feed = jp.via.feed[1:]
    feed_time = np.bincount(row, weights=np.where(np.isfinite(feed) & (feed > 0), np.diff(s) / feed, 0.0),
                            minlength=travel.shape[0])
    got = nominal_times(jp, lim, s)
    assert got.shape == joint.shape and np.all(got > 0)
    np.testing.assert_allclose(got, np.fmax(joint, feed_time), rtol=2e-16 * 4, atol=0)


def test_a_thread_lasting_for_ever_is_refused_naming_its_line():
    """A pitch of 1e-7 mm at 1000 rpm: 10 mm of thread is 1e8 revolutions, 6e6 s, per pass.  The
    passes are planned between planner.spindle_plan's free blocks (rows -1 there): that was a
    numpy ValueError from bincount, and G33's would-last error named the line before it."""
    head = "G18 G21 G90 G7 G94 F300 S1000 M3\nG0 X20 Z5\n"
    for cut, seconds in (("G76 P0.0000001 Z-10 I-1 J0.1 K1", None), ("G33 Z-10 K0.0000001", 15 / 1e-7 * 60 / 1000)):
        with pytest.raises(nctraj.Error) as err:
            nctraj.compile(head + cut + "\nM2\n", "lathe2", topp_bound=False)
        msg = str(err.value)
        assert err.value.line == 3 and "would last" in msg and "this line takes the longest" in msg
        if seconds is not None:  # G33 from X20 Z5 to Z-10: one pass of 15 mm
            assert f"{seconds:.4g} s" in msg
