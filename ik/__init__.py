"""ik: machines (kinematic models, limits), forward and inverse kinematics, inverse Jacobian."""
from ik.errors import IKError, MachineError
from ik.jointpath import JointLimits, JointPath
from ik.machine import Machine, load_machine
from ik.registry import builtin_machines

__all__ = ["IKError", "MachineError", "JointLimits", "JointPath", "Machine", "load_machine", "builtin_machines"]
