"""``nctraj parse``: JSON layout of issue 3 and the error contract."""
import json
import math

from click.testing import CliRunner

from nctraj.cli import main


def _run(tmp_path, text, *args):
    p = tmp_path / "p.nc"
    p.write_text(text)
    return CliRunner().invoke(main, ["parse", str(p), *args]), p


def test_json_layout(tmp_path):
    res, _ = _run(tmp_path, "G21\nG0 X1\nG1 X2 F60\nG2 X4 R1\nG4 P0.5\n", "--format", "json")
    assert res.exit_code == 0, res.output
    segs = json.loads(res.output)["segments"]
    assert [s["kind"] for s in segs] == ["rapid", "linear", "arc", "dwell"]
    assert [s["line"] for s in segs] == [2, 3, 4, 5]
    assert segs[0]["feed"] is None and segs[0]["end"] == [0.001, 0.0, 0.0]
    assert math.isclose(segs[1]["feed"], 0.001)
    arc = segs[2]
    assert arc["center"] == [0.003, 0.0, 0.0] and arc["axis"] == [0.0, 0.0, -1.0]
    assert math.isclose(arc["angle"], math.pi)
    assert segs[3]["duration"] == 0.5
    assert "rotary_end" not in segs[0]


def test_rotary_end_in_radians_when_rotary_used(tmp_path):
    res, _ = _run(tmp_path, "G20 G0 A90 X1\n", "--format", "json")
    seg = json.loads(res.output)["segments"][0]
    assert math.isclose(seg["rotary_end"][0], math.pi / 2)      # degrees, never inch-scaled
    assert math.isclose(seg["end"][0], 0.0254)


def test_error_exit_1_compiler_style(tmp_path):
    res, p = _run(tmp_path, "G0 X1\nG1 X2\n")
    assert res.exit_code == 1
    assert res.output.strip().startswith(f"{p}:2:1: error: ")
    assert "Traceback" not in res.output


def test_text_format_lists_segments(tmp_path):
    res, _ = _run(tmp_path, "G0 X1\nG1 X2 F60\n")
    assert res.exit_code == 0
    assert "line      2  linear" in res.output


def test_parse_sub_path_and_max_segments(tmp_path):
    """--sub-path finds subroutine files (first directory first); --max-segments stops endless loops."""
    import json as _json

    from click.testing import CliRunner

    from nctraj.cli import main

    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    (b / "drill.ngc").write_text("o<drill> sub\nG0 X#1\no<drill> endsub\n")
    prog = tmp_path / "p.nc"
    prog.write_text("o<drill> call [3]\nM2\n")
    r = CliRunner().invoke(main, ["parse", str(prog), "--format", "json", "--sub-path", f"{a}:{b}"])
    assert r.exit_code == 0, r.output
    seg = _json.loads(r.output)["segments"]
    assert seg[0]["end"][0] == 0.003 and seg[0]["line"] == 1
    r = CliRunner().invoke(main, ["parse", str(prog)])
    assert r.exit_code == 1 and "p.nc:1:1: error: subroutine o<drill> is not defined" in r.output
    loop = tmp_path / "loop.nc"
    loop.write_text("G91\no1 while [1 + #1 * 0]\nG0 X1\no1 endwhile\n")  # (not constant: see test_control)
    r = CliRunner().invoke(main, ["parse", str(loop), "--max-segments", "50"])
    assert r.exit_code == 1 and "loop.nc:2:1: error: o1 while loop made more than 50" in r.output
    loop.write_text("G91\no1 while [1]\nG0 X1\no1 endwhile\n")  # constant, nothing leaves it: refused at once
    r = CliRunner().invoke(main, ["parse", str(loop)])
    assert r.exit_code == 1 and "loop.nc:2:1: error: o1 while is an endless loop" in r.output
    r = CliRunner().invoke(main, ["parse", str(loop), "--sub-path", str(tmp_path / "nope")])
    assert r.exit_code == 2
