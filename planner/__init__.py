"""Trajectory generation: interpolators, time scaling of joint paths, verification."""
from planner.trajectory import Trajectory
from planner.interp import InfeasibleError, double_s, double_s_batch, double_s_optimal, synchronize_double_s  # noqa: F401,E501

__all__ = ["Trajectory"]
