"""verify trusts no file (issue 11 §3): NaN and time that does not increase are errors naming
the row or point, joints are matched by name, malformed files are one-line errors."""
import json

import numpy as np
import pytest
from click.testing import CliRunner

import nctraj
from nctraj.cli import main
from nctraj.io.trajectory import TrajectoryFileError, read_trajectory_file, write_trajectory

PROGRAM = "G21 G90\nG0 X5 Y5 Z-1\nG1 X40 Y20 F900\nG2 X60 Y20 I10 J0\nM2\n"


@pytest.fixture(scope="module")
def compiled():
    return nctraj.compile(PROGRAM, "mill3", topp_bound=False)


def verify_cli(path, machine="mill3"):
    r = CliRunner().invoke(main, ["verify", str(path), "-m", machine, "-q"], catch_exceptions=False)
    assert "Traceback" not in r.output
    return r


def written(tmp_path, compiled, name, rate=200.0):
    path = tmp_path / name
    write_trajectory(path, compiled.trajectory, rate)
    return path


def test_csv_nan_names_its_row(tmp_path, compiled):
    path = written(tmp_path, compiled, "t.csv")
    lines = path.read_text().splitlines()
    cells = lines[7].split(",")
    cells[2] = "nan"
    lines[7] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    r = verify_cli(path)
    assert r.exit_code == 1
    assert f"{path}:8:1: error: q_y is nan (not a finite number)" in r.output


def test_csv_time_that_does_not_increase_names_its_row(tmp_path, compiled):
    path = written(tmp_path, compiled, "t.csv")
    lines = path.read_text().splitlines()
    lines[5], lines[6] = lines[6], lines[5]
    path.write_text("\n".join(lines) + "\n")
    r = verify_cli(path)
    assert r.exit_code == 1 and f"{path}:7:1: error: time does not increase" in r.output


def test_ragged_csv_row_is_an_error_naming_it(tmp_path, compiled):
    path = written(tmp_path, compiled, "t.csv")
    lines = path.read_text().splitlines()
    lines[3] = lines[3].rsplit(",", 2)[0]
    path.write_text("\n".join(lines) + "\n")
    r = verify_cli(path)
    assert r.exit_code == 1 and f"{path}:4:1: error: the row has" in r.output


def _reorder_csv(path, order):
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    cols = [0] + [1 + j for j in order] + [4 + j for j in order] + [7 + j for j in order] + [10]
    out = [",".join(header[c] for c in cols)]
    out += [",".join(row.split(",")[c] for c in cols) for row in lines[1:]]
    path.write_text("\n".join(out) + "\n")


def test_csv_columns_are_matched_by_name(tmp_path, compiled):
    plain = written(tmp_path, compiled, "plain.csv")
    swapped = written(tmp_path, compiled, "swapped.csv")
    _reorder_csv(swapped, [2, 1, 0])  # t,q_z,q_y,q_x,...
    assert swapped.read_text().startswith("t,q_z,q_y,q_x,")
    a = nctraj.verify_file(plain, "mill3")
    b = nctraj.verify_file(swapped, "mill3")
    assert a.peak_ratio == b.peak_ratio and a.joint_names == b.joint_names == ("x", "y", "z")
    data = read_trajectory_file(swapped, ("x", "y", "z"))
    assert np.array_equal(data.q, read_trajectory_file(plain, ("x", "y", "z")).q)


def test_unknown_and_missing_joint_names_are_errors(tmp_path, compiled):
    path = written(tmp_path, compiled, "t.csv")
    path.write_text(path.read_text().replace("q_z", "q_w").replace("qd_z", "qd_w").replace("qdd_z", "qdd_w"))
    r = verify_cli(path)
    assert r.exit_code == 1 and "joint columns w name no joint of the machine (x, y, z)" in r.output
    with pytest.raises(TrajectoryFileError, match="no column for joint"):
        from nctraj.io.trajectory import column_order

        column_order(["x", "y"], ("x", "y", "z"), path)


def test_json_joint_names_are_matched_by_name(tmp_path, compiled):
    plain = written(tmp_path, compiled, "plain.json")
    doc = json.loads(plain.read_text())
    order = [1, 2, 0]
    doc["joint_names"] = [doc["joint_names"][j] for j in order]
    for p in doc["points"]:
        for key in ("positions", "velocities", "accelerations"):
            p[key] = [p[key][j] for j in order]
    swapped = tmp_path / "swapped.json"
    swapped.write_text(json.dumps(doc))
    assert nctraj.verify_file(plain, "mill3").peak_ratio == nctraj.verify_file(swapped, "mill3").peak_ratio


