"""The reference phi*(s): the best rotation about the spray axis along a path.

What the pipeline uses is :func:`path_reference` (issue 11, at the end of this module): on
every IK branch, the best smooth phi along the whole densified path, an exact shortest path over
a phi grid (a ladder graph, :mod:`rapidgen.fit.ladder`) whose node cost is -log W (W = U * L,
:mod:`rapidgen.fit.task`) and whose steps are kept within the axis speeds (where no route keeps
them, within the smallest uniform relaxation of them that has a route) and, as a penalty,
within a joint-speed-norm cap; the branch with the best total wins. :func:`paintable` says
whether a path can be painted at all.

The per-point tools above it, :func:`grid_criterion` (W on a phi grid, in batch) and
:func:`refine_maximum` (batched golden section), serve the simulation's maxima. The former
method, :func:`choose_family` / :func:`follow_family` (one family of local maxima of W(phi)
followed from the path's first point), is no longer called by the pipeline: it could fit across
a fold of W(phi) or commit to a branch that is worse further on. It is kept, with its tests, as
the diagnostic the hit-and-run tests seed from; removing it means reseeding those tests from
:func:`path_reference`.

Units: s (m, rad), phi (rad; the reference's is continuous, not wrapped to (-pi, pi]), q (rad),
dt (s), joint speeds rad/s.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rapidgen.fit import refine
from rapidgen.fit.task import DEFAULT_MARGIN, Task

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0

#: A climb longer than this (rad) from the previous point's maximum counts as a family jump.
JUMP_LIMIT = math.radians(30.0)


def _wrap(a: FloatArray) -> FloatArray:
    return np.asarray(np.remainder(np.asarray(a) + np.pi, 2 * np.pi) - np.pi, dtype=float)


def phi_grid(n: int) -> FloatArray:
    """n equally spaced phi (rad) on [-pi, pi)."""
    return np.asarray(-np.pi + 2 * np.pi * np.arange(n) / n, dtype=float)


def grid_criterion(task: Task, s: FloatArray, cfx: int, n_grid: int = 360
                   ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(phis[G], W[N, G], U[N, G]) on a phi grid for task points s[N, 5] on branch cfx."""
    phis = phi_grid(n_grid)
    W, U, _ = task.criterion_at(np.asarray(s)[:, None, :], phis[None, :], cfx)
    return phis, W, U


def local_maxima(W: FloatArray, floor: float = 0.0) -> list[NDArray[np.int64]]:
    """Per row of W[N, G] (periodic in G): grid indices of strict local maxima above floor,
    highest first."""
    prev = np.roll(W, 1, axis=-1)
    nxt = np.roll(W, -1, axis=-1)
    is_max = (prev < W) & (nxt <= W) & (floor < W)
    out: list[NDArray[np.int64]] = []
    for i in range(W.shape[0]):
        idx = np.nonzero(is_max[i])[0]
        out.append(idx[np.argsort(-W[i, idx])].astype(np.int64))
    return out


def refine_maximum(task: Task, s: FloatArray, phi0: FloatArray, cfx: int,
                   half_width: float, iterations: int = 30) -> tuple[FloatArray, FloatArray]:
    """Golden-section search for the maximum of W(phi) in [phi0 - hw, phi0 + hw], batched.

    s[N, 5] (m, rad), phi0[N] (rad). Returns (phi[N], W[N]). 30 iterations shrink the bracket
    by 0.618^30 ~ 5e-7 of its width.
    """
    s = np.asarray(s, dtype=float)
    a = np.asarray(phi0, dtype=float) - half_width
    b = np.asarray(phi0, dtype=float) + half_width
    c = b - _GOLDEN * (b - a)
    d = a + _GOLDEN * (b - a)
    fc = task.criterion_at(s, c, cfx)[0]
    fd = task.criterion_at(s, d, cfx)[0]
    for _ in range(iterations):
        left = fc >= fd
        # Keep [a, d] where f(c) >= f(d), else [c, b].
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        new_c = b - _GOLDEN * (b - a)
        new_d = a + _GOLDEN * (b - a)
        c_next = np.where(left, new_c, d)
        d_next = np.where(left, c, new_d)
        f_eval = task.criterion_at(s, np.where(left, new_c, new_d), cfx)[0]
        fc, fd = np.where(left, f_eval, fd), np.where(left, fc, f_eval)
        c, d = c_next, d_next
    phi = (a + b) / 2
    return phi, task.criterion_at(s, phi, cfx)[0]


@dataclass
class Family:
    """One family of local maxima of W(phi) followed along a sequence of task points.

    ``phi`` (rad) is continuous (unwrapped); ``W`` the criterion with the limit factor, ``U``
    plain manipulability; ``q`` the configurations (rad). ``jumps`` lists the point indices
    where the family vanished and the continuation had to jump (empty for a clean family);
    ``lost`` those where no configuration of the branch is feasible at all.
    """

    cfx: int
    s: FloatArray
    phi: FloatArray
    W: FloatArray
    U: FloatArray
    q: FloatArray
    seed_index: int
    seed_phi: float
    seed_rank: int
    seed_count: int
    jumps: list[int] = field(default_factory=list)
    lost: list[int] = field(default_factory=list)

    @property
    def clean(self) -> bool:
        """True when the family runs through every point without a jump or a gap."""
        return not self.jumps and not self.lost

    def describe(self) -> str:
        """One sentence saying which local maximum is followed."""
        rank = ("the only" if self.seed_count == 1 else
                f"the {_ordinal(self.seed_rank + 1)} highest of {self.seed_count}")
        return (f"branch cfx={self.cfx}: the local maximum of U*L(phi) at phi = "
                f"{math.degrees(self.seed_phi):.1f} deg at path point {self.seed_index} "
                f"({rank} local maxima there), followed continuously along the path")


def _ordinal(k: int) -> str:
    return {1: "1st", 2: "2nd", 3: "3rd"}.get(k, f"{k}th")


def follow_family(task: Task, s: FloatArray, cfx: int, seed_index: int, seed_phi: float,
                  n_grid: int = 360, grids: tuple[FloatArray, FloatArray, FloatArray] | None = None,
                  seed_rank: int = 0, seed_count: int = 1, refine: bool = True) -> Family:
    """Follow the local maximum of W(phi) through ``seed_phi`` (rad) at point ``seed_index``
    forwards and backwards along the task points s[N, 5].

    At each next point the search starts at the grid node nearest the previous maximum and
    climbs uphill (periodic grid); a climb longer than ``JUMP_LIMIT`` or a start on an infeasible
    node (W = 0) is recorded as a jump. The grid maxima are then refined by golden section
    within one grid step.
    """
    s = np.asarray(s, dtype=float)
    phis, Wg, _ = grids if grids is not None else grid_criterion(task, s, cfx, n_grid)
    G = phis.size
    step = 2 * np.pi / G
    N = s.shape[0]
    idx = np.zeros(N, dtype=np.int64)
    turns = np.zeros(N, dtype=np.int64)  # whole turns accumulated, for unwrapping
    jumps: list[int] = []
    lost: list[int] = []

    def climb(i: int, start: int) -> tuple[int, int]:
        """(index of the maximum, signed grid steps climbed) from ``start`` on row i."""
        w = Wg[i]
        j = start
        moved = 0
        if w[j] <= 0.0:
            return j, G  # infeasible start: the family is lost here
        for _ in range(G):
            left, right = w[(j - 1) % G], w[(j + 1) % G]
            if right > w[j] and right >= left:
                j, moved = (j + 1) % G, moved + 1
            elif left > w[j]:
                j, moved = (j - 1) % G, moved - 1
            else:
                break
        return j, moved

    j0 = int(np.argmin(np.abs(_wrap(phis - seed_phi))))
    j0, _ = climb(seed_index, j0)
    idx[seed_index] = j0
    for order in (range(seed_index + 1, N), range(seed_index - 1, -1, -1)):
        prev = seed_index
        for i in order:
            j, moved = climb(i, int(idx[prev]))
            if not np.any(Wg[i] > 0):
                lost.append(i)
                j, moved = int(idx[prev]), 0
            elif moved == G or abs(moved) * step > JUMP_LIMIT:
                jumps.append(i)
                if moved == G:  # lost the basin: restart at the nearest feasible maximum
                    maxima = local_maxima(Wg[i:i + 1])[0]
                    d = np.abs(_wrap(phis[maxima] - phis[idx[prev]]))
                    j = int(maxima[np.argmin(d)]) if maxima.size else int(np.argmax(Wg[i]))
                    moved = int(np.round(_wrap(np.asarray(phis[j] - phis[idx[prev]])) / step))
            # Unwrap: the number of turns follows the signed path climbed on the grid.
            raw = phis[idx[prev]] + 2 * np.pi * turns[prev] + moved * step
            turns[i] = int(np.round((raw - phis[j]) / (2 * np.pi)))
            idx[i] = j
            prev = i
    phi = phis[idx] + 2 * np.pi * turns
    if refine:
        phi_r, W = refine_maximum(task, s, phi, cfx, half_width=step)
        # Golden section on a flat-zero bracket (infeasible) stays where it was.
        phi = np.where(W > 0, phi_r, phi)
    W, U, q = task.criterion_at(s, phi, cfx)
    return Family(cfx=cfx, s=s, phi=phi, W=W, U=U, q=q, seed_index=seed_index,
                  seed_phi=float(_wrap(np.asarray(phis[j0]))), seed_rank=seed_rank,
                  seed_count=seed_count, jumps=sorted(jumps), lost=sorted(lost))


def choose_family(task: Task, s: FloatArray, n_grid: int = 180,
                  branches: tuple[int, ...] = tuple(range(8)), source: str | None = None
                  ) -> Family:
    """The family to fit: over every branch and every local maximum at the first point the
    branch reaches, the one that reaches the most points, then has the fewest jumps, then the
    largest mean W (ties: lower cfx).

    The search uses a coarse grid (``n_grid``, default 2 deg); the caller refines the chosen
    family on a finer grid with :func:`follow_family`. Raises a UserError (naming ``source``)
    when no point is reachable within the axis ranges on any branch.
    """
    s = np.asarray(s, dtype=float)
    best: Family | None = None
    best_key: tuple[int, int, float] | None = None
    for cfx in branches:
        grids = grid_criterion(task, s, cfx, n_grid)
        reach = np.nonzero(np.any(grids[1] > 0, axis=1))[0]
        if reach.size == 0:
            continue
        first = int(reach[0])
        maxima = local_maxima(grids[1][first:first + 1])[0]
        for rank, j in enumerate(maxima):
            fam = follow_family(task, s, cfx, first, float(grids[0][j]), grids=grids,
                                seed_rank=rank, seed_count=int(maxima.size), refine=False)
            key = (-len(fam.lost), -len(fam.jumps), float(np.mean(fam.W)))
            if best_key is None or key > best_key:
                best, best_key = fam, key
    if best is None:
        from rapidgen.errors import SourcePos, UserError
        raise UserError("no pose of the path is reachable within the axis ranges on any IK "
                        "branch with this tool (path files are in mm)",
                        SourcePos(file=source) if source else None)
    return best


def densify(s: FloatArray, factor: int) -> FloatArray:
    """Linear interpolation of task points s[N, 5] with ``factor - 1`` points between each pair
    (angles are not wrapped: consecutive path points are close). Point k*factor is s[k]."""
    s = np.asarray(s, dtype=float)
    if factor <= 1 or s.shape[0] < 2:
        return s
    t = np.arange((s.shape[0] - 1) * factor + 1) / factor
    k = np.minimum(np.floor(t).astype(int), s.shape[0] - 2)
    f = (t - k)[:, None]
    return np.asarray(s[k] * (1 - f) + s[k + 1] * f, dtype=float)


def track_phi(task: Task, s: FloatArray, phi_start: FloatArray, cfx: int,
              half_width: float = math.radians(20.0)) -> tuple[FloatArray, FloatArray]:
    """The nearby local maximum of W(phi) from a guess phi_start[N] (rad) at each s[N, 5]:
    a coarse scan over +-half_width, then golden section. Returns (phi, W)."""
    s = np.asarray(s, dtype=float)
    offs = np.linspace(-half_width, half_width, 41)
    cand = np.asarray(phi_start, dtype=float)[:, None] + offs[None, :]
    W = task.criterion_at(s[:, None, :], cand, cfx)[0]
    j = np.argmax(W, axis=1)
    phi0 = np.take_along_axis(cand, j[:, None], axis=1)[:, 0]
    return refine_maximum(task, s, phi0, cfx, half_width=offs[1] - offs[0])


# ============================================================================ path-level reference
#
# The reference of issue 11: for every IK branch, the best smooth phi along the whole
# (densified) path, by an exact shortest path over a phi grid (a ladder graph,
# :mod:`rapidgen.fit.ladder`); the branch with the best total wins. It replaces "the first
# point's family, followed" (:func:`choose_family`), which could fit across a fold of W(phi) or
# commit to a branch that is worse further on.

