"""Helpers the tests share: Python values of RAPID records, and a fitted panel run on the
IRB 140 controller model."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rapidgen.robot.rotations import quaternion_from_matrix
from rapidgen.robot.tooldata import parse_wobjdata

WOBJ0 = '[FALSE,TRUE,"",[[0,0,0],[1,0,0,0]],[[0,0,0],[1,0,0,0]]]'


def tool_value(tool: Any) -> list[Any]:
    """A tooldata value (mm) for RapidProgram.call, from a parsed tool (m)."""
    q = quaternion_from_matrix(tool.tframe[:3, :3])
    return [tool.robhold, [tool.tframe[:3, 3] * 1000, q],
            [tool.mass, tool.cog * 1000, tool.aom, *tool.inertia]]


def wobj_value(text: str) -> list[Any]:
    """A wobjdata value (mm) for RapidProgram.call, from a wobjdata literal."""
    w = parse_wobjdata(text)
    return [w.robhold, w.ufprog, w.ufmec,
            [w.uframe[:3, 3] * 1000, quaternion_from_matrix(w.uframe[:3, :3])],
            [w.oframe[:3, 3] * 1000, quaternion_from_matrix(w.oframe[:3, :3])]]


def run_fitted_panel(seed: int, name: str) -> tuple[Any, Any, Any, Any, np.ndarray]:
    """Random panel ``seed``: fit (600 samples), generate (zone fine), run on the controller
    model to its end. Returns (path, fit outcome, program, controller, log rows at the end of
    each move)."""
    from rapidinterp.api import load_sources

    from rapidgen.controller.model import RobotController
    from rapidgen.fit.pathfit import fit_model
    from rapidgen.paths.random_panels import random_panel
    from rapidgen.rapid import codegen
    from rapidgen.robot.spec import load_robot
    from rapidgen.robot.tooldata import default_tool

    _, path = random_panel(seed)
    out = fit_model(path, default_tool(), load_robot(), samples=600, seed=1, progress=False)
    mods = codegen.generate(out.model, "model.json", path,
                            codegen.ProgramOptions(name=name, zone="fine"))
    ctrl = RobotController()
    prog = load_sources({m.filename: m.text for m in mods}, controller=ctrl,
                        output=lambda _line: None)
    assert prog.run("main").how == "end"
    ends = np.cumsum([m.steps for m in ctrl.motions]) - 1
    assert len(ends) == len(path)
    return path, out, prog, ctrl, ends


def corner_loads(task: Any, s: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Per inner target of s[N, 5]: the largest axis acceleration of the z10 blend at 1 m/s
    (twice v500) of joints q[N, 6] (rad) over the controller model's limit
    (rapidgen.controller.motion.Limits), computed apart from rapidgen.fit.segments."""
    from rapidgen.controller.motion import Limits
    from rapidgen.fit.reference import corner_accelerations

    lim = Limits.of(task.robot)
    dt = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1) / 1.0
    return np.asarray(np.max(np.abs(corner_accelerations(s, q, dt)) / (lim.qdd_max * lim.margin),
                             axis=1))


def assert_corners_and_ramps(task: Any, s: np.ndarray, q: np.ndarray, q_ref: np.ndarray,
                             rtol: float, atol: float) -> None:
    """The program's rules at the targets, from its joints q[N, 6] and the reference's q_ref
    (rad): every corner within the controller's accelerations or the reference's own corner,
    and no axis moving further on the first or last step (the ramps) than the reference's."""
    load, load_ref = corner_loads(task, s, q), corner_loads(task, s, q_ref)
    assert np.all(load <= np.maximum(1.0, load_ref) * (1 + rtol))
    for i in (0, s.shape[0] - 2):
        d, d_ref = np.abs(q[i + 1] - q[i]), np.abs(q_ref[i + 1] - q_ref[i])
        d[5], d_ref[5] = (min(x, 2 * np.pi - x) for x in (d[5], d_ref[5]))
        assert np.all(d <= d_ref * (1 + rtol) + atol), i


def panel_piece(seed: int, n: int, every: int) -> tuple[Any, np.ndarray]:
    """(IRB 140 task with the default gun, task points s[n, 5] m/rad, s[:, 3] unwrapped) of
    targets 0, every, 2 every, ... of seeded random panel ``seed`` (n of them)."""
    from rapidgen.fit import reference
    from rapidgen.fit.task import Task, choose_task_frame, limit_scale
    from rapidgen.paths.random_panels import random_panel
    from rapidgen.paths.taskpath import TaskPath
    from rapidgen.robot.spec import load_robot
    from rapidgen.robot.tooldata import default_tool

    _, path = random_panel(seed)
    k = np.arange(0, every * n, every)[:n]
    sub = TaskPath(p=path.p[k], q=path.q[k], t=None, name="sub", source="built-in")
    T = sub.matrices()
    task = Task(robot=load_robot("irb140"), tool_T=default_tool().tframe,
                task_R=choose_task_frame(T[:, :3, :3]),
                limit_margin=limit_scale(reference.HARD_MARGIN))
    s, _ = task.task_of_pose(T)
    s[:, 3] = np.unwrap(s[:, 3])
    return task, s


