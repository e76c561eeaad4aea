"""Toolpath.discretize puts via points where the formulas before its speed-up put them, bit for bit:
every point on its chord, an arc's on its helix by ArcGeometry.point_and_tangent as written before
(each array gathered per use), a spline's on its curve, a row's last point exactly on its end."""
import numpy as np
import pytest

import gcode
import gcode.toolpath as toolpath
from gcode.geometry import ArcGeometry, unit
from gcode.kinds import ARC, SPLINE
from gcode.splines import SplineRows


def old_point_and_tangent(g: ArcGeometry, i, s):
    """ArcGeometry.point_and_tangent before it gathered each array once (the formula of record)."""
    phi = s * g.angle[i]
    cphi, sphi = np.cos(phi)[:, None], np.sin(phi)[:, None]
    r0 = np.where(g.r0[i] > 0, g.r0[i], 1.0)
    scale = (g.r0[i] + s * (g.r1[i] - g.r0[i])) / r0
    radial = g.u0p[i] * cphi + g.w0[i] * sphi
    h = g.h0[i] + s * (g.h1[i] - g.h0[i])
    pos = g.center[i] + g.axis[i] * h[:, None] + radial * scale[:, None]
    d = (g.axis[i] * (g.h1[i] - g.h0[i])[:, None]
         + radial * ((g.r1[i] - g.r0[i]) / r0)[:, None]
         + (g.w0[i] * cphi - g.u0p[i] * sphi) * (scale * g.angle[i])[:, None])
    return pos, unit(d)


def _bits(x):
    return np.ascontiguousarray(x, float).view(np.uint64)


def program(seed: int) -> str:
    """Short lines, arcs (CAM steps and whole helical turns, in the XY and XZ planes), G5 splines, smooth
    junctions (ladders) and corners, rapids, dwells."""
    rng = np.random.default_rng(seed)
    out = ["G21 G90 G64 P0.01 F1500", "G0 X0 Y0 Z5", "G1 Z0"]
    p = np.zeros(3)
    for _ in range(300):
        c = rng.random()
        if c < 0.35:
            p[:2] += rng.uniform(-0.2, 0.2, 2)
            out.append(f"G1 X{p[0]:.4f} Y{p[1]:.4f}")
        elif c < 0.75:
            xz = rng.random() < 0.3
            u, v = (0, 2) if xz else (0, 1)
            off = rng.uniform(-3, 3, 2)
            theta = rng.uniform(-2.5, 2.5) if rng.random() < 0.8 else 0.0
            rel = -off
            end = p.copy()
            end[u] = p[u] + off[0] + np.cos(theta) * rel[0] - np.sin(theta) * rel[1]
            end[v] = p[v] + off[1] + np.sin(theta) * rel[0] + np.cos(theta) * rel[1]
            if not xz:
                end[2] += rng.uniform(-0.3, 0.3) if rng.random() < 0.3 else 0.0
            g = "G3" if theta >= 0 else "G2"
            turns = f" P{rng.integers(1, 3)}" if theta == 0.0 else ""
            words = f"I{off[0]:.4f} K{off[1]:.4f}" if xz else f"I{off[0]:.4f} J{off[1]:.4f}"
            out.append(f"{'G18' if xz else 'G17'} {g} X{end[0]:.4f} Y{end[1]:.4f} Z{end[2]:.4f} {words}{turns}")
            centre = p[[u, v]] + off
            p = end.copy()
            for _ in range(rng.integers(0, 6) if theta else 0):  # on round the same circle: smooth junctions
                rel = p[[u, v]] - centre
                step = theta * rng.uniform(0.05, 0.3)
                p[u] = centre[0] + np.cos(step) * rel[0] - np.sin(step) * rel[1]
                p[v] = centre[1] + np.sin(step) * rel[0] + np.cos(step) * rel[1]
                off = centre - np.round(end[[u, v]], 9)
                words = f"I{off[0]:.9f} K{off[1]:.9f}" if xz else f"I{off[0]:.9f} J{off[1]:.9f}"
                out.append(f"{'G18' if xz else 'G17'} {g} X{p[0]:.9f} Y{p[1]:.9f} Z{p[2]:.9f} {words}")
                end = p.copy()
            out.append("G17")
            p = np.round(end, 9)
        elif c < 0.82:
            out.append(f"G5 I0 J1 P0 Q-1 X{p[0] + 1:.4f} Y{p[1] + 1:.4f}")
            p[:2] = np.round(p[:2] + 1, 4)
        elif c < 0.92:
            p[1] += 1
            out.append(f"G0 Z{p[2] + 2:.4f}\nG0 X{p[0]:.4f} Y{p[1]:.4f}\nG1 Z{p[2]:.4f}")
        else:
            out.append("G4 P0.1")
    return "\n".join(out) + "\nM2\n"


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("options", [dict(chord_tol=5e-6), dict(chord_tol=1e-6, max_step=2e-4),
                                     dict(chord_tol=5e-6, max_step=2e-3, max_rot_step=0.05)])
