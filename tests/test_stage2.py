"""Issue 20, paths on which no route keeps every axis within its speed at the programmed TCP
speed: the reference relaxes the axis speeds uniformly, by the smallest factor of
``reference.STAGE2_FACTORS`` with which a route exists, and takes the best route by W within
them (not the route with the fewest steps above the speeds, whatever it costs in U).

Checked on pieces of seeded random panels against a dynamic programme written here over every
pair of grid nodes (no band): the smallest relaxation any route needs (a bottleneck route) and
the best sum of node costs within the chosen factor.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from rapid_values import consecutive_piece

from rapidgen.fit import ladder, reference
from rapidgen.fit.task import Task
from rapidgen.robot import kinematics
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool

ROBOT = load_robot()
TOOL = default_tool()
G = reference.PATH_GRID


def _piece(seed: int, n: int = 10) -> tuple[Task, np.ndarray, np.ndarray]:
    """(task, s[n, 5], dt at v500) of n consecutive targets of seeded random panel ``seed``,
    from a seeded random start."""
    task, s, _, ds = consecutive_piece(seed, n)
    return task, s, ds / 0.5


def _nodes(task: Task, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q[8, N, G, 6], cost[8, N, G], slack[8, N, G, 6]) on the grid, from the task's own IK and
    criterion: cost = -log W times the arc-length weight (inf within the margin of a range
    end); slack = SLACK times the larger joint motion of one grid step up or down."""
    phis = -math.pi + 2 * math.pi * np.arange(G) / G
    n = s.shape[0]
    seg = np.concatenate([[0.0], np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1), [0.0]])
    w = 0.5 * (seg[:-1] + seg[1:])
    w = np.maximum(w / w.mean(), 1e-3)
    q = np.zeros((8, n, G, 6))
    cost = np.zeros((8, n, G))
    for b in range(8):
        W, _, qq = task.criterion_at(s[:, None, :], phis[None, :], b)
        q[b] = qq
        ok = kinematics.within_limits(ROBOT, qq, reference.HARD_MARGIN) & (W > 0)
        with np.errstate(divide="ignore"):
            cost[b] = np.where(ok, -np.log(np.where(ok, W, 1.0)) * w[:, None], np.inf)

    def wrap(d: np.ndarray) -> np.ndarray:
        return np.asarray((d + math.pi) % (2 * math.pi) - math.pi)

    up = np.abs(wrap(np.roll(q, -1, axis=2) - q))
    down = np.abs(wrap(q - np.roll(q, 1, axis=2)))
    return q, cost, reference.SLACK * np.fmax(up, down)


def _ratio(q: np.ndarray, slack: np.ndarray, dt: np.ndarray, i: int, b: int) -> np.ndarray:
    """[G from, G to]: the largest axis's (|dq| - slack) over its speed times dt, step i."""
    d = np.abs(q[b, i + 1][None, :, :] - q[b, i][:, None, :])
    d[..., 5] = np.minimum(d[..., 5], 2 * math.pi - d[..., 5])   # axis 6 modulo a turn
    lim = np.asarray(ROBOT.qd_max)[None, None, :] * dt[i]
    r = np.max((d - slack[b, i][:, None, :]) / lim, axis=-1)
    return np.asarray(np.where(np.isfinite(r), r, np.inf))


def _bottleneck(q: np.ndarray, cost: np.ndarray, slack: np.ndarray, dt: np.ndarray) -> float:
    """The smallest factor of the axis speeds with which some route links every point (over
    every branch and every pair of nodes)."""
    best = math.inf
    for b in range(8):
        V = np.where(np.isfinite(cost[b, 0]), -np.inf, np.inf)
        for i in range(dt.size):
            V = np.min(np.maximum(V[:, None], _ratio(q, slack, dt, i, b)), axis=0)
            V = np.where(np.isfinite(cost[b, i + 1]), V, np.inf)
        best = min(best, float(np.min(V)))
    return best


def _best_total(q: np.ndarray, cost: np.ndarray, slack: np.ndarray, dt: np.ndarray,
                factor: float) -> float:
    """The least sum of node costs of a route keeping every axis within ``factor`` times its
    speed (plus the slack), over every branch and every pair of nodes."""
    best = math.inf
    for b in range(8):
        V = cost[b, 0].copy()
        for i in range(dt.size):
            ok = _ratio(q, slack, dt, i, b) <= factor
            V = np.min(np.where(ok, V[:, None], np.inf), axis=0) + cost[b, i + 1]
        best = min(best, float(np.min(V)))
    return best


def _grid_index(phi: np.ndarray) -> np.ndarray:
    """The grid node of each phi (rad) of a grid route (unwrapped)."""
    return np.asarray(np.rint((phi + math.pi) / (2 * math.pi / G)).astype(int) % G)


