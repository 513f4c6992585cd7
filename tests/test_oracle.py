"""The random-panel benchmark's brute-force optimum (benchmarks/random_panels.py, issue 20)
keeps its joint-speed rules during every move, not only from target to target.

Checked independently of the oracle's own interpolation: the poses DURING each move are the
controller's, followed as generate follows a program's MoveL
(:func:`rapidgen.robot.configurations.linear_move_joints`: position linear, orientation by
quaternion slerp between the two targets' TCP frames at the route's phi, each point the IK
solution nearest the point before).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from rapidgen.fit.task import Task, choose_task_frame
from rapidgen.paths.random_panels import random_panel
from rapidgen.paths.taskpath import TaskPath
from rapidgen.robot.configurations import linear_move_joints
from rapidgen.robot.rotations import quaternion_from_matrix
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import random_panels as rp

GRID = 72  # 5-deg grid: coarse, so that the moves between nodes are long


def _short_path(seed: int, every: int, count: int) -> TaskPath:
    path = random_panel(seed)[1]
    M = path.matrices()[::every][:count]
    return TaskPath(p=M[:, :3, 3], q=quaternion_from_matrix(M[:, :3, :3]))


def _during_motion(robot, path: TaskPath, tool_T, opt: rp.Optimum) -> tuple[np.ndarray, np.ndarray]:
    """(|dq| [n - 1, m, 6] rad of the route's sub-steps, q [n - 1, m - 1, 6] DURING the moves)."""
    T = path.matrices()
    task = Task(robot=robot, tool_T=tool_T, task_R=choose_task_frame(T[:, :3, :3]))
    s, _ = task.task_of_pose(T)
    Tr = task.pose(s, opt.phi)                              # the route's TCP frames
    mids = linear_move_joints(robot, Tr, tool_T, opt.q, np.asarray(rp.DURING))
    chain = np.concatenate([opt.q[:-1, None], mids, opt.q[1:, None]], axis=1)
    steps = np.abs(np.diff(chain, axis=1))
    steps[..., 5] = np.minimum(steps[..., 5], 2 * np.pi - steps[..., 5])
    return steps, mids


@pytest.mark.parametrize("seed", [1, 4])
def test_optimum_keeps_axis_speeds_during_each_move(seed: int) -> None:
    robot = load_robot("irb140")
    tool_T = default_tool().tframe
    path = _short_path(seed, every=3, count=14)
    opt = rp.optimum(robot, path, tool_T, grid=GRID)
    assert opt is not None and opt.rules.startswith("axis speeds")
    steps, mids = _during_motion(robot, path, tool_T, opt)
    ds = np.linalg.norm(np.diff(path.p, axis=0), axis=1)
    m = len(rp.DURING) + 1
    lim = np.asarray(robot.qd_max) * (ds / m)[:, None] / rp.SPEED          # [n - 1, 6]
    # The oracle turns phi linearly with the frame at phi = 0 slerped; the controller slerps
    # the turned frames: the same to second order in the step, hence the 3 % tolerance.
    assert np.all(steps <= 1.03 * lim[:, None, :] + 1e-4)
    lo = np.asarray(robot.q_min) + rp.MARGIN - 1e-3
    hi = np.asarray(robot.q_max) - rp.MARGIN + 1e-3
    assert np.all((mids >= lo) & (mids <= hi))


def test_a_spin_between_two_targets_is_seen_by_the_optimum(monkeypatch) -> None:
    """Axis 6 made to spin by 1 rad at the middle of one move, on every node, only there:
    no route then keeps the axis speeds, so the optimum relaxes them, although every target
    is as before."""
    robot = load_robot("irb140")
    tool_T = default_tool().tframe
    path = _short_path(1, every=3, count=8)
    plain = rp.optimum(robot, path, tool_T, grid=GRID)
    assert plain is not None and plain.rules.startswith("axis speeds")
    real = rp._during_joints

    def spun(*args, **kwargs):
        q = real(*args, **kwargs)
        q[3, rp.DURING.index(0.5), :, :, 5] += np.float32(1.0)
        return q

    monkeypatch.setattr(rp, "_during_joints", spun)
    moved = rp.optimum(robot, path, tool_T, grid=GRID)
    assert moved is not None and not moved.rules.startswith("axis speeds")
