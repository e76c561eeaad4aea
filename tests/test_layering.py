"""The stages import only downward: gcode ← ik ← planner ← verify, servo and sim beside them,
and no stage imports nctraj (the front door and CLI wire the stages, never the reverse).
Every import is read, module-level or inside a function."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
STAGES = ("gcode", "ik", "planner", "verify", "servo", "sim", "nctraj")
#: stage -> the packages (or modules) it may import
ALLOWED = {
    "gcode": set(),
    "ik": {"gcode"},
    "planner": {"gcode", "ik"},
    "verify": {"gcode", "ik", "planner.trajectory", "planner.poly", "planner.folds"},
    "servo": {"gcode", "ik", "planner"},
    "sim": {"gcode", "ik", "planner", "servo"},
    "nctraj": set(STAGES),
}


def imports_of(path: Path):
    tree = ast.parse(path.read_text(), str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.lineno, node.module


def allowed(stage: str, module: str) -> bool:
    top = module.split(".")[0]
    if top not in STAGES or top == stage:
        return True
    return any(module == a or module.startswith(a + ".") for a in ALLOWED[stage])


@pytest.mark.parametrize("stage", STAGES)
def test_stage_imports_only_downward(stage):
    bad = [f"{p.relative_to(ROOT)}:{line}: imports {m}"
           for p in sorted((ROOT / stage).rglob("*.py"))
           for line, m in imports_of(p) if not allowed(stage, m)]
    assert not bad, "\n".join(bad)


def test_the_checker_sees_function_level_imports(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("def f():\n    from nctraj.background import Background\n")
    assert [m for _, m in imports_of(f)] == ["nctraj.background"]
    assert not allowed("verify", "nctraj.background") and not allowed("verify", "planner.plan")
    assert allowed("verify", "planner.trajectory") and allowed("nctraj", "verify.report")
