"""G-code programs the ur5 cannot follow, reported with their lines (through gcode.parse and discretize)."""
from __future__ import annotations

import pytest

import gcode
import ik

HEADER = "G21 G90 G17\nG0 X60 Y60 Z10\n"


def solve(text, machine="ur5"):
    via = gcode.parse(text, "test.nc").toolpath.discretize(1e-5, 0.002)
    return ik.load_machine(machine).solve(via)


def test_leaving_the_workspace():
    """Towards and past the robot's base: inside the column around the base axis no branch reaches."""
    with pytest.raises(ik.IKError) as e:
        solve(HEADER + "G1 X100 F600\nG0 Z30\nG0 X-600\nG0 X60\n")
    assert e.value.line == 5 and "out of reach" in str(e.value)


def test_a_move_that_needs_a_branch_flip():
    """Stretching away from the robot: the home branch (wrist offset outwards) ends first."""
    with pytest.raises(ik.IKError) as e:
        solve(HEADER + "G1 X100 F600\nG1 X480\nG1 X60\n")
    assert e.value.line == 4 and "needs a branch flip to shoulder+/wrist+/elbow+" in str(e.value)


def test_crossing_the_wrist_singularity():
    """Tool turned horizontal (A90 B90): sliding along Y lines wrist 3 up with wrist 1 (q5 = 0)."""
    with pytest.raises(ik.IKError) as e:
        solve(HEADER + "G0 Z50\nG0 Y-200 A90 B90\nG1 Y300 F500\n")
    assert e.value.line == 5 and "singularity" in str(e.value)


def test_the_same_program_without_the_excursions_is_fine():
    jp = solve(HEADER + "G1 X100 F600\nG1 Y100\nG0 Z50\nG0 Y-200 A90 B90\nG1 Y150 F500\n")
    assert jp.sigma_min.min() > 0.01
