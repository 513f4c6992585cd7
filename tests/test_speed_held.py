"""Issue 20, the programmed speed held: the corner easing of the path reference
(rapidgen.fit.reference.ease_corners), checked on seeded random routes against a computation
of the controller's corner blends and axis speeds written here, and against the controller
model's own log (rapidgen.sim.cycle at v1000, zone z10)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rapid_values import (
    assert_kept_within,
    jagged_reference,
    jagged_rules,
    panel_piece,
    route_slow_share,
)

from rapidgen.controller.motion import Limits
from rapidgen.fit import reference
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool

ROBOT = load_robot("irb140")
TOOL = default_tool()
ZONE = 0.010  # m, z10


def _excess(s: np.ndarray, q: np.ndarray, speed: float) -> float:
    """The corners' total excess over the controller's accelerations (0: all within) of
    joints q[N, 6] (rad) at targets s[N, 5] run at ``speed`` (m/s): the joint velocity change
    of the z10 blend over its window (r before and after the corner, r cut to half the
    shorter neighbour) over the controller model's axis accelerations, minus 1."""
    lim = Limits.of(ROBOT)
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    d = np.diff(q, axis=0)
    d[:, 5] = (d[:, 5] + np.pi) % (2 * np.pi) - np.pi        # axis 6 the shorter way
    vel = d * (speed / ds)[:, None]
    r = np.minimum(ZONE, 0.5 * np.minimum(ds[:-1], ds[1:]))
    acc = np.abs(vel[1:] - vel[:-1]) / (2 * r / speed)[:, None]
    load = np.max(acc / (lim.qdd_max * lim.margin), axis=1)
    return float(np.sum(np.clip(load - 1, 0, None)))


@pytest.mark.parametrize("seed", [9, 21])
def test_easing_lowers_the_controllers_excess_and_keeps_every_rule(seed: int) -> None:
    task, s = panel_piece(seed, 30, 3)
    phi, cfx = jagged_reference(task, s, seed)
    dt, q0, _, cap, allow = jagged_rules(task, s, phi, cfx, 1.0)   # v1000
    free = reference.ease_corners(task, s, phi, cfx, reference.HARD_MARGIN, dt)
    before = _excess(s, q0, 1.0)
    assert before > 0.5                      # the noise makes corners the controller slows for
    assert _excess(s, task.ik(s, free, cfx), 1.0) < before
    # With a joint-speed cap and a per-axis allowance: never worse, and both kept.
    eased = reference.ease_corners(task, s, phi, cfx, reference.HARD_MARGIN, dt, cap,
                                   allow=allow)
    q1 = task.ik(s, eased, cfx)
    assert _excess(s, q1, 1.0) <= before
    assert_kept_within(task, q0, q1, dt, cap, allow, reference.HARD_MARGIN)


def test_easing_leaves_a_route_within_the_limits_as_it_is() -> None:
    task, s = panel_piece(9, 30, 3)
    phi, cfx = jagged_reference(task, s, 9)
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    slow = ds / 0.02                                            # 20 mm/s: nothing to ease
    assert _excess(s, task.ik(s, phi, cfx), 0.02) == 0.0
    out = reference.ease_corners(task, s, phi, cfx, reference.HARD_MARGIN, slow)
    np.testing.assert_array_equal(out, phi)


def test_the_eased_route_is_slow_on_less_of_the_path_in_the_controller_model() -> None:
    """The controller model's log at v1000 z10 (its own planner, not the easing's
    arithmetic): the eased route below 95 % of the speed on less of the path."""
    task, s = panel_piece(9, 30, 3)
    phi, cfx = jagged_reference(task, s, 5)
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    eased = reference.ease_corners(task, s, phi, cfx, reference.HARD_MARGIN, ds / 1.0)
    share = [route_slow_share(task, s, p, cfx, ROBOT, TOOL.tframe) for p in (phi, eased)]
    assert math.isfinite(share[0]) and share[1] < share[0]
