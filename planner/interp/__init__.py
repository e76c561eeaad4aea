"""The trajectory generators of the lecture notes (ch. 5, "Trajectory generation"), each
returning an exact ``planner.trajectory.Trajectory`` (piecewise polynomial)."""
from planner.interp.double_s import DoubleS, double_s, double_s_optimal
from planner.interp.infeasible import InfeasibleError
from planner.interp.lfpb import LFPBVia, Trapezoid, bang_bang, lfpb, lfpb_via, trapezoid
from planner.interp.point_to_point import cubic, cubic_coefficients, linear, parabolic, quintic, quintic_coefficients

__all__ = ["DoubleS", "double_s", "double_s_optimal", "InfeasibleError", "LFPBVia", "Trapezoid",
           "bang_bang", "lfpb", "lfpb_via", "trapezoid", "cubic", "cubic_coefficients", "linear",
           "parabolic", "quintic", "quintic_coefficients"]
