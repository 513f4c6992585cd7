"""Issue 20: the path reference's refinement (rapidgen.fit.refine) against an exhaustive
enumeration of every route of its band, with node and edge costs computed here by plain loops;
the refusal's "largest margin" against a scan of every margin."""

from __future__ import annotations

import dataclasses
import itertools
import math
import re

import numpy as np
import pytest
from rapid_values import panel_piece

from rapidgen.errors import UserError
from rapidgen.fit import reference, refine
from rapidgen.fit.task import Task
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool

ROBOT = load_robot()
TOOL = default_tool()


def _tables(task: Task, s: np.ndarray, phi: np.ndarray, cfx: int, step: float
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per node of the band phi[N, G], point by point: -log W (inf out of the margin), the
    joints, and the slack (half a grid step's motion, the larger side)."""
    margin = reference.HARD_MARGIN
    lo, hi = ROBOT.q_min + margin, ROBOT.q_max - margin
    n, g = phi.shape
    cost = np.full((n, g), math.inf)
    q = np.zeros((n, g, 6))
    slack = np.zeros((n, g, 6))
    for i in range(n):
        for j in range(g):
            W, _, qq = task.criterion_at(s[i], phi[i, j], cfx)
            q[i, j] = qq
            if np.all(np.isfinite(qq)) and np.all(qq >= lo) and np.all(qq <= hi) and W > 0:
                cost[i, j] = -math.log(float(W))
            sides = []
            for d in (-step, step):
                gm = np.abs(task.ik(s[i], phi[i, j] + d, cfx) - qq)
                gm = np.minimum(gm, 2 * np.pi - gm)
                if np.all(np.isfinite(gm)) and 0 <= j + (1 if d > 0 else -1) < g:
                    sides.append(gm)
            slack[i, j] = reference.SLACK * np.max(sides, axis=0)
    return cost, q, slack


def _route_cost(route: tuple[int, ...], phi: np.ndarray, cost: np.ndarray, q: np.ndarray,
                slack: np.ndarray, dt: np.ndarray, step: float, cap: float) -> float:
    """Stage-1 cost of one route: the node costs; a step within every axis speed plus the
    source node's slack; the cap penalty; the tie cost of the phi moved."""
    qd = np.asarray(ROBOT.qd_max)
    total = sum(cost[i, j] for i, j in enumerate(route))
    for i in range(1, len(route)):
        a, b = route[i - 1], route[i]
        dq = np.abs(q[i, b] - q[i - 1, a])
        dq[5] = min(dq[5], 2 * np.pi - dq[5])
        if not np.all(dq <= qd * dt[i - 1] + slack[i - 1, a] + 1e-6):
            return math.inf
        norm = float(np.linalg.norm(dq))
        if norm > cap * dt[i - 1]:
            total += reference.CAP_PENALTY * norm / (cap * dt[i - 1])
        total += 1e-6 * abs(phi[i, b] - phi[i - 1, a]) / step
    return float(total)


@pytest.mark.parametrize("seed", [3, 11])
def test_refined_route_is_the_cheapest_of_its_band_by_enumeration(seed: int) -> None:
    task, s = panel_piece(seed, 5, 4)
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    dt = ds / 0.5
    coarse = reference.path_reference(task, s, dt, refine_step=None, ease=False,
                                      smooth_length=0.0)
    w = np.ones(s.shape[0])
    step, half = math.radians(0.5), math.radians(1.0)
    # A cap just below the coarse route's own peak, so that the penalty takes part.
    q = task.ik(s, coarse.grid_phi, coarse.cfx)
    cap = 0.97 * float(np.max(np.linalg.norm(np.diff(q, axis=0), axis=1) / dt))
    rules = reference.band_rules(task, dt, reference.HARD_MARGIN, w, cap, 1)
    got = refine.refine_route(task, s, coarse.grid_phi, coarse.cfx, *rules, step=step,
                              half_width=half)
    offs = step * np.arange(-2, 3)
    band = coarse.grid_phi[:, None] + offs[None, :]
    cost, qn, slack = _tables(task, s, band, coarse.cfx, step)
    best: tuple[float, tuple[int, ...]] = (math.inf, ())
    for route in itertools.product(range(offs.size), repeat=s.shape[0]):
        c = _route_cost(route, band, cost, qn, slack, dt, step, cap)
        if c < best[0]:
            best = (c, route)
    assert math.isfinite(best[0])
    assert got is not None
    phi, total = got
    assert total == pytest.approx(best[0], rel=1e-5)
    assert np.allclose(phi, band[np.arange(s.shape[0]), list(best[1])], atol=1e-9)


def test_the_largest_margin_named_is_the_largest_that_has_a_route() -> None:
    task, s = panel_piece(2, 8, 3)
    top = reference.largest_margin(task, s)
    shrink = top - math.radians(0.34)         # the best rotation then keeps 0.34 deg
    narrow = dataclasses.replace(ROBOT, q_min=ROBOT.q_min + shrink, q_max=ROBOT.q_max - shrink)
    task2 = dataclasses.replace(task, robot=narrow)
    dt = np.full(s.shape[0] - 1, 0.12)
    with pytest.raises(UserError) as exc:
        reference.path_reference(task2, s, dt, margin=math.radians(0.6))
    found = re.search(r"largest axis margin a route keeps is ([0-9.]+) deg", exc.value.message)
    assert found, exc.value.message
    deg = float(found.group(1))

    def works(d: float) -> bool:
        try:
            reference.path_reference(task2, s, dt, margin=math.radians(d))
        except UserError:
            return False
        return True

    scan = [k / 10 for k in range(6) if works(k / 10)]
    assert scan and deg == max(scan)
    assert f"fit with --margin {deg:g}" in exc.value.message

