"""The path reference's refinement: a fine ladder in a narrow band around the coarse route.

The coarse ladder of :func:`rapidgen.fit.reference.path_reference` is exact on its 2-deg grid,
which costs up to ~5 % of U at a point against a 1-deg route (issue 20: panels 25 and 1000 of
``benchmarks/random_panels.py``); a full 1-deg grid costs about 2 s of CPU more per fit. The
optimum on a finer grid lies near the coarse one, so this pass solves the same problem again
on a grid of ``REFINE_STEP`` in a band of +-``REFINE_HALF_WIDTH`` about the coarse route of
each branch: the same node cost (-log W weighted by arc length, nodes within the axis margin)
and the same edge rule (:func:`rapidgen.fit.reference.edge_cost`, with the slack of half of
*this* grid's step: a finer grid needs less), IK only at the band's nodes.

Units: s (m, rad), phi (rad, continuous), dt (s), joint speeds rad/s.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from rapidgen.fit import ladder
from rapidgen.fit.task import Task

FloatArray = NDArray[np.float64]

#: Step (rad) of the refinement grid: a quarter of the coarse grid's 2 deg.
REFINE_STEP = math.radians(0.5)
#: Half width (rad) of the band about the coarse route: two coarse grid steps each way, so
#: that the fine route can leave the coarse one by more than the coarse grid's resolution.
REFINE_HALF_WIDTH = math.radians(4.0)


def refine_route(task: Task, s: FloatArray, dt: FloatArray, phi_coarse: FloatArray, cfx: int,
                 margin: float, weights: FloatArray, qdot_cap: float | None, stage: int,
                 step: float = REFINE_STEP, half_width: float = REFINE_HALF_WIDTH,
                 tie_unit: float = REFINE_STEP, axis4_turns: bool = True
                 ) -> tuple[FloatArray, float] | None:
    """The cheapest route phi[N] (rad) on branch cfx through s[N, 5] within +-``half_width``
    (rad) of ``phi_coarse[N]`` (rad, continuous) on a grid of ``step`` (rad), and its total
    cost; None when no route of the band keeps the rules.

    ``dt[N - 1]`` (s), ``margin`` (rad), ``weights[N]`` (the node costs' arc-length weights),
    ``qdot_cap`` (rad/s) and ``stage`` (1: the axis speeds kept; 2: a penalty) as in
    :func:`rapidgen.fit.reference.path_reference`; ``tie_unit`` (rad): among routes of equal
    cost the one that turns less, at 1e-6 per ``tie_unit`` of phi moved (the coarse ladder's
    tie rule: pass its grid step so that the totals compare); ``axis4_turns``: axis 4 may
    pass +-180 deg (False: kept within (-180, 180] deg, as the coarse pass was).
    """
    from rapidgen.fit.reference import SLACK, _joint_diff, _node_cost, _wrap_diff, edge_cost

    s = np.asarray(s, dtype=float)
    n = s.shape[0]
    h = max(1, round(half_width / step))
    offs = step * np.arange(-h, h + 1)                       # [G] phi offsets of the band
    G = offs.size
    phi = np.asarray(phi_coarse, dtype=float)[:, None] + offs[None, :]   # [N, G]
    q = task.ik(s[:, None, :], phi, cfx)                                 # [N, G, 6]
    cost, _ = _node_cost(task, q, margin)
    cost = cost * np.asarray(weights, dtype=float)[:, None]
    if not np.all(np.isfinite(cost).any(axis=1)):
        return None
    # The grid's slack: half the joint motion of one step of this grid at the source node
    # (the larger of its two sides), as the coarse ladder takes it on its own grid.
    g = np.abs(_wrap_diff(np.diff(q, axis=1)))                           # [N, G - 1, 6]
    side = np.full((n, G, 6), np.nan)
    side[:, :-1] = g
    left = np.full((n, G, 6), np.nan)
    left[:, 1:] = g
    grid = np.fmax(side, left)
    K = ladder.band(2 * h)                                               # every pair of nodes
    jn = np.arange(G)
    src = jn[:, None] - K[None, :]                                       # [G, K]
    valid = (src >= 0) & (src < G)
    src_c = np.clip(src, 0, G - 1)
    qa = q[:-1][:, src_c, :].astype(np.float32)                          # [N-1, G, K, 6]
    qb = q[1:][:, :, None, :].astype(np.float32)                         # [N-1, G, 1, 6]
    raw = qb - qa
    dq = np.abs(_joint_diff(raw))
    if not axis4_turns:
        dq[..., 3] = np.abs(raw[..., 3])   # the coarse pass's axis-4 rule, as it was given
    slack = (SLACK * grid[:-1][:, src_c, :]).astype(np.float32)
    d = np.asarray(dt, dtype=np.float32).reshape(-1)[:, None, None]
    qd = np.asarray(task.robot.qd_max, dtype=float)
    with np.errstate(invalid="ignore"):
        e = edge_cost(dq, np.nan_to_num(slack), d, qd, qdot_cap, stage).astype(float)
    e[:, ~valid] = np.inf
    e[~np.isfinite(dq).all(axis=-1)] = np.inf
    # The tie rule of the coarse ladder, on the phi actually moved.
    moved = np.abs(phi[1:][:, :, None] - phi[:-1][:, src_c])
    e = e + 1e-6 * moved / tie_unit
    edges = e[:, None]                                                   # [N-1, 1, G, K]
    res = ladder.solve(cost[None], n, K, edges=lambda i: edges[i], periodic=False)
    total = float(res.total[0])
    if not math.isfinite(total):
        return None
    return np.asarray(phi[np.arange(n), res.index[0]], dtype=float), total