#: Grid of the path reference: 180 nodes, 2 deg.
PATH_GRID = 180
#: Step (rad) of the refinement pass about the 2-deg route (rapidgen.fit.refine), None: off.
#: The pass opens its band only near the points the cap or an axis speed holds the coarse
#: route off W's maximum (refine.held_points, _held_by; issue 20, fifth round: seeded panels
#: 3017 and 4016, worst target against the brute-force optimum 0.960 and 0.925 with the plain
#: 2-deg route), and puts back the stretches whose corners are harder (_keep_corners).
#: Refined everywhere (the third round) it made seeded panel 37 slower at v1000 (36 % of the
#: path below 95 % against 31 % unrefined: its finer route passes other corners where no rule
#: binds) and cost 0.4-1.4 s CPU per fit.
DEFAULT_REFINE_STEP: float | None = refine.REFINE_STEP
#: Nodes closer than this (rad) to an axis range end are excluded from the reference: the
#: default axis margin, the one the samples, the fit's verification and the program keep too
#: (``rapidgen fit --margin`` sets another for all of them).
HARD_MARGIN = DEFAULT_MARGIN
#: TCP speed (m/s) the transitions are checked at when the path gives no times: RobotWare's
#: v500, the default of ``rapidgen generate``.
DEFAULT_PROGRAM_SPEED = 0.5
#: Arc length (m) of the Gaussian that smooths the grid route (a staircase of 2 deg steps).
SMOOTH_LENGTH = 0.015
#: Fraction of one grid step's joint motion allowed on top of the axis speeds between
#: neighbours (the grid's resolution): 1 would let a route climb one node per point for free.
SLACK = 0.5
#: Cost of a step of the route above the joint-speed-norm cap, when no route keeps within it
#: (times 1 + the excess over the cap, relative): a route exceeds the cap as rarely and as
#: little as it can, and only there. In units of the node cost -log W (about 5 per point).
CAP_PENALTY = 200.0
#: Where no route keeps every axis within its speed (stage 2), the axis speeds are relaxed
#: uniformly, by the first of these factors with which a route exists, and the route is the
#: best by W within them (as the brute-force optimum of benchmarks/random_panels.py relaxes
#: them, 2x, 4x, 8x, ...). The first, 1, is the axis speeds themselves with the band of phi
#: steps they bound (the first stage's band is the cap's, or narrower).
STAGE2_FACTORS = (1.0, 2.0, 4.0, 8.0)
#: Where a relaxed route's move between neighbours leaves the margin, the edges of that step
#: whose moves do are taken out and the route computed again, at most this many times.
MOVE_ROUNDS = 6
#: Fractions of a move between neighbours where that is checked (as the brute-force optimum
#: checks its moves).
MOVE_CHECK = (0.25, 0.5, 0.75)
#: Relative tolerance of the checks during the moves (the ladder's edges are single precision).
MOVE_TOL = 1e-5
#: The controller slows the TCP in proportion to how far an axis's move exceeds its speed: a
#: move within 1 / HELD_SHARE of the axis speeds (or of the motion rule) runs at HELD_SHARE of
#: the programmed speed or more, what issue 20 counts as the speed held. The checks during
#: the moves allow that much over those rules and no more: the grid's resolution. The
#: ladder's SLACK (half of one 2-deg grid step's motion) stays a help to find routes, but near
#: a wrist singularity it is worth more than the speed itself (panels 35 and 3021: routes up
#: to 1.34x and 1.51x their axis speeds between targets, 14 % of the path slow at v500).
HELD_SHARE = 0.95
#: The largest sub-step ratio to the axis speeds or the motion rule a route keeps.
HELD_RATIO = (1 + MOVE_TOL) / HELD_SHARE
#: Beyond the last factor (an axis that has to pass a quarter turn between neighbours), the
#: steps above the axis speeds cost this much times 1 + their excess, up to a quarter turn.
SPEED_PENALTY = 10000.0
#: Edges between neighbouring columns computed at once (bounds the memory of the check).
EDGE_BLOCK = 32
#: Bytes of edge costs :func:`path_reference` keeps across the rounds of its move check (0:
#: none, and the nodes are computed again for every ladder too).
EDGE_CACHE_BYTES = 256 * 2**20
#: Points of the path whose nodes are computed at once (bounds the memory of a long path).
CHUNK = 256
#: Lower bound of the norm of dq/dphi (rad/rad): J_w n = z_tcp with unit z and columns of J_w
#: unit vectors gives |n| >= 1/sqrt(6); so phi turns at most sqrt(6) times the fastest axis.
_PHI_RATE_FACTOR = math.sqrt(6.0)
#: The largest share of the route's geometric-mean W the motion rule may cost: beyond it the
#: route is computed without the rule (panel 29: the 2-deg grid kept it, up to its slack, at
#: 15 % of U, where the brute-force optimum's 1-deg grid finds no route keeping it at all).
FAST_U_COST = 0.01
#: The share of the grid's slack (SLACK) that rule allows: a quarter of one grid step's motion
#: (measured on random panels: without it the 2-deg grid cannot turn phi where the oracle's
#: 1-deg grid does, and U falls up to 14 % below the optimum that keeps the same rule; with
#: the whole slack the route turns an axis up to 1.1x what the controller allows at v1000).
FAST_SLACK = 0.5

#: Per step and branch (cfx): costs added to that step's edges (:func:`_step_bans`).
Bans = dict[int, dict[int, NDArray[np.float32]]]

AXIS_NAMES = ("axis 1", "axis 2", "axis 3", "axis 4", "axis 5", "axis 6")


@dataclass
class BranchOutcome:
    """How one IK branch did in the path reference.

    ``total``: the route's cost, sum over points of -log W weighted by arc length (inf when no
    route exists); ``blocked_point``: the first (densified) point no route reaches, -1 if
    none; ``reason``: a sentence for the report.
    """

    cfx: int
    total: float
    blocked_point: int
    reason: str


@dataclass
class PathReference:
    """The path-level reference along task points s[N, 5] (m, rad).

    ``phi`` (rad, unwrapped, smoothed), ``W`` (U times the limit factor), ``U`` (plain
    manipulability, m^3), ``q`` (rad) on branch ``cfx``; ``grid_phi`` the unsmoothed grid
    route; ``branches`` how every branch did; ``speed_limited``: True when the route keeps
    the joint motion between neighbours within the axis speeds (and the cap, if one was
    given) at the programmed TCP speed; False when no such route exists and the reference
    had to turn faster (then ``speed_note`` says so); ``qdot_cap`` (rad/s) the cap used.
    """

    cfx: int
    s: FloatArray
    phi: FloatArray
    grid_phi: FloatArray
    W: FloatArray
    U: FloatArray
    q: FloatArray
    branches: list[BranchOutcome]
    speed_limited: bool
    qdot_cap: float | None
    speed_note: str = ""
    #: Steps on which some axis moves more than :func:`motion_allowance` (what the controller
    #: allows at EASE_SPEED_FACTOR times the programmed speed and on the ramps, or the best
    #: feasible baseline's motion) plus the grid's slack; None when no baseline is feasible
    #: (the rule is off), -1 when no route keeps the rule within FAST_U_COST of U (the route
    #: is computed without it).
    #: ``fast_steps`` of ``steps``.
    fast_steps: int | None = None
    steps: int = 0
    #: The factor of :data:`STAGE2_FACTORS` the route keeps the axis speeds within, where no
    #: route keeps them (``speed_limited`` False); None otherwise and when no factor had a route.
    speed_factor: float | None = None

    @property
    def worst(self) -> int:
        """Index of the point with the lowest U."""
        return int(np.argmin(self.U))


def _node_joints(task: Task, s: FloatArray, phis: FloatArray) -> FloatArray:
    """q[n, 8, G, 6] (rad): all 8 IK branches at every (point, grid phi)."""
    from rapidgen.robot import kinematics

    T = task.pose(s[:, None, :], phis[None, :])
    tool = np.asarray(task.tool_T, dtype=float)
    Rt = tool[:3, :3].T
    inv = np.eye(4)
    inv[:3, :3] = Rt
    inv[:3, 3] = -Rt @ tool[:3, 3]
    q8 = kinematics.ik(task.robot, T @ inv)  # [n, G, 8, 6]
    return np.ascontiguousarray(np.swapaxes(q8, 1, 2))


def _node_cost(task: Task, q: FloatArray, margin: float) -> tuple[FloatArray, FloatArray]:
    """(cost, W) of nodes q[..., 6]: cost = -log W, inf outside the ranges shrunk by margin.

    W = U * prod tanh^2(d_i / m) as :meth:`Task.criterion_at` (m the task's limit margin),
    computed here without the gradients the task's functions also return.
    """
    robot = task.robot
    d = np.minimum(q - robot.q_min, robot.q_max - q)
    with np.errstate(invalid="ignore"):
        ok = np.all(d >= margin, axis=-1)
    U = task.manipulability(np.nan_to_num(q))
    ok &= U > 0
    m = task.limit_margin
    if m > 0:
        logL = 2.0 * np.sum(np.log(np.tanh(np.where(ok[..., None], d, 1.0) / m)), axis=-1)
    else:
        logL = np.zeros(U.shape)
    with np.errstate(divide="ignore"):
        logW = np.log(np.where(ok, U, 1.0)) + logL
    cost = np.where(ok, -logW, np.inf)
    return cost, np.where(ok, np.exp(logW), 0.0)


def _wrap_diff(d: NDArray[Any]) -> NDArray[Any]:
    """A difference of two angles in (-pi, pi] moved into [-pi, pi] (two shifts, no remainder)."""
    d = d - np.where(d > np.pi, 2 * np.pi, 0.0).astype(d.dtype)
    return d + np.where(d < -np.pi, 2 * np.pi, 0.0).astype(d.dtype)


def _joint_diff(d: NDArray[Any]) -> NDArray[Any]:
    """Joint differences [..., 6] between IK solutions (each in (-180, 180] deg) as the arm
    moves: axis 6 (+-400 deg) by the shorter way round, the others as they are. Axis 1's range
    is exactly one turn (179 to -179 deg is a 358 deg move, not 2); axis 4's (+-200 deg) leaves
    20 deg past +-180, which a route that crossed it repeatedly could exceed unseen (the route
    carries no turn count), so the reference keeps axis 4 within (-180, 180]: conservative."""
    out = d.copy()
    out[..., 5] = _wrap_diff(d[..., 5])
    return out


def _step_motion(raw: NDArray[Any]) -> NDArray[Any]:
    """|joint motion| [..., 6] of steps with IK differences ``raw`` (rad), as the reference
    measures it (:func:`_joint_diff`)."""
    return np.asarray(np.abs(_joint_diff(raw)))


def band_rules(task: Task, dt: FloatArray, margin: float, weights: FloatArray,
               qdot_cap: float | None, stage: int, slack_scale: float = 1.0,
               allow: FloatArray | None = None, speeds: float = 1.0,
               own: FloatArray | None = None) -> tuple[Any, Any]:
    """(node_cost, step_cost) of :func:`rapidgen.fit.refine.refine_route`: the node cost and
    the edge rule of :func:`path_reference` (``dt[N - 1]`` s, ``margin`` rad, ``weights[N]``
    the arc-length weights, ``qdot_cap`` rad/s, ``stage``), the cap kept strictly; the slack
    is ``slack_scale`` times ``SLACK`` of the band grid's step motion (the coarse grid's step
    over the band's: the refinement keeps the coarse pass's rule, so that no refined route
    costs more than the coarse one it refines). ``allow[N - 1, 6]`` (rad): the motion rule of
    :func:`motion_allowance` where the coarse pass kept it. ``speeds``: the factor the coarse
    pass relaxed the axis speeds by (stage 2). ``own[N - 1, 6]`` (rad): the joint motion of
    the coarse route's steps; a step that moves no axis more than the coarse route's step
    there is allowed whatever the slack (the coarse pass allowed it), the cap kept strictly."""
    qd = np.asarray(task.robot.qd_max, dtype=float) * speeds
    d = np.asarray(dt, dtype=np.float32).reshape(-1)[:, None, None]
    al = (None if allow is None
          else np.asarray(allow, dtype=np.float32)[:, None, None, :])
    w = np.asarray(weights, dtype=float)[:, None]

    def node_cost(q: FloatArray) -> FloatArray:
        return np.asarray(_node_cost(task, q, margin)[0] * w, dtype=float)

    mine = (None if own is None
            else np.asarray(own, dtype=np.float32)[:, None, None, :] * np.float32(1 + 1e-6))

    def step_cost(qa: FloatArray, qb: FloatArray, motion: FloatArray) -> NDArray[np.float32]:
        dq = _step_motion((qb - qa).astype(np.float32))
        cost = edge_cost(dq, (SLACK * slack_scale * motion).astype(np.float32), d, qd,
                         qdot_cap, stage, allow=al)
        if mine is None:
            return cost
        free = np.full(dq.shape, np.inf, dtype=np.float32)
        within = np.all(dq <= mine, axis=-1)
        return np.where(within, edge_cost(dq, free, d, qd, qdot_cap, stage, allow=al), cost)

    return node_cost, step_cost


def edge_cost(dq: NDArray[np.float32], slack: NDArray[np.float32], dt: NDArray[np.float32],
              qd: FloatArray, qdot_cap: float | None, stage: int, cap_slack: bool = False,
              allow: NDArray[np.float32] | None = None) -> NDArray[np.float32]:
    """The reference's rule for one step between neighbouring points (the coarse ladder and
    its refinement, :mod:`rapidgen.fit.refine`, both use it): cost of edges with joint motion
    dq[..., 6] (rad, :func:`_joint_diff`), the grid's slack[..., 6] (rad) and dt[...] (s,
    broadcast against dq[..., 0]). 0 within the rules, a penalty, inf not allowed. Stage 1:
    every axis within its speed ``qd[6]`` (rad/s; :func:`path_reference`'s stage 2 passes the
    speeds times a factor of ``STAGE2_FACTORS``) plus the slack; stage 2 (beyond the last
    factor): beyond that at ``SPEED_PENALTY`` times the excess, up to a quarter turn per axis.
    Given ``qdot_cap``
    (rad/s), a step above the joint-speed-norm cap costs ``CAP_PENALTY`` times its ratio; with
    ``cap_slack`` the cap too allows the slack (its norm): the coarse pass, whose 2-deg nodes
    cannot follow a route that runs close to the cap, so that the refinement (which keeps the
    cap strictly) can find it near the coarse route. Given ``allow[..., 6]`` (rad, the motion
    allowance of :func:`motion_allowance`, broadcast against dq), a step on which an axis moves
    more than its allowance plus ``FAST_SLACK`` of the slack is not allowed."""
    lim = qd.astype(np.float32) * dt[..., None]
    cost = np.zeros(dq.shape[:-1], dtype=np.float32)
    if stage < 2:
        cost[~np.all(dq <= lim + slack, axis=-1)] = np.inf
    else:
        excess = np.max((dq - slack) / lim, axis=-1) - 1.0
        cost += np.where(excess > 0, np.float32(SPEED_PENALTY) * (1 + excess), 0)
        cost[~np.all(dq <= np.float32(np.pi / 2) + slack, axis=-1)] = np.inf
    if allow is not None:
        cost[~np.all(dq <= allow + np.float32(FAST_SLACK) * slack, axis=-1)] = np.inf
    if qdot_cap is not None:
        # No grid slack here: the cap is the baseline's own peak, which a program
        # should not exceed at all; where the route must, it pays for every step.
        norm = np.sqrt(np.einsum("...a,...a->...", dq, dq))
        allow = np.float32(qdot_cap) * dt
        if cap_slack:
            allow = allow + np.sqrt(np.einsum("...a,...a->...", slack, slack))
        cost += np.where(norm > allow, np.float32(CAP_PENALTY) * (norm / allow), 0)
    return cost


