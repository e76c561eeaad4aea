"""TOPP lower bound (toppra): the analytic minimum time of a straight feed move; the jerk-limited
plan is never faster."""
import numpy as np
import pytest

from gcode.toolpath import LINEAR, Toolpath
from ik.jointpath import JointPath
from planner.plan import plan
from planner.topp import stop_to_stop, topp_bound
from toppkit import LIMITS, N3, straight


def test_bound_equals_trapezoid_minimum_time():
    jp = straight([0.02], [[0.04, 0, 0]])
    # rest to rest at feed F under acceleration a: T = L/F + F/a
    assert topp_bound(jp, LIMITS) == pytest.approx(0.04 / 0.02 + 0.02 / 2.0, rel=1e-3)


def test_feed_change_and_corner_split_the_path():
    jp = straight([0.02, 0.05, 0.05], [[0.02, 0, 0], [0.06, 0, 0], [0.06, 0.03, 0]])
    assert len(stop_to_stop(jp)) == 2  # one corner stop at (0.06, 0, 0)
    # x: 0.02 m at 20 mm/s then 0.04 m at 50 mm/s, rest to rest, a = 2 (speed-up after the
    # feed change takes (0.05² - 0.02²)/(2a) of path); y: 0.03 m at 50 mm/s rest to rest
    up = (0.05**2 - 0.02**2) / (2 * 2.0)
    t_up = (0.05 - 0.02) / 2.0
    t_x = 0.02 / 2.0 + (0.02 - 0.02**2 / 4.0) / 0.02 + t_up + (0.04 - up - 0.05**2 / 4.0) / 0.05 + 0.05 / 2.0
    t_y = 0.03 / 0.05 + 0.05 / 2.0
    bound = topp_bound(jp, LIMITS)
    assert bound == pytest.approx(t_x + t_y, rel=2e-3)
    assert plan(jp, LIMITS).trajectory.duration >= bound * (1 - 2e-3)


def test_stretch_toppra_cannot_parametrise_counts_at_its_top_speed(monkeypatch):
    """With no toppra attempt left, a stretch counts as its length at the highest speed allowed
    on it (here the feed: 0.04 m at 20 mm/s = 2 s), below toppra's own bound (2.01 s)."""
    import planner.topp as topp

    jp = straight([0.02], [[0.04, 0, 0]])
    exact = topp_bound(jp, LIMITS)
    monkeypatch.setattr(topp, "RETRIES", ())
    assert topp_bound(jp, LIMITS) == pytest.approx(0.04 / 0.02)
    assert topp_bound(jp, LIMITS) < exact
    with pytest.raises(ValueError):
        topp.topp_pieces(jp, LIMITS)


@pytest.mark.parametrize("seed", range(6))
def test_a_one_interval_stretch_in_closed_form_is_what_toppra_finds(seed):
    """A stretch of one via interval is a straight joint-space chord: its bang-coast-bang time
    under the feed and the joints' v, a (planner.topp._straight_time) is toppra's, which only its
    grid makes a hair slower; both reach the short-move case (v never reached) and the long one."""
    from planner.topp import topp_pieces

    rng = np.random.default_rng(seed)
    end = rng.uniform(-0.05, 0.05, 3) * (0.01 if seed % 2 else 1.0)
    tp = Toolpath.from_rows(dict(kind=[LINEAR], start=[[0, 0, 0]], end=[end.tolist()], center=[N3], axis=[N3],
                                 angle=[0], rotary_start=[[0] * 3], rotary_end=[[0] * 3],
                                 feed=[rng.uniform(0.01, 0.2)], duration=[np.nan], tolerance=[np.nan], line=[1]))
    via = tp.discretize(1e-5)
    q = via.position * rng.uniform(0.5, 2.0, 3)  # joints scaled differently: each has its own cap
    jp = JointPath(("x", "y", "z"), q, via.tangent.copy(), np.full(len(via), np.inf), via)
    (fast,) = topp_pieces(jp, LIMITS, straight=True)
    (slow,) = topp_pieces(jp, LIMITS)
    assert fast.trajectory is None and slow.trajectory is not None
    assert slow.duration * (1 - 5e-3) <= fast.duration <= slow.duration * (1 + 1e-9)


def test_a_parametrisation_that_never_arrives_counts_as_a_failure(monkeypatch):
    """A profile with a zero speed inside the stretch has an infinite duration: that is no bound;
    the stretch counts at its top speed instead."""
    import planner.reachability as reachability

    monkeypatch.setattr(reachability, "forward",
                        lambda st, h, sequential=False: (np.zeros_like(h), np.ones(h.shape, bool)))
    jp = straight([0.02], [[0.04, 0, 0]])
    assert topp_bound(jp, LIMITS) == pytest.approx(0.04 / 0.02)


def test_toppra_is_imported_without_pyplot_until_pyplot_is_used():
    """planner.topp.import_toppra defers the matplotlib.pyplot toppra imports for its plots: toppra
    works without it, and the first use of pyplot (by toppra or anyone) imports the real one."""
    import subprocess
    import sys

    code = "\n".join([
        "import sys",
        "from planner.topp import import_toppra, topp_bound",
        "import_toppra()",
        "assert type(sys.modules['matplotlib.pyplot']).__name__ == '_Deferred'",
        "import toppra.parametrizer as p",
        "assert type(p.plt).__name__ == '_Deferred'",
        "import matplotlib",
        "matplotlib.use('Agg')",
        "import matplotlib.pyplot as plt",
        "fig = plt.figure()",  # the first use: the real pyplot
        "assert type(sys.modules['matplotlib.pyplot']).__name__ == 'module'",
        "assert p.plt.figure is plt.figure and matplotlib.pyplot.figure is plt.figure",
    ])
    subprocess.run([sys.executable, "-c", code], check=True, cwd=str(__import__("pathlib").Path(__file__).parents[2]))
