"""The reference's route chosen with its corners in view: a programme over pairs of nodes.

The ladder of :func:`rapidgen.fit.reference.path_reference` is first order: an edge sees two
points, so it can keep each step's joint motion within the axis speeds but not the corner the
controller blends at each point, which needs three (issue 20: the z10 corners of the fitted
programs at 1.1-1.5x an axis's acceleration where the best baseline's are 0.2-0.9, and a local
easing after the ladder relieved one corner by loading its neighbours). This pass chooses the
route again in a narrow band about the smoothed ladder route (the grid and band of
:mod:`rapidgen.fit.refine`), by a dynamic programme whose state is a pair of neighbouring nodes,
so that every corner is priced exactly as the controller model takes it.

What makes the controller slow (rapidgen.controller.motion): over a corner's blend window the
joint velocity changes from one segment's to the next one's; where that needs more than an
axis's acceleration, the planner lowers the path speed so that it fits, and since the velocity
change scales with the speed and the window with its inverse, the acceleration scales with its
square: the corner is passed at ``1 / sqrt(L)`` of the programmed speed, ``L`` the largest
acceleration over its limit (:func:`rapidgen.fit.reference.corner_accelerations`); on a step
where an axis needs ``u`` times its speed, at ``1 / u``. The route's cost is its -log W (the
ladder's node cost) plus :data:`SPEED_LOSS_COST` times the speed the controller loses, the sum
over corners and steps of ``1 - 1/sqrt(L)`` and ``1 - 1/u`` where above 1, at the programmed
speed and at :data:`rapidgen.fit.reference.EASE_SPEED_FACTOR` times it (a program run faster
than planned), and on the first and last step the share of the step that the ramp from and to
standstill runs longer than the TCP's own, where an axis's acceleration holds it
(:func:`ramp_loss`). Its rules are the easing's (:func:`rapidgen.fit.reference.ease_corners`): every
node within the axis margin and within ``EASE_U_COST`` of the given route's U at that point,
no step's joint speed norm above the cap or an axis's motion above its allowance unless the
given route's was, and every move between neighbours in margin half way (the controller moves
linearly), or, given the path reference's move check (``moves``), keeping during each move
the rules its grid route keeps (else the path reference puts grid points back there, kinks
the controller slows for). The given route keeps every rule, so a route always exists.

Units: s (m, rad), phi (rad, continuous), q (rad), dt (s), joint speeds rad/s.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rapidgen.fit import refine
from rapidgen.fit.task import Task
from rapidgen.robot import kinematics

FloatArray = NDArray[np.float64]

#: Cost (in units of the node cost -log W) of the whole programmed speed lost at one corner or
#: step: a share f of the speed lost at one point costs as much as the share f of W lost at
#: one point (-log(1 - f) ~ f), the neutral exchange. Measured (issue 20, fifth round): at
#: 100 (the speed first within the per-point U budget, as the easing it replaces) panel 2's
#: worst target fell from 0.970 to 0.967 of the optimum's; at 1 it stays at 0.970 and the
#: speed misses it fixes at 100 stay fixed except panel 3021 at v1000.
SPEED_LOSS_COST = 1.0
#: Points each way of a corner or step the controller slows for on the given route where the
#: route may leave it: a corner is three points, and relieving it moves its neighbours'
#: corners, so two. Measured (issue 20, fifth round): leaving it everywhere (None) relieved
#: more (panels 36, 3013, 4022 held v1000 as the best baseline does, 36 v500 too), but
#: re-chose routes the controller holds on the finer grid for W: panel 25's worst target fell
#: from 0.973 to 0.967 of the optimum's, and ``rapidgen optimize --online`` of
#: examples/own_path/SidePanel.mod was refused (its stop ramp 1.48 mm below 95 % against
#: the input's 1.40).
REACH: int | None = 2
#: Steps of the path whose edges are computed at once (bounds the memory on a long path).
BLOCK = 128

#: ``moves(lo, hi, ph[hi - lo + 1, G], q[hi - lo + 1, G, 6], cand[hi - lo, G, G])`` ->
#: ok[hi - lo, G, G]: whether the move of step e (lo <= e < hi) from node a at e to node b at
#: e + 1 (rotations ph, rad, joints q, rad) keeps the rules the route must keep during its
#: moves (the path reference's check at the quarters of each move,
#: :func:`rapidgen.fit.reference.edge_move_check`), computed where ``cand`` (False elsewhere).
MoveCheck = Callable[[int, int, FloatArray, FloatArray, NDArray[np.bool_]], NDArray[np.bool_]]


@dataclass(frozen=True)
class CornerRules:
    """What the programme takes from the path reference (which imports this module, so this
    one may not import it): ``node_cost(q[..., 6])`` -> -log W (inf outside the axis margin),
    ``joint_diff(d[..., 6])`` the joint differences as the reference measures them (axis 6
    the shorter way round), ``factors`` the speeds (times the programmed one) the slowdown is
    priced at, ``u_cost`` the share of U at a point the route may lose against the given
    route, ``radius`` (m) the zone, ``limit_share`` the share of the axis limits the
    controller plans with."""

    node_cost: Callable[[FloatArray], FloatArray]
    joint_diff: Callable[[FloatArray], FloatArray]
    factors: tuple[float, ...]
    u_cost: float
    radius: float
    limit_share: float


def speed_loss(ratio: FloatArray, power: float) -> FloatArray:
    """The share of the programmed speed the controller loses where a limit is exceeded by
    ``ratio`` (the load over the limit): ``1 - ratio ** -power`` above 1, else 0. ``power``
    1 for an axis speed (the path speed scales with it), 1/2 for a corner's acceleration (it
    scales with the square of the path speed)."""
    r = np.maximum(np.nan_to_num(np.asarray(ratio, dtype=float), nan=np.inf), 1.0)
    return np.asarray(1.0 - r ** -power, dtype=float)


def ramp_loss(dq: FloatArray, ds: float, speed: float, acc_max: FloatArray, tcp_acc: float,
              factors: tuple[float, ...]) -> FloatArray:
    """The speed lost on a step of ``ds`` (m) from or to standstill with joint motion
    ``dq[..., 6]`` (rad) at the programmed ``speed`` (m/s) times each of ``factors``: the ramp
    runs at a = min(``tcp_acc``, min_i acc_max_i ds / |dq_i|) (m/s^2), over (f v)^2 / (2 a) of
    path; the part beyond the TCP's own ramp, over ds, is the share of the step the axes make
    slower than the TCP alone would (a step held at its whole speed loses 0)."""
    with np.errstate(divide="ignore"):
        a = np.min(acc_max * ds / np.maximum(np.abs(dq), 1e-12), axis=-1)
    a = np.minimum(a, tcp_acc) if np.isfinite(tcp_acc) else a
    extra = 0.5 * (1.0 / np.maximum(a, 1e-9) - (1.0 / tcp_acc if np.isfinite(tcp_acc) else 0.0))
    return np.asarray(sum((f * speed) ** 2 * extra / max(ds, 1e-9) for f in factors),
                      dtype=float)


def corner_ratio(v_in: FloatArray, v_out: FloatArray, window: FloatArray, acc_max: FloatArray
                 ) -> FloatArray:
    """The largest axis acceleration over its limit of corners whose joint velocity changes
    from ``v_in[..., 6]`` to ``v_out[..., 6]`` (rad/s) over a blend window of ``window`` (s,
    broadcast against the leading axes), ``acc_max[6]`` (rad/s^2) the limits."""
    a = np.abs(v_out - v_in) / (np.asarray(window)[..., None] * acc_max)
    return np.asarray(np.max(a, axis=-1), dtype=float)


def corner_route(task: Task, s: FloatArray, phi: FloatArray, cfx: int, dt: FloatArray,
                 margin: float, weights: FloatArray, rules: CornerRules,
                 cap: float | None = None, allow: FloatArray | None = None, *,
                 step: float = refine.REFINE_STEP,
                 half_width: float = refine.REFINE_HALF_WIDTH,
                 loss_cost: float = SPEED_LOSS_COST, reach: int | None = REACH,
                 moves: MoveCheck | None = None) -> FloatArray:
    """The route phi[N] (rad, continuous) on branch cfx through s[N, 5] (m, rad) chosen again
    within +-``half_width`` (rad) of ``phi`` on a grid of ``step`` (rad) with the controller's
    corners in view (module docstring). ``dt[N - 1]`` (s): the time between neighbours at the
    programmed speed; ``margin`` (rad): the axis margin; ``weights[N]``: the node cost's
    arc-length weights; ``rules``: the node cost, the pricing speeds, the U budget and the
    zone (:class:`CornerRules`); ``cap`` (rad/s) the joint-speed-norm cap; ``allow[N - 1, 6]``
    (rad) the per-axis motion allowance (both: not above them unless ``phi``'s step was);
    ``loss_cost``: the price of the speed lost (:data:`SPEED_LOSS_COST`); ``reach``: how many
    points each way of a corner or step the controller slows for on the given route the
    route may leave it (None: everywhere, :data:`REACH`); ``moves``: the rules every move
    keeps during it (:data:`MoveCheck`; None: only the margin, half way)."""
    s = np.asarray(s, dtype=float)
    phi = np.asarray(phi, dtype=float)
    n = s.shape[0]
    if n < 3:
        return phi.copy()
    factors, u_cost, radius, jd = rules.factors, rules.u_cost, rules.radius, rules.joint_diff
    dt = np.asarray(dt, dtype=float).reshape(-1)
    h = max(1, round(half_width / step))
    offs = step * np.arange(-h, h + 1)
    G = offs.size
    c0 = h                                                   # the given route's node
    ph = phi[:, None] + offs[None, :]                        # [N, G]
    q = task.ik(s[:, None, :], ph, cfx)                      # [N, G, 6]
    q_in = q[:, c0]
    node = np.asarray(rules.node_cost(q), dtype=float)
    U = task.manipulability(np.nan_to_num(q))
    node = np.where((1.0 - u_cost) * U[:, c0:c0 + 1] <= U, node, np.inf)
    node = node * np.asarray(weights, dtype=float)[:, None]
    node[:, c0] = np.where(np.isfinite(node[:, c0]), node[:, c0], 0.0)

    robot = task.robot
    qd = np.asarray(robot.qd_max, dtype=float) * rules.limit_share
    acc = np.asarray(robot.qdd_max, dtype=float) * rules.limit_share
    seg = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    r = np.minimum(radius, 0.5 * np.minimum(seg[:-1], seg[1:]))
    v = np.maximum(seg / dt, 1e-9)
    window = np.maximum(r / v[:-1] + r / v[1:], 1e-6)        # [N - 2] at the programmed speed
    # Only where the controller slows on the given route (a corner or a step priced above 0)
    # and ``reach`` points each way may the route leave it (None: everywhere).
    c_loss, s_loss = route_speed_loss(task, s, q_in, dt, rules)
    hot = np.zeros(n, dtype=bool)
    hot[1:-1] |= c_loss > 0
    hot[:-1] |= s_loss > 0
    hot[1:] |= s_loss > 0
    if reach is not None:
        for _ in range(reach):
            hot[1:] |= hot[:-1].copy()
            hot[:-1] |= hot[1:].copy()
        node[~hot] = np.where(np.arange(G)[None, :] == c0, node[~hot], np.inf)

    dq_in = np.abs(jd(np.diff(q_in, axis=0)))       # [N - 1, 6]
    rate_in = np.linalg.norm(dq_in, axis=-1) / dt
    own = None if allow is None else np.maximum(np.asarray(allow, dtype=float), dq_in)

    tcp_acc = float(robot.tcp_acc_max) * rules.limit_share

    def steps(lo: int, hi: int) -> tuple[FloatArray, FloatArray]:
        """Steps lo..hi - 1 [m, G(from), G(to)]: the joint velocities (rad/s, [..., 6]) and
        the edge costs (the speed lost, inf not allowed)."""
        dq = jd(q[lo + 1:hi + 1, None, :, :] - q[lo:hi, :, None, :])
        d = dt[lo:hi, None, None]
        ok = np.isfinite(dq).all(axis=-1)
        dq = np.nan_to_num(dq, nan=np.pi)
        if own is not None:
            ok &= np.all(np.abs(dq) <= own[lo:hi, None, None, :] * (1 + 1e-9), axis=-1)
        if cap is not None:
            rate = np.linalg.norm(dq, axis=-1) / d
            ok &= rate <= np.maximum(cap, rate_in[lo:hi])[:, None, None] * (1 + 1e-9)
        if moves is not None:
            # (only the edges a route can use: both nodes open, the other rules kept)
            live = np.isfinite(node[lo:hi])[:, :, None] & np.isfinite(node[lo + 1:hi + 1])[:, None]
            ok &= moves(lo, hi, ph[lo:hi + 1], q[lo:hi + 1], ok & live)
        else:
            # Half way between neighbours (s and phi linear, as the controller moves) in margin.
            s_mid = 0.5 * (s[lo:hi] + s[lo + 1:hi + 1])
            ph_mid = 0.5 * (ph[lo:hi, :, None] + ph[lo + 1:hi + 1, None, :])
            q_mid = task.ik(s_mid[:, None, None, :], ph_mid, cfx)
            ok &= kinematics.within_limits(robot, q_mid, margin)
        ok[:, c0, c0] = True
        vel = dq / d[..., None]
        u_ratio = np.max(np.abs(vel) / qd, axis=-1)
        pen = np.zeros(u_ratio.shape)
        for f in factors:
            pen += speed_loss(f * u_ratio, 1.0)
        for e in {0, n - 2} & set(range(lo, hi)):
            # The first and last step: the controller ramps from and to standstill there,
            # at the TCP's acceleration unless an axis's (|dq_i / ds| a <= qdd_i) is less.
            pen[e - lo] += ramp_loss(np.abs(dq[e - lo]), seg[e], v[e], acc, tcp_acc, factors)
            # No axis further than on the given route's step: its ramp is no longer.
            ok[e - lo] &= np.all(np.abs(dq[e - lo]) <= dq_in[e] * (1 + 1e-9) + 1e-12, axis=-1)
            ok[e - lo, c0, c0] = True
        return vel, np.where(ok, loss_cost * pen, np.inf)

    block: dict[str, object] = {"lo": 0, "hi": 0}

    def step_at(i: int) -> tuple[FloatArray, FloatArray]:
        if not (int(block["lo"]) <= i < int(block["hi"])):   # type: ignore[call-overload]
            hi = min(i + BLOCK, n - 1)
            vel_b, edge_b = steps(i, hi)
            block.update(lo=i, hi=hi, vel=vel_b, edge=edge_b)
        j = i - int(block["lo"])   # type: ignore[call-overload]
        return np.asarray(block["vel"])[j], np.asarray(block["edge"])[j]

    # V[a, b]: the best cost of a route through node a at i - 1 and b at i.
    vel_prev, edge0 = step_at(0)
    V = node[0][:, None] + edge0 + node[1][None, :]
    back = np.zeros((n - 2, G, G), dtype=np.int16)
    for i in range(1, n - 1):
        # The corner at i of the route a -> b -> c: velocity vel_prev[a, b] in, vel[b, c] out.
        vel, edge_i = step_at(i)
        ratio = corner_ratio(vel_prev[:, :, None, :], vel[None, :, :, :], window[i - 1], acc)
        pen = sum(speed_loss(f * f * ratio, 0.5) for f in factors)
        cand = V[:, :, None] + loss_cost * pen
        k = np.argmin(cand, axis=0)                       # [Gb, Gc]
        best = np.take_along_axis(cand, k[None], axis=0)[0]
        V = best + edge_i + node[i + 1][None, :]
        back[i - 1] = k
        vel_prev = vel
    flat = int(np.argmin(V))
    b, c = divmod(flat, G)
    if not np.isfinite(V[b, c]):
        return phi.copy()
    idx = np.zeros(n, dtype=np.int64)
    idx[n - 1], idx[n - 2] = c, b
    for i in range(n - 2, 0, -1):
        idx[i - 1] = int(back[i - 1][idx[i], idx[i + 1]])
    return np.asarray(ph[np.arange(n), idx], dtype=float)


def route_speed_loss(task: Task, s: FloatArray, q: FloatArray, dt: FloatArray,
                     rules: CornerRules) -> tuple[FloatArray, FloatArray]:
    """(per inner point [N - 2], per step [N - 1]) the share of the programmed speed the
    controller model loses at the corners and steps of a route q[N, 6] (rad) through s[N, 5]
    (m, rad), dt[N - 1] (s) apart at the programmed speed, summed over ``rules.factors``:
    what :func:`corner_route` prices, route by route (the ramps left out)."""
    robot = task.robot
    qd = np.asarray(robot.qd_max, dtype=float) * rules.limit_share
    acc = np.asarray(robot.qdd_max, dtype=float) * rules.limit_share
    seg = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    r = np.minimum(rules.radius, 0.5 * np.minimum(seg[:-1], seg[1:]))
    v = np.maximum(seg / dt, 1e-9)
    window = np.maximum(r / v[:-1] + r / v[1:], 1e-6)
    vel = rules.joint_diff(np.diff(q, axis=0)) / dt[:, None]
    a = corner_ratio(vel[:-1], vel[1:], window, acc)
    u = np.max(np.abs(vel) / qd, axis=1)
    corner = np.zeros(a.shape)
    steps = np.zeros(u.shape)
    for f in rules.factors:
        corner += speed_loss(f * f * a, 0.5)
        steps += speed_loss(f * u, 1.0)
    return corner, steps
