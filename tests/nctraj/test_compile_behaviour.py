"""What compile does with hard programs: feed unreachable near a singularity, G61 against G64 P."""
import numpy as np
import pytest

from ik import load_machine
import nctraj

NEAR_SHOULDER_SINGULARITY = """(a fast line passing 6 cm from the UR5's shoulder axis)
G21 G90 G17
G0 Z20
G0 X-100 Y-60
G1 Z10 F3000
G1 X-330 F30000
G0 Z30
M2
"""


def test_feed_unreachable_near_singularity_is_slowed_not_violated():
    m = load_machine("ur5")
    r = nctraj.compile(NEAR_SHOULDER_SINGULARITY, m, topp_bound=False)
    assert r.report.ok, r.report.violations[:3]
    slow = {s.line: s for s in r.slowdowns}
    assert 6 in slow
    assert slow[6].joint == "shoulder_pan_joint" and slow[6].speed < 0.5 * 0.5
    # the tool really is slower than F there, and no joint exceeds its limits
    t = np.linspace(0, r.trajectory.duration, 20000)
    on6 = r.trajectory.line_at(t) == 6
    q, qd = r.trajectory.evaluate(t[on6]), r.trajectory.evaluate(t[on6], 1)
    speed = np.linalg.norm(np.gradient(m.tool_position(q), t[on6], axis=0), axis=1)
    assert speed.max() < 0.5 * 0.9
    assert np.all(np.abs(qd) <= m.limits.velocity * (1 + 1e-6))


CORNER = """G21 G90 G17 G94
G0 X10 Y10 Z0
G1 X40 F1200 {mode}
G1 X{x2} Y{y2}
G1 X{x3} Y{y3}
M2
"""


def corner_program(mode):
    # two 40° turns: gentle enough to blend
    a = np.deg2rad(40.0)
    x2, y2 = 40 + 30 * np.cos(a), 10 + 30 * np.sin(a)
    x3, y3 = x2 + 30 * np.cos(2 * a), y2 + 30 * np.sin(2 * a)
    return CORNER.format(mode=mode, x2=f"{x2:.4f}", y2=f"{y2:.4f}", x3=f"{x3:.4f}", y3=f"{y3:.4f}")


@pytest.mark.parametrize("machine", ["mill3", "ur5"])
def test_g61_stops_at_corners_and_g64_p_blends_within_p(machine):
    m = load_machine(machine)
    exact = nctraj.compile(corner_program("G61"), m, topp_bound=False)
    blend = nctraj.compile(corner_program("G64 P0.1"), m, topp_bound=False)
    assert exact.report.ok and blend.report.ok
    corner = np.array([0.040, 0.010, 0.0])

    def at_corner(r):
        t = np.linspace(0, r.trajectory.duration, 40000)
        tip = m.tool_position(r.trajectory.evaluate(t))
        k = np.argmin(np.linalg.norm(tip - corner, axis=1))
        speed = np.linalg.norm(np.gradient(tip, t, axis=0), axis=1)
        return np.linalg.norm(tip[k] - corner), speed[k]

    d_exact, v_exact = at_corner(exact)
    d_blend, v_blend = at_corner(blend)
    assert d_exact < 1e-6 and v_exact < 1e-3          # G61: through the corner point, at rest
    assert 1e-5 < d_blend <= 1e-4 * (1 + 1e-3)         # G64 P0.1: rounds the corner by at most 0.1 mm
    assert v_blend > 2e-3                              # without stopping
    assert blend.trajectory.duration < exact.trajectory.duration


def test_cartesian_tool_jacobians_stand_for_every_pose():
    from nctraj.pipeline import _tool_jacobians

    for name in ("mill3", "ur5"):
        m = load_machine(name)
        q = m.home + np.random.default_rng(1).uniform(-0.05, 0.05, (40, len(m.home)))
        J = _tool_jacobians(m)
        J = np.broadcast_to(J, (len(q),) + J.shape) if isinstance(J, np.ndarray) else J(q)
        assert isinstance(_tool_jacobians(m), np.ndarray) == (m.kinematics == "cartesian")
        assert np.allclose(J, m.jacobians(q), rtol=0, atol=1e-15)