class _Nodes:
    """Node costs and joints of a path, computed chunk by chunk as the ladder advances."""

    def __init__(self, task: Task, s: FloatArray, phis: FloatArray, margin: float,
                 branches: tuple[int, ...], weights: FloatArray) -> None:
        self.task, self.s, self.phis, self.margin = task, s, phis, margin
        self.branches = np.asarray(branches, dtype=np.int64)
        self.weights = weights
        self.start = -1
        self.q: FloatArray = np.zeros((0,))
        self.cost: FloatArray = np.zeros((0,))
        self.dead = np.zeros(len(branches), dtype=bool)
        self.prev_q: FloatArray | None = None  # the column before the current chunk
        self.prev_cost: FloatArray | None = None

    def _load(self, i: int) -> None:
        if self.start >= 0 and self.start <= i < self.start + self.q.shape[0]:
            return
        if self.start >= 0 and i == self.start + self.q.shape[0]:
            self.prev_q = self.q[-1]
            self.prev_cost = self.cost[-1]
        start = (i // CHUNK) * CHUNK
        s = self.s[start:start + CHUNK]
        q = _node_joints(self.task, s, self.phis)[:, self.branches]
        cost, _ = _node_cost(self.task, q, self.margin)
        self.start, self.q = start, q
        self.cost = cost * self.weights[start:start + CHUNK, None, None]
        # A branch with a point where no node is usable can have no route, whatever the edges.
        self.dead |= ~np.isfinite(self.cost).any(axis=2).all(axis=0)

    def column(self, i: int) -> FloatArray:
        self._load(i)
        return self.cost[i - self.start]

    def column_any(self, i: int) -> FloatArray:
        """The cost column i, loaded or the one before the loaded chunk (no reload)."""
        if i == self.start - 1 and self.prev_cost is not None:
            return self.prev_cost
        return self.cost[i - self.start]

    def column_before(self, i: int) -> FloatArray:
        """The cost column i - 1, while column i is the current one."""
        if i == self.start and self.prev_cost is not None:
            return self.prev_cost
        self._load(i)
        return self.cost[i - 1 - self.start]

    def joints(self, i: int) -> FloatArray:
        if self.start >= 0 and i == self.start - 1 and self.prev_q is not None:
            return self.prev_q
        self._load(i)
        return self.q[i - self.start]

    def columns(self) -> Iterator[FloatArray]:
        for i in range(self.s.shape[0]):
            yield self.column(i)


def path_reference(task: Task, s: FloatArray, dt: FloatArray, n_grid: int = PATH_GRID,
                   margin: float = HARD_MARGIN, qdot_cap: float | None = None,
                   branches: tuple[int, ...] = tuple(range(8)),
                   smooth_length: float = SMOOTH_LENGTH, _probe: bool = False,
                   ease: bool = True, refine_step: float | None = DEFAULT_REFINE_STEP,
                   _cap_slack: bool | None = None, base_q: FloatArray | None = None
                   ) -> PathReference:
    """The best smooth phi along the path s[N, 5] (m, rad) on every IK branch; the best branch.

    ``dt[N - 1]`` (s): the time between neighbouring points at the programmed TCP speed. Nodes
    are a grid of ``n_grid`` phi at every point, excluded where an axis is within ``margin``
    (rad) of its range end; node cost -log W (W = U * limit factor) weighted by the arc length
    around the point. An edge between neighbours is allowed where every axis moves at most its
    speed times dt, plus half the motion of one grid step (the grid's resolution); given
    ``qdot_cap`` (rad/s), a step whose joint speed norm exceeds the cap costs
    ``CAP_PENALTY`` times its excess ratio (no grid slack), so that the route keeps within the
    cap wherever it can and exceeds it only where it must. When no branch has a route within
    the axis speeds, they are relaxed uniformly by the first factor of ``STAGE2_FACTORS`` with
    which a route exists and the route is the best by W within them (``speed_limited`` False,
    ``speed_factor`` that factor, ``speed_note`` says it, at how many steps the route turns an
    axis faster than its speed and by how much at most); beyond the last factor a step above
    them is allowed up to a quarter turn per axis at a cost of ``SPEED_PENALTY`` times its
    excess. The route is exact on the grid (dynamic programming) and deterministic. Every
    branch's route is then refined on a ``refine_step`` grid (rad; None: not) in a narrow band
    about it where its rules hold it off W's maximum (:func:`rapidgen.fit.refine.held_points`
    and the points near them; the same rules with the fine grid's slack, none, beyond the
    coarse route's own steps; the cap strictly; the rules during the moves as the rounds
    keep them, :func:`_move_price`) and the best total wins; where the winner's refined route
    ends on the band's edge the band moves about it while its total falls. It is then smoothed
    with a Gaussian of ``smooth_length`` (m) of arc length where that keeps every axis within
    the margin and no step above the cap (and, where refined, U within ``EASE_U_COST``), and,
    with ``ease``, chosen again in a narrow band about that with the controller's corners in
    view (a programme over pairs of nodes pricing the speed the controller loses at each z10
    corner, step and ramp, :func:`rapidgen.fit.corners.corner_route`) and its corners eased
    (:func:`ease_corners`). ``base_q[N, 6]`` (rad): the best feasible baseline's joints at the
    points; a step on which an axis moves more than the controller
    allows at EASE_SPEED_FACTOR times the programmed speed, or ramps from or to standstill
    slower than the TCP's own ramp, and more than the baseline does there
    (:func:`motion_allowance`) plus ``FAST_SLACK`` of the grid's slack, is not allowed: the
    route is slow only where the baseline is. Where no route keeps that rule, or keeping it
    costs more than ``FAST_U_COST`` of the geometric-mean W (and without ``base_q``), the
    route is computed without it, as the brute-force optimum of benchmarks/random_panels.py
    drops it where no route keeps it. Raises
    :class:`UserError` naming the first point and axis that stop the best branch when no
    branch reaches every point.
    """
    from rapidgen.fit import ladder

    if _cap_slack is None:
        _cap_slack = False
    s = np.asarray(s, dtype=float)
    n = s.shape[0]
    dt = np.asarray(dt, dtype=float).reshape(-1)
    phis = phi_grid(n_grid)
    step = 2 * np.pi / n_grid
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1) if n > 1 else np.zeros(0)
    w = np.ones(n)
    if n > 1:
        seg = np.concatenate([[0.0], ds, [0.0]])
        w = 0.5 * (seg[:-1] + seg[1:])
        mean = float(np.mean(w))
        w = w / mean if mean > 0 else np.ones(n)
    w = np.maximum(w, 1e-3)
    qd = np.asarray(task.robot.qd_max, dtype=float)
    dt_max = float(np.max(dt)) if dt.size else 0.0
    # Without a feasible baseline there is no program whose speed the route must hold: the
    # rule is off (measured on panel 3000: the bare 2x rule cost 15 % of U and the route was
    # slower, not faster; the oracle has no such rule there either).
    fast_allow = (motion_allowance(task, s, dt, base_q).astype(np.float32)
                  if n > 1 and base_q is not None and np.all(np.isfinite(base_q))
                  else np.full((max(n - 1, 0), 6), np.inf, dtype=np.float32))

    def band_for(cap: float | None, speeds: float | None = None) -> int:
        # The joint speed norm bounds every axis speed, so a cap bounds phi's rate too.
        rate = float(np.max(qd)) if cap is None else min(float(np.max(qd)), cap)
        if speeds is not None:
            # Axis speeds relaxed by ``speeds``: phi turns at most sqrt(6) times the joint
            # speed norm, which those axis speeds bound by their norm.
            rate = speeds * float(np.linalg.norm(qd))
        h = math.ceil(_PHI_RATE_FACTOR * rate * dt_max / step) + 1
        return max(1, min(h, n_grid // 2))

    def offsets(stage: int, band_cap: float | None, widen: int = 1,
                speeds: float | None = None) -> NDArray[np.int64]:
        return ladder.band(band_for(band_cap, speeds) if stage < 2
                           else min(widen * band_for(None), n_grid // 2))

    # The edge costs of a ladder without the rounds' bans, per branch, kept across the rounds
    # of :func:`checked` (each round solves one branch again with a few more edges banned:
    # computing every edge again made seeded panel 46's reference 25 s, 17 ladders of the
    # whole path); within EDGE_CACHE_BYTES, the oldest rules' dropped first.
    edge_store: dict[tuple[Any, ...], dict[int, tuple[NDArray[np.float32], NDArray[np.bool_]]]] = {}
    # The nodes too, where the path is one chunk (a longer path's are loaded chunk by chunk).
    node_memo: dict[tuple[int, ...], _Nodes] = {}

    def run(stage: int, band_cap: float | None, widen: int = 1,
            branches: tuple[int, ...] = branches, cap_slack: bool = _cap_slack,
            fast: bool = False, speeds: float | None = None,
            banned: Bans | None = None) -> tuple[ladder.LadderResult, _Nodes]:
        """Stage 1: the axis speeds kept (with ``fast``, the motion allowance too), the cap a
        penalty, phi steps within what ``band_cap`` (rad/s) allows, or, given ``speeds``, the
        axis speeds times ``speeds`` kept, phi steps within what they allow; 2: both penalties
        (steps up to a quarter turn per axis), phi steps within ``widen`` times what the axis
        speeds allow (at most half a turn). ``banned``: per step and branch (cfx), costs added
        to its edges ([G, K] in the pull form of :func:`ladder.solve`, inf: not allowed;
        :func:`_step_bans`)."""
        memo = n <= CHUNK and EDGE_CACHE_BYTES > 0
        nodes = node_memo.get(branches) if memo else None
        if nodes is None:
            nodes = _Nodes(task, s, phis, margin, branches, w)
            if memo:
                node_memo[branches] = nodes
        offs = offsets(stage, band_cap, widen, speeds)
        qd_run = qd if speeds is None else qd * speeds
        G = n_grid
        src = np.mod(np.arange(G)[:, None] - offs[None, :], G)
        key = (stage, band_cap, widen, cap_slack, fast, speeds)
        per_branch = 4 * max(n - 1, 0) * G * offs.size
        store: dict[int, tuple[NDArray[np.float32], NDArray[np.bool_]]] | None = None
        if per_branch * len(branches) <= EDGE_CACHE_BYTES:
            store = edge_store.setdefault(key, {})
            need = per_branch * sum(1 for c in branches if c not in store)
            used = sum(a.nbytes for v in edge_store.values() for a, _ in v.values())
            for old in [k for k in edge_store if k != key]:
                if used + need <= EDGE_CACHE_BYTES:
                    break
                used -= sum(a.nbytes for a, _ in edge_store.pop(old).values())
            if used + need > EDGE_CACHE_BYTES:
                store = None
            else:
                for cfx in branches:
                    if cfx not in store:
                        store[cfx] = (np.zeros((max(n - 1, 0), G, offs.size), dtype=np.float32),
                                      np.zeros(max(n - 1, 0), dtype=bool))

        cache: dict[str, Any] = {"lo": 0, "hi": 0, "ok": None}

        def edge_block(lo: int, hi: int) -> NDArray[np.float32]:
            """Cost of the edges e -> e + 1 for e in [lo, hi) (0 within the limits, a penalty,
            inf not allowed), pull form: [hi - lo, B, G, K]."""
            m = hi - lo
            if store is not None and all(store[c][1][lo:hi].all() for c in branches):
                out = np.stack([store[c][0][lo:hi] for c in branches], axis=1)
                return with_bans(out, lo, hi)
            out = np.full((m, len(branches), G, offs.size), np.inf, dtype=np.float32)
            fin = np.stack([np.isfinite(nodes.column_any(e)).any(axis=1)
                            for e in range(lo, hi + 1)])              # [m + 1, B]
            alive = np.flatnonzero((fin[:-1] & fin[1:]).any(axis=0))
            if alive.size == 0:
                return with_bans(out, lo, hi)
            qa = np.stack([nodes.joints(e)[alive] for e in range(lo, hi)]).astype(np.float32)
            qb = np.stack([nodes.joints(e + 1)[alive] for e in range(lo, hi)]).astype(
                np.float32)                                            # [m, b, G, 6]
            grid = np.abs(_wrap_diff(np.roll(qa, -1, axis=2) - qa))  # one grid step's motion
            dq = _step_motion(qb[:, :, :, None, :] - qa[:, :, src, :])
            slack = SLACK * np.fmax(grid, np.roll(grid, 1, axis=2))[:, :, src, :]
            d = dt[lo:hi].astype(np.float32)[:, None, None, None]
            al = fast_allow[lo:hi][:, None, None, None, :] if fast else None
            out[:, alive] = edge_cost(dq, slack, d, qd_run, qdot_cap, stage,
                                      cap_slack=cap_slack, allow=al)
            if store is not None:
                for b, c in enumerate(branches):
                    store[c][0][lo:hi] = out[:, b]
                    store[c][1][lo:hi] = True
            return with_bans(out, lo, hi)

        def with_bans(out: NDArray[np.float32], lo: int, hi: int) -> NDArray[np.float32]:
            """The block ``out`` of edges lo..hi with the bans added."""
            if not banned:
                return out
            out = out.copy()
            for e in range(lo, hi):
                for b, cfx in enumerate(branches):
                    extra = banned.get(e, {}).get(cfx) if banned else None
                    if extra is not None:
                        out[e - lo, b] += extra
            return out

        def edges(i: int) -> NDArray[np.float32]:
            # Column i + 1 is loaded: edges are computed for a block of columns at once, up to
            # the end of the loaded chunk (an edge from the previous chunk's last column alone).
            if not (cache["lo"] <= i < cache["hi"]):
                end = nodes.start + nodes.q.shape[0]
                hi = i + 1 if i < nodes.start else min(i + EDGE_BLOCK, end - 1)
                cache.update(lo=i, hi=hi, ok=edge_block(i, hi))
            return np.asarray(cache["ok"][i - cache["lo"]], dtype=np.float32)

        # A small cost per grid step moved: among routes of equal W, the one that turns less.
        ecost = 1e-6 * np.abs(offs).astype(float)
        res = ladder.solve(nodes.columns(), n, offs, edges=edges, periodic=True,
                           edge_cost=ecost, stop_blocked=speeds is not None)
        return res, nodes

    def route_of(r: ladder.LadderResult, k: int) -> FloatArray:
        return np.asarray(phis[r.index[k, 0]] + step * np.cumsum(r.steps[k]), dtype=float)

    def checked(solve: Any, rules: MoveRules, offs: NDArray[np.int64],
                on: tuple[int, ...] = branches) -> tuple[ladder.LadderResult, bool]:
        """``solve(bans, sub)`` (a LadderResult over the branches ``sub`` of ``on``) in rounds:
        where the winner's move breaks ``rules`` during it (:func:`_moves_excess`), the edges
        of that step and of the moves next to it on its branch that break them are taken out
        (the cap's: penalised, :func:`_step_bans`) and that branch's route computed again (the
        others' are unchanged), at most MOVE_ROUNDS times per branch. Where taking them out
        leaves a branch no route (the 2-deg grid cannot follow one that keeps the rules during
        every move), or its rounds end with a move still breaking them, the next best branch
        is checked in the same way (seeded panel 5007 at 2x: the best branch had none, the
        brute-force optimum's branch one). Returns the result over ``on`` and whether its
        winner keeps the hard rules during every move; where one does, the branches that
        failed have no route in it (blocked at the first point the rounds left unreached, or
        the first move still breaking them); where none does, each branch's route before its
        last round, as it was."""
        bans: Bans = {}
        got = solve(bans, on)
        total, index, steps = got.total.copy(), got.index.copy(), got.steps.copy()
        blocked = got.blocked.copy()
        rounds = np.zeros(len(on), dtype=np.int64)
        failed = np.zeros(len(on), dtype=bool)
        fail_at = np.full(len(on), -1, dtype=np.int64)
        while True:
            res_c = ladder.LadderResult(index=index, steps=steps, total=total, blocked=blocked)
            open_t = np.where(failed, np.inf, total)
            if not np.any(np.isfinite(open_t)):
                return res_c, False
            k = int(np.argmin(open_t))
            cfx = int(on[k])
            hard, cap = _moves_excess(task, s, route_of(res_c, k), cfx, rules)
            bad = np.flatnonzero((hard > HELD_RATIO) | (cap > 1 + MOVE_TOL))
            # The moves next to a broken one too: the route computed again moves the points
            # they share with it (the bans are exact, so banning more costs only the check).
            near = np.unique(np.clip(np.concatenate([bad - 1, bad, bad + 1]), 0, n - 2))
            new = np.asarray([e for e in near if cfx not in bans.get(int(e), {})],
                             dtype=np.int64)
            hard_ok = bool(np.all(hard <= HELD_RATIO))
            if bad.size == 0 or (hard_ok and (new.size == 0 or rounds[k] >= MOVE_ROUNDS)):
                out_t = np.where(failed, np.inf, total)
                out_b = np.where(failed, fail_at, blocked)
                return ladder.LadderResult(index=index, steps=steps, total=out_t,
                                           blocked=out_b), True
            if new.size == 0 or rounds[k] >= MOVE_ROUNDS:
                failed[k] = True
                fail_at[k] = int(np.flatnonzero(~(hard <= HELD_RATIO))[0])
                continue
            rounds[k] += 1
            for e, c in zip(new, _step_bans(task, s, new, phis, offs, cfx, rules),
                            strict=True):
                bans.setdefault(int(e), {})[cfx] = c
            sub = solve(bans, (cfx,))
            if not math.isfinite(float(sub.total[0])):
                failed[k] = True
                fail_at[k] = int(sub.blocked[0])
                continue
            total[k], index[k], steps[k] = sub.total[0], sub.index[0], sub.steps[0]
            blocked[k] = sub.blocked[0]

    # The band of phi steps first from the cap (a step of phi beyond it would exceed the cap
    # anyway; the narrow band is what keeps a long path fast). Every stage keeps its rules
    # during the moves as well (issue 20, fifth round: the brute-force optimum checks them at
    # the quarters of each move; a route checked only from point to point turned panel 4015's
    # axes up to 1.37x their speeds during 19 moves, and the grid's slack let 35's and 3021's
    # run up to 1.34x and 1.51x between their points): rounds of :func:`checked`, in which the
    # grid's slack stays a help to find routes but no route keeps a step beyond the rules.
    # The cap and the motion rule during the moves are the best feasible baseline's own there:
    # its peak joint speed norm over the sub-steps of its moves (the cap, its peak from point to
    # point, is no more), and each of its sub-steps allowed (as the brute-force optimum takes
    # the constant's sub-steps).
    base_sub = (_sub_motion(task, s, np.asarray(base_q, dtype=float))
                if n > 1 and base_q is not None and np.all(np.isfinite(base_q)) else None)
    cap_moves = qdot_cap
    if qdot_cap is not None and base_sub is not None:
        frac = np.diff(np.concatenate([[0.0], MOVE_CHECK, [1.0]]))
        rate = np.linalg.norm(base_sub, axis=-1) / (dt[:, None] * frac[None, :])
        cap_moves = max(qdot_cap, float(np.max(rate)))
    rules1 = MoveRules(margin=margin, dt=dt, speeds=1.0, cap=cap_moves)
    nodes_box: list[_Nodes] = []

    def first(bans: Bans, sub: tuple[int, ...]) -> ladder.LadderResult:
        got, nd = run(1, qdot_cap, branches=sub, banned=bans)
        if not nodes_box:
            nodes_box.append(nd)
        return got

    rule_on = bool(n > 1 and np.all(np.isfinite(fast_allow)))
    res, kept = checked(first, rules1, offsets(1, qdot_cap))
    nodes1 = nodes_box[0]
    fast_kept = False
    if rule_on and kept and np.any(np.isfinite(res.total)):
        # The motion rule is kept where it costs at most FAST_U_COST of the geometric mean
        # of W (the totals are n times the mean node cost -log W, plus penalties).
        # A branch's route with the rule costs at least its route without it: only the
        # branches within that budget of the best are tried (most paths: one).
        budget = -n * math.log(1 - FAST_U_COST)
        t_free = float(np.min(res.total))
        near = tuple(branches[k] for k in range(len(branches))
                     if res.total[k] <= t_free + budget)
        rules_f = MoveRules(margin=margin, dt=dt, speeds=1.0, cap=cap_moves,
                            allow=fast_allow.astype(float), own=base_sub)
        held, held_kept = checked(
            lambda bans, sub: run(1, qdot_cap, branches=sub, fast=True, banned=bans)[0],
            rules_f, offsets(1, qdot_cap), near)
        k_best = int(np.argmin(held.total))
        if held_kept and float(held.total[k_best]) <= t_free + budget:
            # The other branches keep their routes without the rule: each costs more than
            # the best with it, so the winner stays one that keeps it.
            total, index, steps = res.total.copy(), res.index.copy(), res.steps.copy()
            kk = np.asarray([branches.index(b) for b in near])
            total[kk], index[kk], steps[kk] = held.total, held.index, held.steps
            blocked = res.blocked.copy()
            blocked[kk] = held.blocked
            res = ladder.LadderResult(index=index, steps=steps, total=total, blocked=blocked)
            fast_kept = True
    # The later stages only on the branches with a usable node at every point (the others
    # have no route at any speed); the result is put back on every branch.
    live = tuple(b for b, dead in zip(branches, nodes1.dead, strict=True) if not dead)

    def run_live(widen: int, speeds: float | None = None, banned: Bans | None = None,
                 on: tuple[int, ...] | None = None) -> ladder.LadderResult:
        """Stage 2 on the live branches (or those of them in ``on``, the result over ``on``):
        the axis speeds times ``speeds`` kept (the cap a penalty; ``banned`` edges not
        allowed), or (None) both penalties with phi steps within ``widen`` times the band."""
        if not live:
            return res
        sub, _ = (run(1, None, branches=on or live, speeds=speeds, banned=banned)
                  if speeds is not None else run(2, None, widen, live))
        return sub if on is not None else spread(sub, live)

    def spread(sub: ladder.LadderResult, on: tuple[int, ...]) -> ladder.LadderResult:
        """A result over the branches ``on`` put on every branch (inf on the others)."""
        if not on:
            return res
        k = np.asarray([branches.index(b) for b in on])
        total = np.full(len(branches), np.inf)
        total[k] = sub.total
        index = np.zeros((len(branches), n), dtype=np.int64)
        steps = np.zeros((len(branches), n), dtype=np.int64)
        index[k], steps[k] = sub.index, sub.steps
        blocked = res.blocked.copy()
        blocked[k] = sub.blocked
        return ladder.LadderResult(index=index, steps=steps, total=total, blocked=blocked)

    # Then the axis speeds relaxed uniformly, by the smallest factor of STAGE2_FACTORS with
    # which a route exists, the route the best by W within them (issue 20: penalising each
    # step above the axis speeds instead found the route with the fewest such steps whatever
    # it cost in U: on seeded panel 46 through a wrist singularity, U 0.004 of the optimum's
    # and 25 mm/s at v500 there). Beyond the last factor, the axis speeds a penalty with phi
    # steps up to half a turn.
    # A relaxed route turns phi up to several times faster between neighbours, and the
    # controller moves linearly between them: the relaxed speeds, the margin and the cap are
    # kept during the moves as in the first stage (seeded panel 46 at 4x: axis 3 0.5 deg
    # beyond its range end half way between two targets 32 deg of phi apart, ERR_ROBLIMIT;
    # checked at the points only, a wrist turned 30x its speed half way between two others).
    # Where no factor's rounds end with a route that keeps its rules during every move, the
    # first route found stays (the smallest relaxation; its note says where it breaks them).
    stage = 1
    relax: float | None = None
    if not (kept and np.any(np.isfinite(res.total))):
        fallback: tuple[ladder.LadderResult, float | None] | None = (
            (res, None) if np.any(np.isfinite(res.total)) else None)
        for factor in STAGE2_FACTORS if live else ():
            relaxed, ok = checked(lambda bans, sub, f=factor: run_live(0, f, bans, sub),
                                  MoveRules(margin=margin, dt=dt, speeds=factor, cap=cap_moves),
                                  offsets(1, None, speeds=factor), live)
            relaxed = spread(relaxed, live)
            if not np.any(np.isfinite(relaxed.total)):
                continue
            if ok:
                res, relax, stage = relaxed, factor, 2
                break
            if fallback is None:
                fallback = (relaxed, factor)
        else:
            if fallback is not None:
                res, relax = fallback
                stage = 1 if relax is None else 2
                if relax is not None:
                    # No factor's route keeps its speeds during every move: the smallest
                    # factor's keeps at least the margin during them, as a program must (seeded
                    # panel 46: with the speeds checked too no 2-deg route at 4x or 8x kept
                    # them, and the route left before the last round took axis 3 0.2 deg
                    # beyond its range a quarter of the way between targets 100 and 101).
                    kept_m, ok_m = checked(
                        lambda bans, sub, f=relax: run_live(0, f, bans, sub),
                        MoveRules(margin=margin), offsets(1, None, speeds=relax), live)
                    if ok_m:
                        res = spread(kept_m, live)
            else:
                res, relax, stage = run_live(n_grid), None, 2
    outcomes = _branch_outcomes(task, s, phis, margin, branches, res)
    b = int(np.argmin(res.total))
    if not math.isfinite(float(res.total[b])):
        # (a probe's words are not shown: no need to look at every point's nodes)
        exc = _unpaintable(task, s, phis, margin, branches, res, quick=_probe)
        if _probe:
            raise exc
        raise _with_largest_margin(exc, task, s, dt, n_grid, margin, qdot_cap, branches)
    grid_phi = phis[res.index[b, 0]] + step * np.cumsum(res.steps[b])
    cfx = int(branches[b])
    rule = fast_allow.astype(float) if fast_kept else None
    # With the axis speeds relaxed, the smoothing and the easing keep the relaxed speeds (the
    # grid route's own steps stay allowed): unchecked, smoothing the route of seeded panel 46
    # near a wrist singularity turned axis 4 29x its speed, where the grid route kept 5x.
    # Without the motion rule (no feasible baseline, or it cost too much U) they keep the
    # axis speeds the ladder kept: unchecked, the smoothing and easing of seeded panel 4015's
    # route turned axes 1.30x their speeds at 22 steps, where the grid route kept 1.11x.
    speeds = np.asarray(qd[None, :] * (relax or 1.0) * dt[:, None], dtype=float)
    keep = speeds if rule is None else np.minimum(rule, speeds)
    # The rules the route keeps during its moves: the refinement's, the smoothing's and the
    # easing's (:func:`_keep_moves`).
    move_rules = MoveRules(margin=margin, dt=dt, cap=cap_moves,
                           speeds=None if stage >= 2 and relax is None else (relax or 1.0),
                           allow=rule, own=base_sub if rule is not None else None)
    fine: NDArray[np.bool_] | None = None   # the points the winner was refined at
    coarse_phi = grid_phi                    # and its 2-deg route
    if refine_step:
        # Every branch with a coarse route is refined where its rules hold it off W's maximum
        # (refine.held_points: the cap or an axis speed binds, and the 2-deg nodes cannot
        # follow the route the rule allows), and the best total wins: a finer grid can change
        # which branch is best. Elsewhere the route stays the coarse one: a route the rules
        # leave free is at the grid node nearest W's maximum already, and a finer route there
        # gains little U but passes other corners (seeded panel 37 at v1000, refined
        # everywhere: 36 % of the path below 95 % against 31 % unrefined).
        def route(r: ladder.LadderResult, k: int) -> FloatArray:
            return np.asarray(phis[r.index[k, 0]] + step * np.cumsum(r.steps[k]), dtype=float)

        def rules_of(coarse: FloatArray, cf: int) -> tuple[Any, Any]:
            # The rules' slack is the fine grid's own (SLACK of its step's motion, a quarter
            # of the coarse grid's), beyond which no step moves an axis unless the coarse
            # route's step there did: with the coarse grid's slack the fine route rode the
            # slack's edge, axis 2 at 1.06-1.08x the controller's v1000 allowance over 7
            # targets of seeded panel 37 (36 % of the path below 95 % at v1000, unrefined 31 %).
            own = np.abs(_joint_diff(np.diff(task.ik(s, coarse, cf), axis=0)))
            return band_rules(task, dt, margin, w, qdot_cap, 1 if relax else stage, 0.0,
                              allow=(fast_allow.astype(float) if fast_kept and stage < 2
                                     else None),
                              speeds=relax or 1.0, own=own)

        # (total, route, cfx, open points, coarse route) of every branch that has a route:
        # the refined one where its windows have a route (it keeps the coarse pass's rules, on
        # the finer grid, during its moves too: :func:`_move_price`), else the coarse one.
        cands: list[tuple[float, FloatArray, int, NDArray[np.bool_] | None, FloatArray]] = []
        prices: dict[int, refine.MoveCost] = {}
        for k in range(len(branches)):
            t_k = float(res.total[k])
            if not math.isfinite(t_k):
                continue
            coarse, cf = route(res, k), int(branches[k])
            rules = rules_of(coarse, cf)
            limits_c = move_limits(task, s, coarse, cf, move_rules)
            prices[cf] = _move_price(task, move_rules, limits_c)
            bound = refine.held_points(task, s, coarse, cf, rules[0], step)
            if bound.any():
                bound &= _held_by(task, s, coarse, cf, rules[0], step, dt, qdot_cap,
                                  qd * (relax or 1.0), move_rules, limits_c)
            wins = refine.windows(bound)
            got = (refine.refine_route(task, s, coarse, cf, *rules, step=refine_step,
                                       tie_unit=step, margin_between=margin, open_points=wins,
                                       move_cost=prices[cf], move_fracs=MOVE_CHECK)
                   if wins.any() else None)
            cands.append((t_k, coarse, cf, None, coarse) if got is None
                         else (got[1], got[0], cf, wins, coarse))
        if cands:
            t_win, grid_phi, cfx, fine, coarse_phi = min(cands, key=lambda c: c[0])
            # Where the winner's refined route ends on the band's edge, the band held it: the
            # band moves about the refined route, open there, while the total falls (seeded
            # panel 6017: the refined route 4 deg below its 2-deg centre, the band's edge,
            # over 13 targets where the brute-force optimum's is 15 deg below; 4016: 20-40 deg
            # below over 35 targets).
            prev, once = coarse_phi, grid_phi
            for _ in range(refine.REFINE_ROUNDS if fine is not None else 0):
                assert fine is not None
                edge = np.abs(grid_phi - prev) >= refine.REFINE_HALF_WIDTH - 0.25 * refine_step
                if not edge.any():
                    break
                more = refine.windows(edge)
                nxt = refine.refine_route(task, s, grid_phi, cfx, *rules_of(grid_phi, cfx),
                                          step=refine_step, tie_unit=step,
                                          margin_between=margin, open_points=more,
                                          move_cost=prices[cfx], move_fracs=MOVE_CHECK)
                if nxt is None or not nxt[1] < t_win - 1e-9:
                    break
                prev, (grid_phi, t_win), fine = grid_phi, nxt, fine | more
            if fine is not None and not np.array_equal(grid_phi, once):
                # A walked stretch whose corners are harder than the first band's route's and
                # the best baseline's goes back to the first band's (seeded panel 6011: walked,
                # 38.9 % of the path below 95 % of v1000 against the best constant's 33.4 %
                # and 29.7 % unwalked).
                grid_phi, _ = _keep_corners(task, s, grid_phi, once, fine, cfx, margin,
                                            smooth_length, dt, qdot_cap, keep, move_rules,
                                            harder_only=True, base_q=base_q)
    if fine is not None and fine.any():
        grid_phi, fine = _keep_corners(task, s, grid_phi, coarse_phi, fine, cfx, margin,
                                       smooth_length, dt, qdot_cap, keep, move_rules)
    phi = _smooth_route(task, s, grid_phi, cfx, margin, smooth_length, dt, qdot_cap, keep,
                        fine=fine)
    if ease:
        # The route chosen again about the smoothed one with the controller's corners in
        # view (rapidgen.fit.corners), at the programmed speed and EASE_SPEED_FACTOR times it,
        # then eased for EASE_SPEED_FACTOR times the programmed speed: a corner the controller
        # takes at v1000 needs a quarter of the joint velocity change it takes at v500.
        # Both within one EASE_U_COST of the smoothed route's U at every point.
        from rapidgen.fit import corners

        # Both keep the rules during every move as the grid route does (what _keep_moves
        # below would otherwise put back, leaving a kink where it does).
        limits = move_limits(task, s, grid_phi, cfx, move_rules)
        U_smooth = task.manipulability(np.nan_to_num(task.ik(s, phi, cfx)))
        phi = corners.corner_route(task, s, phi, cfx, dt, margin, w,
                                   corner_rules(task, margin), qdot_cap, keep,
                                   moves=edge_move_check(task, s, cfx, move_rules, limits))
        f = EASE_SPEED_FACTOR
        phi = ease_corners(task, s, phi, cfx, margin, dt / f,
                           None if qdot_cap is None else f * qdot_cap, allow=keep,
                           U_ref=U_smooth,
                           moves=route_move_check(task, s, cfx, move_rules, limits),
                           factors=tuple(g / f for g in corner_rules(task, margin).factors))
    # The smoothing and the easing check their steps from point to point: where either
    # makes a move break during it a rule the grid route keeps there (or break it further),
    # the grid route's rotations come back at both ends of that move.
    phi = _keep_moves(task, s, phi, grid_phi, cfx, move_rules)
    W, U, q = task.criterion_at(s, phi, cfx)
    note = ""
    over_cap, _ = _route_excess(task, s, grid_phi, cfx, dt, qdot_cap, step)
    # Within the axis speeds (up to the grid's slack) when the first stage or the first
    # factor (1) found the route.
    speed_limited = stage < 2 or relax == 1.0
    hard_end, _ = _moves_excess(task, s, phi, cfx, move_rules)
    broken = np.flatnonzero(~(hard_end <= HELD_RATIO))
    if not speed_limited:
        note = _speed_words(_axes_over(q, qd[None, :] * dt[:, None]), relax, broken.size == 0)
    elif over_cap.size and qdot_cap is not None:
        note = (f"no route keeps the joint speed norm within the cap "
                f"{math.degrees(qdot_cap):.0f} deg/s: the reference exceeds it at "
                f"{over_cap.size} of {n - 1} steps (first after path point "
                f"{int(over_cap[0])})")
    if broken.size:
        what = ("every axis within its speed" if move_rules.speeds in (None, 1.0)
                else f"every axis within {move_rules.speeds:g}x its speed")
        if move_rules.speeds is None:
            what = "every axis inside its margin"
        note = (f"{note}; " if note else "") + (
            f"no route of the 2-deg grid keeps {what} during every move between the points "
            f"(checked at 1/4, 1/2 and 3/4 of the way): the reference breaks it during "
            f"{broken.size} of {n - 1} moves (first after path point {int(broken[0])})")
    fast_steps = -1 if rule_on and not fast_kept else None
    if rule is not None:
        grid = np.abs(_wrap_diff(task.ik(s, phi + step, cfx) - q))
        slack = FAST_SLACK * SLACK * np.fmax(grid[:-1], grid[1:])
        fast_steps = int(np.sum(~(_axes_over(q, rule + slack) <= 1 + 1e-6)))
    return PathReference(cfx=cfx, s=s, phi=phi, grid_phi=grid_phi, W=W, U=U, q=q,
                         branches=outcomes, speed_limited=speed_limited, qdot_cap=qdot_cap,
                         speed_note=note, fast_steps=fast_steps, steps=max(n - 1, 0),
                         speed_factor=None if speed_limited else relax)


def _held_by(task: Task, s: FloatArray, phi: FloatArray, cfx: int, node_cost: Any,
             step: float, dt: FloatArray, cap: float | None, qd: FloatArray,
             rules: MoveRules | None = None,
             limits: tuple[FloatArray, FloatArray] | None = None) -> NDArray[np.bool_]:
    """Per point of the grid route phi[N] (rad) on branch cfx: whether moving it alone to
    its cheaper grid neighbour (``step`` rad either side, ``node_cost`` as the refinement's)
    takes a step next to it above the joint-speed-norm cap (rad/s) or an axis above its speed
    ``qd[6]`` (rad/s, no slack), ``dt[N - 1]`` (s) apart. A point the rules hold off W's
    maximum (:func:`rapidgen.fit.refine.held_points`) is held by one of its two steps: by the
    cap or an axis speed, or else by the controller's allowance of :func:`motion_allowance`
    alone, where the refined route turns phi on the allowance's edge (seeded panel 37: 34 %
    of the path below 95 % of v1000 against 31 % unrefined and the constant's 33 %).
    Given ``rules``, also by those rules during a move next to it (:func:`_moves_excess`):
    where the moved point's move breaks them beyond ``limits`` (:func:`move_limits`: the
    rule's excess the route may keep per step; None: HELD_RATIO and 1 + MOVE_TOL)."""
    n = s.shape[0]
    offs = step * np.array([-1.0, 0.0, 1.0])
    q3 = task.ik(s[:, None, :], phi[:, None] + offs[None, :], cfx)       # [N, 3, 6]
    c = np.asarray(node_cost(q3), dtype=float)
    side = np.where(c[:, 0] <= c[:, 2], 0, 2)
    q = q3[:, 1]
    moved = q3[np.arange(n), side]

    def over(qa: FloatArray, qb: FloatArray) -> NDArray[np.bool_]:
        dq = np.abs(_joint_diff(qb - qa))                                   # [N - 1, 6]
        with np.errstate(invalid="ignore"):
            bad = ~np.all(dq <= qd[None, :] * dt[:, None], axis=1)
            if cap is not None:
                bad |= ~(np.linalg.norm(dq, axis=1) <= cap * dt)
        return np.asarray(bad, dtype=bool)

    out = np.zeros(n, dtype=bool)
    out[1:] |= over(q[:-1], moved[1:])      # the step into the moved point
    out[:-1] |= over(moved[:-1], q[1:])     # the step out of it
    if rules is not None and n > 1:
        e = np.arange(n - 1)
        to = phi + offs[side]
        lim_h, lim_c = (HELD_RATIO, 1 + MOVE_TOL) if limits is None else limits
        for a, b, at in ((phi, to, 1), (to, phi, 0)):
            hard, cap_r = _sub_steps(task.robot, _move_chain(task, s, a, cfx, e, b), rules,
                                     *rules.at(e))
            bad = ~(hard <= lim_h) | ~(cap_r <= lim_c)
            out[at:n - 1 + at] |= bad
    return out


def _move_price(task: Task, rules: MoveRules, limits: tuple[FloatArray, FloatArray]
                ) -> refine.MoveCost:
    """The refinement's price of moves (:data:`rapidgen.fit.refine.MoveCost`) under ``rules``
    during them (:func:`_sub_steps`), ``limits`` the coarse route's (:func:`move_limits`: its
    own excess at a step where it breaks a rule more than HELD_RATIO, which the coarse pass
    accepted where no route of its grid keeps the rule): inf where a hard rule is broken
    beyond the hard limit, ``CAP_PENALTY`` times the sub-step's ratio to the cap where it is
    above the cap limit, as the rounds' bans price them (:func:`_step_bans`)."""
    lim_h, lim_c = (np.asarray(x, dtype=float) for x in limits)

    def price(e: NDArray[np.int64], chain: FloatArray) -> FloatArray:
        hard, cap = _sub_steps(task.robot, chain, rules, *rules.at(e))
        return np.asarray(np.where(~(hard <= lim_h[e]), np.inf,
                                   np.where(cap > lim_c[e], CAP_PENALTY * cap, 0.0)),
                          dtype=float)

    return price


def _keep_corners(task: Task, s: FloatArray, phi: FloatArray, coarse: FloatArray,
                  fine: NDArray[np.bool_], cfx: int, margin: float, length: float,
                  dt: FloatArray, cap: float | None, keep: FloatArray,
                  rules: MoveRules | None = None, harder_only: bool = False,
                  base_q: FloatArray | None = None) -> tuple[FloatArray, NDArray[np.bool_]]:
    """The refined grid route phi[N] (rad) with each refined stretch (a run of ``fine[N]``)
    put back to the ``coarse[N]`` route (rad) where, both smoothed as :func:`path_reference`
    smooths them, its corners are harder in total: the controller's z10 blend at
    EASE_SPEED_FACTOR times the programmed speed (``dt[N - 1]`` s at it), each corner's largest
    axis acceleration beyond that axis's limit (:func:`corner_accelerations`). The refinement
    is a programme over pairs of points and does not see corners; seeded panel 37, refined with
    its corners unchecked: the reference 34.0 % of the path below 95 % of v1000 against 31.0 %
    unrefined and the best constant's 33.2 % (a corner at target 23 at 1.6x axis 2's limit,
    the constant's 1.2x). Given ``rules``, a stretch is put back only where the moves at its
    points keep them (:func:`_moves_excess`) as well as the refined route's do (putting a
    stretch back changes the moves at its two ends, which neither route has). Returns
    (route, the stretches kept refined). With ``harder_only``, a stretch is put back where its
    corners are harder, whatever U it gains, than both ``coarse``'s and those of the joints
    ``base_q[N, 6]`` (rad, the best feasible baseline's; None: not counted) there (the band's
    walk, :func:`path_reference`: the route may slow the controller as much as the baseline,
    whose speed the program must hold, does)."""
    n = s.shape[0]
    if n < 3:
        return phi, fine
    acc_max = np.asarray(task.robot.qdd_max, dtype=float) * CONTROLLER_LIMIT_SHARE
    f = EASE_SPEED_FACTOR

    def slowing(route: FloatArray, where: NDArray[np.bool_] | None
                ) -> tuple[FloatArray, FloatArray]:
        """Per point of the smoothed route: the share of the speed its corner costs,
        1 - 1/sqrt(L) for a corner L times the limits (0 within them), and U (m^3)."""
        sm = _smooth_route(task, s, route, cfx, margin, length, dt, cap, keep, fine=where)
        q = task.ik(s, sm, cfx)
        a = np.abs(corner_accelerations(s, q, dt / f)) / acc_max
        L = np.ones(n)
        L[1:-1] = np.maximum(np.nan_to_num(np.max(a, axis=1), nan=np.inf), 1.0)
        return 1.0 - 1.0 / np.sqrt(L), task.manipulability(np.nan_to_num(q))

    (slow_f, U_f), (slow_c, U_c) = slowing(phi, fine), slowing(coarse, None)
    slow_b = np.zeros(n)
    if harder_only and base_q is not None and np.all(np.isfinite(base_q)):
        a_b = np.abs(corner_accelerations(s, np.asarray(base_q, dtype=float), dt / f)) / acc_max
        slow_b[1:-1] = 1.0 - 1.0 / np.sqrt(np.maximum(np.max(a_b, axis=1), 1.0))
    out, kept = phi.copy(), fine.copy()
    # Each stretch where the refined route leaves the coarse one is judged on its own.
    apart = fine & (np.abs(phi - coarse) > 1e-12)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], apart.astype(np.int64), [0]])))
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        # The corners at the stretch's own points and at the point either side of it.
        lo, hi = max(a - 1, 0), min(b + 1, n)
        # Where the coarse route's corners cost the controller no more speed, it is put back,
        # unless that costs more of U at a point than the corner easing may (EASE_U_COST):
        # the easing's own trade of U for corners (seeded panels 3017 and 4016: the refined
        # stretch at the worst target gains 3 % and 7 % of U there). Equal corners keep the
        # coarse route: the route changes only for U or for easier corners.
        harder = (float(np.sum(slow_f[lo:hi])) > max(float(np.sum(slow_c[lo:hi])),
                                                     float(np.sum(slow_b[lo:hi]))) + 1e-9
                  if harder_only else
                  float(np.sum(slow_f[lo:hi])) >= float(np.sum(slow_c[lo:hi])) - 1e-9
                  and np.all(U_c[a:b] >= (1.0 - EASE_U_COST) * U_f[a:b]))
        if harder:
            trial = out.copy()
            trial[a:b] = coarse[a:b]
            if rules is not None:
                m = np.arange(max(a - 1, 0), min(b, n - 1))
                h_t, c_t = _moves_excess(task, s, trial, cfx, rules)
                h_o, c_o = _moves_excess(task, s, out, cfx, rules)
                if not (np.all(h_t[m] <= np.maximum(h_o[m], HELD_RATIO))
                        and np.all(c_t[m] <= np.maximum(c_o[m], 1 + MOVE_TOL))):
                    continue
            out = trial
            kept[a:b] = False
    return out, kept


