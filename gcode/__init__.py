"""gcode: an RS274/NGC interpreter (LinuxCNC semantics; grbl and Marlin dialects).

``parse(text) -> Program``; ``Program.toolpath`` holds the segments in the
machine frame in SI units; ``Toolpath.discretize`` gives via points.
"""
from .errors import GCodeError
from .interpreter import Event
from .program import ParseOptions, Program, parse, parse_chunks, parse_file
from .toolpath import ARC, DWELL, KIND_NAMES, LINEAR, RAPID, Toolpath, ViaPoints

__all__ = ["parse", "parse_file", "parse_chunks", "ParseOptions", "Program", "Event", "GCodeError",
           "Toolpath", "ViaPoints", "RAPID", "LINEAR", "ARC", "DWELL", "KIND_NAMES"]
