"""Issue 20, fifth round: the reference's refinement opens only where the coarse route is held
off W's maximum by its rules (rapidgen.fit.refine.held_points, windows), and there reaches the
optimum of a finer grid. Checked against computations written here: W point by point, an
enumeration of every route of a small band, and a plain dynamic programme over the whole
0.5-deg grid under the cap."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from rapid_values import panel_piece

from rapidgen.fit import reference, refine
from rapidgen.fit.task import Task
from rapidgen.robot import kinematics

MARGIN = reference.HARD_MARGIN


def _cost(task: Task, s: np.ndarray, phi: float, cfx: int) -> float:
    """-log W of one node, inf outside the axis margin (W as Task.criterion_at)."""
    W, _, q = task.criterion_at(s, phi, cfx)
    if not (np.all(np.isfinite(q)) and kinematics.within_limits(task.robot, q, MARGIN)):
        return math.inf
    return -math.log(float(W)) if W > 0 else math.inf


def _weights(s: np.ndarray) -> np.ndarray:
    """The reference's weights: half the neighbouring segments' lengths, over their mean."""
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    seg = np.concatenate([[0.0], ds, [0.0]])
    w = 0.5 * (seg[:-1] + seg[1:])
    return np.maximum(w / np.mean(w), 1e-3)


def test_held_points_are_where_a_grid_neighbour_has_the_higher_W() -> None:
    task, s = panel_piece(3, 12, 3)
    rng = np.random.default_rng(7)
    step = math.radians(2.0)
    ref = reference.path_reference(task, s, np.full(11, 0.05), refine_step=None, ease=False,
                                   smooth_length=0.0)
    phi = ref.grid_phi + step * rng.integers(-3, 4, size=s.shape[0])
    rules = reference.band_rules(task, np.full(11, 0.05), MARGIN, np.ones(12), None, 1)
    held = refine.held_points(task, s, phi, ref.cfx, rules[0], step)
    for i in range(s.shape[0]):
        here = _cost(task, s[i], phi[i], ref.cfx)
        side = min(_cost(task, s[i], phi[i] + d, ref.cfx) for d in (-step, step))
        assert held[i] == (side < here - 1e-9 * abs(here)), i
    # Each point's best grid node is a local maximum of W: a route of them is held nowhere.
    grid = -np.pi + step * np.arange(180)
    W, _, q = task.criterion_at(np.repeat(s[:, None, :], grid.size, axis=1),
                                np.tile(grid, (s.shape[0], 1)), ref.cfx)
    ok = kinematics.within_limits(task.robot, q, MARGIN) & (W > 0)
    best = grid[np.argmax(np.where(ok, W, -1.0), axis=1)]
    assert not refine.held_points(task, s, best, ref.cfx, rules[0], step).any()
    # The windows: every point within REFINE_PAD points of a held one, no other.
    h = np.zeros(40, dtype=bool)
    h[[3, 30]] = True
    win = refine.windows(h, 4)
    assert np.flatnonzero(win).tolist() == list(range(0, 8)) + list(range(26, 35))


def test_a_closed_point_keeps_the_coarse_node_and_the_open_ones_are_the_band_optimum() -> None:
    task, s = panel_piece(11, 5, 4)
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    dt = ds / 0.5
    coarse = reference.path_reference(task, s, dt, refine_step=None, ease=False,
                                      smooth_length=0.0)
    cf, phi0 = coarse.cfx, coarse.grid_phi
    q0 = task.ik(s, phi0, cf)
    own = np.abs(reference._joint_diff(np.diff(q0, axis=0)))
    cap = 0.9 * float(np.max(np.linalg.norm(own, axis=1) / dt))
    step, half = math.radians(0.5), math.radians(1.0)
    rules = reference.band_rules(task, dt, MARGIN, np.ones(5), cap, 1, 0.0, own=own)
    is_open = np.array([True, False, True, True, False])
    got = refine.refine_route(task, s, phi0, cf, *rules, step=step, half_width=half,
                              tie_unit=step, open_points=is_open)
    assert got is not None
    qd = np.asarray(task.robot.qd_max)
    offs = step * np.arange(-2, 3)
    best = (math.inf, np.zeros(0))
    choices = [range(5) if o else [2] for o in is_open]
    for pick in itertools.product(*choices):
        phi = phi0 + offs[list(pick)]
        q = task.ik(s, phi, cf)
        total = sum(_cost(task, s[i], phi[i], cf) for i in range(5))
        for i in range(4):
            dq = np.abs(q[i + 1] - q[i])
            dq[5] = min(dq[5], 2 * np.pi - dq[5])
            if not (np.all(dq <= own[i] * (1 + 1e-6)) or np.all(dq <= qd * dt[i])):
                total = math.inf
            mid = task.ik(0.5 * (s[i] + s[i + 1]), 0.5 * (phi[i] + phi[i + 1]), cf)
            if not kinematics.within_limits(task.robot, mid, 0.0):
                total = math.inf
            norm = float(np.linalg.norm(dq))
            if norm > cap * dt[i]:
                total += reference.CAP_PENALTY * norm / (cap * dt[i])
            total += 1e-6 * abs(phi[i + 1] - phi[i]) / step
        if total < best[0]:
            best = (total, phi)
    assert math.isfinite(best[0])
    assert got[1] == pytest.approx(best[0], rel=1e-5)
    np.testing.assert_allclose(got[0], best[1], atol=1e-9)
    assert got[0][1] == phi0[1] and got[0][4] == phi0[4]


def _fine_optimum(task: Task, s: np.ndarray, dt: np.ndarray, cfx: int, cap: float,
                  step: float) -> float:
    """The cheapest route's sum of weighted -log W over a whole grid of ``step`` on branch
    cfx: every axis within its speed, the joint speed norm within ``cap``, every node in the
    margin and every move in range half way (a plain programme over all node pairs)."""
    grid = -np.pi + step * np.arange(round(2 * np.pi / step))
    n = s.shape[0]
    w = _weights(s)
    q = task.ik(np.repeat(s[:, None, :], grid.size, axis=1), np.tile(grid, (n, 1)), cfx)
    ok = kinematics.within_limits(task.robot, q, MARGIN)
    W = task.criterion_at(np.repeat(s[:, None, :], grid.size, axis=1), np.tile(grid, (n, 1)),
                          cfx)[0]
    cost = np.where(ok & (W > 0), -np.log(np.where(W > 0, W, 1.0)), np.inf) * w[:, None]
    qd = np.asarray(task.robot.qd_max)
    V = cost[0].copy()
    for i in range(n - 1):
        dq = np.abs(q[i + 1][None, :, :] - q[i][:, None, :])            # [from, to, 6]
        dq[..., 5] = np.minimum(dq[..., 5], 2 * np.pi - dq[..., 5])
        allowed = np.all(dq <= qd * dt[i], axis=-1)
        allowed &= np.linalg.norm(dq, axis=-1) <= cap * dt[i]
        allowed &= np.isfinite(V)[:, None] & np.isfinite(cost[i + 1])[None, :]
        a, b = np.nonzero(allowed)
        d = np.remainder(grid[b] - grid[a] + np.pi, 2 * np.pi) - np.pi
        mid = task.ik(np.repeat(0.5 * (s[i] + s[i + 1])[None, :], a.size, axis=0),
                      grid[a] + 0.5 * d, cfx)
        bad = ~kinematics.within_limits(task.robot, mid, 0.0)
        allowed[a[bad], b[bad]] = False
        V = np.min(np.where(allowed, V[:, None], np.inf), axis=0) + cost[i + 1]
    return float(np.min(V))


def test_where_the_cap_binds_the_refined_route_reaches_the_fine_grids_optimum() -> None:
    """A cap at 80 % of the free route's peak joint speed norm holds the 2-deg route off W's
    maximum; refined where it is held (the windows, the rules path_reference gives the
    refinement), the route keeps the cap and costs no more than the optimum of the whole
    0.5-deg grid under the same cap (the 2-deg route alone costs more). The band reaches only
    routes within REFINE_HALF_WIDTH of the coarse one: where the cap makes the 2-deg route
    take another family altogether, the refinement does not find the fine grid's
    (benchmarks/README.md, fifth round). path_reference itself keeps the cap and costs no
    more than its 2-deg route (it puts back the stretches its corner and ramp rules refuse)."""
    task, s = panel_piece(2, 14, 2)
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    dt = ds / 0.5
    free = reference.path_reference(task, s, dt, refine_step=None, ease=False,
                                    smooth_length=0.0)
    qf = task.ik(s, free.grid_phi, free.cfx)
    cap = 0.8 * float(np.max(np.linalg.norm(reference._joint_diff(np.diff(qf, axis=0)),
                                            axis=1) / dt))
    w = _weights(s)

    def total(phi: np.ndarray, cfx: int) -> float:
        W = task.criterion_at(s, phi, cfx)[0]
        return float(np.sum(-np.log(W) * w))

    def rate(phi: np.ndarray, cfx: int) -> np.ndarray:
        q = task.ik(s, phi, cfx)
        return np.linalg.norm(reference._joint_diff(np.diff(q, axis=0)), axis=1) / dt

    coarse = reference.path_reference(task, s, dt, qdot_cap=cap, refine_step=None, ease=False,
                                      smooth_length=0.0)
    cf = coarse.cfx
    own = np.abs(reference._joint_diff(np.diff(task.ik(s, coarse.grid_phi, cf), axis=0)))
    rules = reference.band_rules(task, dt, MARGIN, w, cap, 1, 0.0, own=own)
    held = refine.held_points(task, s, coarse.grid_phi, cf, rules[0], math.radians(2.0))
    assert held.any()
    got = refine.refine_route(task, s, coarse.grid_phi, cf, *rules, step=math.radians(0.5),
                              tie_unit=math.radians(2.0), margin_between=MARGIN,
                              open_points=refine.windows(held))
    assert got is not None
    best = _fine_optimum(task, s, dt, cf, cap, math.radians(0.5))
    assert np.all(rate(got[0], cf) <= cap * (1 + 1e-5))
    assert total(coarse.grid_phi, cf) > best + 1e-3
    assert total(got[0], cf) <= best + 1e-9 * abs(best)
    ref = reference.path_reference(task, s, dt, qdot_cap=cap, ease=False, smooth_length=0.0)
    assert np.all(rate(ref.grid_phi, ref.cfx) <= cap * (1 + 1e-5))
    assert total(ref.grid_phi, ref.cfx) <= total(coarse.grid_phi, cf) + 1e-9