def test_tool_stretch_with_one_fixed_jacobian_is_the_per_pose_one():
    from planner.path_spline import path_spline
    from planner.plan import tool_stretch

    m = load_machine("mill3")
    rng = np.random.default_rng(2)
    q = m.home + np.cumsum(rng.uniform(-1e-3, 1e-3, (30, 3)), axis=0)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    dq = np.gradient(q, s, axis=0)
    sp = path_spline(q, dq / np.linalg.norm(dq, axis=1)[:, None], s)
    moving = np.ones(29, bool)
    fixed = tool_stretch(sp, m.jacobians(m.home[None, :])[0], moving)
    assert np.allclose(fixed, tool_stretch(sp, m.jacobians, moving), rtol=1e-14, atol=0)
    assert fixed.max() > 1.0  # the spline does bend between these points


@pytest.mark.parametrize("name", ["ur5", "trunnion5", "panda", "scara", "planar2r"])
def test_tool_stretch_from_the_velocity_kinematics_is_the_jacobian_one(name):
    # the plan's tool-speed probes from J_v(q) q' without forming J (the verifier's tool_motion)
    # give the same factor as the (k, 6, n) Jacobians to rounding, on every kind of machine
    from nctraj.pipeline import _tool_jacobians, _tool_velocity
    from planner.path_spline import path_spline
    from planner.plan import tool_stretch

    m = load_machine(name)
    n = len(m.home)
    rng = np.random.default_rng(7)
    q = m.home + np.cumsum(rng.uniform(-2e-3, 2e-3, (60, n)), axis=0)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(m.tool_position(q)[1:] - m.tool_position(q)[:-1], axis=1))])
    dq = np.gradient(q, s, axis=0)
    sp = path_spline(q, dq, s)
    moving = np.ones(59, bool)
    moving[5] = False
    ref = tool_stretch(sp, m.jacobians, moving)
    velocity = _tool_velocity(m)
    assert velocity is not None  # each has a URDF (or a closed form of its own)
    got = tool_stretch(sp, _tool_jacobians(m), moving, velocity)
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=0)
    assert got[5] == 1.0 and ref.max() > 1.0


@pytest.mark.parametrize("name", ["ur5", "trunnion5", "panda", "mill3"])
def test_tool_positions_of_the_deviation_probes_are_the_machines(name):
    # the densification's probes take the vectorised FK where there is one: the same points
    from nctraj.pipeline import _tool_position

    m = load_machine(name)
    q = m.home + np.random.default_rng(8).uniform(-0.3, 0.3, (200, len(m.home)))
    np.testing.assert_allclose(_tool_position(m)(q), m.tool_position(q), rtol=0, atol=1e-12)


@pytest.mark.parametrize("threads", [True, False], ids=["threads", "serial"])
def test_tool_stretch_in_chunks_is_the_one_chunk_factor(monkeypatch, threads):
    # the probes run TOOL_CHUNK intervals at a time, side by side on threads (gcode.parallel) or
    # one after another: every interval's factor is the one-chunk factor, bit for bit
    import planner.plan as plan_module
    from gcode import parallel
    from nctraj.pipeline import _tool_jacobians, _tool_velocity
    from planner.path_spline import path_spline

    m = load_machine("ur5")
    rng = np.random.default_rng(11)
    q = m.home + np.cumsum(rng.uniform(-2e-3, 2e-3, (400, 6)), axis=0)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(m.tool_position(q), axis=0), axis=1))])
    sp = path_spline(q, np.gradient(q, s, axis=0), s)
    moving = rng.uniform(size=399) > 0.1
    one = plan_module.tool_stretch(sp, _tool_jacobians(m), moving, _tool_velocity(m))
    assert one.max() > 1.0 and np.all(one[~moving] == 1.0)
    monkeypatch.setattr(plan_module, "TOOL_CHUNK", 37)
    monkeypatch.setattr(parallel, "THREADS", threads)
    monkeypatch.setattr(parallel, "workers", lambda: 2)
    assert np.array_equal(plan_module.tool_stretch(sp, _tool_jacobians(m), moving, _tool_velocity(m)), one)
