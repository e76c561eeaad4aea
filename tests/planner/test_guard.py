"""planner.guard's nominal time of each row: the row's joint travel summed step by step,
against a plain loop over the via points (the same additions in the same order)."""
import math

import numpy as np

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
