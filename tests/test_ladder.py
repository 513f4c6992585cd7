"""The ladder graph (rapidgen.fit.ladder) and the path-level reference built on it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rapidgen.errors import UserError
from rapidgen.fit import ladder, reference
from rapidgen.fit.task import Task, choose_task_frame
from rapidgen.paths.cardoor import car_door_path
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool


@pytest.mark.parametrize("periodic", [True, False])
@pytest.mark.parametrize("seed", range(6))
def test_dp_finds_the_brute_force_optimum_on_random_small_ladders(seed: int,
                                                                  periodic: bool) -> None:
    rng = np.random.default_rng(seed)
    N, G = 5, 5
    cost = rng.uniform(0.0, 1.0, size=(N, G))
    cost[rng.uniform(size=(N, G)) < 0.15] = np.inf           # some excluded nodes
    offs = ladder.band(1)
    allowed = rng.uniform(size=(N - 1, G, offs.size)) < 0.8  # some forbidden edges
    want, _ = ladder.brute_force(cost, offs, allowed, periodic=periodic)
    res = ladder.solve(cost[None], N, offs, edges=lambda i: allowed[i][None],
                       periodic=periodic)
    assert res.total[0] == pytest.approx(want) if math.isfinite(want) else \
        not math.isfinite(res.total[0])
    if math.isfinite(want):
        got = float(sum(cost[i, j] for i, j in enumerate(res.index[0])))
        assert got == pytest.approx(want)
        # The route only takes allowed steps.
        for i in range(1, N):
            k = list(offs).index(int(res.steps[0, i]))
            assert allowed[i - 1, res.index[0, i], k]
            assert (res.index[0, i - 1] + offs[k]) % G == res.index[0, i] or not periodic


def test_a_known_optimum_with_edge_costs_and_unwrapping() -> None:
    # One cheap node per column walking up by one each column, across the periodic seam.
    N, G = 6, 8
    cost = np.full((1, N, G), 5.0)
    for i in range(N):
        cost[0, i, (5 + i) % G] = 0.0
    offs = ladder.band(2)
    res = ladder.solve(cost, N, offs, edge_cost=0.01 * np.abs(offs))
    assert list(res.index[0]) == [5, 6, 7, 0, 1, 2]
    assert list(res.steps[0]) == [0, 1, 1, 1, 1, 1]           # unwrapped: +1 each column
    assert res.total[0] == pytest.approx(0.05)


def test_a_blocked_column_leaves_no_route_and_says_where() -> None:
    cost = np.zeros((2, 5, 4))
    cost[0, 3, :] = np.inf                                    # ladder 0: column 3 excluded
    res = ladder.solve(cost, 5, ladder.band(1))
    assert not math.isfinite(res.total[0]) and res.blocked[0] == 3
    assert res.total[1] == 0.0 and res.blocked[1] == -1


def test_at_a_fold_the_best_route_is_the_other_family_from_the_start() -> None:
    # Family A (node 2) is the cheaper one at the first columns but ends (a fold) at column 5;
    # family B (node 8) runs through. Crossing from A to B costs 6 steps through dear nodes,
    # so the optimum is B throughout: what following the first point's family cannot find.
    N, G = 10, 12
    cost = np.full((1, N, G), 3.0)
    cost[0, :5, 2] = 0.0
    cost[0, 5:, 2] = np.inf
    cost[0, :, 8] = 0.5
    offs = ladder.band(1)
    res = ladder.solve(cost, N, offs)
    assert list(res.index[0]) == [8] * N
    assert res.total[0] == pytest.approx(0.5 * N)
    # The same on a shorter piece that still holds the fold, against every route through it.
    want = _cheapest_band_route(cost[0, :6], offs)
    rng = np.random.default_rng(0)  # the enumeration agrees with ladder.brute_force where cheap
    small = np.where(rng.uniform(size=(4, 6)) < 0.2, np.inf, rng.uniform(size=(4, 6)))
    assert _cheapest_band_route(small, offs) == pytest.approx(ladder.brute_force(small, offs)[0])
    sub = ladder.solve(cost[:, :6], 6, offs)
    assert sub.total[0] == pytest.approx(want)


def _cheapest_band_route(cost: np.ndarray, offs: np.ndarray) -> float:
    """The cheapest periodic route through cost[N, G] by enumeration: every start node and
    every sequence of steps in ``offs``, G * K**(N - 1) routes. These are all the routes of
    finite cost (any other step is not an edge), so the minimum equals that of
    ``ladder.brute_force``, which tries all G**N node sequences (3 million for 6 x 12, 10 s)."""
    import itertools

    N, G = cost.shape
    best = math.inf
    for j0 in range(G):
        for steps in itertools.product(offs.tolist(), repeat=N - 1):
            route = (j0 + np.concatenate([[0], np.cumsum(steps)])) % G
            best = min(best, float(cost[np.arange(N), route].sum()))
    return best


def _door_task(n: int = 25) -> tuple[Task, np.ndarray, np.ndarray]:
    path = car_door_path(n_points=n)
    T = path.matrices()
    task = Task(robot=load_robot(), tool_T=default_tool().tframe,
                task_R=choose_task_frame(T[:, :3, :3]))
    s, _ = task.task_of_pose(T)
    s[:, 3] = np.unwrap(s[:, 3])
    dt = np.diff(np.asarray(path.t))
    return task, s, dt


def test_path_reference_is_deterministic_feasible_and_beats_every_constant_phi() -> None:
    task, s, dt = _door_task()
    a = reference.path_reference(task, s, dt)
    b = reference.path_reference(task, s, dt)
    np.testing.assert_array_equal(a.phi, b.phi)
    assert a.cfx == b.cfx
    q = task.ik(s, a.grid_phi, a.cfx)
    assert np.all(task.robot.q_min + reference.HARD_MARGIN - 1e-9 <= q)
    assert np.all(q <= task.robot.q_max - reference.HARD_MARGIN + 1e-9)
    # Its total cost on the grid is no more than that of any feasible constant grid phi on any
    # branch (a constant route is one of the routes the DP considers when its steps are
    # within the axis speeds, and phi constant is).
    phis = reference.phi_grid(reference.PATH_GRID)
    w = np.ones(s.shape[0])
    seg = np.concatenate([[0.0], np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1), [0.0]])
    w = 0.5 * (seg[:-1] + seg[1:])
    w = np.maximum(w / w.mean(), 1e-3)
    best = {o.cfx: o.total for o in a.branches}
    for cfx in range(8):
        W = task.criterion_at(s[:, None, :], phis[None, :], cfx)[0]
        qq = task.ik(s[:, None, :], phis[None, :], cfx)
        ok = task.within_limits(qq) & np.all(
            (qq >= task.robot.q_min + reference.HARD_MARGIN)
            & (qq <= task.robot.q_max - reference.HARD_MARGIN), axis=-1)
        with np.errstate(divide="ignore"):
            tot = np.where(ok.all(axis=0), (-np.log(np.where(ok, W, 1.0)) * w[:, None]).sum(0),
                           np.inf)
        assert best[cfx] <= tot.min() + 1e-6


def test_path_reference_refuses_an_unpaintable_path_naming_the_point_and_axis() -> None:
    task, s, dt = _door_task(9)
    s = s.copy()
    s[4, 0] += 2.5                                            # one point 2.5 m further out
    with pytest.raises(UserError) as exc:
        reference.path_reference(task, s, dt)
    assert "not paintable" in exc.value.message and "point 4" in exc.value.message
    ok, _ = reference.paintable(task, s)
    assert not ok


@pytest.mark.parametrize("seed", range(6))
def test_float_edge_costs_give_the_cheapest_route_counted_by_hand(seed: int) -> None:
    """Edges returned as costs (inf = not allowed): the DP total equals the cheapest route of
    an exhaustive enumeration that adds the same costs."""
    import itertools

    rng = np.random.default_rng(seed)
    N, G = 5, 4
    cost = rng.uniform(0.0, 3.0, (N, G))
    offs = ladder.band(1)
    ecost = rng.choice([0.0, 0.5, 5.0, np.inf], size=(N - 1, G, offs.size))

    res = ladder.solve(cost[None], N, offs, edges=lambda i: ecost[i][None], periodic=True)
    best = np.inf
    for route in itertools.product(range(G), repeat=N):
        total = float(cost[0, route[0]])
        for i in range(1, N):
            ks = [k for k, o in enumerate(offs) if (route[i - 1] + o) % G == route[i]]
            total += min((ecost[i - 1, route[i], k] for k in ks), default=np.inf)
            total += float(cost[i, route[i]])
        best = min(best, total)
    assert res.total[0] == pytest.approx(best) if math.isfinite(best) else not np.isfinite(
        res.total[0])


def test_a_joint_speed_cap_no_route_keeps_is_a_penalty_not_dropped() -> None:
    """A cap far below what the path needs: the reference still exists, says at how many steps
    it exceeds the cap, and turns the arm no faster than the uncapped reference does."""
    task, s, dt = _door_task()
    free = reference.path_reference(task, s, dt)
    q_free = task.ik(s, free.grid_phi, free.cfx)
    # Axis 6 by the shorter way round, as the reference measures a step.
    def rate_of(q: np.ndarray) -> np.ndarray:
        return np.asarray(np.linalg.norm(reference._joint_diff(np.diff(q, axis=0)), axis=1) / dt)

    peak_free = float(np.max(rate_of(q_free)))
    capped = reference.path_reference(task, s, dt, qdot_cap=0.05 * peak_free)
    assert capped.speed_limited and capped.qdot_cap == pytest.approx(0.05 * peak_free)
    assert "exceeds it at" in capped.speed_note
    assert float(np.max(rate_of(task.ik(s, capped.grid_phi, capped.cfx)))) <= peak_free * (
        1 + 1e-9)
    # A cap the uncapped route keeps changes nothing.
    same = reference.path_reference(task, s, dt, qdot_cap=2.0 * peak_free)
    np.testing.assert_array_equal(same.grid_phi, free.grid_phi)
    assert same.speed_note == ""