@pytest.mark.parametrize("seed", [1, 2, 4])
def test_the_smallest_relaxation_with_a_route_and_the_best_route_within_it(seed: int) -> None:
    task, s, dt = _piece(seed)
    q, cost, slack = _nodes(task, s)
    need = _bottleneck(q, cost, slack, dt)
    assert math.isfinite(need) and need > 0
    # The programmed speed raised until a route needs 2.9x the axis speeds: 4x is the first
    # factor with a route, 2x has none.
    dt = dt * need / 2.9
    ref = reference.path_reference(task, s, dt, smooth_length=0.0, ease=False)
    assert not ref.speed_limited
    # 4x is the first factor with a route from point to point; the route keeps its factor
    # during the moves too (tests/test_between.py), which can need the next one.
    f = ref.speed_factor
    assert f in (4.0, 8.0)
    # The route is no better by W than the best within its factor from point to point (the
    # ladder adds 1e-6 per grid step turned), and equal to it where that route keeps the
    # factor during its moves as well.
    j = _grid_index(ref.grid_phi)
    got = float(np.sum(cost[ref.cfx, np.arange(s.shape[0]), j]))
    want = _best_total(q, cost, slack, dt, f)
    assert got >= want - 1e-4
    # Its steps: at most f times the axis speeds plus the slack, and the note counts the
    # steps above the speeds and the largest ratio, from the route's joints.
    r = np.array([_ratio(q, slack, dt, i, ref.cfx)[j[i], j[i + 1]] for i in range(dt.size)])
    assert np.all(r <= f + 1e-5)
    assert reference._moves_out(task, s, ref.phi, ref.cfx, reference.HARD_MARGIN).size == 0
    d = np.abs(np.diff(ref.q, axis=0))
    d[:, 5] = np.minimum(d[:, 5], 2 * math.pi - d[:, 5])
    over = np.max(d / (np.asarray(ROBOT.qd_max)[None, :] * dt[:, None]), axis=1)
    assert f"within {f:g}x their speeds (the smallest of 2x, 4x, 8x" in ref.speed_note
    assert f"at {int(np.sum(over > 1 + 1e-6))} of {dt.size} steps" in ref.speed_note
    assert f"at most {over.max():.2f}x" in ref.speed_note


@pytest.mark.parametrize("seed", [1, 3])
def test_a_route_within_the_speeds_is_kept_and_said_so(seed: int) -> None:
    task, s, dt = _piece(seed)
    q, cost, slack = _nodes(task, s)
    need = _bottleneck(q, cost, slack, dt)
    # Slow enough that the first stage finds a route within the axis speeds.
    dt = dt * max(need, 0.1) / 0.5
    ref = reference.path_reference(task, s, dt, smooth_length=0.0, ease=False)
    assert ref.speed_limited and ref.speed_factor is None and ref.speed_note == ""
    # The check the note used to come from agrees with the ladder's rule on that route.
    _, fast = reference._route_excess(task, s, ref.grid_phi, ref.cfx, dt, None,
                                      2 * math.pi / G)
    assert fast.size == 0
    want = _best_total(q, cost, slack, dt, 1.0)
    j = _grid_index(ref.grid_phi)
    assert float(np.sum(cost[ref.cfx, np.arange(s.shape[0]), j])) == pytest.approx(
        want, rel=1e-6, abs=1e-4)


def test_the_ladder_stops_at_the_first_column_no_route_reaches() -> None:
    rng = np.random.default_rng(3)
    cost = rng.uniform(0, 1, (2, 12, 9))
    cost[:, 7, :] = np.inf                      # column 7: no node, on either ladder
    offs = ladder.band(1)
    full = ladder.solve(cost, 12, offs)
    stop = ladder.solve(cost, 12, offs, stop_blocked=True)
    assert np.all(np.isinf(stop.total)) and np.array_equal(stop.blocked, full.blocked)
    assert np.array_equal(stop.blocked, [7, 7])
    cost[0, 7, 3] = 0.5                         # one ladder passes: both run to the end
    full = ladder.solve(cost, 12, offs)
    stop = ladder.solve(cost, 12, offs, stop_blocked=True)
    assert np.array_equal(full.total, stop.total) and np.array_equal(full.index, stop.index)


@pytest.mark.parametrize("seed", [2, 4])
def test_the_edges_taken_out_are_the_moves_that_leave_the_margin(seed: int) -> None:
    # A random route of phi steps up to 6 deg through a piece of a seeded panel: the edges a
    # step's check takes out, read at the route's own edge, are the steps whose move (s and
    # phi linear between the neighbours) leaves the margin.
    task, s, _ = _piece(seed)
    rng = np.random.default_rng(seed)
    step = 2 * math.pi / G
    offs = ladder.band(3)
    k = rng.integers(0, offs.size, s.shape[0] - 1)
    j0 = int(rng.integers(0, G))
    phi = -math.pi + step * (j0 + np.concatenate([[0], np.cumsum(offs[k])]))
    jn = np.mod(j0 + np.concatenate([[0], np.cumsum(offs[k])]), G)
    phis = -math.pi + step * np.arange(G)
    counts = []
    for cfx in range(8):
        out = set(reference._moves_out(task, s, phi, cfx, reference.HARD_MARGIN).tolist())
        got = {e for e in range(s.shape[0] - 1)
               if reference._move_bans(task, s, e, phis, offs, (cfx,),
                                       reference.HARD_MARGIN)[0, jn[e + 1], k[e]]}
        assert got == out
        # Independently: the joints at a quarter, half and three quarters of each move.
        for e in range(s.shape[0] - 1):
            u = np.array([0.25, 0.5, 0.75])
            q = task.ik(s[e][None] * (1 - u[:, None]) + s[e + 1][None] * u[:, None],
                        phi[e] * (1 - u) + phi[e + 1] * u, cfx)
            inside = kinematics.within_limits(ROBOT, q, reference.HARD_MARGIN).all()
            assert (e in out) == (not inside)
        counts.append(len(out))
    assert min(counts) > 0 and max(counts[:2]) < s.shape[0] - 1   # both kinds of step
