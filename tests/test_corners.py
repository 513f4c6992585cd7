"""Issue 20, the programmed speed held at the corners: the path reference's programme over
pairs of nodes (rapidgen.fit.corners), checked on seeded random routes against an enumeration
of every route of a small band with the cost written here from the controller's corner blends
(rapidgen.fit.reference.corner_accelerations) and axis speeds, and against the controller
model's own log (rapidgen.sim.cycle at v1000, zone z10)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from numpy.typing import NDArray
from rapid_values import (
    assert_kept_within,
    jagged_reference,
    jagged_rules,
    panel_piece,
    route_slow_share,
)

from rapidgen.controller.motion import Limits
from rapidgen.fit import corners, reference
from rapidgen.fit.task import Task
from rapidgen.robot import kinematics
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool

ROBOT = load_robot("irb140")
TOOL = default_tool()
MARGIN = reference.HARD_MARGIN


def _slowdown(s: np.ndarray, q: np.ndarray, dt: np.ndarray, per_point: bool = False
              ) -> NDArray[np.float64]:
    """The controller's speed lost over routes q[..., N, 6] (rad) at the programmed speed (dt
    s between neighbours) and twice it, written from the controller model's limits: at a
    corner 1 - 1/sqrt(L), L the z10 blend's largest axis acceleration over its limit (the
    joint velocity change over r before and after the corner, r cut to half the shorter
    neighbour; it scales with the square of the speed), on a step 1 - 1/u, u the largest axis
    speed over its limit. ``per_point``: (per corner [..., N - 2], per step [..., N - 1])."""
    lim = Limits.of(ROBOT)
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    d = np.diff(q, axis=-2)
    d[..., 5] = (d[..., 5] + np.pi) % (2 * np.pi) - np.pi        # axis 6 the shorter way
    vel = d / dt[:, None]
    r = np.minimum(0.010, 0.5 * np.minimum(ds[:-1], ds[1:]))
    window = r / (ds[:-1] / dt[:-1]) + r / (ds[1:] / dt[1:])
    acc = np.abs(np.diff(vel, axis=-2)) / window[:, None] / (lim.qdd_max * lim.margin)
    u = np.abs(vel) / (lim.qd_max * lim.margin)
    corner = np.zeros(acc.shape[:-1])
    step = np.zeros(u.shape[:-1])
    for f in (1.0, 2.0):
        L = np.max(acc, axis=-1) * f * f
        corner += np.where(L > 1, 1 - 1 / np.sqrt(np.maximum(L, 1)), 0.0)
        uu = np.max(u, axis=-1) * f
        step += np.where(uu > 1, 1 - 1 / np.maximum(uu, 1), 0.0)
    if per_point:
        return corner, step  # type: ignore[return-value]
    return np.asarray(np.sum(corner, axis=-1) + np.sum(step, axis=-1), dtype=float)


def _objectives(task: Task, s: np.ndarray, phi_in: np.ndarray, offs: np.ndarray, cfx: int,
                dt: np.ndarray, cap: float, allow: np.ndarray, routes: np.ndarray,
                loss_cost: float, reach: int | None) -> NDArray[np.float64]:
    """The programme's objective of routes (rows of ``routes[R, N]``: the offset index per
    point, phi = phi_in + offs[index]), written here: -log W at every node plus
    ``loss_cost`` times the slowdown; inf where a rule is broken (a node out of margin or
    below 99 % of the given route's U, a step above the cap or an axis's allowance beyond
    the given route's, a move out of margin half way), the given route's own steps allowed."""
    n, G = s.shape[0], offs.size
    c0 = G // 2
    q_all = task.ik(s[:, None, :], phi_in[:, None] + offs[None, :], cfx)       # [N, G, 6]
    rows = np.arange(n)
    q = q_all[rows[None, :], routes]                                           # [R, N, 6]
    cost, _ = reference._node_cost(task, q, MARGIN)
    d = np.abs(reference._joint_diff(np.diff(q, axis=1)))
    d_in = np.abs(reference._joint_diff(np.diff(q_all[:, c0], axis=0)))
    U = task.manipulability(q)
    U_in = task.manipulability(q_all[:, c0])
    bad = ~np.isfinite(cost).all(axis=1)
    bad |= np.any((1 - reference.EASE_U_COST) * U_in * (1 - 1e-12) > U, axis=1)
    # Only within ``reach`` points of a corner or step the given route is slowed at may it
    # move (None: anywhere).
    c_in, s_in = _slowdown(s, q_all[:, c0], dt, per_point=True)
    hot = np.zeros(n, dtype=bool)
    hot[1:-1] |= c_in > 0
    hot[:-1] |= s_in > 0
    hot[1:] |= s_in > 0
    # The ramps from and to standstill on the first and last step: at the TCP's acceleration
    # unless an axis's (qdd_i ds / |dq_i|) is less.
    lim = Limits.of(ROBOT)
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    tcp = lim.tcp_acc_max * lim.margin

    def ramp(dq: np.ndarray, e: int) -> np.ndarray:
        a = np.min(lim.qdd_max * lim.margin * ds[e] / np.maximum(dq, 1e-12), axis=-1)
        return np.minimum(a, tcp)

    if reach is not None:
        near = np.array([hot[max(i - reach, 0):i + reach + 1].any() for i in range(n)])
        bad |= np.any(~near[None, :] & (routes != c0), axis=1)
    # The first and last step: no axis further than on the given route's; the share of the
    # step the ramp runs beyond the TCP's own ramp, at the programmed speed and twice it, is
    # speed lost.
    ramp_cost = np.zeros(routes.shape[0])
    for e in (0, n - 2):
        a = ramp(d[:, e], e)
        ends = np.all(d[:, e] <= d_in[e] * (1 + 1e-9) + 1e-12, axis=-1)
        bad |= ~ends & ~((routes[:, e] == c0) & (routes[:, e + 1] == c0))
        v = ds[e] / dt[e]
        ramp_cost += sum((f * v) ** 2 for f in (1.0, 2.0)) * 0.5 * (1 / a - 1 / tcp) / ds[e]
    rate, rate_in = np.linalg.norm(d, axis=-1) / dt, np.linalg.norm(d_in, axis=-1) / dt
    ok = (rate <= np.maximum(cap, rate_in) * (1 + 1e-9)) & np.all(
        d <= np.maximum(allow, d_in) * (1 + 1e-9), axis=-1)
    ph = phi_in[:, None] + offs[None, :]
    mid_phi = 0.5 * (ph[:-1, :, None] + ph[1:, None, :])                      # [N-1, G, G]
    mid = task.ik(0.5 * (s[:-1] + s[1:])[:, None, None, :], mid_phi, cfx)
    mid_ok = kinematics.within_limits(ROBOT, mid, MARGIN)
    ok &= mid_ok[rows[None, :-1], routes[:, :-1], routes[:, 1:]]
    same = (routes[:, :-1] == c0) & (routes[:, 1:] == c0)
    bad |= ~np.all(ok | same, axis=1)
    total = np.sum(np.where(np.isfinite(cost), cost, 0.0), axis=1)
    total = total + loss_cost * (_slowdown(s, q, dt) + ramp_cost)
    return np.asarray(np.where(bad, np.inf, total), dtype=float)


@pytest.mark.parametrize(("seed", "loss_cost", "reach", "n", "h"),
                         [(21, corners.SPEED_LOSS_COST, corners.REACH, 6, 2),
                          (9, 100.0, None, 9, 1)])
def test_the_programme_finds_the_best_route_of_its_band(seed: int, loss_cost: float,
                                                        reach: int | None, n: int, h: int
                                                        ) -> None:
    """Every route of a (2 h + 1)-node band over n points enumerated: the programme's route
    is the cheapest by the objective written here (at the default price of the speed lost
    and reach, and at 100 times the price free everywhere, where the route must leave the
    given one)."""
    task, s = panel_piece(seed, n, 1)
    phi, cfx = jagged_reference(task, s, seed)
    dt, _, d0, cap, allow = jagged_rules(task, s, phi, cfx, 1.0)   # v1000
    if reach is None:
        # Looser rules: room to leave the given route.
        cap, allow = 4 * cap, 2 * np.max(d0, axis=0)[None, :].repeat(d0.shape[0], axis=0)
    step, half = math.radians(1.0), math.radians(float(h))
    got = corners.corner_route(task, s, phi, cfx, dt, MARGIN, np.ones(n),
                               reference.corner_rules(task, MARGIN), cap, allow,
                               step=step, half_width=half, loss_cost=loss_cost, reach=reach)
    offs = step * np.arange(-h, h + 1)
    routes = np.array(list(itertools.product(range(2 * h + 1), repeat=n)))
    costs = _objectives(task, s, phi, offs, cfx, dt, cap, allow, routes, loss_cost, reach)
    best = int(np.argmin(costs))
    assert math.isfinite(costs[best])
    pick = np.rint((got - phi) / step).astype(np.int64) + h
    np.testing.assert_allclose(got, phi + offs[pick], atol=1e-12)
    mine = _objectives(task, s, phi, offs, cfx, dt, cap, allow, pick[None, :],
                       loss_cost, reach)[0]
    assert mine == pytest.approx(costs[best], rel=1e-7, abs=1e-7)
    given = costs[np.flatnonzero(np.all(routes == h, axis=1))[0]]
    assert costs[best] <= given
    if loss_cost > corners.SPEED_LOSS_COST:
        # Not the given route: the noise leaves corners the band can soften.
        assert costs[best] < given


@pytest.mark.parametrize("seed", [9, 21])
def test_the_route_keeps_every_rule_and_loses_less_speed(seed: int) -> None:
    task, s = panel_piece(seed, 30, 3)
    phi, cfx = jagged_reference(task, s, seed)
    dt, q0, _, cap, allow = jagged_rules(task, s, phi, cfx, 0.5)   # v500 (priced at v1000 too)
    rules = reference.corner_rules(task, MARGIN)
    out = corners.corner_route(task, s, phi, cfx, dt, MARGIN, np.ones(s.shape[0]), rules, cap,
                               allow)
    q1 = task.ik(s, out, cfx)
    assert _slowdown(s, q0, dt) > 0.5  # the noise makes corners the controller slows for
    assert _slowdown(s, q1, dt) < _slowdown(s, q0, dt)
    assert np.all(np.abs(out - phi) <= corners.refine.REFINE_HALF_WIDTH + 1e-12)
    assert_kept_within(task, q0, q1, dt, cap, allow, MARGIN)
    # What the programme prices is what the function that reports it says.
    c, st = corners.route_speed_loss(task, s, q1, dt, rules)
    assert float(np.sum(c) + np.sum(st)) == pytest.approx(_slowdown(s, q1, dt), rel=1e-9)


def test_pricing_changes_a_route_only_where_the_controller_slows() -> None:
    """At 20 mm/s no corner or step needs more than the axes give: the priced route is the
    unpriced one (W's best of the band under the rules); at v1000 it is not."""
    task, s = panel_piece(9, 30, 3)
    phi, cfx = jagged_reference(task, s, 9)
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    w = np.ones(s.shape[0])
    rules = reference.corner_rules(task, MARGIN)
    for v, differs in ((0.02, False), (1.0, True)):
        dt = ds / v
        free = corners.corner_route(task, s, phi, cfx, dt, MARGIN, w, rules, loss_cost=0.0)
        priced = corners.corner_route(task, s, phi, cfx, dt, MARGIN, w, rules)
        slow = _slowdown(s, task.ik(s, free, cfx), dt)
        assert (slow > 0.0) == differs
        assert (not np.allclose(free, priced)) == differs
        if differs:
            assert _slowdown(s, task.ik(s, priced, cfx), dt) < slow


def test_the_route_is_slow_on_less_of_the_path_in_the_controller_model() -> None:
    """The controller model's log at v1000 z10 (its own planner, not the programme's
    arithmetic): the route chosen with its corners below 95 % of the speed on less of the
    path."""
    task, s = panel_piece(9, 30, 3)
    phi, cfx = jagged_reference(task, s, 5)
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    out = corners.corner_route(task, s, phi, cfx, ds / 0.5, MARGIN, np.ones(s.shape[0]),
                               reference.corner_rules(task, MARGIN))
    share = [route_slow_share(task, s, p, cfx, ROBOT, TOOL.tframe) for p in (phi, out)]
    assert math.isfinite(share[0]) and share[1] < share[0]
