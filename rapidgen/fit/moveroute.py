"""A route over the path's own targets whose every linear move stays inside the axis ranges, for
paths on which the path-level reference's route does not (issue 20: seeded panel 5021, where
the reference's relaxed route turned axis 4 to -222 deg on a MoveL between two in-range
targets, while a route within 2.5x the axis speeds keeps every move inside).

The reference (:mod:`rapidgen.fit.reference`) checks a route's moves only at the quarters of
each step, with s and phi interpolated linearly and axis 4 taken modulo a turn. Here the moves
are the controller's: the TCP position linear, the orientation by slerp, every axis followed
continuously from the target the move starts at, axis 4 included (its range, +-200 deg on the
IRB 140, is more than a turn: a node is a rotation phi and one of axis 4's values, as the IK
gives it or a turn away where that is in range). A dynamic programme over those nodes finds
the smallest factor of the axis speeds (:data:`rapidgen.fit.reference.STAGE2_FACTORS`, then
none) with which a route exists, and the route of largest W (U times the range-end factor)
within it, as stage 2 of the reference chooses. Exact on its grid (:data:`GRID`).

Units: s in m and rad, phi and joints in rad, dt in s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rapidgen.fit.reference import STAGE2_FACTORS
from rapidgen.fit.task import Task
from rapidgen.robot import kinematics
from rapidgen.robot.rotations import (
    matrix_from_quaternion,
    quaternion_from_matrix,
    quaternion_slerp,
)

FloatArray = NDArray[np.float64]

#: Rotations phi per target (4 deg apart).
GRID = 90
#: Fractions of each move where the axes are checked, as the reference and the brute-force
#: optimum check theirs (fit checks the program's moves again at 15 points each,
#: :func:`rapidgen.robot.configurations.check_linear_moves`).
CHECK = (0.25, 0.5, 0.75)
#: Longest path (targets) this search runs on: its memory (about 0.3 MB per target) and time
#: (about 0.1 s per target) grow with the targets times GRID squared.
MAX_TARGETS = 500


@dataclass
class MoveRoute:
    """``phi[N]`` (rad, unwrapped) on branch ``cfx``; ``factor``: the axis speeds' factor the
    route keeps (None: none of STAGE2_FACTORS had a route; the route turns as it must)."""

    phi: FloatArray
    cfx: int
    factor: float | None


def _wrap(a: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(np.remainder(a + np.pi, 2 * np.pi) - np.pi, dtype=float)


def move_route(task: Task, s: FloatArray, dt: FloatArray, margin: float,
               branches: tuple[int, ...] = tuple(range(8))) -> MoveRoute | None:
    """The route of the module docstring along the targets s[N, 5] (m, rad), ``dt[N - 1]`` (s)
    between them at the programmed speed, every target ``margin`` (rad) inside the ranges and
    every move inside them; None when no route keeps the moves inside at all (or the path has
    more than :data:`MAX_TARGETS` targets)."""
    robot = task.robot
    n = s.shape[0]
    if n < 2 or n > MAX_TARGETS:
        return None
    G = GRID
    phis = -np.pi + 2 * np.pi * np.arange(G) / G
    br = np.asarray(branches, dtype=np.int64)
    Tn = task.pose(s[:, None, :], phis[None, :])                          # [n, G, 4, 4]
    inv_tool = np.linalg.inv(task.tool_T)
    q8 = kinematics.ik(robot, Tn @ inv_tool)[:, :, br]                    # [n, G, B, 6]
    alt = q8.copy()
    alt[..., 3] -= np.sign(alt[..., 3]) * 2 * np.pi
    Q = np.stack([q8, alt], axis=2)                                       # [n, G, 2, B, 6]
    ok_node = kinematics.within_limits(robot, Q, margin)                  # [n, G, 2, B]
    # Only branches with a node at every target can have a route.
    live = ok_node.any(axis=(1, 2)).all(axis=0)
    if not live.any():
        return None
    br, q8, Q, ok_node = br[live], q8[:, :, live], Q[:, :, :, live], ok_node[..., live]
    U = task.manipulability(np.nan_to_num(Q))
    L, _ = task.limit_factor(np.nan_to_num(Q))
    cost = np.where(ok_node, -np.log(np.maximum(U * L, 1e-300)), np.inf)  # [n, G, 2, B]
    quat = quaternion_from_matrix(Tn[..., :3, :3])
    lo, hi = robot.q_min, robot.q_max
    rigid = [0, 1, 2, 4]
    qd = np.asarray(robot.qd_max, dtype=float)

    def step(i: int) -> tuple[NDArray[np.bool_], FloatArray]:
        """Move i -> i + 1: allowed [G, 2, G, 2, B] (from node, to node) and the largest axis
        motion over its speed times dt [G, G, B]."""
        allow = np.ones((G, G, br.size), dtype=bool)
        q4 = np.broadcast_to(Q[i][:, None, :, :, 3], (G, G, 2, br.size)).copy()
        prev = np.broadcast_to(q8[i][:, None, :, 3], (G, G, br.size))
        in4 = np.ones((G, G, 2, br.size), dtype=bool)
        for u in CHECK:
            Tm = np.zeros((G, G, 4, 4))
            Tm[..., :3, :3] = matrix_from_quaternion(
                quaternion_slerp(quat[i][:, None, :], quat[i + 1][None, :, :], u))
            Tm[..., :3, 3] = (1 - u) * Tn[i, 0, :3, 3] + u * Tn[i + 1, 0, :3, 3]
            Tm[..., 3, 3] = 1.0
            qm = kinematics.ik(robot, Tm @ inv_tool)[:, :, br]             # [G, G, B, 6]
            with np.errstate(invalid="ignore"):
                allow &= np.all((qm[..., rigid] >= lo[rigid]) & (qm[..., rigid] <= hi[rigid]),
                                axis=-1)
                q4 = q4 + _wrap(qm[..., 3] - prev)[:, :, None, :]
                in4 &= (q4 >= lo[3]) & (q4 <= hi[3])
            prev = np.where(np.isfinite(qm[..., 3]), qm[..., 3], prev)
        q4 = q4 + _wrap(q8[i + 1][None, :, :, 3] - prev)[:, :, None, :]    # [G, G', 2, B]
        ends = np.abs(q4[:, :, :, None, :] - Q[i + 1][None, :, None, :, :, 3]) < 1e-6
        full = (allow[:, :, None, None, :] & in4[:, :, :, None, :] & ends
                & ok_node[i][:, None, :, None, :] & ok_node[i + 1][None, :, None, :, :])
        dq = np.abs(q8[i + 1][None] - q8[i][:, None])                       # [G, G', B, 6]
        dq[..., 3] = np.abs(_wrap(dq[..., 3]))
        dq[..., 5] = np.abs(_wrap(dq[..., 5]))
        with np.errstate(invalid="ignore"):
            ratio = np.nan_to_num(np.max(dq / (qd * dt[i]), axis=-1), nan=np.inf)
        return full.transpose(0, 2, 1, 3, 4), ratio                         # [G, 2, G', 2, B]

    # Pass 1: the smallest largest speed ratio any route needs (a bottleneck programme).
    need = np.where(ok_node[0], 0.0, np.inf)                              # [G, 2, B]
    moves: list[tuple[NDArray[np.uint8], NDArray[np.float32]]] = []
    for i in range(n - 1):
        full, ratio = step(i)
        moves.append((np.packbits(full), ratio.astype(np.float32)))
        r = np.where(full, np.maximum(need[:, :, None, None, :],
                                      ratio.astype(np.float32)[:, None, :, None, :]), np.inf)
        need = r.min(axis=(0, 1))
        if not np.isfinite(need).any():
            return None
    top = float(need.min())
    factor: float | None = next((f for f in STAGE2_FACTORS if top <= f * (1 + 1e-9)), None)
    limit = top if factor is None else factor
    # Pass 2: the route of largest W within that factor.
    V = cost[0].copy()                                                    # [G, 2, B]
    back = np.zeros((n, G, 2, br.size, 2), dtype=np.int32)
    shape = (G, 2, G, 2, br.size)
    for i in range(n - 1):
        packed, ratio32 = moves[i]
        full = np.unpackbits(packed, count=int(np.prod(shape))).astype(bool).reshape(shape)
        full &= (ratio32 <= np.float32(limit * (1 + 1e-6)))[:, None, :, None, :]
        cand = np.where(full, V[:, :, None, None, :], np.inf).reshape(2 * G, G, 2, br.size)
        k = np.argmin(cand, axis=0)                                       # [G', 2, B]
        best = np.take_along_axis(cand, k[None], axis=0)[0]
        back[i + 1, ..., 0], back[i + 1, ..., 1] = np.divmod(k, 2)
        V = best + cost[i + 1]
    flat = int(np.argmin(V))
    j, a, b = np.unravel_index(flat, V.shape)
    if not math.isfinite(float(V[j, a, b])):
        return None
    idx = np.zeros(n, dtype=np.int64)
    for i in range(n - 1, -1, -1):
        idx[i] = j
        if i:
            j, a = back[i, j, a, b]
    return MoveRoute(phi=np.unwrap(phis[idx]), cfx=int(br[b]), factor=factor)
