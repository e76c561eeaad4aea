"""The servo loop's in-place steps against textbook steps."""
import numpy as np
import pinocchio as pin
import pytest

from planner.trajectory import Trajectory
from servo import make_controller
from sim.plant import Plant
from sim.simulate import INTEGRATORS, simulate


def textbook_step(integrator, f, q, qd, tau, h):
    """One step of ``integrator`` on θ̈ = f(θ, θ̇, τ), written as in a textbook (new arrays only)."""
    if integrator == "euler":
        qd = qd + h * f(q, qd, tau)
        return q + h * qd, qd
    if integrator == "midpoint":
        vm = qd + h / 2 * f(q, qd, tau)
        return q + h * vm, qd + h * f(q + h / 2 * qd, vm, tau)
    k = []
    for c in (0.0, 0.5, 0.5, 1.0):   # classic RK4 on x = (θ, θ̇), x' = (θ̇, θ̈)
        dq, dv = k[-1] if k else (0.0, 0.0)
        x, v = q + c * h * dq, qd + c * h * dv
        k.append((v, f(x, v, tau)))
    w = (1, 2, 2, 1)
    return (q + h / 6 * sum(wi * ki[0] for wi, ki in zip(w, k)),
            qd + h / 6 * sum(wi * ki[1] for wi, ki in zip(w, k)))


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("friction,substeps", [(False, 1), (True, 1), (True, 3)])
def test_loop_steps_equal_the_textbook_steps(integrator, friction, substeps):
    # The loop writes each step in place into the next record rows and calls ABA in pinocchio's
    # WORLD convention; replaying the applied torques through textbook steps on the default
    # (LOCAL) ABA must give the same states to rounding.  PD + gravity on a UR5 whose drives
    # saturate, with and without friction and sub-steps.
    import ik

    machine = ik.load_machine("ur5")
    model, tool = machine.dynamics()
    friction_args = dict(viscous=[2.0, 2.0, 1.0, 0.1, 0.1, 0.1], coulomb=0.05) if friction else {}
    plant = Plant.build(model, tool, torque_limit=0.3 * machine.limits.torque, **friction_args)
    q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
    goal = Trajectory(np.array([0.0, 0.3]), (q0 + 0.4)[None, None, :])
    r = simulate(plant, make_controller("pd-gravity", model, tool, q0, bandwidth=40.0), goal, 500.0, q0=q0,
                 integrator=integrator, substeps=substeps)
    assert np.any(r.tau != r.tau_cmd)                        # the drive did saturate

    data = model.createData()
    f = lambda q, qd, tau: pin.aba(plant.model, data, q, qd, tau)
    h = 1.0 / 500.0 / substeps
    worst = 0.0
    for k in range(len(r.t) - 1):        # each period from the recorded state (no drift of rounding)
        q, qd = r.q[k], r.qd[k]
        for _ in range(substeps):
            q, qd = textbook_step(integrator, f, q, qd, r.tau[k], h)
            if friction:
                qd = plant.friction_step(data, q, qd, h)
        worst = max(worst, np.abs(q - r.q[k + 1]).max(), np.abs(qd - r.qd[k + 1]).max())
    assert worst < 1e-12 and np.abs(r.qd).max() > 1.0        # rad, rad/s: to rounding, and moving


@pytest.mark.parametrize("hooks", [False, True])
def test_computed_torque_loop_equals_the_textbook_midpoint(hooks):
    # The default path (computed torque, midpoint, saturating drives) and the same with every
    # hook on: adaptive law (estimates recorded), a payload it lacks, encoders, friction.  The
    # states the loop records must be textbook midpoint steps of the torques it applied.
    import ik

    machine = ik.load_machine("ur5")
    model, tool = machine.dynamics()
    extra = dict(payload=2.0, viscous=[2.0, 2.0, 1.0, 0.1, 0.1, 0.1], coulomb=0.05) if hooks else {}
    plant = Plant.build(model, tool, torque_limit=0.3 * machine.limits.torque, **extra)
    q0 = np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0])
    goal = Trajectory(np.array([0.0, 0.3]), (q0 + 0.4)[None, None, :])
    law = make_controller("adaptive" if hooks else "computed-torque", model, tool, q0, bandwidth=40.0)
    r = simulate(plant, law, goal, 1000.0, q0=q0, encoder_resolution=plant.encoder_resolution(2 ** 20)
                 if hooks else None)
    assert np.any(r.tau != r.tau_cmd) and (r.estimates is not None) == hooks

    data = model.createData()
    f = lambda q, qd, tau: pin.aba(plant.model, data, q, qd, tau)
    worst = 0.0
    for k in range(len(r.t) - 1):
        q, qd = textbook_step("midpoint", f, r.q[k], r.qd[k], r.tau[k], 1e-3)
        if hooks:
            qd = plant.friction_step(data, q, qd, 1e-3)
        worst = max(worst, np.abs(q - r.q[k + 1]).max(), np.abs(qd - r.qd[k + 1]).max())
    assert worst < 1e-12 and np.abs(r.qd).max() > 1.0
