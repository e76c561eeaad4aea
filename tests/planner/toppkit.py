"""Joint paths the TOPP tests share: straight feed moves on a cartesian machine, and its limits."""
import numpy as np

from gcode.toolpath import LINEAR, Toolpath
from ik.jointpath import JointLimits, JointPath

N3 = [np.nan] * 3
LIMITS = JointLimits(np.array([[-1, 1]] * 3), np.full(3, 0.1), np.full(3, 2.0), np.full(3, 50.0), np.full(3, np.nan))


def straight(feeds, ends):
    """The joint path of straight feed moves from the origin through ``ends`` on a cartesian machine."""
    n = len(feeds)
    starts = [[0, 0, 0]] + ends[:-1]
    tp = Toolpath.from_rows(dict(kind=[LINEAR] * n, start=starts, end=ends, center=[N3] * n, axis=[N3] * n,
                                 angle=[0] * n, rotary_start=[[0] * 3] * n, rotary_end=[[0] * 3] * n, feed=feeds,
                                 duration=[np.nan] * n, tolerance=[np.nan] * n, line=list(range(1, n + 1))))
    via = tp.discretize(1e-5, 0.002)
    return JointPath(("x", "y", "z"), via.position.copy(), via.tangent.copy(), np.full(len(via), np.inf), via)
