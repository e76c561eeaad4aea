"""Trajectory generation: interpolators, time scaling of joint paths, verification."""
from planner.trajectory import Trajectory

__all__ = ["Trajectory"]