def test_via_points_are_the_old_formulas(seed, options, monkeypatch):
    tp = gcode.parse(program(seed)).toolpath
    assert (tp.kind == ARC).sum() > 50 and (tp.kind == SPLINE).any()
    made = {}
    fractions = toolpath._fractions
    monkeypatch.setattr(toolpath, "_fractions", lambda *a: made.setdefault("seg_s", fractions(*a)))
    min_steps = np.random.default_rng(seed).integers(0, 4, len(tp))
    for kw in (options, {**options, "min_steps": min_steps}):
        made.clear()
        via = tp.discretize(**kw)
        seg, s = made["seg_s"]
        if tp.identity.any():
            pytest.skip("no kinematics switch in these programs")
        # the old way: every point on its chord, then curved rows on their curve, then row ends exact
        pos = tp.start[seg] + (tp.end[seg] - tp.start[seg]) * s[:, None]
        t0 = unit(tp.end - tp.start)
        tan = t0[seg].copy()
        arcs, spl = np.flatnonzero(tp.kind == ARC), np.flatnonzero(tp.kind == SPLINE)
        old_arc = ArcGeometry(tp, arcs)
        for kind, rows, point_and_tangent in ((ARC, arcs, lambda i, f: old_point_and_tangent(old_arc, i, f)),
                                              (SPLINE, spl, SplineRows(tp, spl).point_and_tangent)):
            index = np.full(len(tp), -1)
            index[rows] = np.arange(rows.size)
            on = tp.kind[seg] == kind
            pos[on], tan[on] = point_and_tangent(index[seg[on]], s[on])
        at_end = s == 1.0
        pos[at_end] = tp.end[seg[at_end]]
        assert np.array_equal(_bits(via.position[1:]), _bits(pos))
        kept = np.any(via.tangent[1:] != 0, axis=1)  # (corners, stops: zero after, as before)
        assert kept.sum() > len(via) // 2
        assert np.array_equal(_bits(via.tangent[1:][kept]), _bits(tan[kept]))


def test_point_and_tangent_gathers_as_before():
    tp = gcode.parse(program(7)).toolpath
    arcs = np.flatnonzero(tp.kind == ARC)
    g = ArcGeometry(tp, arcs)
    rng = np.random.default_rng(7)
    i = rng.integers(0, arcs.size, 5000)
    s = np.concatenate([rng.random(4990), [0.0, 1.0, 0.5, 1e-300, 1 - 2**-53, 0.0, 1.0, 0.25, 0.75, 1.0]])
    for got, want in zip(g.point_and_tangent(i, s), old_point_and_tangent(g, i, s)):
        assert np.array_equal(_bits(got), _bits(want))
    every = np.arange(arcs.size)
    for f in (0.0, 1.0, 0.3):
        for got, want in zip(g.point_and_tangent(None, np.full(arcs.size, f)),
                             old_point_and_tangent(g, every, np.full(arcs.size, f))):
            assert np.array_equal(_bits(got), _bits(want))
