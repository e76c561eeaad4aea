"""The servo loop: a controller at the servo rate driving the plant through the reference.

Each servo period the (optionally quantised) encoders are read, the controller
computes τ, the drive saturates it, and the plant integrates
M(θ)θ̈ + C(θ,θ̇)θ̇ + N(θ) = τ - τ_f over the period with τ held (zero-order hold),
which is what a digital servo does.  Friction acts implicitly after each step
(Plant.friction_step).  Integrators, all on pinocchio's ABA:

- ``midpoint`` (default): explicit midpoint rule, two ABA per step, second
  order.  At 1 kHz it reproduces the held-torque plant (RK4 with sub-steps)
  to ~1e-7 rad on a 6-axis arm.
- ``euler``: semi-implicit Euler, one ABA per step, first order: ~1.4x faster,
  but at 1 kHz it misstates a computed-torque tracking error by up to 5x and
  lets the free UR5's energy drift ~15 J in 10 s.  For quick looks at long programs.
- ``rk4``: classic Runge-Kutta, four ABA per step, for accuracy checks.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.trajectory import Trajectory
from sim.plant import Plant

INTEGRATORS = ("midpoint", "euler", "rk4")
DIVERGENCE_CHECK = 64  # periods between checks that the loop has not blown up
DIVERGED_SPEED = 1e6  # rad/s or m/s: a joint this fast (or not finite) means the loop diverged


@dataclass(frozen=True)
class SimResult:
    """Sampled run of the servo loop, one row per servo period.

    t: (N,) times.  q, qd: (N, n) plant state at t.  q_ref, qd_ref, qdd_ref:
    (N, n) reference.  tau_cmd: (N, n) torque the controller asked for; tau:
    (N, n) torque applied after saturation.  line: (N,) G-code line of the
    reference piece.  estimates: (N, p) the adaptive controller's parameter
    estimates after each period (None for other laws), estimate_names their
    names and estimate_truth the plant's true values.  diverged_at: when the
    loop blew up (a joint faster than DIVERGED_SPEED or not finite), the last
    time before that, where the run is cut; None if it did not.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    tau_cmd: np.ndarray
    tau: np.ndarray
    line: np.ndarray
    estimates: np.ndarray | None = None
    estimate_names: tuple[str, ...] = ()
    estimate_truth: np.ndarray | None = None
    diverged_at: float | None = None

    @property
    def error(self) -> np.ndarray:
        """Joint tracking error e = θ_d - θ, (N, n)."""
        return self.q_ref - self.q


