"""Trajectory generation: interpolators, time scaling of joint paths, verification."""
from planner.interp import InfeasibleError, double_s, double_s_batch, double_s_optimal, synchronize_double_s
from planner.trajectory import Trajectory

__all__ = ["Trajectory", "InfeasibleError", "double_s", "double_s_batch", "double_s_optimal", "synchronize_double_s"]