@dataclass(frozen=True)
class MoveRules:
    """The rules a route keeps during each move between neighbouring points of s[N, 5], as the
    controller's linear move runs it (s and phi linear between the neighbours), at
    :data:`MOVE_CHECK` of the way and on the sub-steps between those points (each its share of
    the move's time ``dt[N - 1]``, s, the TCP at constant speed): every axis ``margin`` (rad)
    inside its range and within the arm's reach; given ``speeds``, every axis within that
    factor of its rated speed on every sub-step; given ``allow[N - 1, 6]`` (rad per step, the
    motion rule of :func:`motion_allowance`), every sub-step within its share of it; given
    ``cap`` (rad/s), the joint speed norm of every sub-step within the cap (a penalty on the
    ladder, as on its steps). No grid slack: the route the program runs keeps them."""

    margin: float
    dt: FloatArray | None = None
    speeds: float | None = None
    allow: FloatArray | None = None
    cap: float | None = None
    #: [N - 1, M + 1, 6] (rad): a sub-step motion the motion rule always allows (the best
    #: feasible baseline's own, :func:`_sub_motion`), as ``allow`` allows its steps.
    own: FloatArray | None = None

    def at(self, e: NDArray[np.int64]) -> tuple[FloatArray, FloatArray | None,
                                                FloatArray | None]:
        """(dt, allow, own) of the steps ``e`` (dt 1 s where the rules have none)."""
        dt = np.ones(e.size) if self.dt is None else np.asarray(self.dt, dtype=float)[e]
        allow = None if self.allow is None else np.asarray(self.allow, dtype=float)[e]
        own = None if self.own is None else np.asarray(self.own, dtype=float)[e]
        return dt, allow, own


