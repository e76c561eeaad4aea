"""Joint-space laws against the notes' theorems: Prop. 3 (Lyapunov), errata 6 (closed form), Prop. 4."""
import numpy as np
import pinocchio as pin
import pytest

from servo import AugmentedPD, ComputedTorque, PD, PDGravity, make_controller
from sim.plant import Plant
from sim.simulate import simulate


def lyapunov(model, r, kp, moving=False):
    """V = ½ ėᵀMė + ½ eᵀK_p e along a run (ė = -θ̇ when θ_d is constant)."""
    data = model.createData()
    e = r.error
    ed = (r.qd_ref - r.qd) if moving else -r.qd
    return np.array([0.5 * b @ pin.crba(model, data, q) @ b + 0.5 * a @ (kp * a)
                     for q, a, b in zip(r.q, e, ed)])


@pytest.mark.parametrize("arm,law", [("2r", "pd"), ("2r", "pd-gravity"), ("6", "pd-gravity")])
def test_pd_regulation_lyapunov_never_increases(kit, arm, law):
    # Prop. 3: V = ½θ̇ᵀMθ̇ + ½eᵀK_pe has V̇ = -θ̇ᵀK_vθ̇ ≤ 0 (gravity absent or cancelled).
    model, tool = kit.planar_2r(gravity=law != "pd") if arm == "2r" else kit.sample_arm()
    n = model.nv
    qd_goal = np.linspace(0.3, -0.4, n)
    inertia = np.diag(pin.crba(model, model.createData(), qd_goal))
    kp, kv = inertia * np.linspace(16.0, 9.0, n), inertia * np.linspace(4.0, 2.0, n)
    ctrl = (PD if law == "pd" else PDGravity)(model, kp, kv)
    r = simulate(Plant.build(model, tool), ctrl, kit.hold(qd_goal, 6.0), 1000.0,
                 q0=np.zeros(n), integrator="rk4")
    V = lyapunov(model, r, kp)
    assert np.all(np.diff(V) <= 1e-6 * V[0])     # ZOH + RK4 at 1 kHz: increments below 1 ppm of V(0)
    assert V[-1] < 0.05 * V[0]                   # and it really decays (Lasalle: θ → θ_d)
    assert np.abs(r.error[-1]).max() < 0.05 * np.abs(qd_goal).max()


def closed_form(e0, ed0, kp, kv, t):
    """Solution of ë + k_v ė + k_p e = 0 per coordinate (complex roots, repeated root handled)."""
    out = np.empty((t.size, e0.size))
    for j in range(e0.size):
        disc = kv[j] ** 2 - 4 * kp[j]
        if abs(disc) < 1e-12:
            r = -kv[j] / 2
            out[:, j] = (e0[j] + (ed0[j] - r * e0[j]) * t) * np.exp(r * t)
            continue
        r1 = (-kv[j] + np.sqrt(complex(disc))) / 2
        r2 = (-kv[j] - np.sqrt(complex(disc))) / 2
        c2 = (ed0[j] - r1 * e0[j]) / (r2 - r1)
        c1 = e0[j] - c2
        out[:, j] = (c1 * np.exp(r1 * t) + c2 * np.exp(r2 * t)).real
    return out


