"""Control laws of the notes, each a class with ``torque(t, q, qd, ref) -> tau``.

``ref`` is (θ_d, θ̇_d, θ̈_d) at time t; q, qd are the measured joint state.  A law
may define ``references(q_ref, qd_ref, qdd_ref)`` to turn the run's (N, n) reference
into the N per-period ``ref`` it wants instead (ComputedTorque: its feedforward).
``make_controller`` builds one by its CLI name with gains given or derived
from a bandwidth (servo.gains).
"""
from __future__ import annotations

from servo.adaptive import DEFAULT_GAMMA, AdaptiveComputedTorque
from servo.gains import DEFAULT_BANDWIDTH, from_bandwidth
from servo.joint import PD, AugmentedPD, ComputedTorque, PDGravity, joint_inertia_diagonal
from servo.workspace import AugmentedWorkspacePD, WorkspacePD, task_inertia

CONTROLLERS = {
    "pd": PD,
    "pd-gravity": PDGravity,
    "augmented-pd": AugmentedPD,
    "computed-torque": ComputedTorque,
    "workspace-pd": WorkspacePD,
    "augmented-workspace-pd": AugmentedWorkspacePD,
    "adaptive": AdaptiveComputedTorque,
}


def make_controller(name: str, model, tool_frame: int, q0, *, kp=None, kv=None,
                    bandwidth: float = DEFAULT_BANDWIDTH, rows=None, gamma=None):
    """The controller ``name`` on ``model`` (the controller's belief of the machine).

    Missing gains come from ``bandwidth`` (rad/s), scaled by the inertia the law
    drives at ``q0`` (servo.gains).  ``rows``: task rows of the workspace laws;
    ``gamma``: adaptation gain of ``adaptive`` (kg per unit of the update).
    """
    if name not in CONTROLLERS:
        raise ValueError(f"unknown controller {name!r}; choose one of {', '.join(CONTROLLERS)}")
    cls = CONTROLLERS[name]
    workspace = issubclass(cls, WorkspacePD)
    if kp is None or kv is None:
        if cls.gain_units == "acceleration":
            scale = None
        elif workspace:
            scale = task_inertia(model, tool_frame, q0, rows)
        else:
            scale = joint_inertia_diagonal(model, q0)
        dkp, dkv = from_bandwidth(bandwidth, scale, model.nv)
        kp = dkp if kp is None else kp
        kv = dkv if kv is None else kv
    if workspace:
        return cls(model, tool_frame, kp, kv, rows=rows)
    if cls is AdaptiveComputedTorque:
        return cls(model, tool_frame, kp, kv, gamma=DEFAULT_GAMMA if gamma is None else gamma)
    return cls(model, kp, kv)


__all__ = ["CONTROLLERS", "make_controller", "PD", "PDGravity", "AugmentedPD", "ComputedTorque",
           "WorkspacePD", "AugmentedWorkspacePD", "AdaptiveComputedTorque"]