def test_json_point_without_positions_nan_and_nesting_are_errors(tmp_path, compiled):
    doc = json.loads(written(tmp_path, compiled, "plain.json").read_text())
    del doc["points"][3]["positions"]
    bad = tmp_path / "nopos.json"
    bad.write_text(json.dumps(doc))
    r = verify_cli(bad)
    assert r.exit_code == 1 and f"{bad}: error: point 3 has no positions" in r.output
    doc = json.loads(written(tmp_path, compiled, "plain.json").read_text())
    doc["points"][4]["velocities"][1] = float("nan")
    nan = tmp_path / "nan.json"
    nan.write_text(json.dumps(doc))  # Python writes NaN, which JSON readers often accept
    r = verify_cli(nan)
    assert r.exit_code == 1 and "a velocity is not a finite number at point 4" in r.output
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 200_000 + "]" * 200_000)
    r = verify_cli(deep)
    assert r.exit_code == 1 and f"{deep}: error:" in r.output


def test_npz_nan_reorder_and_absurd_end_time(tmp_path, compiled):
    tr = compiled.trajectory
    good = tmp_path / "good.npz"
    write_trajectory(good, tr)
    order = [2, 0, 1]
    swapped = tmp_path / "swapped.npz"
    np.savez(swapped, breaks=tr.breaks, coeffs=tr.coeffs[:, :, order],
             joint_names=np.array([tr.joint_names[j] for j in order]), line=tr.line)
    assert nctraj.verify_file(good, "mill3").peak_ratio == nctraj.verify_file(swapped, "mill3").peak_ratio
    c = tr.coeffs.copy()
    c[5, 2, 1] = np.nan
    nan = tmp_path / "nan.npz"
    np.savez(nan, breaks=tr.breaks, coeffs=c, joint_names=np.array(tr.joint_names), line=tr.line)
    r = verify_cli(nan)
    assert r.exit_code == 1 and "a coefficient is not a finite number at piece 5" in r.output
    b = tr.breaks.copy()
    b[-1] = 1e15
    long = tmp_path / "long.npz"
    np.savez(long, breaks=b, coeffs=tr.coeffs, joint_names=np.array(tr.joint_names), line=tr.line)
    r = verify_cli(long)
    assert r.exit_code == 1 and "longer than" in r.output


class _Payload:
    """An object whose unpickling would run code: it must never be loaded."""

    def __reduce__(self):
        return (print, ("unpickled!",))


def test_an_npz_of_pickled_objects_is_refused_unloaded(tmp_path, compiled, capfd):
    tr = compiled.trajectory
    bad = tmp_path / "pickled.npz"
    np.savez(bad, breaks=tr.breaks, coeffs=tr.coeffs, joint_names=np.array([_Payload()] * 3, dtype=object),
             line=tr.line)
    r = verify_cli(bad)
    assert r.exit_code == 1 and "it holds pickled Python objects, which are never loaded" in r.output
    assert "allow_pickle" not in r.output and "unpickled!" not in r.output + capfd.readouterr().out


@pytest.mark.parametrize("value", ["1e20", "-5", "2.5"])
def test_a_csv_line_that_is_no_g_code_line_names_its_row(tmp_path, compiled, value):
    # (1e20 was cast to int32 garbage with numpy's 'invalid value encountered in cast' on stderr)
    path = written(tmp_path, compiled, "t.csv")
    lines = path.read_text().splitlines()
    lines[6] = lines[6].rsplit(",", 1)[0] + "," + value
    path.write_text("\n".join(lines) + "\n")
    r = verify_cli(path)
    assert r.exit_code == 1 and r.output.strip() == (
        f"{path}:7:1: error: line {float(value):.15g} is not a G-code line number (a whole number from 0, none, "
        "to 2147483647)")


def test_json_and_npz_lines_that_are_no_g_code_lines_are_errors(tmp_path, compiled):
    doc = json.loads(written(tmp_path, compiled, "plain.json").read_text())
    doc["lines"][3] = 10**30   # (was an OverflowError traceback)
    bad = tmp_path / "big.json"
    bad.write_text(json.dumps(doc))
    r = verify_cli(bad)
    assert r.exit_code == 1 and f"{bad}: error: line 1e+30 at point 3 is not a G-code line number" in r.output
    tr = compiled.trajectory
    line = tr.line.astype(float)
    line[1] = np.nan
    nan = tmp_path / "nan.npz"
    np.savez(nan, breaks=tr.breaks, coeffs=tr.coeffs, joint_names=np.array(tr.joint_names), line=line)
    r = verify_cli(nan)
    assert r.exit_code == 1 and f"{nan}: error: line nan at piece 1 is not a G-code line number" in r.output
    good = written(tmp_path, compiled, "good.json")   # the largest line number is one
    doc = json.loads(good.read_text())
    doc["lines"][0] = 2**31 - 1
    good.write_text(json.dumps(doc))
    assert verify_cli(good).exit_code == 0