def test_computed_torque_error_follows_the_linear_closed_loop(kit):
    # Errata 6 with the exact model: ë + K_v ė + K_p e = 0 whatever the arm does.
    model, tool = kit.sample_arm()
    kp = np.array([100.0, 400.0, 225.0, 100.0, 400.0, 64.0])
    kv = np.array([20.0, 16.0, 30.0, 8.0, 40.0, 16.0])   # critical, under- and over-damped
    traj = kit.quintic(kit.q0_6, kit.q1_6, 1.5)
    e0 = np.array([0.05, -0.04, 0.03, 0.06, -0.02, 0.04])
    ed0 = np.array([0.0, 0.2, -0.1, 0.0, 0.1, 0.0])
    r = simulate(Plant.build(model, tool), ComputedTorque(model, kp, kv), traj, 1000.0,
                 q0=kit.q0_6 - e0, qd0=-ed0, integrator="rk4")
    exact = closed_form(e0, ed0, kp, kv, r.t - r.t[0])
    assert np.abs(r.error - exact).max() < 0.01 * np.abs(e0).max()   # measured 0.4 %
    # the same run with a coarse servo (ZOH error grows with the period) is visibly worse
    coarse = simulate(Plant.build(model, tool), ComputedTorque(model, kp, kv), traj, 100.0,
                      q0=kit.q0_6 - e0, qd0=-ed0, integrator="rk4", substeps=10)
    exact_c = closed_form(e0, ed0, kp, kv, coarse.t - coarse.t[0])
    assert np.abs(coarse.error - exact_c).max() > 3 * np.abs(r.error - exact).max()


def test_augmented_pd_tracking_lyapunov_never_increases(kit):
    # Prop. 4 / errata 7: closed loop M ë + C ė + K_v ė + K_p e = 0, so
    # V = ½ėᵀMė + ½eᵀK_pe has V̇ = -ėᵀK_vė ≤ 0 while tracking a moving θ_d.
    model, tool = kit.sample_arm()
    inertia = np.diag(pin.crba(model, model.createData(), kit.q0_6))
    kp, kv = 25.0 * inertia, 10.0 * inertia
    r = simulate(Plant.build(model, tool), AugmentedPD(model, kp, kv), kit.quintic(kit.q0_6, kit.q1_6, 2.0),
                 1000.0, duration=3.0, q0=kit.q0_6 + 0.1, integrator="rk4")
    V = lyapunov(model, r, kp, moving=True)
    assert np.all(np.diff(V) <= 1e-5 * V[0])
    assert V[-1] < 0.05 * V[0]


@pytest.mark.parametrize("better", ["augmented-pd", "computed-torque"])
def test_model_based_laws_track_better_than_pd(kit, better):
    model, tool = kit.sample_arm()
    traj = kit.quintic(kit.q0_6, kit.q1_6, 1.5)
    plant = Plant.build(model, tool)

    def rms(name):
        r = simulate(plant, make_controller(name, model, tool, kit.q0_6), traj, 1000.0)
        return np.sqrt(np.mean(r.error ** 2))

    assert rms(better) < 0.1 * rms("pd-gravity") < rms("pd")


def test_computed_torque_feedforward_gives_the_textbook_law(kit):
    # ComputedTorque precomputes θ̈_d + K_v θ̇_d + K_p θ_d for the run (its ``references``) and
    # per period subtracts the feedback; τ must be M(θ)(θ̈_d + K_v ė + K_p e) + C(θ,θ̇)θ̇ + N(θ).
    model, _ = kit.sample_arm()
    kp, kv = np.linspace(100.0, 400.0, 6), np.linspace(20.0, 40.0, 6)
    ct = ComputedTorque(model, kp, kv)
    rng = np.random.default_rng(7)
    q_ref, qd_ref, qdd_ref = rng.normal(size=(3, 5, 6))
    q, qd = q_ref + 0.1 * rng.normal(size=(5, 6)), qd_ref + 0.3 * rng.normal(size=(5, 6))
    data = model.createData()
    for k, ref in enumerate(ct.references(q_ref, qd_ref, qdd_ref)):
        M = pin.crba(model, data, q[k])
        M = np.triu(M) + np.triu(M, 1).T
        C = pin.computeCoriolisMatrix(model, data, q[k], qd[k])
        N = pin.computeGeneralizedGravity(model, data, q[k])
        u = qdd_ref[k] + kv * (qd_ref[k] - qd[k]) + kp * (q_ref[k] - q[k])
        assert np.allclose(ct.torque(0.0, q[k], qd[k], ref), M @ u + C @ qd[k] + N, rtol=1e-10, atol=1e-9)
