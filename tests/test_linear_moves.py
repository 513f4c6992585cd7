"""generate refuses a program whose linear move between two in-range targets leaves the arm's
range on the way (rapidgen.robot.configurations.check_linear_moves), instead of one the
controller stops in (50050, ERR_ROBLIMIT): checked against the RAPID interpreter running the
same two moves on the IRB 140 controller model."""

from __future__ import annotations

import numpy as np
import pytest
from rapidinterp.api import load_sources
from rapidinterp.errors import RapidError

from rapidgen.controller.model import RobotController
from rapidgen.errors import UserError
from rapidgen.rapid.codegen import robtarget_literal
from rapidgen.robot import kinematics
from rapidgen.robot.configurations import check_linear_moves
from rapidgen.robot.rotations import quaternion_from_matrix
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import DEFAULT_TOOLDATA, default_tool

ROBOT = load_robot("irb140")
TOOL = default_tool().tframe


def _targets(q_deg: list[list[float]]) -> tuple[np.ndarray, np.ndarray]:
    q = np.radians(np.asarray(q_deg, dtype=float))
    return kinematics.fk_tcp(ROBOT, q, TOOL), q


def _controller_stops(T: np.ndarray, q: np.ndarray) -> str | None:
    """The controller model's error running MoveJ to the first target and MoveL on to the
    others (None: the program ends)."""
    conf = kinematics.confdata(ROBOT, q)
    lits = [robtarget_literal(T[i, :3, 3] * 1000.0, quaternion_from_matrix(T[i, :3, :3]),
                              [int(c) for c in conf[i]], f"target {i + 1}")
            for i in range(len(T))]
    decl = "\n".join(f"  CONST robtarget p{i + 1} := {lit};" for i, lit in enumerate(lits))
    moves = "\n".join(f"    MoveL p{i + 1}, v500, fine, tGun;" for i in range(1, len(T)))
    text = (f"MODULE Moves\n  PERS tooldata tGun := {DEFAULT_TOOLDATA};\n{decl}\n"
            f"  PROC main()\n    MoveJ p1, v500, fine, tGun;\n{moves}\n  ENDPROC\nENDMODULE\n")
    prog = load_sources({"Moves.mod": text}, controller=RobotController(ROBOT),
                        output=lambda _line: None)
    try:
        res = prog.run("main")
    except RapidError as exc:
        return str(exc)
    return None if res.how == "end" else res.how


@pytest.mark.parametrize("swing", [45.0, 60.0])
def test_a_chord_that_folds_the_elbow_past_its_range_is_refused(swing: float) -> None:
    # Both targets 1 deg inside axis 3's upper end (+50 deg), axis 1 apart: the straight
    # line between them passes nearer the base, so the elbow folds further on the way.
    T, q = _targets([[-swing, 20, 49, 0, 30, 0], [swing, 20, 49, 0, 30, 0]])
    with pytest.raises(UserError) as err:
        check_linear_moves(ROBOT, T, TOOL, q)
    msg = err.value.message
    assert msg.startswith("path target 1 -> 2:") and "axis 3 would be at" in msg
    assert "so no program is written" in msg
    stop = _controller_stops(T, q)
    assert stop is not None and "50050" in stop and "axis 3" in stop


def test_moves_inside_the_range_pass_as_the_controller_runs_them() -> None:
    rng = np.random.default_rng(7)
    base = np.array([10.0, 15.0, 5.0, 20.0, 40.0, 30.0])
    q_deg = base + np.cumsum(rng.uniform(-4, 4, size=(6, 6)), axis=0)
    T, q = _targets(q_deg.tolist())
    check_linear_moves(ROBOT, T, TOOL, q)
    assert _controller_stops(T, q) is None


def test_the_refused_move_is_named_among_several() -> None:
    T, q = _targets([[-5, 20, 40, 0, 30, 0], [-40, 20, 49, 0, 30, 0],
                     [40, 20, 49, 0, 30, 0], [45, 20, 40, 0, 30, 0]])
    with pytest.raises(UserError, match=r"path target 2 -> 3: "):
        check_linear_moves(ROBOT, T, TOOL, q)
