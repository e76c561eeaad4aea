"""Workspace laws: J̇ and the workspace dynamics against their definitions; workspace PD regulation."""
import numpy as np
import pinocchio as pin
import pytest

from servo import AugmentedWorkspacePD, WorkspacePD, make_controller
from servo.workspace import ToolTask
from sim.plant import Plant
from sim.simulate import simulate


def test_jacobian_rate_matches_finite_differences(kit):
    model, tool = kit.sample_arm()
    task = ToolTask(model, tool)
    rng = np.random.default_rng(3)
    q, qd = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
    _, Jdot, _ = task.jacobian_and_rate(q, qd)
    h = 1e-6
    numeric = (task.jacobian(q + h * qd)[0] - task.jacobian(q - h * qd)[0]) / (2 * h)
    assert np.allclose(Jdot, numeric, atol=1e-7)


def test_augmented_workspace_feedforward_is_the_notes_workspace_dynamics(kit):
    # Jᵀ(M̃ẍ_d + C̃ẋ_d + Ñ) with M̃ = J⁻ᵀMJ⁻¹, C̃ = J⁻ᵀ(CJ⁻¹ + M d/dt J⁻¹), Ñ = J⁻ᵀN built literally,
    # d/dt J⁻¹ by central differences along θ̇.  On the reference (zero error) the law is exactly that.
    model, tool = kit.sample_arm()
    data = model.createData()
    task = ToolTask(model, tool)
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
    J, Jdot, _ = task.jacobian_and_rate(q, qd)
    Jinv = np.linalg.inv(J)
    h = 1e-6
    dJinv = (np.linalg.inv(task.jacobian(q + h * qd)[0]) - np.linalg.inv(task.jacobian(q - h * qd)[0])) / (2 * h)
    M = pin.crba(model, data, q)
    C = pin.computeCoriolisMatrix(model, data, q, qd)
    N = pin.computeGeneralizedGravity(model, data, q)
    Mt, Ct, Nt = Jinv.T @ M @ Jinv, Jinv.T @ (C @ Jinv + M @ dJinv), Jinv.T @ N
    xd, xdd = J @ qd, J @ qdd + Jdot @ qd
    expected = J.T @ (Mt @ xdd + Ct @ xd + Nt)
    ctrl = AugmentedWorkspacePD(model, tool, kp=1.0, kv=1.0)
    assert np.allclose(ctrl.torque(0.0, q, qd, (q, qd, qdd)), expected, rtol=1e-6, atol=1e-6)
    # and on the reference it equals the plant's inverse dynamics (θ̈ = θ̈_d)
    assert np.allclose(expected, pin.rnea(model, data, q, qd, qdd), atol=1e-6)


def test_workspace_matrices_have_the_notes_structure(kit):
    # Property 1: M̃ symmetric positive definite and dM̃/dt - 2C̃ skew-symmetric.
    model, tool = kit.sample_arm()
    data = model.createData()
    task = ToolTask(model, tool)
    rng = np.random.default_rng(7)
    q, qd = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
    h = 1e-6

    def Mt(q):
        Jinv = np.linalg.inv(task.jacobian(q)[0])
        return Jinv.T @ pin.crba(model, data, q) @ Jinv

    Jinv = np.linalg.inv(task.jacobian(q)[0])
    dJinv = (np.linalg.inv(task.jacobian(q + h * qd)[0]) - np.linalg.inv(task.jacobian(q - h * qd)[0])) / (2 * h)
    Ct = Jinv.T @ (pin.computeCoriolisMatrix(model, data, q, qd) @ Jinv + pin.crba(model, data, q) @ dJinv)
    S = (Mt(q + h * qd) - Mt(q - h * qd)) / (2 * h) - 2 * Ct
    assert np.allclose(Mt(q), Mt(q).T) and np.all(np.linalg.eigvalsh(Mt(q)) > 0)
    assert np.allclose(S, -S.T, atol=1e-5 * np.abs(S).max())


@pytest.mark.parametrize("law", ["workspace-pd", "augmented-workspace-pd"])
def test_workspace_pd_converges_to_the_goal_pose(kit, law):
    # τ = Jᵀ(K_v ė_x + K_p e_x) regulates the tool to x_d (no gravity in the law, none in the plant).
    model, tool = kit.sample_arm(gravity=False)
    goal = kit.q0_6
    start = goal + np.array([0.15, -0.1, 0.12, 0.2, -0.15, 0.1])
    ctrl = make_controller(law, model, tool, goal, bandwidth=8.0)
    r = simulate(Plant.build(model, tool), ctrl, kit.hold(goal, 4.0), 1000.0, q0=start)
    task = ToolTask(model, tool)
    x_goal = task.jacobian(goal)[1].copy()
    errors = [np.linalg.norm(task.error(x_goal, task.jacobian(q)[1])) for q in (r.q[0], r.q[-1])]
    assert errors[-1] < 1e-4 * errors[0]


def test_planar_workspace_pd_converges_to_x_d(kit):
    # Position-only task on the 2R arm (rows x, z), gravity-free.
    model, tool = kit.planar_2r(gravity=False)
    goal = np.array([0.6, -1.1])
    ctrl = WorkspacePD(model, tool, kp=60.0, kv=8.0, rows=(0, 2))
    r = simulate(Plant.build(model, tool), ctrl, kit.hold(goal, 5.0), 1000.0, q0=np.array([-0.2, -0.3]))
    tip = Plant.build(model, tool).tool_positions(np.vstack([goal, r.q[-1]]))
    assert np.linalg.norm(tip[1] - tip[0]) < 1e-5


def test_augmented_workspace_pd_tracks_with_an_exact_model(kit):
    # With M̃, C̃, Ñ exact the closed loop is M̃ë_x + C̃ė_x + K_vė_x + K_pe_x = 0: starting on the
    # reference the tool stays on it while plain workspace PD (no gravity model) sags.
    model, tool = kit.planar_2r()
    traj = kit.quintic([0.3, -0.9], [-0.4, -1.6], 1.5)
    plant = Plant.build(model, tool)
    errs = {}
    for cls in (WorkspacePD, AugmentedWorkspacePD):
        r = simulate(plant, cls(model, tool, kp=400.0, kv=40.0, rows=(0, 2)), traj, 1000.0)
        errs[cls] = np.abs(plant.tool_positions(r.q) - plant.tool_positions(r.q_ref)).max()
    print(errs)
    assert errs[AugmentedWorkspacePD] < 0.01 * errs[WorkspacePD]


def test_task_rows_must_make_a_square_jacobian(kit):
    model, tool = kit.planar_2r()
    with pytest.raises(ValueError, match="task rows"):
        WorkspacePD(model, tool, 1.0, 1.0)
    with pytest.raises(ValueError, match="2 distinct task rows"):
        WorkspacePD(model, tool, 1.0, 1.0, rows=(0, 1, 2))
