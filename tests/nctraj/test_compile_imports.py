"""What a compile imports: the TOPP bound (planner.reachability) needs neither toppra nor
scipy.interpolate, so the compiling process imports neither before its forks."""


def test_compile_imports_neither_toppra_nor_scipy_interpolate():
    """The bound needs neither (their imports cost CPU before the first fork); only the toppra
    planning method (tests/planner/test_plan_holds_own_check.py) imports toppra."""
    import subprocess
    import sys
    from pathlib import Path

    code = "\n".join([
        "import sys, nctraj",
        "c = nctraj.compile('G21 G90\\nG0 X5 Y5\\nG1 X20 Y8 F900\\nG1 X30 Y3\\nM2\\n', 'mill3')",
        "assert c.topp_bound is not None",
        "assert not [m for m in sys.modules if m.startswith(('toppra', 'scipy.interpolate'))], sys.modules.keys()",
    ])
    subprocess.run([sys.executable, "-c", code], check=True, cwd=str(Path(__file__).resolve().parents[2]))
