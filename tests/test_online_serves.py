"""p(s) itself serves a program's targets (issue 20, third round): the fit keeps the program's
rules (corners at the controller's z10 blend, the start and stop ramps, the U floor) along
the path, so few targets hold the stored reference (``\\Seg:=0``). Checked on a seeded random
panel fitted, generated and run in the interpreter on the controller model, against rules
recomputed here from the executed joints (rapidgen.fit.reference.corner_accelerations and the
controller model's limits, not rapidgen.fit.segments)."""

from __future__ import annotations

import math

import numpy as np
from rapid_values import assert_corners_and_ramps, run_fitted_panel

from rapidgen.fit.segments import BAKED, SERVE_U_RATIO, corner_load, run_corner_loads
from rapidgen.fit.task import Task
from rapidgen.robot import kinematics
from rapidgen.robot.rotations import quaternion_angle, quaternion_from_matrix
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool


def test_fitted_panel_is_served_by_p_of_s_within_the_controllers_corners() -> None:
    """Random panel 3 (79 targets; 14 held the stored reference before this round, 600
    samples): p(s) serves at least 95 % of the targets; the program run in the interpreter
    puts the tool where p(s) says at every served target; every corner of the executed
    joints is within the controller's accelerations or the reference's own corner; the first
    and last step move no axis further than the reference's; U at least SERVE_U_RATIO of the
    reference's where p(s) serves."""
    _, out, prog, ctrl, ends = run_fitted_panel(3, "Panel3")
    choice = out.choice
    assert choice is not None
    served = choice.seg != BAKED
    assert served.mean() >= 0.95, f"{int((~served).sum())} of {served.size} targets baked"
    # The program passes each target's segment (1-based; 0: the stored reference).
    np.testing.assert_array_equal(np.asarray(prog.get("sPanel3"), dtype=int),
                                  np.where(served, choice.seg + 1, 0))
    # The executed program against p(s) of the segment each target uses.
    log = ctrl.joint_log()
    q = np.radians(log.joints[ends])
    task, s = out.task, out.s_path
    k = np.flatnonzero(served)
    phi_fit = -out.model.p_segment(s[k], choice.seg[k])
    T_fit = task.pose(s[k], phi_fit)
    T_exec = kinematics.fk(task.robot, q[k]) @ task.tool_T
    np.testing.assert_allclose(T_exec[:, :3, 3], T_fit[:, :3, 3], atol=1e-5)
    ang = [math.degrees(float(quaternion_angle(quaternion_from_matrix(a[:3, :3]),
                                               quaternion_from_matrix(b[:3, :3]))))
           for a, b in zip(T_exec, T_fit, strict=True)]
    assert max(ang) < 1e-3
    # The corners and ramps, recomputed from the executed joints.
    q_ref = out.reference_targets.q
    assert_corners_and_ramps(task, s, q, q_ref, rtol=1e-4, atol=1e-7)
    U_exec = np.abs(np.linalg.det(kinematics.jacobian(task.robot, q, task.tool_T)))
    U_ref = out.reference_targets.U
    assert np.all(U_exec[k] >= SERVE_U_RATIO * U_ref[k] * (1 - 1e-4))


def test_corner_loads_along_a_run_equal_the_targetwise_ones() -> None:
    """run_corner_loads (vectorised, used by the fit and corner_limits) gives corner_load's
    numbers exactly, on seeded random joints and uneven target spacing (some closer than
    the zone)."""
    rng = np.random.default_rng(7)
    task = Task(robot=load_robot(), tool_T=default_tool().tframe, task_R=np.eye(3))
    s = np.cumsum(rng.normal(size=(40, 5)) * rng.choice([0.004, 0.03], size=(40, 1)), axis=0)
    q = rng.normal(size=(40, 6))
    want = [float(corner_load(task, s, q[i - 1], q[i], q[i + 1], i)) for i in range(1, 39)]
    np.testing.assert_array_equal(run_corner_loads(task, s, q), np.array(want))