@dataclass
class _RouteStrategy:
    """The fields :func:`rapidgen.sim.cycle.strategy_cycle` reads of a strategy."""

    name: str
    label: str
    T: NDArray[np.float64]
    conf: NDArray[np.int64]
    feasible: NDArray[np.bool_]
    why: str = ""


def route_slow_share(task: Any, s: np.ndarray, phi: np.ndarray, cfx: int, robot: Any,
                     tool_T: np.ndarray, speed: float = 1000.0, zone: str = "z10") -> float:
    """The share of the path the controller model runs the route phi[N] (rad, branch cfx)
    through s[N, 5] below 95 % of ``speed`` (mm/s) with ``zone``: its own planner's log."""
    from rapidgen.fit.strategies import continue_joints
    from rapidgen.robot import kinematics
    from rapidgen.sim import cycle

    q = continue_joints(robot, task.ik(s, phi, cfx))
    st = _RouteStrategy("route", "route", task.pose(s, phi), kinematics.confdata(robot, q),
                        np.ones(s.shape[0], dtype=bool))
    f = cycle.strategy_cycle(st, tool_T, robot, speed, zone)
    assert f.ran, f.why
    return float(f.share_slow)


def jagged_rules(task: Any, s: np.ndarray, phi: np.ndarray, cfx: int, speed: float = 1.0
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, np.ndarray]:
    """Seeded rules for a route phi[N] (rad, branch cfx) through s[N, 5] at ``speed`` (m/s):
    (dt[N - 1] s, its joints q0[N, 6] rad, their step motion d0[N - 1, 6] rad, a joint-speed
    cap (rad/s: the median step's) and a motion allowance [N - 1, 6] (rad: 60 % quantile of
    each axis's steps), so that the route breaks both at some steps."""
    from rapidgen.fit import reference

    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    dt = ds / speed
    q0 = task.ik(s, phi, cfx)
    d0 = np.abs(reference._joint_diff(np.diff(q0, axis=0)))
    cap = float(np.median(np.linalg.norm(d0, axis=1) / dt))
    allow = np.quantile(d0, 0.6, axis=0)[None, :].repeat(d0.shape[0], axis=0)
    return dt, q0, d0, cap, allow


def consecutive_piece(seed: int, n: int) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray]:
    """(IRB 140 task with the default gun, task points s[n, 5] m/rad with s[:, 3] unwrapped,
    the path's own phi[n] rad unwrapped, step lengths ds[n - 1] m) of n consecutive targets of
    seeded random panel ``seed``, from a seeded random start."""
    from rapidgen.fit.task import Task, choose_task_frame
    from rapidgen.paths.random_panels import random_panel
    from rapidgen.robot.spec import load_robot
    from rapidgen.robot.tooldata import default_tool

    _, path = random_panel(seed)
    T = path.matrices()
    task = Task(robot=load_robot("irb140"), tool_T=default_tool().tframe,
                task_R=choose_task_frame(T[:, :3, :3]))
    s, phi = task.task_of_pose(T)
    s[:, 3] = np.unwrap(s[:, 3])
    a = int(np.random.default_rng(seed).integers(0, s.shape[0] - n))
    s, phi = s[a:a + n], np.unwrap(phi[a:a + n])
    return task, s, phi, np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)


def jagged_reference(task: Any, s: np.ndarray, seed: int, deg: float = 2.0
                     ) -> tuple[np.ndarray, int]:
    """The reference at 500 mm/s (not eased) through s[N, 5] with +-``deg`` of seeded noise on
    its phi (rad), kept where the noisy pose is within the axis margin: (phi[N], cfx)."""
    from rapidgen.fit import reference
    from rapidgen.robot import kinematics

    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    ref = reference.path_reference(task, s, ds / 0.5, ease=False)
    rng = np.random.default_rng(seed)
    phi = ref.phi + np.radians(rng.uniform(-deg, deg, s.shape[0]))
    ok = kinematics.within_limits(task.robot, task.ik(s, phi, ref.cfx), reference.HARD_MARGIN)
    return np.where(ok, phi, ref.phi), ref.cfx


def assert_kept_within(task: Any, q0: np.ndarray, q1: np.ndarray, dt: np.ndarray,
                       cap: float, allow: np.ndarray, margin: float) -> None:
    """A route changed from joints q0[N, 6] to q1[N, 6] (rad) keeps every axis ``margin``
    (rad) inside its range, U within EASE_U_COST of q0's at every point, and no step
    (``dt[N - 1]`` s) above the joint-speed cap (rad/s) or an axis above ``allow[N - 1, 6]``
    (rad) unless q0's step was already."""
    from rapidgen.fit import reference
    from rapidgen.robot import kinematics

    assert np.all(kinematics.within_limits(task.robot, q1, margin))
    U0, U1 = task.manipulability(q0), task.manipulability(q1)
    assert np.all(U1 >= (1 - reference.EASE_U_COST) * U0 * (1 - 1e-12))
    d0 = np.abs(reference._joint_diff(np.diff(q0, axis=0)))
    d1 = np.abs(reference._joint_diff(np.diff(q1, axis=0)))
    rate0, rate1 = np.linalg.norm(d0, axis=1) / dt, np.linalg.norm(d1, axis=1) / dt
    assert np.all(rate1 <= np.maximum(cap, rate0) * (1 + 1e-9))
    assert np.all(d1 <= np.maximum(allow, d0) * (1 + 1e-9))
