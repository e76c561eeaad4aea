"""Adaptive computed torque (Prop. 5): computed torque on estimated inertia parameters π̂,
updated by the regressor so that a payload the model lacks is learned on line.

    τ = M̂(θ)(θ̈_d + K_v ė + K_p e) + Ĉ(θ,θ̇)θ̇ + N̂(θ)        (= Yπ̂ + M̂(ë + K_v ė + K_p e))
    dπ̂/dt = Γ⁻¹ Yᵀ(θ,θ̇,θ̈) M̂⁻¹(θ) Bᵀ P [e; ė]

Y is pinocchio's joint torque regressor (τ = Yπ, 10 parameters per body:
m, m·c, the inertia about the joint origin).  The estimated parameters are the
10 of the body carrying the tool (where a payload lands); the other bodies keep
their nominal values.  P solves the Lyapunov equation PA + AᵀP = -2I for
A = [[0, I], [-K_p, -K_v]]; with diagonal gains it decouples per joint and
BᵀP[e; ė] = e/k_p + (1 + 1/k_p) ė / k_v.  θ̈ in Y is the backward difference of
the measured θ̇, so each update uses the previous period's state and error.
"""
from __future__ import annotations

import numpy as np

from servo.gains import diagonal

PARAMETER_NAMES = ("m", "mc_x", "mc_y", "mc_z", "I_xx", "I_xy", "I_yy", "I_xz", "I_yz", "I_zz")


def lyapunov_rows(kp: np.ndarray, kv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Diagonals (P21, P22) of P solving PA + AᵀP = -2I for A = [[0, I], [-diag kp, -diag kv]]."""
    return 1.0 / kp, (1.0 + 1.0 / kp) / kv


class AdaptiveComputedTorque:
    """Prop. 5 with the tool body's parameters adapted; ``gamma`` is Γ⁻¹ (scalar or (10,))."""

    gain_units = "acceleration"

    def __init__(self, model, tool_frame: int, kp, kv, gamma=1.0):
        import pinocchio as pin

        self.model = pin.Model(model)  # own copy: its tool-body inertia is the estimate
        self.data = self.model.createData()
        n = self.model.nv
        self.kp = diagonal(kp, n, "K_p")
        self.kv = diagonal(kv, n, "K_v")
        self.gamma = diagonal(gamma, len(PARAMETER_NAMES), "adaptation gain")
        self.body = self.model.frames[tool_frame].parentJoint
        self.columns = slice(10 * (self.body - 1), 10 * self.body)
        self.p21, self.p22 = lyapunov_rows(self.kp, self.kv)
        self.estimates = np.array(self.model.inertias[self.body].toDynamicParameters())
        self._previous = None  # (t, q, θ̇, M̂⁻¹BᵀPx) of the last period

    @property
    def estimate_names(self) -> tuple[str, ...]:
        joint = self.model.names[self.body]
        return tuple(f"{joint}.{p}" for p in PARAMETER_NAMES)

    def true_parameters(self, plant_model) -> np.ndarray:
        """The plant's values of the estimated parameters (for reports and tests)."""
        return np.array(plant_model.inertias[self.body].toDynamicParameters())

    def _adapt(self, t, qd):
        import pinocchio as pin

        t0, q0, qd0, s0 = self._previous
        if t <= t0:
            return
        qdd = (qd - qd0) / (t - t0)
        Y = pin.computeJointTorqueRegressor(self.model, self.data, q0, qd0, qdd)[:, self.columns]
        self.estimates = self.estimates + (t - t0) * self.gamma * (Y.T @ s0)
        self.model.inertias[self.body] = pin.Inertia.FromDynamicParameters(self.estimates)

    def torque(self, t, q, qd, ref):
        import pinocchio as pin

        if self._previous is not None:
            self._adapt(t, qd)
        qr, vr, ar = ref
        e, ed = qr - q, vr - qd
        m, d = self.model, self.data
        tau = pin.rnea(m, d, q, qd, ar + self.kv * ed + self.kp * e)
        s = pin.computeMinverse(m, d, q) @ (self.p21 * e + self.p22 * ed)
        self._previous = (t, q, qd, s)
        return tau
