"""Rapid moves through the stock: every G0 whose tool tip travels inside material is a violation.

The stock is a box (``[stock] min = [x, y, z], max = [x, y, z]`` in a machine
file, metres, G-code frame) or a closed triangle mesh (an STL read with
trimesh, in the program's units: millimetres unless ``scale`` says otherwise).
The tool tip of the executed trajectory (verify.program.ToolSamples) is
tested on every sample of a rapid; inside a mesh means an odd number of
crossings of a ray along +z (vectorised, no spatial index needed).  The tool
is a point: its radius and holder are not modelled.  A pure retract, a G0
straight up (+z) from where the tool stands, leaves through the hole it cut
and is never a violation.
"""
from __future__ import annotations

from dataclasses import dataclass
import numpy as np

from gcode.errors import InputError
from gcode.geometry import row_norms
from gcode.toolpath import RAPID, Toolpath
from verify.report import Violation

#: A point closer than this (m) to the stock's surface counts as outside (touching is not cutting).
SURFACE_TOL = 1e-6
#: Point-triangle pairs per chunk of the mesh test.
PAIRS = 2_000_000
TOOL = "tool"


class StockError(InputError):
    """A stock file or table that cannot be used; the message names it."""


@dataclass(frozen=True)
class Stock:
    """Material to keep out of: a box (lo, hi) or a mesh's triangles (t, 3, 3), G-code frame, m."""

    lo: np.ndarray | None = None
    hi: np.ndarray | None = None
    triangles: np.ndarray | None = None
    source: str = ""

    @classmethod
    def box(cls, lo, hi, source: str = "") -> "Stock":
        lo, hi = np.asarray(lo, float).reshape(3), np.asarray(hi, float).reshape(3)
        if not np.all(np.isfinite(lo) & np.isfinite(hi)) or np.any(hi <= lo):
            raise StockError(f"{source or 'stock'}: the box needs finite min < max on every axis, got {lo} .. {hi}")
        return cls(lo=lo, hi=hi, source=source)

    @classmethod
    def from_stl(cls, path, scale: float = 1e-3) -> "Stock":
        """The mesh at ``path`` (any format trimesh reads, no network), scaled to metres."""
        import trimesh

        try:
            mesh = trimesh.load(str(path), force="mesh")
        except (OSError, ValueError) as err:
            raise StockError(f"{path}: cannot read the stock mesh: {err}") from None
        if not len(getattr(mesh, "faces", ())):
            raise StockError(f"{path}: the stock mesh has no triangles")
        if not mesh.is_watertight:
            raise StockError(f"{path}: the stock mesh is not closed (watertight); inside and outside are undefined")
        return cls(triangles=np.asarray(mesh.triangles, float) * scale, source=str(path))

    def describe(self) -> str:
        if self.triangles is not None:
            return f"mesh {self.source} ({len(self.triangles)} triangles)"
        mm = lambda v: "(" + ", ".join(f"{1e3 * x:g}" for x in v) + ")"  # noqa: E731
        return f"box {mm(self.lo)} .. {mm(self.hi)} mm"

    def contains(self, p: np.ndarray) -> np.ndarray:
        """(k,) True where the point is inside the material (more than SURFACE_TOL from its surface)."""
        p = np.atleast_2d(p)
        if self.triangles is None:
            return np.all((p > self.lo + SURFACE_TOL) & (p < self.hi - SURFACE_TOL), axis=1)
        inside = np.zeros(len(p), bool)
        step = max(1, PAIRS // max(len(self.triangles), 1))
        for s in range(0, len(p), step):
            inside[s:s + step] = _odd_crossings(p[s:s + step], self.triangles)
        return inside

    def check_rapids(self, samples, toolpath: Toolpath) -> list[Violation]:
        """One violation per rapid line whose tool tip goes inside: at the first sample inside,
        value the length travelled inside material (m), limit 0."""
        rapid = toolpath.kind[samples.segment] == RAPID
        d = toolpath.end - toolpath.start
        retract = (np.hypot(d[:, 0], d[:, 1]) <= SURFACE_TOL) & (d[:, 2] > 0)
        test = rapid & ~retract[samples.segment]
        hit = np.zeros(len(samples.t), bool)
        hit[test] = self.contains(samples.position[test])
        if not hit.any():
            return []
        step = np.zeros(len(samples.t))  # path length between consecutive samples both inside
        step[1:] = row_norms(np.diff(samples.position, axis=0)) * hit[:-1]
        out = []
        for ln in np.unique(samples.line[hit]):
            on = hit & (samples.line == ln)
            first = int(np.argmax(on))
            out.append(Violation(TOOL, "collision", float(samples.t[first]), float(step[on].sum()), 0.0, int(ln)))
        return out


#: xy offset (m) of the ray: keeps it off shared edges and vertices (a box face's diagonal),
#: far below SURFACE_TOL.
RAY_SHIFT = 1e-9 * np.array([0.5736, 0.8192])


def _odd_crossings(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Parity of the crossings of the vertical rays from p upwards with the triangles."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    px, py = p[:, 0, None] + RAY_SHIFT[0], p[:, 1, None] + RAY_SHIFT[1]

    def edge(u, v):  # signed area of (u, v, p) in the xy projection
        return ((v[:, 0] - u[:, 0])[None, :] * (py - u[:, 1][None, :])
                - (v[:, 1] - u[:, 1])[None, :] * (px - u[:, 0][None, :]))

    w0, w1, w2 = edge(b, c), edge(c, a), edge(a, b)
    area = w0 + w1 + w2
    inside_xy = ((w0 > 0) & (w1 > 0) & (w2 > 0)) | ((w0 < 0) & (w1 < 0) & (w2 < 0))
    safe = np.where(area != 0, area, 1.0)
    z = (w0 * a[:, 2][None, :] + w1 * b[:, 2][None, :] + w2 * c[:, 2][None, :]) / safe
    cross = inside_xy & (area != 0) & (z > p[:, 2, None])
    return (np.count_nonzero(cross, axis=1) % 2) == 1


def stock_for(machine, stl: str | None = None, scale: float = 1e-3) -> "Stock | None":
    """The stock to check rapids against: the STL if given, else the machine file's [stock] box."""
    if stl:
        return Stock.from_stl(stl, scale)
    box = machine.spec.stock
    return None if box is None else Stock.box(*box, f"{machine.spec.file} [stock]")