def _move_chain(task: Task, s: FloatArray, phi: FloatArray, cfx: int | NDArray[np.int64],
                e: NDArray[np.int64], phi_to: FloatArray | None = None) -> FloatArray:
    """Joints (rad) [E, M + 2, 6] of the moves e -> e + 1 of the route phi[N] (rad) through
    s[N, 5] at the fractions 0, MOVE_CHECK..., 1 of the way, s and phi linear, on branch
    ``cfx`` (or one per move, [E]); ``phi_to[N]`` (rad): the rotations the moves end at
    (default ``phi``)."""
    u = np.concatenate([[0.0], MOVE_CHECK, [1.0]])[None, :]
    end = phi if phi_to is None else phi_to
    su = s[e, None, :] * (1 - u[..., None]) + s[e + 1, None, :] * u[..., None]
    pu = phi[e, None] * (1 - u) + end[e + 1, None] * u
    c = cfx if np.isscalar(cfx) else np.asarray(cfx)[:, None]
    return np.asarray(task.ik(su, pu, c), dtype=float)


def _sub_motion(task: Task, s: FloatArray, q: FloatArray) -> FloatArray:
    """|joint motion| (rad) [N - 1, M + 1, 6] of the sub-steps of the moves of a route given by
    its joints q[N, 6] (rad) at s[N, 5] (each move s and phi linear on the branch of its first
    point, as :func:`_moves_excess`; phi from the joints' TCP pose); 0 where unreachable."""
    from rapidgen.robot import kinematics

    _, phi = task.task_of_pose(kinematics.fk_tcp(task.robot, q, task.tool_T))
    phi = np.unwrap(phi)
    chain = _move_chain(task, s, phi, task.cfx(q[:-1]), np.arange(s.shape[0] - 1))
    chain[:, 0], chain[:, -1] = q[:-1], q[1:]
    return np.asarray(np.nan_to_num(np.abs(_joint_diff(np.diff(chain, axis=1)))), dtype=float)


