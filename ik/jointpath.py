"""What the IK stage hands the planner: joint positions and directions at every via point."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gcode.toolpath import ViaPoints


@dataclass(frozen=True)
class JointLimits:
    """Per-joint bounds in SI units (rad or m based); torque is nan where unknown."""

    position: np.ndarray  # (n, 2) lower, upper
    velocity: np.ndarray  # (n,)
    acceleration: np.ndarray  # (n,)
    jerk: np.ndarray  # (n,)
    torque: np.ndarray  # (n,) N·m or N; nan = unknown

    def __len__(self) -> int:
        return int(self.velocity.shape[0])


@dataclass(frozen=True)
class JointPath:
    """Joint positions at the via points and the joint direction of travel there.

    q: (m, n) joint positions.  dq_ds: (m, n) dθ/ds = J⁻¹ [t; ω] per metre of
    tool path (per radian for pure rotary moves), zero where the via point's
    tangent is zero.  sigma_min: (m,) smallest singular value of the Jacobian
    used (inf for machines that are never singular).  via: the via points solved.
    """

    joint_names: tuple[str, ...]
    q: np.ndarray
    dq_ds: np.ndarray
    sigma_min: np.ndarray
    via: ViaPoints

    def __len__(self) -> int:
        return int(self.q.shape[0])

    @property
    def line(self) -> np.ndarray:
        return self.via.line

    @property
    def qd(self) -> np.ndarray:
        """θ̇ = J⁻¹V at the programmed speed; nan rows inside rapids (no programmed speed)."""
        s = np.where(np.isfinite(self.via.speed), self.via.speed, np.nan)
        return self.dq_ds * s[:, None]
