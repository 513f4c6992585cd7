"""How a program serves each target: a model segment, or the path-level reference baked in
(``\\Seg:=0``) where no segment is good enough (issue 11: a working program for every
paintable path, never below a baseline unless the reference is, not faster than the best
baseline). Checked against the rules recomputed here, in the interpreter, and end to end on the
IRB 140 controller model."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rapid_values import WOBJ0, assert_corners_and_ramps, run_fitted_panel, tool_value, wobj_value
from rapidinterp.api import load_sources
from rapidinterp.errors import RapidError

from rapidgen.errors import UserError
from rapidgen.fit import baselines as baselines_mod
from rapidgen.fit.modelfile import load_model, task_of_pose
from rapidgen.fit.segments import (
    BAKED,
    BELOW_TOL,
    MIN_U_RATIO,
    VERIFY_MARGIN,
    choose_program,
    path_step_rate,
)
from rapidgen.fit.strategies import task_for_model
from rapidgen.paths.load import load_path
from rapidgen.rapid import codegen
from rapidgen.robot import kinematics
from rapidgen.robot.rotations import quaternion_angle, quaternion_from_matrix
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import parse_tooldata

GOLDEN = Path(__file__).parent / "golden"


def _check_rules(choice: Any, task: Any, s: np.ndarray, phi_ref: np.ndarray,
                 bl: dict[str, baselines_mod.Baseline]) -> None:
    """Every rule of choose_program, recomputed from the joints of the choice."""
    robot = task.robot
    q = task.ik(s, choice.phi, choice.cfx)
    assert np.all(kinematics.within_limits(robot, q, VERIFY_MARGIN))
    U = np.abs(np.linalg.det(kinematics.jacobian(robot, q, task.tool_T)))
    q_ref = task.ik(s, phi_ref, choice.cfx)
    U_ref = np.abs(np.linalg.det(kinematics.jacobian(robot, q_ref, task.tool_T)))
    baked = choice.seg == BAKED
    np.testing.assert_allclose(choice.phi[baked], phi_ref[baked], atol=1e-12)
    served = ~baked
    assert np.all(U[served] >= MIN_U_RATIO * U_ref[served] * (1 - 1e-9))
    for b in bl.values():
        floor = (1 - BELOW_TOL) * b.U
        bad = b.feasible & (floor * (1 - 1e-9) > U) & ~(U_ref < floor)
        assert not np.any(bad), b.name
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    rate = path_step_rate(q, ds)
    rate_ref = path_step_rate(q_ref, ds)
    assert choice.qdot_cap is not None
    assert np.all(rate <= np.maximum(choice.qdot_cap, rate_ref) * (1 + 1e-6))
    # The corners (issue 20): the controller's z10 blend at twice the programmed speed within
    # the axis accelerations the controller model plans with, or the reference's own corner;
    # at the start and the stop no axis moves further on the first or last step than the
    # reference's does (the controller's ramps from and to standstill run along them).
    assert_corners_and_ramps(task, s, q, q_ref, rtol=1e-6, atol=1e-9)


def _golden_inputs() -> tuple[Any, Any, np.ndarray, dict[str, Any], np.ndarray]:
    """(model, task, s[N, 5], baselines, phi = -p(s) rad) of the golden model on its path."""
    model = load_model(GOLDEN / "model.json")
    path = load_path(GOLDEN / "path.csv")
    task = task_for_model(model, load_robot())
    s, phi_own = task_of_pose(model, path.matrices())
    bl = baselines_mod.compute_baselines(task, s, np.unwrap(phi_own))
    return model, task, s, bl, -model.p(s)


def test_choice_keeps_every_rule_on_random_references() -> None:
    """The golden fixture's p(s) against seeded random references near it: targets the
    segment cannot serve are baked, every served target keeps the rules, and the reference
    everywhere is always possible."""
    model, task, s, bl, phi_fit = _golden_inputs()
    rng = np.random.default_rng(11)
    baked_seen = served_seen = False
    for _ in range(12):
        phi_ref = phi_fit + np.radians(rng.normal(0.0, 20.0, s.shape[0]))
        q_ref = task.ik(s, phi_ref, 0)
        if not np.all(kinematics.within_limits(task.robot, q_ref, VERIFY_MARGIN)):
            continue
        choice = choose_program(model, task, s, 0, phi_ref, bl)
        _check_rules(choice, task, s, phi_ref, bl)
        baked_seen |= bool(np.any(choice.seg == BAKED))
        served_seen |= bool(np.any(choice.seg != BAKED))
    assert baked_seen and served_seen   # the draws exercise both kinds of target
    # The reference equal to the fit: every target served by the segment.
    choice = choose_program(model, task, s, 0, phi_fit, bl)
    assert np.all(choice.seg == 0)


def test_choice_changes_to_the_baked_reference_only_where_the_corner_allows() -> None:
    """A reference a few degrees off the fit over part of the path: changing between the
    segment and the baked reference there would make a corner the controller slows down for
    (as measured on random panels, where the changes were where the program slowed); the
    choice keeps every corner within the limits or the reference's own."""
    model, task, s, bl, phi_fit = _golden_inputs()
    n = s.shape[0]
    tested = 0
    for lo, hi, deg in ((0, n // 2, 8.0), (n // 3, n, -8.0), (1, n - 1, 6.0)):
        phi_ref = phi_fit.copy()
        phi_ref[lo:hi] += math.radians(deg)
        if not np.all(kinematics.within_limits(task.robot, task.ik(s, phi_ref, 0), VERIFY_MARGIN)):
            continue
        choice = choose_program(model, task, s, 0, phi_ref, bl)
        _check_rules(choice, task, s, phi_ref, bl)
        # The change between segment and reference is where a corner could break the rule
        # (_check_rules); without the corner rule in choose_program this case fails.
        tested += 1
    assert tested >= 2


def test_reference_that_breaks_the_margin_is_refused_by_target() -> None:
    model = load_model(GOLDEN / "model.json")
    path = load_path(GOLDEN / "path.csv")
    task = task_for_model(model, load_robot())
    s, _ = task_of_pose(model, path.matrices())
    phi = -model.p(s)
    assert choose_program(model, task, s, 0, phi, {}).seg.tolist() == [0] * s.shape[0]
    s[2, 0] += 2.0      # target 3 two metres further out: out of reach
    with pytest.raises(UserError, match="path target 3: even the path-level reference"):
        choose_program(model, task, s, 0, phi, {})


def _seg_bench() -> str:
    return """MODULE SegBench
    VAR robtarget out;
    VAR num caught := 0;

    PROC Try(robtarget t, tooldata tl, wobjdata wo, num sg)
        caught := 0;
        out := RedTarget(t, tl \\WObj:=wo \\Seg:=sg);
    ERROR
        caught := ERRNO;
        RETURN;
    ENDPROC
ENDMODULE
"""


def test_seg_zero_returns_the_stored_pose_normalised_and_other_numbers_are_refused() -> None:
    model = load_model(GOLDEN / "model.json")
    red = codegen.render_redundancy(model, "model.json")
    prog = load_sources({red.filename: red.text, "SegBench.mod": _seg_bench()})
    tool = tool_value(parse_tooldata(model.tooldata))
    wobj = wobj_value(WOBJ0)
    q = np.array([0.3, 0.6, 0.33, 0.65]) * 2.0          # not normalised
    target = [[550.0, 0.0, 650.0], q, [0, -1, 1, 0], [9e9] * 6]
    prog.call("Try", target, tool, wobj, 0)
    assert prog.get("caught") == 0
    out = prog.get("out")
    assert np.allclose(out.trans, [550.0, 0.0, 650.0]) and list(out.robconf) == [0, -1, 1, 0]
    assert float(np.degrees(quaternion_angle(np.array(out.rot), q / np.linalg.norm(q)))) < 1e-3
    assert abs(np.linalg.norm(out.rot) - 1.0) < 1e-6
    for bad in (2, -1):
        prog.call("Try", target, tool, wobj, bad)
        assert prog.get("caught") == 72
    prog.call("Try", [[550.0, 0.0, 650.0], [0.0, 0.0, 0.0, 0.0], [0, 0, 0, 0], [9e9] * 6],
              tool, wobj, 0)
    assert prog.get("caught") == 72
    # Seg 0 still checks the tool: another TCP is refused.
    tool[1][0] = tool[1][0] + np.array([0.0, 5.0, 0.0])
    prog.call("Try", target, tool, wobj, 0)
    assert prog.get("caught") == 72
    with pytest.raises(RapidError):
        prog.call("RedTarget", [[550.0, 0.0, 650.0], [0.0, 0.0, 0.0, 0.0], [0, 0, 0, 0],
                                [9e9] * 6], tool_value(parse_tooldata(model.tooldata)))


def test_panel_the_former_generate_refused_runs_on_the_controller_model() -> None:
    """Panel 46 of the generator: `generate` stopped with "path target 5: the fitted phi of
    segment(s) 1 puts an axis within 0.5 deg of its range end", and the reference itself
    (relaxed to any motion along the whole path) failed between targets 6 and 7 on the
    controller. Now: fit, generate, run; every rule holds at the executed joints."""
    path, out, prog, ctrl, ends = run_fitted_panel(46, "Panel46")
    robot = out.task.robot
    log = ctrl.joint_log()
    q = np.radians(log.joints[ends])
    U_exec = np.abs(np.linalg.det(kinematics.jacobian(robot, q, out.task.tool_T)))
    U_ref = out.reference_targets.U
    r = U_exec / U_ref
    assert float(np.exp(np.mean(np.log(r)))) >= 0.98 and float(r.min()) >= MIN_U_RATIO - 1e-4
    for b in out.baselines.values():
        below = b.feasible & (U_exec < (1 - BELOW_TOL) * b.U * (1 - 1e-4))
        ref_below = b.feasible & (U_ref < (1 - BELOW_TOL) * b.U)
        assert not np.any(below & ~ref_below), b.name
    # Baked targets hold the reference's orientation in the program, with \Seg 0.
    choice = out.choice
    assert choice is not None
    seg = np.asarray(prog.get("sPanel46"), dtype=int)
    np.testing.assert_array_equal(seg, np.where(choice.seg == BAKED, 0, choice.seg + 1))
    stored = prog.get("pPanel46")
    T_ref = out.task.pose(out.s_path, choice.phi)
    for i in np.flatnonzero(choice.seg == BAKED):
        q_stored = np.array(stored[i].rot, dtype=float)
        assert math.degrees(float(quaternion_angle(
            q_stored, quaternion_from_matrix(T_ref[i, :3, :3])))) < 1e-3
    # Joint speed between targets: within the cap, or the reference's own step.
    ds = np.linalg.norm(np.diff(path.p, axis=0), axis=1)
    rate = path_step_rate(q, ds)
    rate_ref = path_step_rate(out.reference_targets.q, ds)
    cap = choice.qdot_cap if choice.qdot_cap is not None else math.inf
    assert np.all(rate <= np.maximum(cap, rate_ref) * (1 + 1e-3))
