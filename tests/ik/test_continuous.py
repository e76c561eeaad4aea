"""Continuous (unbounded revolute) joints, on the hand-made test arm turn6 (tests/ik/data: a UR5
chain whose base and last wrist joints are continuous, one of them about an unaligned axis).

pinocchio reads a continuous joint as JointModelRUB* (configuration (cos θ, sin θ), nq 2, nv 1);
ik.model builds it as a revolute joint of the angle θ without position limits.  The oracle is
pinocchio's own reading of the same URDF at (cos θ, sin θ): poses, Jacobians and RNEA torques
agree on random angles up to three turns either way."""
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import ik
import nctraj

DATA = Path(__file__).resolve().parent / "data"
TURN6 = DATA / "turn6.toml"
#: 1.25 turns about the base axis at 0.5 m/s, tool down with its x along work X throughout
CIRCLE = """G21 G90 G17
G1 F30000
G2 X0 Y0 I-400 J0
G2 X-400 Y-400 I-400 J0
M2
"""


@pytest.fixture(scope="module")
def circle():
    return nctraj.compile(CIRCLE, TURN6, topp_bound=False)


def pinocchio_q(model, q):
    """pinocchio's configuration of our angles q (k, nv): (cos, sin) for each nq-2 joint."""
    cols = []
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        a = q[:, j.idx_v]
        cols += [np.cos(a), np.sin(a)] if j.nq == 2 else [a]
    return np.stack(cols, axis=1)


def random_q(m, rng, k):
    lo, hi = m.limits.position.T
    lo, hi = np.where(np.isfinite(lo), lo, -3 * 2 * np.pi), np.where(np.isfinite(hi), hi, 3 * 2 * np.pi)
    return rng.uniform(lo, hi, size=(k, len(lo)))


