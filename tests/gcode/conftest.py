import pytest

import gcode


@pytest.fixture
def run():
    """Parse a program given as lines (slow path and fast path must agree; see test_fastpath)."""
    def _run(*lines, **opts):
        return gcode.parse("\n".join(lines) + "\n", options=gcode.ParseOptions(**opts))
    return _run


def error_of(*lines, **opts) -> gcode.GCodeError:
    with pytest.raises(gcode.GCodeError) as info:
        gcode.parse("\n".join(lines) + "\n", filename="t.nc", options=gcode.ParseOptions(**opts))
    return info.value