def _sub_steps(robot: Any, chain: FloatArray, rules: MoveRules, dt: FloatArray | float,
               allow: FloatArray | None, own: FloatArray | None = None
               ) -> tuple[FloatArray, FloatArray]:
    """(hard[...], cap[...]) of moves whose joints are chain[..., M + 2, 6] (rad) at the
    fractions 0, MOVE_CHECK..., 1 of the way, dt[...] (s) long, motion rule allow[..., 6] (rad,
    None: not kept): ``hard`` the largest sub-step motion over what the axis speeds and the
    motion rule allow it (0 without those rules; inf where a point during the move is out of
    the margin or of reach), ``cap`` the largest sub-step joint speed norm over the cap (0
    without one)."""
    from rapidgen.robot import kinematics

    frac = np.diff(np.concatenate([[0.0], MOVE_CHECK, [1.0]]))               # [M + 1]
    d = np.abs(_joint_diff(np.diff(chain, axis=-2)))                         # [..., M + 1, 6]
    t = np.asarray(dt, dtype=float)[..., None] * frac                        # [..., M + 1]
    hard = np.zeros(d.shape[:-2])
    with np.errstate(invalid="ignore", divide="ignore"):
        if rules.speeds is not None:
            lim = rules.speeds * np.asarray(robot.qd_max, dtype=float) * t[..., None]
            hard = np.maximum(hard, np.max(d / lim, axis=(-2, -1)))
        if allow is not None:
            lim = np.asarray(allow, dtype=float)[..., None, :] * frac[:, None]
            if own is not None:
                lim = np.maximum(lim, own)
            hard = np.maximum(hard, np.max(d / np.maximum(lim, 1e-12), axis=(-2, -1)))
        inside = kinematics.within_limits(robot, chain[..., 1:-1, :], rules.margin).all(axis=-1)
        ok = inside & np.isfinite(d).all(axis=(-2, -1))
        hard = np.where(ok, np.nan_to_num(hard, nan=np.inf), np.inf)
        cap = np.zeros(hard.shape)
        if rules.cap is not None:
            norm = np.sqrt(np.einsum("...a,...a->...", d, d))
            cap = np.nan_to_num(np.max(norm / (rules.cap * t), axis=-1), nan=np.inf)
    return np.asarray(hard, dtype=float), np.asarray(cap, dtype=float)


def _moves_excess(task: Task, s: FloatArray, phi: FloatArray, cfx: int, rules: MoveRules,
                  moves: NDArray[np.int64] | None = None) -> tuple[FloatArray, FloatArray]:
    """Per step of the route phi[N] (rad) on branch cfx through s[N, 5] (or per step of
    ``moves``): (hard, cap) of :func:`_sub_steps`, its move checked against ``rules``
    (:class:`MoveRules`). A step keeps the rules where ``hard`` is at most HELD_RATIO and
    ``cap`` 1 (+ ``MOVE_TOL``)."""
    e = np.arange(max(s.shape[0] - 1, 0)) if moves is None else np.asarray(moves, dtype=np.int64)
    if e.size == 0:
        return np.zeros(0), np.zeros(0)
    chain = _move_chain(task, s, phi, cfx, e)                                # [E, M + 2, 6]
    return _sub_steps(task.robot, chain, rules, *rules.at(e))


def _moves_out(task: Task, s: FloatArray, phi: FloatArray, cfx: int, margin: float
               ) -> NDArray[np.int64]:
    """The steps of the route phi[N] (rad) on branch cfx through s[N, 5] whose move (s and phi
    linear between the neighbours, as the controller's linear move runs) leaves the axis
    ranges shrunk by ``margin`` (rad) at a quarter, half or three quarters of the way."""
    hard, _ = _moves_excess(task, s, phi, cfx, MoveRules(margin=margin))
    return np.flatnonzero(~(hard <= 1.0)).astype(np.int64)


def _step_bans(task: Task, s: FloatArray, steps: NDArray[np.int64], phis: FloatArray,
               offs: NDArray[np.int64], cfx: int, rules: MoveRules, nodes_in: bool = True
               ) -> NDArray[np.float32]:
    """[len(steps), G, K], per step e of ``steps`` on branch cfx in the pull form of
    :func:`rapidgen.fit.ladder.solve` (from grid phi ``phis`` by ``offs`` grid steps): inf on
    the edges whose move breaks a hard rule of ``rules`` during it (:func:`_moves_excess`'s
    check), ``CAP_PENALTY`` times the sub-step's ratio to the cap where it is above the cap, 0
    elsewhere. With ``nodes_in``, also inf on the edges from or to a node out of the margin
    (no route uses them; their moves are not computed)."""
    from rapidgen.robot import kinematics

    G = phis.size
    step = 2 * math.pi / G
    e = np.asarray(steps, dtype=np.int64)
    src = np.mod(np.arange(G)[:, None] - offs[None, :], G)                  # [G, K]
    q_ab = task.ik(np.broadcast_to(s[np.stack([e, e + 1])][:, :, None, :], (2, e.size, G, 5)),
                   phis, cfx)                                               # [2, E, G, 6]
    q0 = q_ab[0][:, src]                                                    # [E, G, K, 6]
    q1 = np.broadcast_to(q_ab[1][:, :, None, :], q0.shape)
    dt, allow, own = rules.at(e)
    # A sub-step moves no axis less than its share of the whole step: a step beyond the rules
    # (no slack) breaks them during the move too, with no IK needed.
    whole = np.abs(_joint_diff(q1 - q0))
    cand = np.isfinite(whole).all(axis=-1)
    if nodes_in:
        ok = kinematics.within_limits(task.robot, q_ab, rules.margin)          # [2, E, G]
        cand &= ok[0][:, src] & ok[1][:, :, None]
    with np.errstate(invalid="ignore"):
        if rules.speeds is not None:
            lim = rules.speeds * np.asarray(task.robot.qd_max, dtype=float) * dt[:, None]
            cand &= np.all(whole <= lim[:, None, None, :] * HELD_RATIO, axis=-1)
        if allow is not None:
            tot = allow if own is None else np.maximum(allow, own.sum(axis=1))
            cand &= np.all(whole <= tot[:, None, None, :] * HELD_RATIO, axis=-1)
    out = np.where(cand, 0.0, np.inf).astype(np.float32)
    ee, jn, kk = np.nonzero(cand)
    if ee.size == 0:
        return out
    u = np.asarray(MOVE_CHECK)
    # The middle point first: a move whose middle point is out of the margin or of reach, or
    # whose half before or after it moves an axis more than that half's sub-steps together
    # allow, breaks the rules whatever its other points (a sub-step's limit times the rules'
    # ratio bounds its motion, and the motions of a half's sub-steps sum to at least the
    # half's); its other points are not computed (seeded panel 46: the move checks at 8x
    # were 40 % of its reference's time).
    h = u.size // 2
    frac = np.diff(np.concatenate([[0.0], u, [1.0]]))
    s_m = s[e[ee]] * (1 - u[h]) + s[e[ee] + 1] * u[h]
    q_m = task.ik(s_m, phis[src[jn, kk]] + u[h] * (offs[kk] * step), cfx)   # [P, 6]
    qa, qb = q0[ee, jn, kk], q1[ee, jn, kk]
    keep = kinematics.within_limits(task.robot, q_m, rules.margin)
    halves = (np.abs(_joint_diff(q_m - qa)), np.abs(_joint_diff(qb - q_m)))
    parts = (slice(0, h + 1), slice(h + 1, None))
    bound = HELD_RATIO * (1 + 1e-9)
    with np.errstate(invalid="ignore"):
        if rules.speeds is not None:
            lim = rules.speeds * np.asarray(task.robot.qd_max, dtype=float) * dt[ee][:, None]
            for d_h, part in zip(halves, parts, strict=True):
                keep &= np.all(d_h <= lim * float(frac[part].sum()) * bound, axis=-1)
        if allow is not None:
            lim_a = allow[ee][:, None, :] * frac[None, :, None]               # [P, M + 1, 6]
            if own is not None:
                lim_a = np.maximum(lim_a, own[ee])
            for d_h, part in zip(halves, parts, strict=True):
                keep &= np.all(d_h <= lim_a[:, part].sum(axis=1) * bound, axis=-1)
    out[ee[~keep], jn[~keep], kk[~keep]] = np.inf
    ee, jn, kk, q_m, qa, qb = ee[keep], jn[keep], kk[keep], q_m[keep], qa[keep], qb[keep]
    if ee.size == 0:
        return out
    rest = np.asarray([i for i in range(u.size) if i != h], dtype=np.int64)
    ur = u[rest]
    su = s[e[ee]][:, None, :] * (1 - ur[:, None]) + s[e[ee] + 1][:, None, :] * ur[:, None]
    pu = phis[src[jn, kk]][:, None] + ur[None, :] * (offs[kk] * step)[:, None]
    mid = np.empty((ee.size, u.size, 6))                                    # [P, M, 6]
    mid[:, rest] = task.ik(su, pu, cfx)
    mid[:, h] = q_m
    chain = np.concatenate([qa[:, None], mid, qb[:, None]], axis=1)
    hard, cap = _sub_steps(task.robot, chain, rules, dt[ee],
                           None if allow is None else allow[ee], None if own is None else own[ee])
    val = np.where(hard > HELD_RATIO, np.inf,
                   np.where(cap > 1 + MOVE_TOL, CAP_PENALTY * cap, 0.0))
    out[ee, jn, kk] = val.astype(np.float32)
    return out


def _move_bans(task: Task, s: FloatArray, e: int, phis: FloatArray, offs: NDArray[np.int64],
               branches: tuple[int, ...], margin: float) -> NDArray[np.bool_]:
    """[B, G, K] in the pull form of :func:`rapidgen.fit.ladder.solve`: the edges of step e
    (from grid phi ``phis`` by ``offs`` grid steps) on ``branches`` whose move leaves the
    margin (:func:`_moves_out`'s check)."""
    rules = MoveRules(margin=margin)
    e_ = np.asarray([e], dtype=np.int64)
    return np.stack([~np.isfinite(_step_bans(task, s, e_, phis, offs, int(cfx), rules,
                                             nodes_in=False)[0])
                     for cfx in branches])


def _keep_moves(task: Task, s: FloatArray, phi: FloatArray, base: FloatArray, cfx: int,
                rules: MoveRules) -> FloatArray:
    """The route phi[N] (rad) on branch cfx with the rotations of the route ``base[N]`` (the
    one it was made from) put back at both ends of every move that breaks ``rules`` during it
    (:func:`_moves_excess`) where ``base``'s move does not, or breaks them less. Each round
    puts back at least one point, and a move between two put-back points is ``base``'s."""
    out = np.asarray(phi, dtype=float).copy()
    hard_b, cap_b = _moves_excess(task, s, base, cfx, rules)
    lim_h = np.maximum(hard_b, HELD_RATIO)
    lim_c = np.maximum(cap_b, 1 + MOVE_TOL)
    hard, cap = _moves_excess(task, s, out, cfx, rules)
    for _ in range(s.shape[0]):
        worse = np.flatnonzero(~(hard <= lim_h) | ~(cap <= lim_c))
        if worse.size == 0:
            break
        out[worse] = base[worse]
        out[worse + 1] = base[worse + 1]
        # Only the moves at the points put back change.
        m = np.unique(np.clip(np.concatenate([worse - 1, worse, worse + 1]), 0, hard.size - 1))
        hard[m], cap[m] = _moves_excess(task, s, out, cfx, rules, m)
    return out


def _speed_words(ratio: FloatArray, factor: float | None, during: bool = True) -> str:
    """The report's sentence on a route that turns faster than the axis speeds: ``ratio[N - 1]``
    per step, the largest axis motion over what its speed allows at the programmed TCP
    speed; ``factor`` the relaxation the route keeps (None: none of STAGE2_FACTORS had a
    route, the speeds were a penalty); ``during``: whether that route keeps them during the
    moves as well (else the smallest factor with a route from point to point)."""
    over = np.flatnonzero(~(ratio <= 1 + 1e-6))
    top = float(np.max(ratio)) if ratio.size else 0.0
    tried = ", ".join(f"{f:g}x" for f in STAGE2_FACTORS if f > 1)
    head = "no route keeps every axis within its speed at the programmed TCP speed"
    if factor is not None:
        head += (f": the reference keeps them within {factor:g}x their speeds (the smallest of "
                 f"{tried} with which a route keeps them from point to point"
                 f"{' and during the moves' if during else ''}) and maximises U times the "
                 "range-end "
                 "factor within them")
    else:
        head += (f", nor within {STAGE2_FACTORS[-1]:g}x: the reference turns as few steps "
                 "faster as it can")
    if over.size == 0:
        return head
    return (f"{head}; it turns an axis faster than its speed at {over.size} of {ratio.size} "
            f"steps (first after path point {int(over[0])}), at most {top:.2f}x: the "
            f"controller slows the TCP there, to about 1/{top:.2f} of the programmed speed "
            "at the worst")


def baseline_motion(q: FloatArray) -> FloatArray:
    """|dq| per step and axis (rad) [N - 1, 6] of a baseline's joints q[N, 6] (rad): axes 4
    and 6 by the shorter way round (a baseline's IK values may wrap there; it is continuous)."""
    d = np.diff(np.asarray(q, dtype=float), axis=0)
    d[:, [3, 5]] = _wrap_diff(d[:, [3, 5]])
    return np.asarray(np.abs(d), dtype=float)


