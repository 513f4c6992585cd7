"""Random-panel benchmark (issues 11, 20): every paintable panel gets a program, held against
an independent brute-force optimum.

    nice -n 10 python benchmarks/random_panels.py      # --n 30 --samples 5000 --first-seed 0
    nice -n 10 python benchmarks/random_panels.py --robot irb2600_12_165 --n 5

Draws seeded random raster panels (:mod:`rapidgen.paths.random_panels`), keeps those on which
some rotation about the spray axis keeps every axis ``MARGIN`` (0.5 deg) inside its range at
every target on one IK branch, until ``--n`` are found, and runs each through ``fit`` (default
tool, ``--samples``), ``generate`` (online program, zone fine, v500) and the RAPID interpreter
with the controller model. ``--robot NAME|FILE`` (default irb140) runs it on another arm: the
panels are drawn for the IRB 140 and scaled to the arm's reach about its shoulder
(:func:`rapidgen.paths.random_panels.scale_to_reach`), the tool is the same default gun.

The yardstick is :func:`optimum`, written apart from ``rapidgen.fit.ladder`` and
``rapidgen.fit.reference`` so that it can catch their errors: at the path's targets, every
rotation of a 1-deg grid on all 8 IK branches (closed-form IK of rapidgen.robot.kinematics,
U = |det J| of its Jacobian, not the fit's closed form), nodes only where every axis is the
margin inside its range, and a plain dynamic programme over all pairs of nodes of neighbouring
targets (no band) that maximises the sum of log U (the geometric mean of the paper's index)
under the joint-speed rules: every axis within its rated speed at the programmed TCP speed,
the joint speed norm per metre of path within the best constant rotation's peak (itself found
by brute force on the same grid), and, the program's promise to hold its speed up to twice
the programmed one, every axis's step within its rated speed at ``FAST`` (2) times the
programmed speed or the best constant's own step there where larger, and on the steps the
start and stop ramps run along (``(FAST v)^2 / 2a`` from each end, a the TCP acceleration)
within qdd / a per metre of path (its acceleration at the TCP's own) or the constant's largest
|dq| / qdd there (:func:`_fast_steps`; the same rule as the fit's
``rapidgen.fit.reference.motion_allowance``, written again here). Where no route keeps
them, the rules are dropped one by one (that rule first, then the cap, then the axis speeds
relaxed by factors of 2) and the row says which the optimum keeps. Every rule is kept on the
quarters of each move too (``DURING``: the joints at 1/4, 1/2 and 3/4 of the move, the TCP
linear, the frame slerped, phi linear, each point the margin inside the ranges; the cap and
the constant's own steps taken on the same sub-steps), as the controller moves between the
targets, not only from target to target. Axis 4 is followed through
its whole range (a node past +-160 deg on the IRB 140 also counts with the value a turn away,
and steps are taken as they are), so no route winds it out of range; axis 6 (+-400 deg) is
taken modulo a turn.

Per panel it prints U(executed) / U(optimum) at the targets (geometric mean and worst target;
the executed U is the controller log's manipulability at the end of each move), the share of
targets more than 2 % below the best constant phi (program and optimum), the peak joint speed
norm between targets over the best constant's (program and optimum), and per strategy (phi0,
own, const, fit, reference, optimum) at v500 and v1000 with zone z10: the share of the
painting path below 95 % of the programmed speed (controller model's log), the lowest speed
and the film's std/mean on a surface through the targets.

Targets (issue 20): programs for every paintable panel; on every panel geometric mean >= 0.99
and worst target >= 0.97 against the optimum; more than 2 % below the best constant only where
the optimum is too (1 point tolerance); peak joint speed norm not above the best constant's;
speed held no worse than the best feasible baseline at v500 and v1000; fit median <= 5 s.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rapidgen.errors import UserError
from rapidgen.fit.pathfit import FitOutcome, fit_model
from rapidgen.fit.task import Task, choose_task_frame
from rapidgen.paths.random_panels import random_panel, reach_scale, scale_to_reach
from rapidgen.paths.taskpath import TaskPath
from rapidgen.rapid import codegen
from rapidgen.robot import kinematics
from rapidgen.robot.spec import Robot, load_robot
from rapidgen.robot.tooldata import default_tool

FloatArray = NDArray[np.float64]

TOL = 0.02
SPEED = 0.5  # m/s, v500: the speed the joint-speed rules are taken at
#: The program is promised to hold its speed up to this multiple of SPEED (v1000 for v500):
#: the optimum's steps move no axis more than its rated speed allows at that speed, or than
#: the best constant rotation moves it at that step (the controller's own rule, restated).
FAST = 2.0
MARGIN = math.radians(0.5)
GRID = 360
SPEEDS_MM_S = (500.0, 1000.0)
ZONE = "z10"
STRATEGIES = ("phi0", "own", "const", "fit", "reference", "optimum")
#: Two slow shares closer than this count as equal: far below one sample of the controller
#: log (~2 mm at 500 mm/s on a 1-3 m path, 0.1 %); programs with the same moves at the start
#: and the stop differ by ~1e-6 there because their blended path lengths differ.
SLOW_RESOLUTION = 1e-4


@dataclass
class Optimum:
    """The brute-force optimum at a path's N targets (module docstring).

    ``phi[N]`` (rad, task frame), ``q[N, 6]`` (rad, axes 4 and 6 continued), ``U[N]`` (m^3),
    ``cfx`` its IK branch index; ``rules``: which joint-speed rules it keeps ("axis speeds and
    cap", "axis speeds", "2x axis speeds" ... "none": the stricter ones leave no route). The
    best constant rotation: ``const_phi`` (rad), ``const_U[N]``, ``const_q[N, 6]``, ``cap``
    its peak joint speed norm per metre of path (rad/m; None when no constant rotation is
    feasible at every target).
    """

    cfx: int
    phi: FloatArray
    q: FloatArray
    U: FloatArray
    rules: str
    const_phi: float
    const_U: FloatArray | None
    const_q: FloatArray | None
    cap: float | None


def _steps(qa: FloatArray, qb: FloatArray) -> FloatArray:
    """|qb - qa| per axis (rad), axes 4 and 6 the shorter way round."""
    d = np.abs(qb - qa)
    d[..., [3, 5]] = np.minimum(d[..., [3, 5]], 2 * np.pi - d[..., [3, 5]])
    return d


def step_rate(q: FloatArray, ds: FloatArray) -> FloatArray:
    """Joint speed norm per metre of path (rad/m) between neighbouring targets of q[N, 6]."""
    return np.asarray(np.linalg.norm(_steps(q[:-1], q[1:]), axis=1) / np.maximum(ds, 1e-6))


def _unwrap46(q: FloatArray) -> FloatArray:
    out = q.copy()
    out[:, [3, 5]] = np.unwrap(out[:, [3, 5]], axis=0)
    return out


def _rot_z(a: FloatArray) -> FloatArray:
    """Rotations about z by the angles a[...] (rad): R[..., 3, 3]."""
    c, sn = np.cos(a), np.sin(a)
    R = np.zeros((*np.shape(a), 3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1] = c, -sn, sn, c
    R[..., 2, 2] = 1.0
    return R


def _fast_steps(robot: Robot, ds: FloatArray, speed: float, q_const: FloatArray | None
                ) -> FloatArray:
    """Per step and axis (rad) [N - 1, 6]: how far the axis may move between neighbouring
    targets ds[N - 1] (m) apart so that the controller holds FAST times ``speed`` (m/s) there
    wherever the best constant rotation (joints q_const[N, 6], rad; None: no constant is
    feasible) does: its rated speed times the time at that speed, or the constant's own
    step where larger; and on the steps the start and stop ramps run along ((FAST speed)^2 / 2
    over the TCP acceleration a from each end, at least the first and last step), an axis
    acceleration |dq/ds| * a within its rating (qdd / a * ds), or the constant's largest
    |dq| / (qdd ds) on that step where larger."""
    qd = np.asarray(robot.qd_max, dtype=float)
    qdd = np.asarray(robot.qdd_max, dtype=float)
    a = float(robot.tcp_acc_max)
    lim = qd[None, :] * ds[:, None] / (FAST * speed)
    base = np.zeros_like(lim) if q_const is None else _steps(q_const[:-1], q_const[1:])
    lim = np.maximum(lim, base)
    if ds.size == 0:
        return lim
    reach = (FAST * speed) ** 2 / (2 * a)
    before = np.cumsum(ds) - ds           # path length before each step
    after = ds.sum() - np.cumsum(ds)      # path length after each step
    ramp = (before <= reach) | (after <= reach)
    ramp[0] = ramp[-1] = True
    per_m = np.maximum(1.0 / a, np.max(base / qdd[None, :], axis=1) / np.maximum(ds, 1e-9))
    ramp_lim = qdd[None, :] * (per_m * ds)[:, None]
    lim[ramp] = np.minimum(lim[ramp], ramp_lim[ramp])
    return lim


#: Points checked during each move, as fractions of the move between two targets: the rules
#: hold on the quarters of the move too, not only from target to target (issue 20's "the joint
#: motion between and during the segments"). Panel 35's route kept every axis within its speed
#: from target to target but passed a wrist singularity between two of them, where the
#: controller slowed to 27 mm/s at v1000.
DURING = (0.25, 0.5, 0.75)


def _during_joints(robot: Robot, T: FloatArray, phi_own: FloatArray, tool_T: FloatArray,
                   grid: int) -> FloatArray:
    """Joints (rad) [n - 1, len(DURING), 8, F, 6] at the points DURING each move of the path
    T[n, 4, 4] (m) on a phi grid F = 4 * grid (quarter steps of the targets' grid: a move from
    grid index ja to ja + d passes phi index 4 ja + 4 t d at fraction t): the TCP's position
    linear in t, the frame at phi = 0 by the geodesic (slerp, scipy) between the two targets',
    then turned by phi about its z axis, the way the controller's MoveL interpolates."""
    from scipy.spatial.transform import Rotation, Slerp

    n = T.shape[0]
    fine = 4 * grid
    phis = -np.pi + 2 * np.pi * np.arange(fine) / fine
    R0 = T[:, :3, :3] @ _rot_z(-phi_own)     # each target's frame at phi = 0
    Rphi = _rot_z(phis)
    inv_tool = np.linalg.inv(tool_T)
    out = np.full((n - 1, len(DURING), 8, fine, 6), np.nan, dtype=np.float32)
    for i in range(n - 1):
        slerp = Slerp([0.0, 1.0], Rotation.from_matrix(R0[i:i + 2]))
        Rt = slerp(np.asarray(DURING)).as_matrix()                 # [m, 3, 3]
        Tm = np.zeros((len(DURING), fine, 4, 4))
        Tm[..., :3, :3] = Rt[:, None] @ Rphi[None]
        Tm[..., :3, 3] = ((1 - np.asarray(DURING))[:, None] * T[i, :3, 3]
                          + np.asarray(DURING)[:, None] * T[i + 1, :3, 3])[:, None, :]
        Tm[..., 3, 3] = 1.0
        q = kinematics.ik(robot, Tm @ inv_tool)                    # [m, F, 8, 6]
        out[i] = np.moveaxis(q, 2, 1)
    return out


def optimum(robot: Robot, path: TaskPath, tool_T: FloatArray, margin: float = MARGIN,
            speed: float = SPEED, grid: int = GRID) -> Optimum | None:
    """The brute-force optimum of the module docstring on ``robot`` along ``path`` with the TCP
    ``tool_T`` (4x4, m, in tool0); None when no branch has a node at every target."""
    T = path.matrices()
    n = T.shape[0]
    task = Task(robot=robot, tool_T=np.asarray(tool_T, dtype=float),
                task_R=choose_task_frame(T[:, :3, :3]))
    _, phi_own = task.task_of_pose(T)
    phis = -np.pi + 2 * np.pi * np.arange(grid) / grid
    # The TCP frame turned about its own z axis from the path's rotation to each grid phi.
    a = phis[None, :] - phi_own[:, None]
    Rz = _rot_z(a)
    Tt = np.repeat(T[:, None], grid, axis=1)
    Tt[..., :3, :3] = T[:, None, :3, :3] @ Rz
    q = kinematics.ik(robot, Tt @ np.linalg.inv(tool_T))          # [n, G, 8, 6]
    q = np.ascontiguousarray(np.moveaxis(q, 2, 0))                 # [8, n, G, 6]
    reach = np.isfinite(q).all(axis=-1)
    J = kinematics.jacobian(robot, np.nan_to_num(q))
    U = np.where(reach, np.abs(np.linalg.det(J)), 0.0)
    ok = kinematics.within_limits(robot, q, margin) & (U > 0)
    in_range = kinematics.within_limits(robot, q)
    ds = np.linalg.norm(np.diff(T[:, :3, 3], axis=0), axis=1)
    # The best constant rotation: feasible (in range) at every target, largest worst U.
    every = in_range.all(axis=1)                                    # [8, G]
    cap: float | None = None
    const_phi, const_U, const_q = math.nan, None, None
    const_raw: FloatArray | None = None  # its joints as the IK gives them (wrapped)
    const_b = const_j = 0
    if np.any(every):
        worst = np.where(every, np.where(in_range, U, 0.0).min(axis=1), -1.0)
        b, j = np.unravel_index(int(np.argmax(worst)), worst.shape)
        const_phi, const_U, const_q = float(phis[j]), U[b, :, j], _unwrap46(q[b, :, j])
        const_raw = q[b, :, j]
        const_b, const_j = int(b), int(j)
    if not np.any(ok.any(axis=2).all(axis=1)):
        return None
    during = _during_joints(robot, T, phi_own, tool_T, grid) if n > 1 else None
    m = len(DURING) + 1                                             # sub-steps per move
    ds_sub = np.repeat(ds / m, m)                                   # [(n - 1) m]
    const_sub: FloatArray | None = None
    if const_raw is not None and during is not None:
        # The constant's joints through every move (its phi is the same grid node DURING it).
        chain = np.concatenate([const_raw[:-1, None, :],
                                during[:, :, const_b, 4 * const_j].astype(float)], axis=1)
        const_sub = np.concatenate([chain.reshape(-1, 6), const_raw[-1:]], axis=0)
        if np.all(np.isfinite(const_sub)):
            cap = float(np.max(step_rate(const_sub, ds_sub)))
        else:
            const_sub = None  # the constant leaves the arm's reach between two targets
    # Axis 4's range can exceed a turn (+-200 deg on the IRB 140): a node whose axis 4 lies
    # past -(range - 360) has a second value a turn away. Both are nodes, and axis 4's steps
    # are taken as they are, so the route never winds axis 4 out of its range (taking it
    # modulo a turn let panel 46's route run to -417 deg). Axis 6 stays modulo a turn.
    q_alt = q.copy()
    q_alt[..., 3] -= np.sign(q_alt[..., 3]) * 2 * np.pi
    ok_alt = kinematics.within_limits(robot, q_alt, margin) & (U > 0)
    jn = np.arange(grid)
    if np.any(ok_alt):
        q = np.concatenate([q, q_alt], axis=2)                      # [8, n, 2G, 6]
        ok = np.concatenate([ok, ok_alt], axis=2)
        U = np.concatenate([U, U], axis=2)
        jn = np.concatenate([jn, jn])
    nodes = jn.size
    cost = np.where(ok, -np.log(np.where(ok, U, 1.0)), np.inf)      # [8, n, nodes]
    qd_step = np.asarray(robot.qd_max) * ds[:, None] / speed        # [n - 1, 6]
    # The motion rule per sub-step of every move [n - 1, m, 6]; from target to target the sum
    # of a move's sub-steps (what the sub-steps allow together).
    fast_sub = _fast_steps(robot, ds_sub, speed, const_sub).reshape(-1, m, 6)
    fast_step = fast_sub.sum(axis=1)
    q_lo = (np.asarray(robot.q_min) + margin).astype(np.float32)
    q_hi = (np.asarray(robot.q_max) - margin).astype(np.float32)
    turn = np.abs((jn[None, :] - jn[:, None] + grid // 2) % grid - grid // 2)
    tie = 1e-9 * turn                                               # prefer small turns
    q32 = q.astype(np.float32)

    def _check_during(allow: NDArray[np.bool_], i: int, speeds: float | None, use_cap: bool,
                      use_fast: bool) -> None:
        """Clear ``allow[8, from, to]`` of move i - 1 -> i where a sub-step DURING it breaks
        a rule kept, the arm leaves its reach, or an axis comes within the margin of its range
        end (axis 4 followed from the move's first node through the move, as it turns)."""
        assert during is not None
        bb, fa, tb = np.nonzero(allow)
        lim_speed = (None if speeds is None else
                     np.float32(speeds * (1 + 1e-6)) * (qd_step[i - 1] / m).astype(np.float32))
        lim_fast = (fast_sub[i - 1] * (1 + 1e-6)).astype(np.float32)
        lim_norm = np.float32((cap or 0.0) * ds[i - 1] / m * (1 + 1e-6))
        for lo in range(0, bb.size, 200_000):
            b_, a_, c_ = bb[lo:lo + 200_000], fa[lo:lo + 200_000], tb[lo:lo + 200_000]
            ja, jb = jn[a_], jn[c_]
            turn_d = (jb - ja + grid // 2) % grid - grid // 2           # grid steps of phi
            prev = q32[b_, i - 1, a_]
            good = np.ones(b_.size, dtype=bool)
            for k in range(m):
                if k < m - 1:
                    nxt = during[i - 1, k, b_, (4 * ja + 4 * DURING[k] * turn_d).astype(
                        np.int64) % (4 * grid)].copy()
                    # Axis 4 as it turns from where the move started (a turn away past +-180).
                    d4 = nxt[:, 3] - prev[:, 3]
                    nxt[:, 3] = prev[:, 3] + d4 - np.float32(2 * np.pi) * np.round(
                        d4 / np.float32(2 * np.pi))
                    good &= np.all((nxt >= q_lo) & (nxt <= q_hi), axis=1)
                else:
                    nxt = q32[b_, i, c_]
                d = np.abs(nxt - prev)
                d[:, 5] = np.minimum(d[:, 5], np.float32(2 * np.pi) - d[:, 5])
                with np.errstate(invalid="ignore"):
                    if lim_speed is not None:
                        good &= np.all(d <= lim_speed, axis=1)
                    if use_fast:
                        good &= np.all(d <= lim_fast[k], axis=1)
                    if use_cap and cap is not None:
                        good &= np.einsum("pa,pa->p", d, d) <= lim_norm * lim_norm
                    good &= np.isfinite(d).all(axis=1)
                prev = nxt
            bad = ~good
            allow[b_[bad], a_[bad], c_[bad]] = False

    def solve(speeds: float | None, use_cap: bool, use_fast: bool = False
              ) -> tuple[float, int, NDArray[np.int64]] | None:
        V = cost[:, 0].copy()
        back = np.zeros((n, 8, nodes), dtype=np.int16)
        for i in range(1, n):
            # Axis by axis over every (from, to) pair of nodes: [8, nodes from, nodes to].
            allow = np.ones((8, nodes, nodes), dtype=bool)
            sq = np.zeros((8, nodes, nodes), dtype=np.float32)
            for ax in range(6):
                d = np.abs(q32[:, i][:, None, :, ax] - q32[:, i - 1][:, :, None, ax])
                if ax == 5:
                    d = np.minimum(d, np.float32(2 * np.pi) - d)
                if speeds is not None:
                    allow &= d <= np.float32(speeds * qd_step[i - 1, ax] * (1 + 1e-6))
                if use_fast:
                    allow &= d <= np.float32(fast_step[i - 1, ax] * (1 + 1e-6))
                sq += d * d
            if use_cap and cap is not None:
                allow &= sq <= np.float32((cap * ds[i - 1] * (1 + 1e-6)) ** 2)
            allow &= np.isfinite(sq)
            if during is not None and (speeds is not None or use_cap or use_fast):
                _check_during(allow, i, speeds, use_cap, use_fast)
            cand = np.where(allow, V[:, :, None] + tie[None], np.inf)
            k = np.argmin(cand, axis=1)                             # [8, Gt]
            back[i] = k
            V = np.take_along_axis(cand, k[:, None, :], axis=1)[:, 0] + cost[:, i]
        flat = int(np.argmin(V))
        b, j = divmod(flat, nodes)
        if not math.isfinite(float(V[b, j])):
            return None
        idx = np.zeros(n, dtype=np.int64)
        for i in range(n - 1, -1, -1):
            idx[i] = j
            j = int(back[i, b, j])
        return float(V[b, idx[-1]]), b, idx

    # The rules relaxed step by step where no route keeps them: first the cap, then the axis
    # speeds by factors of 2.
    stages: list[tuple[float | None, bool, bool, str]] = [
        (1.0, True, True, "axis speeds, v1000 motion and cap"),
        (1.0, True, False, "axis speeds and cap"), (1.0, False, False, "axis speeds"),
        (2.0, False, False, "2x axis speeds"), (4.0, False, False, "4x axis speeds"),
        (8.0, False, False, "8x axis speeds"), (None, False, False, "none")]
    rules = "none"
    for speeds, use_cap, use_fast, name in stages:
        if use_cap and cap is None:
            continue
        got = solve(speeds, use_cap, use_fast)
        if got is not None:
            rules = name
            break
    assert got is not None, "with no joint-speed rule a branch with a node everywhere has a route"
    _, b, idx = got
    rows = np.arange(n)
    phi = np.unwrap(phis[jn[idx]])
    q_route = q[b, rows, idx].copy()
    q_route[:, 5] = np.unwrap(q_route[:, 5])
    return Optimum(cfx=int(b), phi=phi, q=q_route, U=U[b, rows, idx],
                   rules=rules, const_phi=const_phi, const_U=const_U, const_q=const_q, cap=cap)


@dataclass
class _Strategy:
    """What rapidgen.sim.cycle.strategy_cycle needs of a strategy."""

    name: str
    label: str
    T: FloatArray
    conf: NDArray[np.int64]
    feasible: NDArray[np.bool_]
    why: str


def _optimum_strategy(robot: Robot, path: TaskPath, tool_T: FloatArray, opt: Optimum
                      ) -> _Strategy:
    """The optimum's targets as a strategy: the path's poses turned to the optimum's phi."""
    task = Task(robot=robot, tool_T=tool_T, task_R=choose_task_frame(path.matrices()[:, :3, :3]))
    s, _ = task.task_of_pose(path.matrices())
    return _Strategy(name="optimum", label="brute-force optimum", T=task.pose(s, opt.phi),
                     conf=kinematics.confdata(robot, opt.q),
                     feasible=np.ones(len(path), dtype=bool), why="")


def run_program(out: FitOutcome, path: TaskPath, robot: Robot
                ) -> tuple[np.ndarray, np.ndarray]:
    """(q_rad[N, 6] and U[N] at the end of each move) of the generated program run in the
    interpreter (zone fine, v500)."""
    from rapidinterp.api import load_sources

    from rapidgen.controller.model import RobotController

    mods = codegen.generate(out.model, "model.json", path,
                            codegen.ProgramOptions(name="Panel", zone="fine"), robot=robot)
    ctrl = RobotController(robot)
    prog = load_sources({m.filename: m.text for m in mods}, controller=ctrl,
                        output=lambda _line: None)
    res = prog.run("main")
    if res.how != "end":
        raise RuntimeError(f"program stopped: {res.how}")
    log = ctrl.joint_log()
    ends = np.cumsum([m.steps for m in ctrl.motions]) - 1
    return np.radians(log.joints[ends]), log.manipulability[ends]


def speed_and_film(out: FitOutcome, path: TaskPath, robot: Robot, opt: Optimum
                   ) -> dict[str, object]:
    """Per strategy and speed: share of the path below 95 % of the programmed speed, lowest
    speed (mm/s) and film std/mean (NaN where the strategy is infeasible)."""
    from rapidgen.fit.strategies import strategy_targets
    from rapidgen.sim import cycle
    from rapidgen.sim import film as film_mod
    from rapidgen.sim.programs import DEFAULT_PERIOD

    tool_T = default_tool().tframe
    strat: dict[str, object] = dict(strategy_targets(out.model, path, robot))
    strat["optimum"] = _optimum_strategy(robot, path, tool_T, opt)
    gun = film_mod.load_gun()
    mesh = film_mod.path_mesh(path.p, margin=gun.radius, cell=0.008)
    row: dict[str, object] = {}
    for v in SPEEDS_MM_S:
        for name in STRATEGIES:
            f = cycle.strategy_cycle(strat[name], tool_T, robot, v, ZONE)  # type: ignore[arg-type]
            key = f"{name}@{v:g}"
            row[f"{key}_slow"] = f.share_slow
            row[f"{key}_min"] = f.min_speed
            spread = math.nan
            if f.log is not None:
                thick = film_mod.film_thickness(gun, mesh, f.log.xyz, f.log.quat, DEFAULT_PERIOD)
                mask = film_mod.painted(mesh, f.log.xyz, gun)
                spread = film_mod.film_figures(thick, mesh, mask).spread
            row[f"{key}_film"] = spread
    return row


def below_share(U: FloatArray, U_const: FloatArray | None) -> float:
    """Share of targets where U is more than TOL below the best constant's (NaN: none)."""
    if U_const is None:
        return math.nan
    return float(np.mean((1 - TOL) * U_const > U))


def one(seed: int, robot: Robot, samples: int, robot_file: str = "irb140"
        ) -> dict[str, object] | None:
    path = scale_to_reach(random_panel(seed)[1], robot)
    tool_T = default_tool().tframe
    t0 = time.perf_counter()
    opt = optimum(robot, path, tool_T)
    t_opt = time.perf_counter() - t0
    if opt is None:
        return None
    row: dict[str, object] = {"seed": seed, "targets": len(path), "opt_rules": opt.rules,
                              "opt_s": t_opt}
    ds = np.linalg.norm(np.diff(path.p, axis=0), axis=1)
    row["opt_below"] = below_share(opt.U, opt.const_U)
    const_peak = (float(np.max(step_rate(opt.const_q, ds)))
                  if opt.const_q is not None else math.nan)
    row["opt_peak_ratio"] = float(np.max(step_rate(opt.q, ds))) / const_peak
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        out = fit_model(path, default_tool(), robot, robot_file=robot_file, samples=samples,
                        seed=1, progress=False)
    except UserError as exc:
        row.update(delivered=False, why=f"fit: {exc.message}")
        return row
    row["fit_s"] = time.perf_counter() - t0
    row["fit_cpu_s"] = time.process_time() - c0
    row["segments"] = len(out.model.segments)
    row["baked"] = int(out.model.errors["path"].get("baked_targets", 0))
    from rapidinterp.errors import RapidError

    try:
        q_exec, U_exec = run_program(out, path, robot)
    except (UserError, RuntimeError, RapidError) as exc:
        # A program that stops on the controller (e.g. ERR_ROBLIMIT between two targets) is
        # a panel without a program, recorded as such, not the end of the run.
        row.update(delivered=False, why=f"generate/run: {exc}")
        return row
    row["delivered"] = True
    r = U_exec / opt.U
    row["geomean"] = float(np.exp(np.mean(np.log(np.maximum(r, 1e-12)))))
    row["worst"] = float(np.min(r))
    row["prog_below"] = below_share(U_exec, opt.const_U)
    row["prog_peak_ratio"] = float(np.max(step_rate(q_exec, ds))) / const_peak
    row.update(speed_and_film(out, path, robot, opt))
    return row


def _pct(v: object) -> str:
    return "-" if not isinstance(v, float) or math.isnan(v) else f"{v:.0%}"


def _speed_ok(row: dict[str, object], v: float) -> bool:
    """The fit's share below 95 % of the speed no larger than the best feasible baseline's
    (the one of phi0, own, const that is slow on the least of the path)."""
    base = [float(row[f"{b}@{v:g}_slow"]) for b in ("phi0", "own", "const")  # type: ignore[arg-type]
            if not math.isnan(float(row[f"{b}@{v:g}_slow"]))]  # type: ignore[arg-type]
    fit = float(row[f"fit@{v:g}_slow"])  # type: ignore[arg-type]
    return not base or fit <= min(base) + SLOW_RESOLUTION


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=30, help="paintable panels to run")
    ap.add_argument("--samples", type=int, default=5000)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--max-seeds", type=int, default=200)
    ap.add_argument("--robot", default="irb140", metavar="NAME|FILE",
                    help="the arm (panels scaled to its reach; default irb140)")
    args = ap.parse_args()
    robot = load_robot(args.robot)
    print(f"robot: {robot.name} ({args.robot}), reach {robot.reach:.3f} m; panels scaled "
          f"{reach_scale(robot):.3f}x about the shoulder", flush=True)
    rows = []
    drawn = 0
    seed = args.first_seed
    while len(rows) < args.n and drawn < args.max_seeds:
        drawn += 1
        row = one(seed, robot, args.samples, args.robot)
        seed += 1
        if row is None:
            continue
        rows.append(row)
        if not row.get("delivered"):
            # "none": the optimum itself links the targets by no joint-speed rule (e.g. axis 1
            # through its range end between two targets), so no route between them exists.
            print(f"panel {row['seed']:3d}: NO PROGRAM (optimum keeps {row['opt_rules']}): "
                  f"{row.get('why')}", flush=True)
            continue
        print(f"panel {row['seed']:3d} ({row['targets']} targets, {row['segments']} seg, "
              f"{row['baked']} baked; optimum keeps {row['opt_rules']}): U/U_opt geomean "
              f"{row['geomean']:.3f} worst {row['worst']:.3f}; >2% below const: program "
              f"{_pct(row['prog_below'])}, optimum {_pct(row['opt_below'])}; peak |qd| / "
              f"const's: program {row['prog_peak_ratio']:.2f}, optimum "
              f"{row['opt_peak_ratio']:.2f}; fit {row['fit_s']:.1f} s, optimum "
              f"{row['opt_s']:.1f} s", flush=True)
        for v in SPEEDS_MM_S:
            parts = [f"{k} {_pct(row[f'{k}@{v:g}_slow'])}/"
                     f"{float(row[f'{k}@{v:g}_min']):.0f}/"  # type: ignore[arg-type]
                     f"{_pct(row[f'{k}@{v:g}_film'])}" for k in STRATEGIES]
            print(f"    v{v:g} slow/lowest mm/s/film std/mean: " + ", ".join(parts), flush=True)
    ok = [r for r in rows if r.get("delivered")]
    print()
    print(f"panels drawn {drawn}, paintable (a rotation {math.degrees(MARGIN):g} deg inside the "
          f"ranges at every target) {len(rows)}, programs delivered {len(ok)} "
          f"({len(ok) / max(len(rows), 1):.0%})")
    refused = [r for r in rows if not r.get("delivered")]
    if refused:
        # A panel counts as paintable on its nodes alone (the rule); where even the
        # optimum links them by no joint-speed rule, no program can paint it at that margin.
        no_route = [int(r["seed"]) for r in refused if r["opt_rules"] == "none"]  # type: ignore[call-overload]
        print(f"refused: seeds {[int(r['seed']) for r in refused]}"  # type: ignore[call-overload]
              f"; of them, the optimum too links the targets by no joint-speed rule at all "
              f"(e.g. axis 1 through its range end between two targets): {no_route}")
    if not ok:
        return 1
    gm = np.array([r["geomean"] for r in ok], dtype=float)
    wo = np.array([r["worst"] for r in ok], dtype=float)
    print(f"U(executed)/U(optimum) geometric mean: min over panels {gm.min():.3f}, median "
          f"{np.median(gm):.3f}; panels >= 0.99: {np.sum(gm >= 0.99)}/{len(ok)}")
    print(f"U(executed)/U(optimum) worst target: min over panels {wo.min():.3f}, median "
          f"{np.median(wo):.3f}; panels >= 0.97: {np.sum(wo >= 0.97)}/{len(ok)}")
    pb = np.array([r["prog_below"] for r in ok], dtype=float)
    ob = np.array([r["opt_below"] for r in ok], dtype=float)
    has = ~np.isnan(pb)
    worse = has & (pb > ob + 0.01)
    print(f">2% below the best constant phi more than the optimum (+1 point): "
          f"{int(worse.sum())}/{int(has.sum())} panels with a feasible constant"
          + (f" (seeds {[int(r['seed']) for r, w in zip(ok, worse, strict=True) if w]})"  # type: ignore[call-overload]
             if worse.any() else ""))
    pr = np.array([r["prog_peak_ratio"] for r in ok], dtype=float)
    has = ~np.isnan(pr)
    print(f"peak joint speed norm over the best constant's: above 1 on "
          f"{int(np.sum(pr[has] > 1 + 1e-6))}/{int(has.sum())} panels; max "
          f"{np.nanmax(pr) if has.any() else math.nan:.2f}, median "
          f"{np.nanmedian(pr) if has.any() else math.nan:.2f}")
    for v in SPEEDS_MM_S:
        good = [_speed_ok(r, v) for r in ok]
        bad = [int(r["seed"]) for r, g in zip(ok, good, strict=True) if not g]  # type: ignore[call-overload]
        fit_slow = np.array([r[f"fit@{v:g}_slow"] for r in ok], dtype=float)
        opt_slow = np.array([r[f"optimum@{v:g}_slow"] for r in ok], dtype=float)
        ref_ok = [float(r[f"fit@{v:g}_slow"]) <= float(r[f"reference@{v:g}_slow"]) + SLOW_RESOLUTION  # type: ignore[arg-type]
                  for r in ok]
        ref_bad = [int(r["seed"]) for r, g in zip(ok, ref_ok, strict=True) if not g]  # type: ignore[call-overload]
        print(f"v{v:g}: fit slow (below 95%) on no more of the path than the best feasible "
              f"baseline on {sum(good)}/{len(ok)} panels" + (f" (not: seeds {bad})" if bad else "")
              + f"; than the reference on {sum(ref_ok)}/{len(ok)}"
              + (f" (not: seeds {ref_bad})" if ref_bad else "")
              + f"; fit slow share median {np.nanmedian(fit_slow):.1%}, max "
              f"{np.nanmax(fit_slow):.1%}; optimum median {np.nanmedian(opt_slow):.1%}, max "
              f"{np.nanmax(opt_slow):.1%}")
    nb = np.array([r["baked"] for r in ok], dtype=float)
    nt = np.array([r["targets"] for r in ok], dtype=float)
    print(f"targets holding the stored reference (\\Seg:=0, baked): {int(nb.sum())} of "
          f"{int(nt.sum())} ({nb.sum() / nt.sum():.1%}); per panel median "
          f"{np.median(nb / nt):.1%}, max {np.max(nb / nt):.1%}")
    ft = np.array([r["fit_s"] for r in ok], dtype=float)
    fc = np.array([r["fit_cpu_s"] for r in ok], dtype=float)
    print(f"fit time: median {np.median(ft):.1f} s, max {ft.max():.1f} s wall; CPU median "
          f"{np.median(fc):.1f} s, max {fc.max():.1f} s ({args.samples} samples; the wall time "
          "depends on what else the machine runs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
