"""The plant and the servo loop: manipulator dynamics M(θ)θ̈ + C(θ,θ̇)θ̇ + N(θ) = τ via pinocchio,
driven by a servo.Controller at the servo rate; reports of tracking and contour error."""
from sim.plant import Plant, with_payload
from sim.simulate import INTEGRATORS, SimResult, simulate

__all__ = ["Plant", "with_payload", "INTEGRATORS", "SimResult", "simulate"]