def axis_allowance(qd_max: FloatArray, dt: FloatArray, base_q: FloatArray | None = None,
                   factor: float | None = None) -> FloatArray:
    """The joint motion (rad) [N - 1, 6] each axis may make between neighbours dt[N - 1] (s)
    apart at the programmed speed: what the controller allows at ``factor`` times that speed
    (qd_max / factor * dt, qd_max rad/s; a program run faster than planned still holds its
    speed), or the motion of the best feasible baseline ``base_q[N, 6]`` (rad) at that step
    where that is larger (a route is as slow there as the baseline, not slower). ``factor``
    defaults to :data:`EASE_SPEED_FACTOR`, the speed the reference's corners are eased for."""
    f = EASE_SPEED_FACTOR if factor is None else factor
    lim = np.asarray(qd_max, dtype=float)[None, :] * np.asarray(dt, dtype=float)[:, None] / f
    if base_q is not None and np.all(np.isfinite(base_q)):
        lim = np.maximum(lim, baseline_motion(base_q))
    return np.asarray(lim, dtype=float)


def ramp_allowance(robot: Any, s: FloatArray, dt: FloatArray, base_q: FloatArray | None = None,
                   factor: float | None = None) -> FloatArray:
    """The joint motion (rad) [N - 1, 6] each axis may make on the steps of s[N, 5] (m, rad)
    along which the controller ramps from standstill at the start and to it at the stop, at
    ``factor`` (default :data:`EASE_SPEED_FACTOR`) times the programmed speed (dt[N - 1] s
    between neighbours); inf on the other steps. The TCP accelerates at the robot's TCP
    acceleration a unless an axis's acceleration |dq_i/ds| * a exceeds its limit; so the ramp is
    no longer than the TCP's own where every axis keeps |dq_i| <= qdd_i / a * ds, and no longer
    than the best feasible baseline's (``base_q[N, 6]``, rad) where max_i |dq_i| / (qdd_i ds)
    stays within the baseline's on that step. The ramp runs over (factor v)^2 / (2 a) of path
    at each end (v = ds / dt), at least one step."""
    f = EASE_SPEED_FACTOR if factor is None else factor
    n = s.shape[0]
    out = np.full((max(n - 1, 0), 6), np.inf)
    if n < 2:
        return out
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    a = max(float(robot.tcp_acc_max), 1e-9)
    qdd = np.asarray(robot.qdd_max, dtype=float)
    v = f * ds / np.maximum(np.asarray(dt, dtype=float), 1e-12)
    ramp = np.max(v) ** 2 / (2 * a)
    start = np.concatenate([[0.0], np.cumsum(ds)[:-1]])   # arc length at each step's start
    end = np.cumsum(ds)[-1] - np.cumsum(ds)                # from each step's end to the stop
    on = (start <= ramp) | (end <= ramp)
    on[0] = on[-1] = True
    r = np.full(n - 1, 1.0 / a)                            # s^2/m: |dq_i| / (qdd_i ds)
    if base_q is not None and np.all(np.isfinite(base_q)):
        r_base = np.max(baseline_motion(base_q) / qdd[None, :], axis=1) / np.maximum(ds, 1e-9)
        r = np.maximum(r, r_base)
    out[on] = qdd[None, :] * (r * ds)[on, None]
    return out


def motion_allowance(task: Task, s: FloatArray, dt: FloatArray,
                     base_q: FloatArray | None = None) -> FloatArray:
    """Per step of s[N, 5] and axis (rad) [N - 1, 6]: the joint motion a route may make without
    the controller slowing it where the best feasible baseline ``base_q[N, 6]`` is not, the
    smaller of :func:`axis_allowance` and :func:`ramp_allowance`."""
    return np.minimum(axis_allowance(task.robot.qd_max, dt, base_q),
                      ramp_allowance(task.robot, s, dt, base_q))


def _axes_over(q: FloatArray, allow: FloatArray) -> FloatArray:
    """Per step of q[N, 6] (rad): the largest axis motion over its ``allow[N - 1, 6]`` (rad)."""
    dq = np.abs(_joint_diff(np.diff(q, axis=0)))
    return np.asarray(np.nan_to_num(np.max(dq / np.maximum(allow, 1e-12), axis=1), nan=np.inf),
                      dtype=float)


def _steps_faster(q: FloatArray, q_base: FloatArray, dt: FloatArray, cap: float | None,
                  allow: FloatArray | None) -> NDArray[np.bool_]:
    """Per step of the route q[N, 6] (rad, dt[N - 1] s apart): whether its joint speed norm
    is above ``cap`` (rad/s; None: no cap) or an axis moves more than ``allow[N - 1, 6]`` (rad,
    :func:`motion_allowance`; None: no such rule), each beyond what the route ``q_base[N, 6]``
    it replaces did there (its own rate and steps stay allowed; 1e-9 relative for rounding).
    The check of the smoothing and of the corner easing."""
    over = np.zeros(max(q.shape[0] - 1, 0), dtype=bool)
    if cap is not None:
        over |= ~(_step_rate(q, dt) <= np.maximum(cap, _step_rate(q_base, dt)) * (1 + 1e-9))
    if allow is not None:
        own = np.maximum(allow, np.abs(_joint_diff(np.diff(q_base, axis=0))))
        over |= ~(_axes_over(q, own) <= 1 + 1e-9)
    return over


def _step_rate(q: FloatArray, dt: FloatArray) -> FloatArray:
    """Joint speed norm (rad/s) between neighbours of q[N, 6] (rad) dt[N - 1] (s) apart, each
    step as the reference measures it (:func:`_joint_diff`)."""
    return np.asarray(np.linalg.norm(_joint_diff(np.diff(q, axis=0)), axis=1) / dt)


def _route_excess(task: Task, s: FloatArray, phi: FloatArray, cfx: int, dt: FloatArray,
                  cap: float | None, step: float) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """(steps above the cap, steps above an axis speed) of a grid route phi[N] (rad) on
    branch cfx, with the slack the ladder allows: half the larger motion of one grid step up or
    down from the step's first point (as :func:`path_reference`'s edges take it; 1e-5
    relative for their single precision)."""
    q = task.ik(s, phi, cfx)
    up = np.abs(_wrap_diff(task.ik(s, phi + step, cfx) - q))
    down = np.abs(_wrap_diff(q - task.ik(s, phi - step, cfx)))
    slack = SLACK * np.fmax(up, down)[:-1]
    dq = np.abs(_joint_diff(np.diff(q, axis=0)))
    lim = np.asarray(task.robot.qd_max, dtype=float)[None, :] * dt[:, None]
    fast = np.flatnonzero(~np.all(dq <= (lim + slack) * (1 + 1e-5) + 1e-9, axis=1))
    if cap is None:
        return np.zeros(0, dtype=np.int64), fast
    over = _step_rate(q, dt) > cap * (1 + 1e-6)
    return np.flatnonzero(over), fast


def _smooth_route(task: Task, s: FloatArray, phi: FloatArray, cfx: int, margin: float,
                  length: float, dt: FloatArray | None = None, cap: float | None = None,
                  allow: FloatArray | None = None, fine: NDArray[np.bool_] | None = None
                  ) -> FloatArray:
    """The grid route phi[N] (rad) smoothed along arc length (Gaussian of ``length`` m), kept
    only where every axis stays in margin and, given ``cap`` (rad/s) and ``dt[N - 1]`` (s),
    where no step's joint speed norm rises above the cap unless the grid route's did, and,
    given ``allow[N - 1, 6]`` (rad, :func:`motion_allowance`), no axis's step above its
    allowance unless the grid route's was. ``fine[N]``: the points the route was refined at
    (:mod:`rapidgen.fit.refine`); there the smoothed phi is kept only where U stays within
    ``EASE_U_COST`` of the grid route's."""
    from scipy.ndimage import gaussian_filter1d

    from rapidgen.robot import kinematics

    n = s.shape[0]
    if n < 3 or length <= 0:
        return phi.copy()
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    spacing = float(np.median(ds)) if np.any(ds > 0) else 0.0
    if spacing <= 0:
        return phi.copy()
    sigma = length / spacing
    smooth = np.asarray(gaussian_filter1d(phi, sigma, mode="nearest"), dtype=float)
    q = task.ik(s, smooth, cfx)
    ok = kinematics.within_limits(task.robot, q, margin)
    if fine is not None and np.any(fine):
        # The refined stretches follow a rule's bound on the 0.5-deg grid, where U can fall
        # steeply with phi (seeded panel 4016, target 88: the refined route at 0.998 of the
        # brute-force optimum, smoothed 0.964): the smoothing, made for the 2-deg staircase,
        # may cost there no more of U than the corner easing may.
        U_grid = task.manipulability(np.nan_to_num(task.ik(s, phi, cfx)))
        U_smooth = task.manipulability(np.nan_to_num(q))
        ok &= ~np.asarray(fine, dtype=bool) | (U_smooth >= (1.0 - EASE_U_COST) * U_grid)
    out = np.where(ok, smooth, phi)
    if (cap is None and allow is None) or dt is None:
        return out
    # Where the smoothed route turns the arm faster than the cap and the grid route did not,
    # the grid route's rotations are kept at both ends of that step (a few rounds: putting one
    # point back changes its other step too).
    q_grid = task.ik(s, phi, cfx)
    for _ in range(8):
        fast = np.flatnonzero(_steps_faster(task.ik(s, out, cfx), q_grid, dt, cap, allow))
        if fast.size == 0:
            break
        out[fast] = phi[fast]
        out[fast + 1] = phi[fast + 1]
    return out


#: Blend radius (m) of the zone the reference's corners are eased for: z10, generate's default.
ZONE_RADIUS = 0.010
#: The share of the axis accelerations the controller model plans with (the margin of
#: rapidgen.controller.motion.Limits, which this stage may not import: tests/test_layout.py).
CONTROLLER_LIMIT_SHARE = 0.98
#: Rounds of :func:`ease_corners`.
EASE_ROUNDS = 30
#: The reference's corners are eased for this multiple of the programmed speed (v1000 for a
#: v500 program), so that a program run faster than the fit assumed still holds its speed.
EASE_SPEED_FACTOR = 2.0
#: Easing a corner may cost at most this share of U at any point (issue 20's budget: the
#: program within 3 % of the optimum's U at its worst target, of which the 2-deg grid and the
#: fit take the rest). Measured against the brute-force optimum before this rule: the easing
#: cost 2-3 % at the worst target (panel 2: 0.954 -> 0.937, panel 4: 0.988 -> 0.965).
EASE_U_COST = 0.01


def corner_accelerations(s: FloatArray, q: FloatArray, dt: FloatArray,
                         radius: float = ZONE_RADIUS) -> FloatArray:
    """Joint accelerations (rad/s^2) [N - 2, 6] at the inner points of a route q[N, 6] (rad)
    through s[N, 5] (m, rad) run at the programmed speed (dt[N - 1] s between neighbours), as
    the controller's corner blend takes them (rapidgen.controller.motion): the joint velocity
    changes from one segment's to the next one's over the blend window, ``radius`` (m) before and
    after the corner, cut to half the shorter neighbouring segment."""
    dq = _joint_diff(np.diff(q, axis=0))
    vel = dq / dt[:, None]
    seg = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    r = np.minimum(radius, 0.5 * np.minimum(seg[:-1], seg[1:]))
    v = np.maximum(seg / dt, 1e-9)                      # the programmed TCP speed (m/s)
    window = np.maximum(r / v[:-1] + r / v[1:], 1e-6)
    return np.asarray((vel[1:] - vel[:-1]) / window[:, None], dtype=float)


def corner_rules(task: Task, margin: float) -> Any:
    """The rules of :func:`rapidgen.fit.corners.corner_route` as the path reference keeps
    them: its node cost (-log W, ``margin`` rad), its joint differences, the slowdown priced at
    the programmed speed and EASE_SPEED_FACTOR times it, U within EASE_U_COST at every point,
    the z10 zone, the controller's share of the limits."""
    from rapidgen.fit import corners

    return corners.CornerRules(
        node_cost=lambda q: np.asarray(_node_cost(task, q, margin)[0], dtype=float),
        joint_diff=lambda d: np.asarray(_joint_diff(d), dtype=float),
        factors=(1.0, EASE_SPEED_FACTOR), u_cost=EASE_U_COST, radius=ZONE_RADIUS,
        limit_share=CONTROLLER_LIMIT_SHARE)


def move_limits(task: Task, s: FloatArray, base: FloatArray, cfx: int, rules: MoveRules
                ) -> tuple[FloatArray, FloatArray]:
    """(hard[N - 1], cap[N - 1]): per move, how far a route through s[N, 5] may break
    ``rules`` during it (:func:`_sub_steps`' ratios) where the route ``base[N]`` (rad) on
    branch cfx is the one it was made from: HELD_RATIO and 1 (+ MOVE_TOL), or ``base``'s own
    move where that breaks them more (what :func:`_keep_moves` puts back)."""
    hard_b, cap_b = _moves_excess(task, s, base, cfx, rules)
    return np.maximum(hard_b, HELD_RATIO), np.maximum(cap_b, 1 + MOVE_TOL)


def edge_move_check(task: Task, s: FloatArray, cfx: int, rules: MoveRules,
                    limits: tuple[FloatArray, FloatArray]) -> Any:
    """The move check of :func:`rapidgen.fit.corners.corner_route` (its ``MoveCheck``): for
    the steps lo..hi - 1 of s[N, 5] (m, rad), the nodes ph[hi - lo + 1, G] (rad) with joints
    q[hi - lo + 1, G, 6] (rad) on branch cfx, ok[hi - lo, G, G] where the move from node a to
    node b keeps ``rules`` during it (s and phi linear, at MOVE_CHECK of the way) within
    ``limits`` (:func:`move_limits`). The programme then chooses no route that
    :func:`_keep_moves` would put back (a point put back to the grid route leaves a kink:
    seeded panel 36, the corner route's cap 1.0027 during one move, its grid route's 1.0005,
    both ends put back up to 4 deg)."""
    lim_h, lim_c = (np.asarray(x, dtype=float) for x in limits)
    u = np.asarray(MOVE_CHECK, dtype=float)

    def check(lo: int, hi: int, ph: FloatArray, q: FloatArray, cand: NDArray[np.bool_]
              ) -> NDArray[np.bool_]:
        out = np.zeros(cand.shape, dtype=bool)
        ee, ia, ib = np.nonzero(cand)
        if ee.size == 0:
            return out
        e = lo + ee
        su = s[e, None, :] * (1 - u[:, None]) + s[e + 1, None, :] * u[:, None]   # [P, M, 5]
        pu = ph[ee, ia, None] * (1 - u) + ph[ee + 1, ib, None] * u                # [P, M]
        chain = np.concatenate([q[ee, ia][:, None], task.ik(su, pu, cfx),
                                q[ee + 1, ib][:, None]], axis=1)                  # [P, M + 2, 6]
        hard, cap = _sub_steps(task.robot, chain, rules, *rules.at(e))
        with np.errstate(invalid="ignore"):
            out[ee, ia, ib] = (hard <= lim_h[e]) & (cap <= lim_c[e])
        return out

    return check