def oracle(urdf, frame, q, qd, qdd):
    """(poses (k, 4, 4), frame Jacobians (k, 6, n) world axes, RNEA torques (k, n)) by pinocchio's
    own model of the URDF (continuous joints as JointModelRUB*)."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(urdf))
    assert model.nq > model.nv  # it does read them as (cos, sin)
    data = model.createData()
    fid = model.getFrameId(frame)
    T, J, tau = [], [], []
    for a, b, c in zip(pinocchio_q(model, q), qd, qdd):
        pin.framesForwardKinematics(model, data, a)
        T.append(data.oMf[fid].homogeneous.copy())
        J.append(pin.computeFrameJacobian(model, data, a, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED))
        tau.append(pin.rnea(model, data, a, b, c))
    return np.array(T), np.array(J), np.array(tau)


def check_against_pinocchio(m, frame, rng, k=40):
    q = random_q(m, rng, k)
    assert np.abs(q[:, m.kin.continuous]).max() > 2 * np.pi  # angles beyond a whole turn
    qd, qdd = rng.uniform(-2, 2, q.shape), rng.uniform(-5, 5, q.shape)
    T, J, tau = oracle(m.urdf, frame, q, qd, qdd)
    T_ours, J_ours = m.kin.fk_jacobian(q)
    np.testing.assert_allclose(T_ours, T, atol=1e-9)
    np.testing.assert_allclose(J_ours, J, atol=1e-9)
    np.testing.assert_allclose(m.inverse_dynamics(q, qd, qdd), tau, atol=1e-9 * max(1.0, np.abs(tau).max()))
    p, v = m.kin.frame.motion(q, qd)  # the vectorised tool motion of the path checks
    np.testing.assert_allclose(p, T[:, :3, 3], atol=1e-9)
    np.testing.assert_allclose(v, np.einsum("kij,kj->ki", J[:, :3], qd), atol=1e-9)


def test_the_urdfs_continuous_joints_are_unbounded_revolute_joints():
    m = ik.load_machine(TURN6)
    assert m.kin.continuous.tolist() == [True, False, False, False, False, True]
    assert m.kin.revolute.all()
    assert np.isinf(m.limits.position[[0, 5]]).all()
    assert m.limits.position[2].tolist() == [-np.pi, np.pi]                  # the elbow keeps its limits
    assert m.limits.velocity[0] == 3.14159265 and m.limits.torque[0] == 150  # from <limit> without lower/upper
    assert m.limits.velocity[5] == np.pi and np.isnan(m.limits.torque[5])     # no <limit>: the TOML's speed


def test_fk_jacobian_and_torque_equal_pinocchios_beyond_a_turn():
    check_against_pinocchio(ik.load_machine(TURN6), "tool0", np.random.default_rng(16))


def test_ik_takes_the_turn_nearest_the_previous_point():
    """The same pose from a seed two turns further on: the continuous joints come back two turns
    further on (the solution nearest the seed), the bounded ones the same."""
    from ikcheck import via_points

    m = ik.load_machine(TURN6)
    via = via_points([[0.0, 0.0, 0.0], [0.001, 0.0, 0.0]])
    a = m.solve(via).q
    shift = 4 * np.pi * m.kin.continuous
    b = m.solve(via, seed=m.home + shift).q
    np.testing.assert_allclose(b - a, np.tile(shift, (2, 1)), atol=1e-8)


def test_more_than_a_full_turn_compiles_clean_and_continuous(circle):
    c = circle
    assert not c.report.violations, c.report.violations
    pos = c.report.peak_ratio["position"]  # no range, no share of it: unchecked (nan), the rest checked
    assert np.isnan(pos[0]) and np.isnan(pos[5]) and all(0 < r < 1 for r in pos[1:5])
    assert all(0 < c.report.peak_ratio["velocity"][j] < 1 for j in (0, 5))
    m = ik.load_machine(TURN6)
    t = np.arange(0.0, c.trajectory.duration, 1.0 / m.servo_rate)
    q = c.trajectory.evaluate(t)
    pan, wrist = q[:, 0], q[:, 5]
    # the base turns 1.25 times one way and wrist 3 (its axis -z, tool orientation held) the same way
    assert pan[0] - pan[-1] == pytest.approx(2.5 * np.pi, abs=0.05)
    assert wrist[-1] - wrist[0] == pytest.approx(2.5 * np.pi, abs=0.05)
    assert pan.min() < m.home[0] - 2 * np.pi and wrist.max() > m.home[5] + 2 * np.pi
    step = m.limits.velocity / m.servo_rate * 1.001
    assert np.all(np.abs(np.diff(q, axis=0)) <= step)   # no 2 pi jump anywhere: within a period's speed
    # the tool follows the circle (radius 0.4 m about) the whole way
    r = np.linalg.norm(m.tool_position(q)[:, :2] - [-0.4, 0.0], axis=1)
    assert np.abs(r - 0.4).max() < m.default_tolerance


@pytest.mark.parametrize("fmt", ["csv", "json", "npz", "hal", "mcap"])
def test_written_files_carry_the_continuous_angle_and_verify(tmp_path, fmt, circle):
    from nctraj.io.formats import read_trajectory_file, write_output

    if fmt == "mcap":
        pytest.importorskip("rosbags")
    c = circle
    m = ik.load_machine(TURN6)
    path = tmp_path / f"circle.{fmt}"
    write_output(path, c.trajectory, m, 250.0)
    back = read_trajectory_file(path, m.joint_names)
    if hasattr(back, "coeffs"):  # npz: the exact pieces
        np.testing.assert_array_equal(back.coeffs, c.trajectory.coeffs)
    else:
        want = c.trajectory.evaluate(np.minimum(back.t, c.trajectory.breaks[-1]))
        np.testing.assert_allclose(back.q, want, atol=1e-9)
        assert back.q[:, 0].min() < m.home[0] - 2 * np.pi  # the angle as it is, not modulo a turn
    report = nctraj.verify_file(path, TURN6, program=CIRCLE)
    assert not report.violations, report.violations


def test_a_soft_range_is_checked(tmp_path):
    """position = [lo, hi] on a continuous joint limits it like any other: the circle, which turns
    the base more than a turn, is refused at the line that leaves the range."""
    text = TURN6.read_text().replace('name = "shoulder_pan_joint"\n',
                                     'name = "shoulder_pan_joint"\nposition = [-3.2, 3.2]\n')
    f = tmp_path / "turn6_soft.toml"
    f.write_text(text.replace('urdf = "turn6.urdf"', f'urdf = "{DATA / "turn6.urdf"}"'))
    m = ik.load_machine(f)
    assert not m.kin.continuous[0] and m.limits.position[0].tolist() == [-3.2, 3.2]
    with pytest.raises(nctraj.Error, match="shoulder_pan_joint .*outside its position limits") as e:
        nctraj.compile(CIRCLE, f, topp_bound=False)
    assert e.value.line == 3


def test_machines_lists_a_continuous_joint_as_unbounded():
    from nctraj.cli import main

    r = CliRunner().invoke(main, ["machines", str(TURN6)], catch_exceptions=False)
    row = next(line for line in r.output.splitlines() if "shoulder_pan_joint" in line)
    assert row.split()[1:3] == ["continuous", "unbounded"]
    d = ik.load_machine(TURN6).to_dict()
    assert d["joints"][0]["type"] == "continuous" and d["joints"][0]["position"] == [None, None]
    assert d["joints"][2]["type"] == "revolute" and d["joints"][2]["position"] == [-np.pi, np.pi]


def test_simulated_servo_tracks_past_a_turn(circle):
    """Computed torque on the plant (pinocchio's ABA on the model of angles) follows the turns."""
    res = nctraj.simulate(circle, TURN6)
    assert res.diverged_at is None
    assert np.abs(res.q - res.q_ref).max() < 1e-3
    assert res.q[:, 0].min() < -2 * np.pi


def _wrapped_recording(tmp_path, circle):
    """The circle written at 250 Hz as positions alone (t, q, line), and the same with the
    continuous joints wrapped into (-pi, pi] as a driver may publish them: (header, rows, wrapped)."""
    from nctraj.io.formats import write_output

    m = ik.load_machine(TURN6)
    path = tmp_path / "circle.csv"
    write_output(path, circle.trajectory, m, 250.0)
    header = path.read_text().splitlines()[0].split(",")
    keep = [i for i, h in enumerate(header) if h == "t" or h.startswith("q_") or h == "line"]
    header, rows = [header[i] for i in keep], np.loadtxt(path, delimiter=",", skiprows=1)[:, keep]
    pan, wrist = (header.index(f"q_{n}") for n in ("shoulder_pan_joint", "wrist_3_joint"))
    wrapped = rows.copy()
    wrapped[:, [pan, wrist]] = np.angle(np.exp(1j * rows[:, [pan, wrist]]))  # into (-pi, pi]
    assert np.abs(np.diff(wrapped[:, pan])).max() > 6  # the recording jumps a turn, more than once
    return header, rows, wrapped


def _save(path, header, values):
    np.savetxt(path, values, delimiter=",", header=",".join(header), comments="", fmt="%.12g")
    return path


def test_a_recording_that_wraps_a_continuous_joint_verifies(tmp_path, circle):
    """A recording of positions alone (t, q, line) in which a driver published the continuous joints
    within (-pi, pi] (as ROS joint states may): the verifier takes each wrap for the same pose,
    so the run checks clean, limits and program; the same wrap on a bounded joint is flagged."""
    header, rows, wrapped = _wrapped_recording(tmp_path, circle)
    elbow = header.index("q_elbow_joint")
    rec = tmp_path / "recorded.csv"

    def verify(values, **kw):
        return nctraj.verify_file(_save(rec, header, values), TURN6, **kw)

    assert not verify(rows).violations                       # (positions alone check clean)
    report = verify(wrapped, program=CIRCLE)
    assert not report.violations, report.violations
    wrapped[len(rows) // 2:, elbow] -= 2 * np.pi            # a bounded joint "wrapped": a real jump
    bad = {v.quantity for v in verify(wrapped).violations if v.joint == "elbow_joint"}
    assert {"position", "velocity"} <= bad


def test_a_wrapped_recording_is_simulated_and_plotted_as_the_motion_it_is(tmp_path, circle):
    """simulate and verify --html read the wrapped recording as verify checks it, whole turns
    restored: the servo tracks the continuous motion (a wrap read as a 2 pi step in one sample
    would ask ~1500 rad/s of the base), and the page plots the same angles as the clean recording's."""
    from nctraj.cli import main

    header, rows, wrapped = _wrapped_recording(tmp_path, circle)
    clean, rec = _save(tmp_path / "clean.csv", header, rows), _save(tmp_path / "wrapped.csv", header, wrapped)
    res = nctraj.simulate(rec, TURN6)
    assert res.diverged_at is None
    assert np.abs(res.q - res.q_ref).max() < 1e-3 and res.q_ref[:, 0].min() < -2 * np.pi
    np.testing.assert_allclose(res.q_ref, nctraj.simulate(clean, TURN6).q_ref, atol=1e-9)
    pages = []
    for src in (clean, rec):
        page = tmp_path / f"{src.stem}.html"
        r = CliRunner().invoke(main, ["verify", str(src), "--machine", str(TURN6), "--html", str(page), "-q"])
        assert r.exit_code == 0, r.output
        pages.append(page.read_text().replace(src.name, "recording"))
    assert pages[0] == pages[1]


def test_a_continuous_spindle_joint_is_the_same_spindle(tmp_path):
    """lathe2's spindle written as URDF's continuous joint (what a spindle is) instead of a
    revolute one with +-1e9 rad limits: the same machine, spindle inertia and torque."""
    from ik.registry import DATA as BUILTIN

    urdf = (BUILTIN / "lathe2.urdf").read_text()
    old = '<joint name="spindle" type="revolute">'
    assert old in urdf
    (tmp_path / "lathe2c.urdf").write_text(urdf.replace(old, '<joint name="spindle" type="continuous">')
                                           .replace('lower="-1e9" upper="1e9" ', ''))
    (tmp_path / "lathe2c.toml").write_text((BUILTIN / "lathe2.toml").read_text()
                                           .replace('urdf = "lathe2.urdf"', 'urdf = "lathe2c.urdf"'))
    a, b = ik.load_machine("lathe2"), ik.load_machine(tmp_path / "lathe2c.toml")
    assert b.spindle_inertia == a.spindle_inertia and b.spindle.torque == a.spindle.torque == 7.0
    da, db = a.to_dict(), b.to_dict()
    for d in (da, db):
        d.pop("file"), d.pop("urdf")
    assert da == db


def test_closed_form_ik_with_continuous_joints_chooses_the_tool_rotation(tmp_path):
    """The built-in ur5 (closed-form IK) on a URDF whose base and wrist 3 are continuous, with
    tool_rotation = "free": the rotation search keeps no margin on joints without a range (it
    found every angle infeasible when it took their mid-range, -inf + inf); the pocket compiles clean."""
    from ik.registry import DATA as BUILTIN

    urdf = (BUILTIN / "ur5.urdf").read_text()
    for name in ("shoulder_pan_joint", "wrist_3_joint"):
        old = f'<joint name="{name}" type="revolute">'
        assert old in urdf
        urdf = urdf.replace(old, f'<joint name="{name}" type="continuous">')
    (tmp_path / "ur5c.urdf").write_text(urdf)
    toml = (BUILTIN / "ur5.toml").read_text().replace('urdf = "ur5.urdf"', 'urdf = "ur5c.urdf"')
    (tmp_path / "ur5c.toml").write_text(toml.replace('tool_rotation = "fixed"', 'tool_rotation = "free"'))
    m = ik.load_machine(tmp_path / "ur5c.toml")
    assert m.kin.continuous.tolist() == [True, False, False, False, False, True] and m.chooses_tool_rotation
    c = nctraj.compile(Path(__file__).resolve().parents[2] / "samples" / "square_pocket.nc", m, topp_bound=False)
    assert not c.report.violations
