"""Issue 20, the programmed speed held: the reference's steps keep each axis within what the
controller allows at twice the programmed speed (and the start and stop ramps within the TCP's
own), or within the best feasible baseline's motion there; so the program is slow at v1000 on
no more of the path than the careful programmer's constant rotation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from rapidgen.fit import baselines, pathfit, reference, segments
from rapidgen.fit.strategies import _make
from rapidgen.fit.task import Task, choose_task_frame
from rapidgen.paths.random_panels import random_panel
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool
from rapidgen.sim import cycle

ROBOT = load_robot()
TOOL = default_tool()


def test_the_allowance_is_the_controllers_rule_at_twice_the_speed_or_the_baselines() -> None:
    # A straight 200 mm line, 20 mm steps at v500: 0.04 s per step.
    n, step, v = 11, 0.02, 0.5
    s = np.zeros((n, 5))
    s[:, 0] = step * np.arange(n)
    dt = np.full(n - 1, step / v)
    qd = np.radians([200.0, 200, 260, 360, 360, 450])
    qdd = np.radians([2000.0, 2000, 2600, 3600, 3600, 4500])
    a = 20.0  # the IRB 140's TCP acceleration (m/s^2)
    assert np.allclose(ROBOT.qd_max, qd) and np.allclose(ROBOT.qdd_max, qdd)
    assert ROBOT.tcp_acc_max == pytest.approx(a)
    task = Task(robot=ROBOT, tool_T=TOOL.tframe)
    got = reference.motion_allowance(task, s, dt)
    # At v1000 an axis covers qd * 0.02 s per step; the ramps from and to standstill run
    # (1 m/s)^2 / (2 a) = 25 mm from each end: the first two and the last two steps, where an
    # axis may move qdd / a * 20 mm (its acceleration at the TCP's own a).
    want = np.tile(qd * 0.02, (n - 1, 1))
    ramp = [0, 1, n - 3, n - 2]
    want[ramp] = np.minimum(want[ramp], qdd / a * step)
    assert np.allclose(got, want, rtol=1e-12)
    # A baseline that moves axis 1 by 5 deg per step widens axis 1's allowance to that,
    # and on the ramps every axis's by the same ratio to its acceleration limit.
    base = np.zeros((n, 6))
    base[:, 0] = np.radians(5.0) * np.arange(n)
    got = reference.motion_allowance(task, s, dt, base)
    want_b = want.copy()
    want_b[:, 0] = np.maximum(want[:, 0], np.radians(5.0))
    per = max(1 / a, np.radians(5.0) / (qdd[0] * step))
    want_b[ramp] = np.minimum(np.maximum(np.tile(qd * 0.02, (4, 1)), base_steps(base)[ramp]),
                              qdd * per * step)
    assert np.allclose(got, want_b, rtol=1e-12)


def base_steps(q: np.ndarray) -> np.ndarray:
    return np.abs(np.diff(q, axis=0))


def _reference_and_const(seed: int) -> tuple[Task, np.ndarray, object, baselines.Baseline,
                                             np.ndarray]:
    _, path = random_panel(seed)
    T = path.matrices()
    task = Task(robot=ROBOT, tool_T=TOOL.tframe, task_R=choose_task_frame(T[:, :3, :3]))
    s, phi_own = task.task_of_pose(T)
    s[:, 3] = np.unwrap(s[:, 3])
    run = pathfit.reference_and_baselines(task, path, s, np.unwrap(phi_own))
    best = baselines.best_feasible(run.baselines)
    assert best is not None
    return task, s, run, best, np.linalg.norm(np.diff(path.p, axis=0), axis=1)


def test_the_reference_holds_v1000_where_the_best_constant_does(monkeypatch: pytest.MonkeyPatch
                                                                 ) -> None:
    # Seeded random panel 37: a route of best U turns axis 2 up to 1.35x what the controller
    # allows at v1000 where the constant rotation stays within it (measured before this rule:
    # the reference 44 % of the path below 95 % of v1000, the constant 33 %).
    task, s, run, best, ds = _reference_and_const(37)
    ref = _make("reference", task, s, run.targets.phi, run.targets.cfx)
    const = _make("const", task, s, best.phi, best.cfx)
    fig = {k: cycle.strategy_cycle(st, TOOL.tframe, ROBOT, 1000.0, "z10")
           for k, st in (("reference", ref), ("const", const))}
    assert fig["reference"].share_slow <= fig["const"].share_slow + 1e-4
    # Step by step: no axis moves more than its allowance, up to the grid's resolution (the
    # slack of a quarter of one 2-deg grid step's motion).
    q = np.radians(ref.q_deg)
    allow = reference.motion_allowance(task, s, ds / reference.DEFAULT_PROGRAM_SPEED, best.q)
    grid = np.abs(reference._joint_diff(
        task.ik(s, run.targets.phi + 2 * math.pi / reference.PATH_GRID, run.targets.cfx) - q))
    slack = reference.FAST_SLACK * reference.SLACK * np.fmax(grid[:-1], grid[1:])
    d = np.abs(reference._joint_diff(np.diff(q, axis=0)))
    assert np.all(d <= allow + slack + 1e-9)
    # The rule is what does it: without it the route turns axis 2 faster again.
    monkeypatch.setattr(reference, "motion_allowance",
                        lambda task, s, dt, base_q=None: np.full((len(dt), 6), np.inf))
    _, _, run0, _, _ = _reference_and_const(37)
    ref0 = _make("reference", task, s, run0.targets.phi, run0.targets.cfx)
    slow0 = cycle.strategy_cycle(ref0, TOOL.tframe, ROBOT, 1000.0, "z10").share_slow
    # (0.05 over the constant's before the corner programme of rapidgen.fit.corners, 0.02
    # before the corner easing priced below 95 % of the speed and the refinement's rules during
    # the moves, which relieve some of it: now 34.9 % of the path against the constant's
    # 33.2 % and 30.0 % with the rule.)
    assert slow0 > fig["const"].share_slow
    assert slow0 > fig["reference"].share_slow + 0.02


def test_the_programs_steps_keep_the_rule_or_the_references_own() -> None:
    task, s, run, best, ds = _reference_and_const(37)
    rules = segments.target_rules(task, s, run.targets.cfx, run.targets.phi, run.baselines)
    allow = reference.motion_allowance(task, s, ds / reference.DEFAULT_PROGRAM_SPEED, best.q)
    d_ref = np.abs(reference._joint_diff(np.diff(run.targets.q, axis=0)))
    assert np.allclose(rules.axis_lim, np.maximum(allow, d_ref), rtol=1e-8, atol=1e-11)
    # The reference's own steps always pass; a step 10 % beyond an axis's limit does not.
    q = run.targets.q
    assert np.all(rules.steps_ok(q[:-1], q[1:], np.arange(len(ds))))
    i = int(np.argmax(rules.axis_lim[:, 1] > d_ref[:, 1] * 1.2))
    qb = q[i + 1].copy()
    qb[1] = q[i, 1] + 1.1 * rules.axis_lim[i, 1]
    no_norm = dataclasses.replace(rules, lim=np.full_like(rules.lim, np.inf))
    assert bool(no_norm.steps_ok(q[i], q[i + 1], i))
    assert not bool(no_norm.steps_ok(q[i], qb, i))
