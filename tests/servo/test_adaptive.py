"""Adaptive computed torque (Prop. 5) on the UR5 with a payload its model lacks."""
import numpy as np
import pinocchio as pin
import pytest
from scipy.linalg import solve_continuous_lyapunov

from planner.trajectory import Trajectory
from servo import AdaptiveComputedTorque, ComputedTorque
from servo.adaptive import lyapunov_rows, point_mass_parameters
from sim.plant import Plant, with_payload
from sim.simulate import simulate

PAYLOAD = 2.0


@pytest.fixture(scope="module")
def ur5():
    import ik

    machine = ik.load_machine("ur5")
    model, tool = machine.dynamics()
    return machine, model, tool


@pytest.fixture(scope="module")
def runs(ur5, kit):
    machine, model, tool = ur5
    quintic = kit.quintic
    q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
    q1 = q0 + np.array([0.8, 0.5, -0.6, 0.5, 0.5, 0.5])
    traj = Trajectory.concatenate([quintic(q0, q1, 1.5), quintic(q1, q0, 1.5)])
    plant = Plant.build(model, tool, payload=PAYLOAD, torque_limit=machine.limits.torque)
    kp, kv = 400.0, 40.0
    adaptive = AdaptiveComputedTorque(model, tool, kp, kv)
    return {"ct": simulate(plant, ComputedTorque(model, kp, kv), traj, 1000.0),
            "adaptive": simulate(plant, adaptive, traj, 1000.0), "ctrl": adaptive, "kp": kp, "kv": kv, "traj": traj}


def test_lyapunov_solution_matches_scipy():
    kp, kv = np.array([400.0, 9.0, 100.0]), np.array([40.0, 2.0, 30.0])
    p21, p22 = lyapunov_rows(kp, kv)
    for j in range(3):
        A = np.array([[0.0, 1.0], [-kp[j], -kv[j]]])
        P = solve_continuous_lyapunov(A.T, -2.0 * np.eye(2))   # AᵀP + PA = -2I
        assert np.allclose([P[1, 0], P[1, 1]], [p21[j], p22[j]])


def test_payload_direction_is_a_point_mass_in_the_regressor(ur5):
    # Y φ m = the torque the payload adds: rnea(heavy) - rnea(nominal).
    _, model, tool = ur5
    body = model.frames[tool].parentJoint
    rng = np.random.default_rng(11)
    q, v, a = rng.uniform(-1, 1, (3, 6))
    Y = pin.computeJointTorqueRegressor(model, model.createData(), q, v, a)[:, 10 * (body - 1):10 * body]
    heavy = with_payload(model, tool, 1.7)
    extra = pin.rnea(heavy, heavy.createData(), q, v, a) - pin.rnea(model, model.createData(), q, v, a)
    assert np.allclose(Y @ point_mass_parameters(model, tool) * 1.7, extra, atol=1e-9)


def test_adaptive_tracks_better_than_computed_torque_with_the_same_wrong_model(runs):
    rms = {k: np.sqrt(np.mean(runs[k].error[1500:] ** 2)) for k in ("ct", "adaptive")}
    assert rms["adaptive"] < 0.1 * rms["ct"]


def test_estimate_moves_toward_the_truth_and_never_away(runs):
    r = runs["adaptive"]
    assert r.estimate_names == ("payload_mass",) and np.allclose(r.estimate_truth, [PAYLOAD])
    gap = np.abs(r.estimates[:, 0] - PAYLOAD)
    assert gap[0] == PAYLOAD
    assert gap[-1] < 0.1 * PAYLOAD
    # V = ½xᵀPx + ½π̃ᵀΓπ̃ is non-increasing and x(0) = 0, so |π̃(t)| ≤ |π̃(0)| throughout.
    assert gap.max() <= PAYLOAD * (1 + 1e-3)


def lyapunov(r, kp, kv, gamma):
    """V = ½xᵀPx + ½π̃ᵀΓπ̃ with x = (e, ė) and PA + AᵀP = -2I."""
    p21, p22 = lyapunov_rows(np.full(6, kp), np.full(6, kv))
    p11 = kp * p22 + kv / kp
    e, ed = r.error, r.qd_ref - r.qd
    return 0.5 * np.sum(p11 * e * e + 2 * p21 * e * ed + p22 * ed * ed, axis=1) \
        + 0.5 * (r.estimates[:, 0] - PAYLOAD) ** 2 / gamma


def test_adaptive_lyapunov_function_never_increases_up_to_the_servo_period(runs, ur5):
    # V̇ = -xᵀx ≤ 0 in continuous time.  The digital law updates π̂ from the previous period,
    # so V rises by O(h^1.5) in the first milliseconds: 1.3 % at 1 kHz, 0.4 % at 2 kHz.
    kp, kv, gamma = runs["kp"], runs["kv"], runs["ctrl"].gamma
    V = lyapunov(runs["adaptive"], kp, kv, gamma)
    overshoot = V.max() / V[0] - 1
    assert overshoot < 0.02 and V[-1] < 0.05 * V[0]
    machine, model, tool = ur5
    plant = Plant.build(model, tool, payload=PAYLOAD, torque_limit=machine.limits.torque)
    fine = simulate(plant, AdaptiveComputedTorque(model, tool, kp, kv), runs["traj"], 2000.0)
    V2 = lyapunov(fine, kp, kv, gamma)
    assert V2.max() / V2[0] - 1 < 0.5 * overshoot
