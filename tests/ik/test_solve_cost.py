"""The shortcuts of Machine.solve change no result: the predicted joint steps are skipped only where
no step can be a jump, and the positions-only solve gives the same q and refuses the same points."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import ik
import ik.consistency
import ik.machine

from ik.consistency import JUMP_FLOOR, check_jumps, may_jump
from ik.errors import PointError
from ik.inverse_jacobian import rates_and_steps
from ikcheck import line_path, rotary_words, via_points
from planner.topp import topp_bound


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 30), st.integers(1, 7), st.floats(0.0, 2 * JUMP_FLOOR), st.integers(0, 2 ** 32 - 1))
def test_check_jumps_finds_nothing_where_may_jump_says_no(k, n, scale, seed):
    rng = np.random.default_rng(seed)
    q = np.cumsum(rng.uniform(-scale, scale, (k, n)), axis=0)
    predicted = np.abs(rng.normal(0.0, 1e-3, (k - 1, n))) * rng.integers(0, 2, (k - 1, n))
    try:
        check_jumps(q, predicted, np.ones(k), [f"j{i}" for i in range(n)])
        raised = False
    except PointError:
        raised = True
    assert not raised or may_jump(q)
    if not may_jump(q):
        assert np.abs(np.diff(q, axis=0)).max() <= JUMP_FLOOR


@pytest.mark.parametrize("m_", [3, 6])
def test_rates_without_steps_are_the_same_bits(m_):
    rng = np.random.default_rng(m_)
    k = 300
    J = rng.normal(size=(k, m_, m_))
    J[::7, :, 0] *= 1e-4  # some near-singular: the damped branch
    V, dx = rng.normal(size=(k, m_)), rng.normal(size=(k - 1, m_))
    dq, sigma, steps = rates_and_steps(J, V, dx)
    dq2, sigma2, none = rates_and_steps(J, V, dx, steps=False)
    assert none is None and steps.shape == (k - 1, m_)
    np.testing.assert_array_equal(dq2, dq)
    np.testing.assert_array_equal(sigma2, sigma)



def _raster(k=400):
    """A dense zig-zag over the sample box, with tangents, like CAM output."""
    rows = [line_path([0.0, 0.015 * i, 0.0], [0.12, 0.015 * i, 0.01], k // 8) for i in range(8)]
    pts = np.vstack([r if i % 2 == 0 else r[::-1] for i, r in enumerate(rows)])
    t = np.gradient(pts, axis=0)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    return via_points(pts, tangent=t)


def wrist_crossing(m, k=41):
    q = np.tile(m.home, (k, 1))
    q[:, 4] = np.linspace(0.3, -0.3, k)
    q[:, 3] += np.linspace(0.0, 0.2, k)
    T = m.tool_pose(q)
    return via_points(T[:, :3, 3], rotary=rotary_words(T[:, :3, :3], m.spec.tool_orientation),
                      line=np.arange(1, k + 1))


def _outcome(m, via, **kw):
    try:
        return m.solve(via, **kw)
    except ik.IKError as e:
        return (type(e), str(e), e.line)


@pytest.mark.parametrize("name", ["ur5", "mill3", "trunnion5", "head5bc", "scara", "panda"])
def test_positions_only_is_the_same_q_and_the_same_refusals(name):
    m = ik.load_machine(name)
    rng = np.random.default_rng(len(name))
    via = _raster(160 if name == "panda" else 400)
    cases = [via]
    far = via_points(np.vstack([via.position[:5], via.position[5:6] + [5.0, 0.0, 0.0], via.position[6:9]]))
    cases.append(far)  # out of reach at its sixth point
    noisy = via_points(via.position + rng.normal(0.0, 1e-4, via.position.shape), tangent=via.tangent)
    cases.append(noisy)
    if name == "ur5":
        cases += [wrist_crossing(m), via_points(line_path([0.0, 0.0, 0.0], [1.5, 0.0, 0.0], 30))]
    for case in cases:
        full, pos = _outcome(m, case), _outcome(m, case, rates=False)
        if isinstance(full, tuple):
            assert pos == full
        else:
            assert not isinstance(pos, tuple)
            np.testing.assert_array_equal(pos.q, full.q)
            if not np.isnan(pos.dq_ds).all():  # a step the jump check looks at: the full solve ran
                assert m.kin.never_singular is False and ik.consistency.may_jump(full.q)
                np.testing.assert_array_equal(pos.dq_ds, full.dq_ds)
            else:
                assert np.isnan(pos.sigma_min).all()


def test_positions_only_checks_a_jump_by_the_full_solve(monkeypatch):
    """Wherever the jump check could fire, the full solve runs: on the wrist crossing it is what
    refuses the path, whichever block the crossing falls in."""
    m = ik.load_machine("ur5")
    calls = []
    solve = ik.Machine.solve

    def counted(self, via, seed=None, **kw):
        calls.append(kw.get("rates", True))
        return solve(self, via, seed, **kw)

    monkeypatch.setattr(ik.Machine, "solve", counted)
    for block in (7, 65536):
        monkeypatch.setattr(ik.machine, "BLOCK", block)
        calls.clear()
        with pytest.raises(ik.IKError) as full:
            m.solve(wrist_crossing(m))
        with pytest.raises(ik.IKError) as pos:
            m.solve(wrist_crossing(m), rates=False)
        assert str(pos.value) == str(full.value) and pos.value.line == full.value.line
        assert calls == [True, False, True]


@pytest.mark.parametrize("name", ["ur5", "mill3"])
def test_the_topp_bound_of_the_positions_only_path_is_the_same(name):
    m = ik.load_machine(name)
    via = _raster(240)
    assert topp_bound(m.solve(via, rates=False), m.limits) == topp_bound(m.solve(via), m.limits)


@pytest.mark.parametrize("name", ["ur5", "mill3", "scara"])
@pytest.mark.parametrize("row", [[0.0, 0.0, 0.0], [-0.0, 0.0, -0.0], [0.3, -0.2, 1.1]])
def test_orientation_of_one_repeated_row_is_the_rowwise_formula(name, row):
    """A program without rotary words: the orientation and its rate are computed once for all
    rows, and equal the formula on every row (zero signs too: -0.0 words turn rot's signs)."""
    from ik.se3 import rot

    m = ik.load_machine(name)
    rng = np.random.default_rng(7)
    for k in (2, 5, 3000):
        words = np.tile(row, (k, 1))
        for rate in (np.zeros((k, 3)), np.tile(rng.normal(size=3), (k, 1)), rng.normal(size=(k, 3))):
            A, B, C = words.T
            R0 = rot(2, C) @ rot(1, B) @ rot(0, A) @ m.spec.tool_orientation
            Rz, Rzy = rot(2, C), rot(2, C) @ rot(1, B)
            w0 = np.array([0.0, 0.0, 1.0]) * rate[:, 2:3] + Rz[:, :, 1] * rate[:, 1:2] + Rzy[:, :, 0] * rate[:, 0:1]
            R, w = m.kin.orientation(words), m.kin.angular_rate(words, rate)
            for got, want in ((R, R0), (w, w0)):
                np.testing.assert_array_equal(got, want)
                assert np.array_equal(np.signbit(got), np.signbit(want))


def test_damped_pinv_of_regular_jacobians_is_the_gathered_inverse():
    """All regular: the inverse of the whole batch, the same bits as inverting the regular ones
    gathered into their own array (as it was done)."""
    from ik.inverse_jacobian import damped_pinv

    rng = np.random.default_rng(11)
    J = rng.normal(size=(500, 6, 6)) + 6 * np.eye(6)
    Jp, sigma = damped_pinv(J)
    assert (sigma > 0.02).all()
    gathered = np.empty_like(J)
    gathered[sigma > 0] = np.linalg.inv(J[sigma > 0])
    np.testing.assert_array_equal(Jp, gathered)


@pytest.mark.parametrize("name", ["ur5", "panda", "trunnion5", "scara"])
def test_jacobians_at_the_tcp_are_the_cross_product_formula(name):
    """Machine._at_tcp's written-out r x J_w is np.cross's, to the bit (zero signs too)."""
    m = ik.load_machine(name, tool="0.01,-0.02,0.15")
    rng = np.random.default_rng(3)
    for k in (1, 4, 700):
        q = m.home + 0.3 * rng.normal(size=(k, len(m.joint_names)))
        T, J = m.kin.fk_jacobian(q)
        r = np.einsum("kij,j->ki", T[:, :3, :3], m.spec.flange_T_tool[:3, 3])
        Jv = J[:, :3] - np.cross(r[:, :, None], J[:, 3:], axis=1)
        R = m.work_T_base[:3, :3]
        want = np.concatenate([R @ Jv, R @ J[:, 3:]], axis=1)
        got = m._at_tcp(T, J)
        np.testing.assert_array_equal(got, want)
        assert np.array_equal(np.signbit(got), np.signbit(want))
