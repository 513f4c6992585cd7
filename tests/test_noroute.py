"""fit refuses a path on which no route's linear moves stay inside the axis ranges (naming the
move, the axis and whether a smaller margin helps), instead of delivering a model whose program
generate then refuses; and the program fit checks is the one generate writes (issue 20: panels
5017 and 5021, where fit delivered and generate refused a MoveL leaving axis 3 / axis 5 range
half way between two in-range targets)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rapidgen.cli.main import main
from rapidgen.fit import reference
from rapidgen.fit.task import Task, choose_task_frame
from rapidgen.paths.csvfile import write_path_csv
from rapidgen.paths.random_panels import random_panel, scale_to_reach
from rapidgen.paths.taskpath import TaskPath
from rapidgen.robot import kinematics
from rapidgen.robot.configurations import first_move_out, moves_leaving_range
from rapidgen.robot.rotations import (
    matrix_from_quaternion,
    quaternion_from_matrix,
    quaternion_slerp,
)
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool

ROBOT = load_robot("irb140")
TOOL = default_tool().tframe


def _piece(seed: int, first: int, stop: int, every: int) -> TaskPath:
    path = scale_to_reach(random_panel(seed)[1], ROBOT)
    k = np.arange(first, stop, every)
    return TaskPath(p=path.p[k], q=path.q[k], t=None, name="piece", source="built-in")


def _route_with_moves_in_range(path: TaskPath, grid: int, margin: float) -> bool:
    """Brute force, written apart from the product: on a ``grid``-node phi grid at every target
    (every axis ``margin`` rad inside its range), on each of the 8 IK branches, is there any
    sequence of rotations (no speed rule, any turn between targets) whose every linear move
    (position linear, orientation by slerp, the branch's IK at 15 points inside the move) keeps
    axes 1, 2, 3 and 5 inside their ranges (axes 4 and 6 turn through their ends)."""
    T = path.matrices()
    n = T.shape[0]
    task = Task(robot=ROBOT, tool_T=TOOL, task_R=choose_task_frame(T[:, :3, :3]))
    s, _ = task.task_of_pose(T)
    phis = -np.pi + 2 * np.pi * np.arange(grid) / grid
    inv = np.linalg.inv(TOOL)
    Tn = task.pose(s[:, None, :], phis[None, :])                       # [n, G, 4, 4]
    qn = kinematics.ik(ROBOT, Tn @ inv)                                 # [n, G, 8, 6]
    ok = kinematics.within_limits(ROBOT, qn, margin)                    # [n, G, 8]
    quat = quaternion_from_matrix(Tn[..., :3, :3])
    lo, hi = ROBOT.q_min[[0, 1, 2, 4]], ROBOT.q_max[[0, 1, 2, 4]]
    reach = ok[0]                                                       # [G, 8]
    for i in range(n - 1):
        edge = reach[:, None, :] & ok[i + 1][None, :, :]                # [G, G, 8]
        for u in np.arange(1, 16) / 16:
            Tm = np.zeros((grid, grid, 4, 4))
            Tm[..., :3, :3] = matrix_from_quaternion(
                quaternion_slerp(quat[i][:, None, :], quat[i + 1][None, :, :], u))
            Tm[..., :3, 3] = (1 - u) * T[i, :3, 3] + u * T[i + 1, :3, 3]
            Tm[..., 3, 3] = 1.0
            qm = kinematics.ik(ROBOT, Tm @ inv)[..., [0, 1, 2, 4]]     # [G, G, 8, 4]
            with np.errstate(invalid="ignore"):
                edge &= np.all((qm >= lo) & (qm <= hi), axis=-1)
        reach = edge.any(axis=0)
        if not reach.any():
            return False
    return True


def test_fit_refuses_a_path_no_route_of_which_keeps_its_moves_in_range(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Every third target of seeded panel 5017's targets 37-71: two families of rotations,
    # apart by a band where axis 3 passes its +50 deg end; the one the path starts in closes.
    path = _piece(5017, 36, 71, 3)
    task = Task(robot=ROBOT, tool_T=TOOL, task_R=choose_task_frame(path.matrices()[:, :3, :3]))
    s, _ = task.task_of_pose(path.matrices())
    # Paintable by the definition: a rotation 0.5 deg inside at every target...
    assert reference.paintable(task, s)[0]
    # ... but no route links them by moves that stay in range, even at margin 0.
    assert not _route_with_moves_in_range(path, 60, 0.0)
    csv = tmp_path / "piece.csv"
    write_path_csv(path, csv)
    out = tmp_path / "model.json"
    code = main(["fit", "--path", str(csv), "-o", str(out), "--samples", "200", "-q"])
    err = capsys.readouterr().err
    assert code == 1 and not out.exists()
    assert err.count("error:") == 1 and "Traceback" not in err
    assert err.startswith(f"{csv}: error: path target 11 -> 12: no route keeps every linear "
                          "move (MoveL, as the controller runs it) inside the axis ranges")
    assert "at any axis speed" in err and "finds no route either" in err
    assert "would be at" in err and "beyond its range" in err
    assert "No axis margin gives such a route (tried down to 0 deg)" in err
    assert "no model is written" in err


def test_where_the_references_move_leaves_the_range_fit_finds_a_route_that_runs(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Every second target of seeded panel 5021's targets 51-85: the reference's relaxed
    # route had a MoveL that left an axis range (its moves are now kept in the margin by the
    # reference's own rounds, or else computed again by moveroute); a program runs.
    from rapidinterp.api import load_sources

    from rapidgen.controller.model import RobotController

    path = _piece(5021, 50, 85, 2)
    csv = tmp_path / "piece.csv"
    write_path_csv(path, csv)
    model = tmp_path / "model.json"
    assert main(["fit", "--path", str(csv), "-o", str(model), "--samples", "200"]) == 0
    warned = capsys.readouterr().err
    # What it gave up: the axis speeds, and by how much.
    assert "the reference keeps them within 2x their speeds" in warned
    out = tmp_path / "prog"
    assert main(["generate", str(model), "--path", str(csv), "--zone", "fine",
                 "-o", str(out)]) == 0
    mods = {f.name: f.read_text() for f in out.glob("*.mod")}
    ctrl = RobotController(ROBOT)
    prog = load_sources(mods, controller=ctrl, output=lambda _line: None)
    assert prog.run("main").how == "end"
    assert len(ctrl.motions) == len(path)
    # Every move in range as the controller model ran it, at its own fine steps.
    q = np.radians(ctrl.joint_log().joints)
    assert np.all(kinematics.within_limits(ROBOT, q))


def test_the_move_check_follows_axis_4_past_its_range_end_as_the_controller_does() -> None:
    # Axis 4 at -190 deg, then the same wrist a turn away at +150 deg (-210 deg): both targets
    # are in range, but MoveL turns axis 4 the short way, through -200 deg.
    from test_linear_moves import _controller_stops

    from rapidgen.errors import UserError
    from rapidgen.robot.configurations import check_linear_moves

    q = np.radians([[0.0, 10.0, 10.0, -190.0, 40.0, 0.0], [0.0, 10.0, 10.0, 150.0, 40.0, 0.0]])
    T = kinematics.fk_tcp(ROBOT, q, TOOL)
    assert moves_leaving_range(ROBOT, T, TOOL, q).tolist() == [True]
    with pytest.raises(UserError, match=r"path target 1 -> 2: .*axis 4 would be at -20") as err:
        check_linear_moves(ROBOT, T, TOOL, q)
    # How far the wrist turns on the move, and how near axis 5 comes to the singularity (it
    # stays at 40 deg here: the two wrists differ in axis 4 only).
    words = err.value.message
    turn = float(words.split("axis 4 turns through ")[1].split(" deg")[0])
    assert 15 <= turn <= 25
    assert "while axis 5 comes within 40.0 deg of 0 (the wrist singularity)" in words
    stop = _controller_stops(T, q)
    assert stop is not None and "50050" in stop and "axis 4" in stop


def test_move_flags_agree_with_the_first_move_named() -> None:
    rng = np.random.default_rng(11)
    for _ in range(5):
        base = np.array([0.0, 20.0, 45.0, 0.0, 30.0, 0.0])
        q_deg = base + np.cumsum(rng.uniform(-25, 25, size=(6, 6)) * [1, 0.2, 0.2, 1, 1, 1],
                                 axis=0)
        q = np.radians(q_deg)
        q = np.clip(q, ROBOT.q_min + 1e-3, ROBOT.q_max - 1e-3)
        T = kinematics.fk_tcp(ROBOT, q, TOOL)
        flags = moves_leaving_range(ROBOT, T, TOOL, q)
        first = first_move_out(ROBOT, T, TOOL, q)
        assert (first is None) == (not flags.any())
        if first is not None:
            # the first point along the moves: the earliest fraction, then the earliest move
            assert flags[first[0]]
        for i in range(len(T) - 1):
            one = moves_leaving_range(ROBOT, T[i:i + 2], TOOL, q[i:i + 2])
            assert bool(one[0]) == bool(flags[i])


def test_the_move_checked_search_finds_a_route_whose_moves_stay_in_range() -> None:
    # The search fit falls back on where the reference's route has a move leaving a range
    # (rapidgen.fit.moveroute), on the piece of seeded panel 5021 where such a route exists:
    # every move of its route passes the program's move check (MoveL followed at 15 points).
    from rapidgen.fit import moveroute
    from rapidgen.fit.pathfit import program_moves_out

    path = _piece(5021, 50, 85, 2)
    task = Task(robot=ROBOT, tool_T=TOOL, task_R=choose_task_frame(path.matrices()[:, :3, :3]))
    s, _ = task.task_of_pose(path.matrices())
    dt = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1) / 0.5
    got = moveroute.move_route(task, s, dt, reference.HARD_MARGIN)
    assert got is not None
    assert program_moves_out(task, s, got.phi, got.cfx) is None
    q = task.ik(s, got.phi, got.cfx)
    assert np.all(kinematics.within_limits(ROBOT, q, reference.HARD_MARGIN - 1e-9))
