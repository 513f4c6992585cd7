"""The path reference's refinement: a fine ladder in a narrow band around the coarse route.

The coarse ladder of :func:`rapidgen.fit.reference.path_reference` is exact on its 2-deg grid,
which costs up to ~5 % of U at a point against a 1-deg route (issue 20: panels 25 and 1000 of
``benchmarks/random_panels.py``); a full 1-deg grid costs about 2 s of CPU more per fit. The
optimum on a finer grid lies near the coarse one, so this pass solves the same problem again
on a grid of ``REFINE_STEP`` in a band of +-``REFINE_HALF_WIDTH`` about the coarse route of
each branch: the same node cost (-log W weighted by arc length, nodes within the axis margin)
and the same edge rule (:func:`rapidgen.fit.reference.band_rules`), IK only at the band's
nodes. The path reference opens the band only near the points the coarse route's rules hold
off W's maximum (:func:`held_points`, :func:`windows`); elsewhere the route keeps its node.
Each move of the band is priced at the quarters of the way as the coarse pass's rounds check
it (``move_cost``), and where the winner's refined route ends on the band's edge the band
moves about it, up to ``REFINE_ROUNDS`` times (issue 20, sixth round: the optimum of the fine
grid can lie 15-40 deg from the 2-deg route where the cap holds both).

Units: s (m, rad), phi (rad, continuous), dt (s), joint speeds rad/s.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from rapidgen.fit import ladder
from rapidgen.fit.task import Task
from rapidgen.robot import kinematics

FloatArray = NDArray[np.float64]

#: Step (rad) of the refinement grid: a quarter of the coarse grid's 2 deg.
REFINE_STEP = math.radians(0.5)
#: Half width (rad) of the band about the coarse route: two coarse grid steps each way, so
#: that the fine route can leave the coarse one by more than the coarse grid's resolution.
REFINE_HALF_WIDTH = math.radians(4.0)
#: Points either side of a held point (:func:`held_points`) where the band opens too: as many
#: as the fine route needs to come back from the band's edge to the coarse route at one fine
#: step per point (the slowest turn of phi the fine grid has).
REFINE_PAD = round(REFINE_HALF_WIDTH / REFINE_STEP)
#: Times the band may move about the refined route where that route ends on the band's edge
#: (:func:`rapidgen.fit.reference.path_reference`): up to this many half widths from the
#: coarse route.
REFINE_ROUNDS = 8


#: ``node_cost(q[N, G, 6])`` -> cost[N, G]: a band's node costs (inf: excluded).
NodeCost = Callable[[FloatArray], FloatArray]
#: ``step_cost(qa, qb, motion)`` -> cost[N - 1, G, K]: the cost of the steps from joints
#: qa[N - 1, G, K, 6] to qb[N - 1, G, 1, 6] (rad), ``motion`` the joint motion (rad) of one
#: step of the grid at the source node (the larger side), 0 within the rules, inf not allowed.
StepCost = Callable[[FloatArray, FloatArray, FloatArray], NDArray[np.generic]]
#: ``move_cost(e[P], chain[P, M + 2, 6])`` -> cost[P]: the cost of moves e -> e + 1 whose joints
#: (rad) at 0, the fractions ``move_fracs`` of :func:`refine_route` and 1 of the way are
#: ``chain`` (0 within the rules during the move, a penalty, inf not allowed).
MoveCost = Callable[[NDArray[np.int64], FloatArray], FloatArray]


def refine_route(task: Task, s: FloatArray, phi_coarse: FloatArray, cfx: int,
                 node_cost: NodeCost, step_cost: StepCost, step: float = REFINE_STEP,
                 half_width: float = REFINE_HALF_WIDTH, tie_unit: float = REFINE_STEP,
                 margin_between: float = 0.0, open_points: NDArray[np.bool_] | None = None,
                 move_cost: MoveCost | None = None, move_fracs: tuple[float, ...] = (0.5,)
                 ) -> tuple[FloatArray, float] | None:
    """The cheapest route phi[N] (rad) on branch cfx through s[N, 5] within +-``half_width``
    (rad) of ``phi_coarse[N]`` (rad, continuous) on a grid of ``step`` (rad), and its total
    cost; None when no route of the band keeps the rules.

    ``node_cost`` and ``step_cost``: the rules, as the coarse pass applies them
    (:func:`rapidgen.fit.reference.band_rules`); ``tie_unit`` (rad): among routes of equal
    cost the one that turns less, at 1e-6 per ``tie_unit`` of phi moved (the coarse ladder's
    tie rule: pass its grid step so that the totals compare). A step whose pose half way
    (s and phi interpolated linearly) puts an axis within ``margin_between`` (rad) of its
    range end is not allowed. ``open_points[N]``: where the band is open (None: everywhere);
    elsewhere the route keeps ``phi_coarse`` (its one node; IK only there and at its two fine
    neighbours, for the step motion the rules' slack is a share of). ``move_cost``: the rule
    during each move, priced on the joints at the fractions ``move_fracs`` of the way (s and
    phi linear; every one of them also kept ``margin_between`` inside the ranges), added to
    the edge's cost (inf: not allowed); without it only the pose half way is checked.
    """
    s = np.asarray(s, dtype=float)
    n = s.shape[0]
    h = max(1, round(half_width / step))
    offs = step * np.arange(-h, h + 1)                       # [G] phi offsets of the band
    G = offs.size
    phi = np.asarray(phi_coarse, dtype=float)[:, None] + offs[None, :]   # [N, G]
    if open_points is None:
        is_open = np.ones(n, dtype=bool)
    else:
        is_open = np.asarray(open_points, dtype=bool).reshape(n)
    q = np.full((n, G, 6), np.nan)                                       # [N, G, 6]
    q[is_open] = task.ik(s[is_open][:, None, :], phi[is_open], cfx)
    shut = ~is_open
    if np.any(shut):
        mid = slice(h - 1, h + 2)
        q[shut, mid] = task.ik(s[shut][:, None, :], phi[shut, mid], cfx)
    cost = np.asarray(node_cost(q), dtype=float)
    # A closed point keeps its one node: its two neighbours were only for the step motion.
    cost[np.ix_(shut, np.flatnonzero(np.arange(G) != h))] = np.inf
    if not np.all(np.isfinite(cost).any(axis=1)):
        return None
    # One step of this grid's joint motion at each node (the larger of its two sides): the
    # rules' slack is a share of it, as the coarse ladder takes it on its own grid.
    d = np.diff(q, axis=1)
    g = np.abs(np.remainder(d + np.pi, 2 * np.pi) - np.pi)               # [N, G - 1, 6]
    side = np.full((n, G, 6), np.nan)
    side[:, :-1] = g
    left = np.full((n, G, 6), np.nan)
    left[:, 1:] = g
    motion = np.nan_to_num(np.fmax(side, left))
    K = ladder.band(2 * h)                                               # every pair of nodes
    jn = np.arange(G)
    src = jn[:, None] - K[None, :]                                       # [G, K]
    valid = (src >= 0) & (src < G)
    src_c = np.clip(src, 0, G - 1)
    qa = q[:-1][:, src_c, :]                                             # [N-1, G, K, 6]
    qb = q[1:][:, :, None, :]                                            # [N-1, G, 1, 6]
    with np.errstate(invalid="ignore"):
        e = np.asarray(step_cost(qa, qb, motion[:-1][:, src_c, :]), dtype=float)
    e[:, ~valid] = np.inf
    e[~np.isfinite(qa).all(axis=-1) | ~np.isfinite(qb).all(axis=-1)] = np.inf
    # The controller moves linearly between the points (position and rotation): half way,
    # where a route near a range end bulges furthest, every axis must still be in range
    # (a finer grid hugs the margin at the points more closely than the 2-deg one did).
    # Only the edges between usable nodes are checked (the IK half way is most of the cost).
    e[~np.isfinite(cost[:-1][:, src_c]) | ~np.isfinite(cost[1:])[:, :, None]] = np.inf
    live = np.nonzero(np.isfinite(e))
    fr = np.asarray(move_fracs if move_cost is not None else (0.5,), dtype=float)
    s_u = (s[:-1][live[0]][:, None, :] * (1 - fr[None, :, None])
           + s[1:][live[0]][:, None, :] * fr[None, :, None])                # [P, M, 5]
    phi_u = (phi[:-1][live[0], src_c[live[1], live[2]]][:, None] * (1 - fr[None, :])
             + phi[1:][live[0], live[1]][:, None] * fr[None, :])            # [P, M]
    q_u = task.ik(s_u, phi_u, cfx)                                          # [P, M, 6]
    bad = ~kinematics.within_limits(task.robot, q_u, margin_between).all(axis=-1)
    if move_cost is not None:
        chain = np.concatenate([qa[live][:, None], q_u, qb[live[0], live[1], 0][:, None]],
                               axis=1)                                      # [P, M + 2, 6]
        extra = np.asarray(move_cost(live[0].astype(np.int64), chain), dtype=float)
        e[live] += np.where(bad, 0.0, extra)
    e[tuple(a[bad] for a in live)] = np.inf
    # The tie rule of the coarse ladder, on the phi actually moved.
    moved = np.abs(phi[1:][:, :, None] - phi[:-1][:, src_c])
    e = e + 1e-6 * moved / tie_unit
    edges = e[:, None]                                                   # [N-1, 1, G, K]
    res = ladder.solve(cost[None], n, K, edges=lambda i: edges[i], periodic=False)
    total = float(res.total[0])
    if not math.isfinite(total):
        return None
    return np.asarray(phi[np.arange(n), res.index[0]], dtype=float), total


def held_points(task: Task, s: FloatArray, phi: FloatArray, cfx: int, node_cost: NodeCost,
                step: float) -> NDArray[np.bool_]:
    """Points of the route phi[N] (rad) on branch cfx through s[N, 5] that its rules hold off
    W's nearest maximum: one of the nodes ``step`` (rad, the coarse grid's step) either side
    costs less (``node_cost``, as :func:`refine_route` takes it). A route the rules leave free
    sits on the grid node nearest a maximum (within half a step of it; W there is within the
    grid's resolution of its maximum); one held by the cap or an axis speed does not."""
    offs = step * np.arange(-1.0, 2.0)
    q = task.ik(np.asarray(s, dtype=float)[:, None, :],
                np.asarray(phi, dtype=float)[:, None] + offs[None, :], cfx)
    c = np.asarray(node_cost(q), dtype=float)
    with np.errstate(invalid="ignore"):
        return np.asarray(np.fmin(c[:, 0], c[:, 2]) < c[:, 1] - 1e-9 * np.abs(c[:, 1]),
                          dtype=bool)


def windows(held: NDArray[np.bool_], pad: int = REFINE_PAD) -> NDArray[np.bool_]:
    """The points ``pad`` or fewer points from a held point (:func:`held_points`): where the
    band of :func:`refine_route` opens."""
    held = np.asarray(held, dtype=bool)
    if pad <= 0 or not held.any():
        return held.copy()
    n = held.size
    c = np.concatenate([[0], np.cumsum(held.astype(np.int64))])
    i = np.arange(n)
    near = c[np.minimum(i + pad + 1, n)] - c[np.maximum(i - pad, 0)]
    return np.asarray(near > 0, dtype=bool)