def reference(trajectory: Trajectory, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """θ_d, θ̇_d, θ̈_d at times ``t``; after the end the reference holds the final position at rest."""
    tc = np.clip(t, trajectory.start_time, trajectory.breaks[-1])
    q, qd, qdd = (trajectory.evaluate(tc, k) for k in range(3))
    after = t > trajectory.breaks[-1]
    qd[after] = 0.0
    qdd[after] = 0.0
    return q, qd, qdd


def _acceleration(plant: Plant, data):
    """θ̈ = ABA(θ, θ̇, τ): the plant's rigid-body forward dynamics (friction is applied per step)."""
    import pinocchio as pin

    aba, model = pin.aba, plant.model
    return lambda q, qd, tau: aba(model, data, q, qd, tau)


def _euler(f, dt):
    def step(q, qd, tau):
        qd = qd + dt * f(q, qd, tau)
        return q + dt * qd, qd
    return step


def _midpoint(f, dt):
    half = 0.5 * dt

    def step(q, qd, tau):
        vm = qd + half * f(q, qd, tau)
        return q + dt * vm, qd + dt * f(q + half * qd, vm, tau)
    return step


def _rk4(f, dt):
    half, sixth = 0.5 * dt, dt / 6.0

    def step(q, qd, tau):
        k1v = f(q, qd, tau)
        k2q = qd + half * k1v
        k2v = f(q + half * qd, k2q, tau)
        k3q = qd + half * k2v
        k3v = f(q + half * k2q, k3q, tau)
        k4q = qd + dt * k3v
        k4v = f(q + dt * k3q, k4q, tau)
        return q + sixth * (qd + 2 * k2q + 2 * k3q + k4q), qd + sixth * (k1v + 2 * k2v + 2 * k3v + k4v)
    return step


INTEGRATOR_STEPS = {"midpoint": _midpoint, "euler": _euler, "rk4": _rk4}


def _stepper(plant: Plant, data, dt: float, integrator: str, substeps: int):
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {', '.join(INTEGRATORS)}, got {integrator!r}")
    if substeps < 1:
        raise ValueError("substeps must be >= 1")
    h = dt / substeps
    one = INTEGRATOR_STEPS[integrator](_acceleration(plant, data), h)
    if plant.has_friction:
        smooth, friction_step = one, plant.friction_step

        def one(q, qd, tau):
            q, qd = smooth(q, qd, tau)
            return q, friction_step(data, q, qd, h)
    if substeps == 1:
        return one

    def step(q, qd, tau):
        for _ in range(substeps):
            q, qd = one(q, qd, tau)
        return q, qd
    return step


def simulate(plant: Plant, controller, trajectory: Trajectory, rate: float, *,
             duration: float | None = None, q0=None, qd0=None, integrator: str = "midpoint",
             substeps: int = 1, encoder_resolution=None) -> SimResult:
    """Run ``controller`` on ``plant`` tracking ``trajectory`` at ``rate`` Hz.

    duration: simulated time (default: the trajectory's; longer holds the end).
    q0, qd0: initial plant state (default: the reference's).
    encoder_resolution: one encoder count in joint units (scalar or per joint,
    see Plant.encoder_resolution); the controller then sees quantised positions
    and velocities from their backward difference, as a drive without a
    tachometer does.
    """
    if rate <= 0:
        raise ValueError("rate must be positive")
    dt = 1.0 / rate
    duration = trajectory.duration if duration is None else float(duration)
    steps = int(np.floor(duration * rate + 1e-9)) + 1
    t = trajectory.start_time + dt * np.arange(steps)
    q_ref, qd_ref, qdd_ref = reference(trajectory, t)
    n = plant.n
    if q_ref.shape[1] != n:
        raise ValueError(f"trajectory has {q_ref.shape[1]} joints, the machine {n}")
    q = np.array(q_ref[0] if q0 is None else q0, dtype=float)
    qd = np.array(qd_ref[0] if qd0 is None else qd0, dtype=float)

    data = plant.model.createData()
    step = _stepper(plant, data, dt, integrator, substeps)
    torque = controller.torque
    records = getattr(controller, "estimates", None) is not None
    out_q = np.empty((steps, n))
    out_qd = np.empty((steps, n))
    out_tau = np.empty((steps, n))
    out_est = np.empty((steps, len(controller.estimates))) if records else None
    lo, hi = -plant.torque_limit, plant.torque_limit
    clip = plant.saturates
    res = None if encoder_resolution is None else np.broadcast_to(
        np.asarray(encoder_resolution, float), (n,)).copy()
    q_seen_prev = None
    diverged_at = None

    with np.errstate(over="ignore", invalid="ignore"):  # divergence is reported, not warned
        for k, (tk, ref) in enumerate(zip(t.tolist(), zip(q_ref, qd_ref, qdd_ref))):
            out_q[k] = q
            out_qd[k] = qd
            if res is None:
                tau = torque(tk, q, qd, ref)
            else:
                q_seen = np.round(q / res) * res
                qd_seen = qd if q_seen_prev is None else (q_seen - q_seen_prev) * rate
                q_seen_prev = q_seen
                tau = torque(tk, q_seen, qd_seen, ref)
            out_tau[k] = tau
            if records:
                out_est[k] = controller.estimates
            if clip:
                tau = np.minimum(np.maximum(tau, lo), hi)
            q, qd = step(q, qd, tau)
            if k % DIVERGENCE_CHECK == 0 and not np.abs(qd).max() < DIVERGED_SPEED:   # also catches nan
                fine = np.abs(out_qd[:k + 1]).max(axis=1) < DIVERGED_SPEED
                fine &= np.all(np.isfinite(out_q[:k + 1]) & np.isfinite(out_tau[:k + 1]), axis=1)
                steps = max(1, int(np.argmin(fine)) if not fine.all() else k + 1)
                diverged_at = float(t[steps - 1])
                break

    t, q_ref, qd_ref, qdd_ref = t[:steps], q_ref[:steps], qd_ref[:steps], qdd_ref[:steps]
    out_q, out_qd, out_tau = out_q[:steps], out_qd[:steps], out_tau[:steps]
    out_est = None if out_est is None else out_est[:steps]
    applied = np.clip(out_tau, lo, hi) if clip else out_tau
    names, truth = (), None
    if records:
        names = tuple(controller.estimate_names)
        truth = controller.true_parameters(plant.model)
    return SimResult(t, out_q, out_qd, q_ref, qd_ref, qdd_ref, out_tau, applied,
                     trajectory.line_at(t), out_est, names, truth, diverged_at)
