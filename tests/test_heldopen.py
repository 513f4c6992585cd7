"""Issue 20, sixth round: the reference's refinement keeps the rules during the moves, and its
band follows the route where the band's edge holds it.

The 0.5-deg refinement (rapidgen.fit.refine.refine_route) prices each move at 1/4, 1/2 and 3/4
of the way (reference._move_price, the rounds' rule): a refined route turns no axis beyond
1 / HELD_SHARE of its speed, and the joint speed norm not beyond the cap, on any quarter of a
move, where the coarse route keeps that. Checked against the moves computed here: the TCP
linear and the orientation along the geodesic (slerp, scipy) between neighbours, the arm's
closed-form IK.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from rapid_values import consecutive_piece
from scipy.spatial.transform import Rotation

from rapidgen.fit import reference, refine
from rapidgen.fit.task import Task
from rapidgen.robot import kinematics
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool

ROBOT = load_robot()
TOOL = default_tool()
QD = np.asarray(ROBOT.qd_max, dtype=float)
QUARTERS = np.array([0.0, 0.25, 0.5, 0.75, 1.0])


def _piece(seed: int, n: int, faster: float) -> tuple[Task, np.ndarray, np.ndarray]:
    """(task, s[n, 5], dt[n - 1] at ``faster`` times v500) of n consecutive targets of seeded
    random panel ``seed`` from a seeded random start."""
    task, s, _, ds = consecutive_piece(seed, n)
    return task, s, ds / (0.5 * faster)


def _moves(task: Task, s: np.ndarray, phi: np.ndarray, cfx: int) -> np.ndarray:
    """Joints (rad) [N - 1, 5, 6] at 0, 1/4, 1/2, 3/4, 1 of each move between neighbouring
    poses (s, phi): the TCP linear, the orientation slerped (scipy), branch cfx."""
    Ta, Tb = task.pose(s[:-1], phi[:-1]), task.pose(s[1:], phi[1:])
    Ra, Rb = Rotation.from_matrix(Ta[:, :3, :3]), Rotation.from_matrix(Tb[:, :3, :3])
    rel = (Ra.inv() * Rb).as_rotvec()
    M = np.zeros((s.shape[0] - 1, QUARTERS.size, 4, 4))
    for k, u in enumerate(QUARTERS):
        M[:, k, :3, :3] = (Ra * Rotation.from_rotvec(u * rel)).as_matrix()
        M[:, k, :3, 3] = (1 - u) * Ta[:, :3, 3] + u * Tb[:, :3, 3]
    M[..., 3, 3] = 1.0
    return np.asarray(kinematics.ik(ROBOT, M @ np.linalg.inv(TOOL.tframe))[..., cfx, :])


def _sub(q: np.ndarray) -> np.ndarray:
    """|joint motion| (rad) of the quarters of moves q[..., 5, 6] (axis 6 modulo a turn)."""
    d = np.abs(np.diff(q, axis=-2))
    d[..., 5] = np.minimum(d[..., 5], 2 * math.pi - d[..., 5])
    return d


def _speed_ratio(q: np.ndarray, dt: np.ndarray) -> np.ndarray:
    """Per move of q[N - 1, 5, 6]: its largest quarter's axis motion over what the axis speed
    allows in a quarter of dt[N - 1] (s)."""
    return np.asarray(np.max(_sub(q) / (QD * dt[:, None, None] / 4), axis=(1, 2)))


def _peak(q: np.ndarray, dt: np.ndarray) -> float:
    """The largest joint speed norm (rad/s) over the quarters of moves q[N - 1, 5, 6]."""
    return float(np.max(np.linalg.norm(_sub(q), axis=-1) / (dt[:, None] / 4)))


def _refined(task: Task, s: np.ndarray, dt: np.ndarray, during: bool, cap: bool
             ) -> tuple[np.ndarray, np.ndarray, int, float]:
    """(coarse route, refined route, cfx, cap rad/s): the 2-deg route of the reference refined
    everywhere in the +-4 deg band, the axis speeds during the moves and (``cap``) the joint
    speed norm during them within the coarse route's own peak there priced (``during``), or
    only the pose half way checked (as before this round)."""
    ref = reference.path_reference(task, s, dt, refine_step=None, ease=False,
                                   smooth_length=0.0)
    cf, coarse = ref.cfx, ref.grid_phi
    peak = _peak(_moves(task, s, coarse, cf), dt)
    own = np.abs(reference._joint_diff(np.diff(task.ik(s, coarse, cf), axis=0)))
    rules = reference.band_rules(task, dt, reference.HARD_MARGIN, np.ones(s.shape[0]), None,
                                 1, 0.0, own=own)
    mr = reference.MoveRules(margin=reference.HARD_MARGIN, dt=dt, speeds=1.0,
                             cap=peak if cap else None)
    limits = reference.move_limits(task, s, coarse, cf, mr)
    price = reference._move_price(task, mr, limits) if during else None
    got = refine.refine_route(task, s, coarse, cf, *rules, tie_unit=math.radians(2.0),
                              margin_between=reference.HARD_MARGIN, move_cost=price,
                              move_fracs=reference.MOVE_CHECK)
    assert got is not None
    return coarse, got[0], cf, peak


def test_the_refined_route_keeps_the_rules_during_every_move() -> None:
    over_before = 0.0
    for seed in (1, 2, 3, 4, 9):
        # At 3x v500, where the axis speeds bind: within 1 / HELD_SHARE of them on every
        # quarter (slerp against the task's angles linear: within a hundredth), every axis
        # the margin inside at the quarters.
        task, s, dt = _piece(seed, 14, 3.0)
        coarse, phi, cf, _ = _refined(task, s, dt, during=True, cap=False)
        q = _moves(task, s, phi, cf)
        assert np.all(_speed_ratio(q, dt) <= reference.HELD_RATIO * 1.01), seed
        assert np.all(kinematics.within_limits(ROBOT, q[:, 1:4], reference.HARD_MARGIN * 0.99))
        # No worse by W than the coarse route it refines (which is in its band).
        Wf, Wc = task.criterion_at(s, phi, cf)[0], task.criterion_at(s, coarse, cf)[0]
        assert float(np.sum(np.log(Wf))) >= float(np.sum(np.log(Wc))) - 1e-6
        # At v500 with the coarse route's own peak joint speed norm during its moves as the
        # cap during the moves: the refined route keeps it on every quarter.
        task, s, dt = _piece(seed, 14, 1.0)
        _, phi, cf, peak = _refined(task, s, dt, during=True, cap=True)
        assert _peak(_moves(task, s, phi, cf), dt) <= peak * 1.005, seed
        _, old, cf, peak = _refined(task, s, dt, during=False, cap=True)
        over_before = max(over_before, _peak(_moves(task, s, old, cf), dt) / peak)
    # Checked only from point to point and half way (as before), a refined route exceeds it.
    assert over_before > 1.03


@pytest.mark.parametrize(("seed", "share"), [(3, 0.7)])
def test_where_the_band_holds_the_refined_route_it_walks_to_the_fine_grids_optimum(
        monkeypatch: pytest.MonkeyPatch, seed: int, share: float) -> None:
    """30 targets of a seeded panel, the joint speed norm capped at ``share`` of the free
    route's peak: the cap holds the 2-deg route off W's maximum, and the 0.5-deg grid's optimum
    under the cap (a plain programme over every pair of nodes, test_capgrid) lies 16 deg
    from it, beyond the band's half width. The band walking about the refined route closes
    the 2-deg route's gap to that optimum (sum of weighted -log W) to within 5 %; one band
    alone (no walk) does not close 70 % of it. The route exceeds the cap from point to point
    only where the 2-deg route does, and no further."""
    from rapid_values import panel_piece
    from test_capgrid import _fine_optimum, _weights

    task, s = panel_piece(seed, 30, 1)
    dt = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1) / 0.5
    free = reference.path_reference(task, s, dt, refine_step=None, ease=False,
                                    smooth_length=0.0)
    qf = task.ik(s, free.grid_phi, free.cfx)
    cap = share * float(np.max(np.linalg.norm(reference._joint_diff(np.diff(qf, axis=0)),
                                              axis=1) / dt))
    w = _weights(s)

    def total(r: reference.PathReference) -> float:
        return float(np.sum(-np.log(task.criterion_at(s, r.grid_phi, r.cfx)[0]) * w))

    coarse = reference.path_reference(task, s, dt, qdot_cap=cap, refine_step=None, ease=False,
                                      smooth_length=0.0)
    best = _fine_optimum(task, s, dt, coarse.cfx, cap, math.radians(0.5))
    gap = total(coarse) - best
    assert gap > 1.0
    walked = reference.path_reference(task, s, dt, qdot_cap=cap, ease=False, smooth_length=0.0)
    assert total(walked) - best <= 0.05 * gap

    def rate(r: reference.PathReference) -> np.ndarray:
        q = task.ik(s, r.grid_phi, r.cfx)
        return np.linalg.norm(reference._joint_diff(np.diff(q, axis=0)), axis=1) / dt

    # Above the cap only where the 2-deg route is (no route of its grid keeps it there), and
    # no further above it.
    assert np.all(rate(walked) <= np.maximum(cap, rate(coarse)) * (1 + 1e-5))
    monkeypatch.setattr(refine, "REFINE_ROUNDS", 0)
    once = reference.path_reference(task, s, dt, qdot_cap=cap, ease=False, smooth_length=0.0)
    assert total(once) - best > 0.3 * gap


def test_a_walked_stretch_with_harder_corners_than_the_baseline_goes_back() -> None:
    """_keep_corners with ``harder_only`` (the band's walk): a stretch of the route that zig-zags
    (+-1.5 deg from point to point, corners the controller slows for) goes back to the smooth
    route it was walked from when the baseline's corners there are easy (the smooth route's
    joints), whatever U it gains; it stays when the baseline zig-zags as hard (the stretch's
    own joints), and a route that zig-zags nowhere is kept as it is."""
    from rapid_values import panel_piece

    task, s = panel_piece(2, 14, 1)
    dt = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1) / 0.5
    ref = reference.path_reference(task, s, dt, ease=False, smooth_length=0.0)
    smooth, cf = ref.grid_phi, ref.cfx
    zig = smooth.copy()
    zig[4:10] += math.radians(1.5) * (-1.0) ** np.arange(6)
    fine = np.zeros(s.shape[0], dtype=bool)
    fine[2:12] = True
    keep = np.full((s.shape[0] - 1, 6), np.inf)
    args = (task, s)
    common: dict[str, Any] = dict(cfx=cf, margin=reference.HARD_MARGIN, length=0.0, dt=dt, cap=None,
                  keep=keep, harder_only=True)
    back, _ = reference._keep_corners(*args, zig, smooth, fine, base_q=task.ik(s, smooth, cf),
                                      **common)
    assert np.array_equal(back, smooth)
    stays, _ = reference._keep_corners(*args, zig, smooth, fine, base_q=task.ik(s, zig, cf),
                                       **common)
    assert np.array_equal(stays, zig)
    same, _ = reference._keep_corners(*args, smooth, smooth, fine,
                                      base_q=task.ik(s, smooth, cf), **common)
    assert np.array_equal(same, smooth)