def route_move_check(task: Task, s: FloatArray, cfx: int, rules: MoveRules,
                     limits: tuple[FloatArray, FloatArray]
                     ) -> Callable[[FloatArray, NDArray[np.int64]], NDArray[np.bool_]]:
    """``check(phi[N], e[E])`` -> ok[E]: whether the moves e -> e + 1 of the route phi (rad) on
    branch cfx through s[N, 5] keep ``rules`` during them within ``limits``
    (:func:`move_limits`), the check of :func:`ease_corners`' ``moves``."""
    lim_h, lim_c = (np.asarray(x, dtype=float) for x in limits)

    def check(phi: FloatArray, e: NDArray[np.int64]) -> NDArray[np.bool_]:
        e = np.asarray(e, dtype=np.int64)
        hard, cap = _sub_steps(task.robot, _move_chain(task, s, phi, cfx, e), rules,
                               *rules.at(e))
        with np.errstate(invalid="ignore"):
            return np.asarray((hard <= lim_h[e]) & (cap <= lim_c[e]), dtype=bool)

    return check


def ease_corners(task: Task, s: FloatArray, phi: FloatArray, cfx: int, margin: float,
                 dt: FloatArray, cap: float | None = None, radius: float = ZONE_RADIUS,
                 rounds: int = EASE_ROUNDS, allow: FloatArray | None = None,
                 U_ref: FloatArray | None = None,
                 moves: Callable[[FloatArray, NDArray[np.int64]], NDArray[np.bool_]] | None
                 = None, factors: tuple[float, ...] | None = None) -> FloatArray:
    """The route phi[N] (rad) on branch cfx with its corners eased where the controller would
    slow down for them: where a corner's joint acceleration (:func:`corner_accelerations`, at
    the programmed speed) exceeds an axis's (the controller's limits as
    :class:`rapidgen.controller.motion.Limits` applies them), phi there moves half way towards its
    neighbours' mean, a few rounds, each change kept only where it lowers that excess, keeps
    U at that point within ``EASE_U_COST`` of the route's as given, keeps
    every axis ``margin`` (rad) inside its range and, given ``cap`` (rad/s), no step's joint
    speed norm above the cap unless it was before (``U_ref[N]``: the U that budget is taken
    from, default the route's as given); given ``allow[N - 1, 6]`` (rad,
    :func:`motion_allowance`), no axis's step above its allowance unless it was before; given
    ``moves`` (:func:`route_move_check`), no move that breaks the rules during it (a route
    eased onto the margin's edge at its points left it by 0.001 deg a quarter of the way
    between two, seeded panel 3013, and the grid route put back there made a corner 2.2x an
    axis acceleration at v1000); given ``factors`` (multiples of the speed ``dt`` is taken
    at), a change is kept where it lowers the speed the controller loses below HELD_SHARE at
    the corners around it at those speeds (``1 - 1/(HELD_SHARE sqrt(L))`` where positive,
    summed: the price of :func:`rapidgen.fit.corners.corner_route`), and only corners the
    controller takes below that share are eased, instead of the excess at ``dt``'s speed
    alone (seeded panel 3013 at v1000: the easing traded corners at 1.05-1.14x an axis
    acceleration, where the controller holds 94-98 % of the speed, for one at 1.21x, and the
    program was slow on 8.3 % of the path against the best baseline's 6.3 %; with this rule
    5.3 %; the corner programme keeps pricing every share lost: priced below 95 % too it left
    panel 6004 slow on 5.7 % of the path at v500 against 1.7 %). Every
    corner is eased towards the controller's own limits, also where the best baseline's
    corner is as hard (measured: relaxing the rule to the baseline's corner there made panel
    36 slower at v1000, 0.55 against 0.50 of the path). Corners the path's own geometry makes (a
    constant phi has them too) stay as they are where easing phi does not help."""
    from rapidgen.robot import kinematics

    n = s.shape[0]
    if n < 3:
        return phi.copy()
    acc_max = np.asarray(task.robot.qdd_max, dtype=float) * CONTROLLER_LIMIT_SHARE

    def excess(q: FloatArray) -> FloatArray:
        """Per point: how far its corner's acceleration exceeds the limits (0: within), or
        with ``factors`` the speed its corner costs at them."""
        a = np.abs(corner_accelerations(s, q, dt, radius)) / acc_max
        L = np.nan_to_num(np.max(a, axis=1), nan=np.inf)
        out = np.zeros(n)
        if factors is None:
            out[1:-1] = (L - 1.0).clip(min=0.0)
        else:
            from rapidgen.fit.corners import speed_loss

            out[1:-1] = sum(speed_loss(HELD_SHARE ** 2 * g * g * L, 0.5) for g in factors)
        return out

    out = np.asarray(phi, dtype=float).copy()
    q = task.ik(s, out, cfx)
    U_floor = (1.0 - EASE_U_COST) * (task.manipulability(np.nan_to_num(q)) if U_ref is None
                                     else np.asarray(U_ref, dtype=float))
    ex = excess(q)
    for _ in range(rounds):
        bad = np.flatnonzero(ex > 0)
        if bad.size == 0:
            break
        idx = np.unique(np.clip(np.concatenate([bad - 1, bad, bad + 1]), 1, n - 2))
        trial = out.copy()
        trial[idx] = 0.5 * out[idx] + 0.25 * (out[idx - 1] + out[idx + 1])
        q_t = q.copy()
        q_t[idx] = task.ik(s[idx], trial[idx], cfx)
        ok = kinematics.within_limits(task.robot, q_t[idx], margin)
        ok &= task.manipulability(np.nan_to_num(q_t[idx])) >= U_floor[idx]
        if cap is not None or allow is not None:
            fast = _steps_faster(q_t, q, dt, cap, allow)
            ok &= ~(fast[idx - 1] | fast[idx])
        if moves is not None:
            e_near = np.unique(np.concatenate([idx - 1, idx]))
            broke = np.zeros(n - 1, dtype=bool)
            broke[e_near] = ~moves(trial, e_near)
            ok &= ~(broke[idx - 1] | broke[idx])
        ex_t = excess(q_t)
        # A change is kept where the corners around it get no worse in total.
        ok &= (ex_t[idx - 1] + ex_t[idx] + ex_t[idx + 1]
               < ex[idx - 1] + ex[idx] + ex[idx + 1] - 1e-12)
        if not np.any(ok):
            break
        keep = idx[ok]
        prev_out, prev_q = out.copy(), q.copy()
        out[keep] = trial[keep]
        q[keep] = q_t[keep]
        if cap is not None or allow is not None or moves is not None:
            # The changes were checked together; with some of them left out a step between
            # a kept and a dropped one can still turn faster than the cap or an axis's
            # allowance, or break the rules during its move: put those back (a move between
            # two points put back is the previous round's, which keeps them).
            for _ in range(n):
                over = (np.flatnonzero(_steps_faster(q, prev_q, dt, cap, allow))
                        if cap is not None or allow is not None else np.zeros(0, np.int64))
                if moves is not None:
                    e_near = np.unique(np.clip(np.concatenate([keep - 1, keep]), 0, n - 2))
                    over = np.union1d(over, e_near[~moves(out, e_near)])
                if over.size == 0:
                    break
                back = np.unique(np.concatenate([over, over + 1]))
                out[back], q[back] = prev_out[back], prev_q[back]
        ex = excess(q)
    return out


def _column_reason(task: Task, s_i: FloatArray, phis: FloatArray, margin: float,
                   cfx: int) -> tuple[str, int | None]:
    """Why no node of branch cfx at one point is usable: (words, axis index or None)."""
    q = _node_joints(task, s_i[None, :], phis)[0, cfx]  # [G, 6]
    reach = np.isfinite(q).all(axis=-1)
    if not np.any(reach):
        return "no rotation about the spray axis reaches the pose on this branch", None
    lo = q < task.robot.q_min + margin
    hi = q > task.robot.q_max - margin
    out = (lo | hi) & reach[:, None]
    axis = int(np.argmax(out.sum(axis=0)))
    side = "lower" if lo[:, axis].sum() >= hi[:, axis].sum() else "upper"
    return (f"every rotation about the spray axis puts {AXIS_NAMES[axis]} beyond its {side} "
            f"range end (within {math.degrees(margin):g} deg)"), axis


def _branch_outcomes(task: Task, s: FloatArray, phis: FloatArray, margin: float,
                     branches: tuple[int, ...], res: Any) -> list[BranchOutcome]:
    out: list[BranchOutcome] = []
    best = float(np.min(res.total))
    n = s.shape[0]
    for b, cfx in enumerate(branches):
        total = float(res.total[b])
        blk = int(res.blocked[b])
        if math.isfinite(total):
            if total == best:
                reason = "best total"
            else:
                # total is n * mean(-log W): the geometric mean of W against the winner's.
                ratio = math.exp(-(total - best) / max(n, 1))
                reason = f"geometric-mean W {ratio:.2f} of the winner's"
        else:
            words, _ = _column_reason(task, s[blk], phis, margin, cfx)
            col = _node_joints(task, s[blk][None, :], phis)[0, cfx]
            if np.any(np.isfinite(_node_cost(task, col, margin)[0])):
                words = ("no continuous route reaches it within the axis speeds at the "
                         "programmed TCP speed")
            reason = f"stopped at path point {blk}: {words}"
        out.append(BranchOutcome(cfx=int(cfx), total=total, blocked_point=blk, reason=reason))
    return out


def _unpaintable(task: Task, s: FloatArray, phis: FloatArray, margin: float,
                 branches: tuple[int, ...], res: Any, quick: bool = False) -> Exception:
    from rapidgen.errors import UserError

    b = int(np.argmax(res.blocked))  # the branch that got furthest
    blk = int(res.blocked[b])
    cfx = int(branches[b])
    words, _ = _column_reason(task, s[blk], phis, margin, cfx)
    col = _node_joints(task, s[blk][None, :], phis)[0, cfx]
    deg = math.degrees(margin)
    head = (f"the path is not paintable: on no IK branch does one rotation about the spray "
            f"axis per point reach every point with every axis {deg:g} deg inside its range")
    if np.any(np.isfinite(_node_cost(task, col, margin)[0])):
        # Rotations keeping the margin exist there: what stops the route is the way to them
        # (an axis cannot move more than a quarter turn between neighbours, nor through
        # its range end: axis 1's range is one turn).
        words = (f"the rotations that keep every axis {deg:g} deg inside its "
                 "range there are not reached continuously from the points before (an axis "
                 "would have to pass its range end or turn more than a quarter turn between "
                 "neighbouring points)")
        if not quick and paintable(task, s, margin, phis.size)[0]:
            # Panel 3008: a rotation per point keeps the margin, but on the branch that has
            # them everywhere axis 1 would pass its +-180 deg end between two points.
            head = (f"the path is not paintable with every axis {deg:g} deg inside its range: "
                    "every point has rotations about the spray axis that keep it, but no "
                    "route links them")
    return UserError(f"{head}. The branch that gets furthest (cfx={cfx}) stops at point {blk}: "
                     f"{words}", None)


def largest_margin(task: Task, s: FloatArray, branches: tuple[int, ...] = tuple(range(8)),
                   n_grid: int = PATH_GRID) -> float:
    """The largest axis margin (rad) with which one branch has, at every point of s[N, 5], a
    rotation of the grid keeping every axis that far inside its range: max over branches of
    the min over points of the max over the grid of the nearest range end's distance.
    Negative when some point has no in-range rotation on every branch. An upper bound of the
    margin a route keeps (the route must also link the points within the joint speeds)."""
    phis = phi_grid(n_grid)
    robot = task.robot
    best = np.full(len(branches), np.inf)
    for a in range(0, s.shape[0], CHUNK):
        q = _node_joints(task, np.asarray(s[a:a + CHUNK], dtype=float), phis)[:, branches]
        d = np.min(np.minimum(q - robot.q_min, robot.q_max - q), axis=-1)   # [n, B, G]
        d = np.where(np.isfinite(d), d, -np.inf)
        best = np.minimum(best, d.max(axis=2).min(axis=0))
    return float(np.max(best))


def _with_largest_margin(exc: Exception, task: Task, s: FloatArray, dt: FloatArray,
                         n_grid: int, margin: float, qdot_cap: float | None,
                         branches: tuple[int, ...]) -> Exception:
    """The refusal ``exc`` with the largest margin (0.1 deg steps below the asked one) with
    which the reference has a route, the option that asks for it and where that route comes
    closer to a range end than asked. Found by bisection, computing the reference (without its
    refinement, smoothing and easing) at each margin tried: a smaller margin only adds nodes,
    so whether a route exists does not decrease as the margin shrinks."""
    from rapidgen.errors import UserError
    from rapidgen.robot import kinematics

    msg = exc.message if isinstance(exc, UserError) else str(exc)
    top = largest_margin(task, s, branches, n_grid)   # no route keeps more than this
    if not (math.isfinite(top) and top >= 0):
        return UserError(f"{msg}. No route keeps any axis margin: some point is out of reach "
                         "or out of range at every rotation about the spray axis on every "
                         "branch", None)
    asked = math.degrees(margin)
    hi = min(math.floor(math.degrees(top) * 10 + 1e-9),
             math.ceil(asked * 10 - 1e-9) - 1)       # tenths of a degree
    found: tuple[int, PathReference] | None = None

    def probe(k: int) -> PathReference | None:
        try:
            return path_reference(task, s, dt, n_grid, math.radians(k / 10), qdot_cap,
                                  branches, smooth_length=0.0, _probe=True, ease=False,
                                  refine_step=None)
        except UserError:
            return None

    lo_k, hi_k = 0, hi
    while lo_k <= hi_k:
        mid = (lo_k + hi_k) // 2
        got = probe(mid)
        if got is None:
            hi_k = mid - 1
        else:
            found = (mid, got)
            lo_k = mid + 1
    if found is None:
        return UserError(f"{msg}. No route keeps the axes within their ranges at all "
                         "(margin 0 deg)", None)
    k, ref = found
    deg = k / 10
    close = ~kinematics.within_limits(task.robot, ref.q, margin)
    where = ""
    if np.any(close):
        d = np.minimum(ref.q - task.robot.q_min, task.robot.q_max - ref.q)[close]
        axis = int(np.bincount(np.argmin(d, axis=1), minlength=6).argmax())
        where = (f"; that route passes {AXIS_NAMES[axis]} closer than {asked:g} deg to its "
                 f"range end at {int(close.sum())} of {close.size} points, first at point "
                 f"{int(np.argmax(close))}")
    return UserError(f"{msg}. The largest axis margin a route keeps is {deg:g} deg "
                     f"(asked: {asked:g} deg){where}: fit with --margin {deg:g} to paint it "
                     "that close to the range ends", None)


def paintable(task: Task, s: FloatArray, margin: float = HARD_MARGIN,
              n_grid: int = PATH_GRID) -> tuple[bool, int]:
    """(True, cfx) when on one IK branch some phi of the grid reaches every point of s[N, 5]
    with every axis at least ``margin`` inside its range (issue 11's definition, with the
    reference's margin); else (False, the branch that reaches most points)."""
    phis = phi_grid(n_grid)
    count = np.zeros(8, dtype=np.int64)
    for a in range(0, s.shape[0], CHUNK):
        q = _node_joints(task, np.asarray(s[a:a + CHUNK], dtype=float), phis)
        cost, _ = _node_cost(task, q, margin)
        count += np.isfinite(cost).any(axis=2).sum(axis=0)
    b = int(np.argmax(count))
    return bool(count[b] == s.shape[0]), b
