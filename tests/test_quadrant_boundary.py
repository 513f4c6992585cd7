"""A robtarget whose axis 1, 4 or 6 sits exactly on a confdata quadrant boundary (0 or +-90 deg,
as a programmer jogs a wrist axis to) runs on the controller model with the confdata its own
joints give: the float32 literals move the IK solution by micro-radians, to either side."""

from __future__ import annotations

import numpy as np
import pytest
from rapidinterp.api import load_sources
from rapidinterp.errors import RapidError
from test_linear_moves import ROBOT, _controller_stops, _targets

from rapidgen.controller.model import RobotController
from rapidgen.rapid.codegen import robtarget_literal
from rapidgen.robot.rotations import quaternion_from_matrix
from rapidgen.robot.tooldata import DEFAULT_TOOLDATA


@pytest.mark.parametrize("axis", [0, 3, 5])
def test_targets_on_a_quadrant_boundary_run(axis: int) -> None:
    rng = np.random.default_rng(11 + axis)
    stops = []
    for _ in range(12):
        base = rng.uniform(-40.0, 40.0, size=6)
        base[4] = rng.uniform(20.0, 80.0)  # axis 5 away from the wrist singularity
        for value in (0.0, 90.0, -90.0):
            q = base.copy()
            q[axis] = value
            T, qq = _targets([q.tolist(), (q + 1.0).tolist()])
            stop = _controller_stops(T, qq)
            if stop is not None:
                stops.append((value, stop[:200]))
    assert not stops, stops


def test_a_neighbouring_quadrant_is_still_refused() -> None:
    # The tolerance is a hair about the boundary, not the quadrant next to it: axis 4 at
    # 10 deg with cf4 = -1 (the quadrant below) is no match.
    T, _ = _targets([[10.0, 15.0, 5.0, 10.0, 40.0, 30.0]])
    lit = robtarget_literal(T[0, :3, 3] * 1000.0, quaternion_from_matrix(T[0, :3, :3]),
                            [0, -1, 0, 0], "target")
    text = (f"MODULE M\n  PERS tooldata tGun := {DEFAULT_TOOLDATA};\n"
            f"  CONST robtarget p1 := {lit};\n"
            "  PROC main()\n    MoveJ p1, v500, fine, tGun;\n  ENDPROC\nENDMODULE\n")
    prog = load_sources({"M.mod": text}, controller=RobotController(ROBOT),
                        output=lambda _line: None)
    with pytest.raises(RapidError, match="configuration mismatch"):
        prog.run("main")
