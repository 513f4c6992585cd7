"""Issue 20, the programmed speed held (sixth round): the corner route and the corner easing of
the path reference keep the rules the route keeps during each move (the controller's linear
move, checked at the quarters), so that the final check puts no grid-route point back (a point
put back is a kink the controller slows for). Checked on seeded random routes against the
move check of whole routes (rapidgen.fit.reference._moves_excess)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rapid_values import jagged_reference, jagged_rules, panel_piece

from rapidgen.fit import reference
from rapidgen.fit.task import Task

MARGIN = reference.HARD_MARGIN


def _kept(task: Task, s: np.ndarray, phi: np.ndarray, cfx: int, rules: reference.MoveRules,
          limits: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Per move of the route: whether it keeps ``rules`` within ``limits`` during it."""
    hard, cap = reference._moves_excess(task, s, phi, cfx, rules)
    return np.asarray((hard <= limits[0]) & (cap <= limits[1]), dtype=bool)


@pytest.mark.parametrize("seed", [4, 17])
def test_the_edge_check_is_the_check_of_the_routes_through_the_edges(seed: int) -> None:
    """The corner programme's check of every edge of a band (one chain per pair of nodes)
    says of each route through the band what the check of that whole route says."""
    task, s = panel_piece(seed, 10, 3)
    phi, cfx = jagged_reference(task, s, seed)
    dt, _, _, cap, _ = jagged_rules(task, s, phi, cfx, 1.0)
    rules = reference.MoveRules(margin=MARGIN, dt=dt, speeds=1.0, cap=cap)
    limits = reference.move_limits(task, s, phi, cfx, rules)
    offs = np.radians(0.5) * np.arange(-3, 4)
    ph = phi[:, None] + offs[None, :]
    q = task.ik(s[:, None, :], ph, cfx)
    n, G = ph.shape
    cand = np.ones((n - 1, G, G), dtype=bool)
    cand[0, 0, 0] = False                      # not computed: reported as not kept
    ok = reference.edge_move_check(task, s, cfx, rules, limits)(0, n - 1, ph, q, cand)
    assert not ok[0, 0, 0]
    rng = np.random.default_rng(seed)
    routes = rng.integers(0, G, size=(40, n))
    got = np.stack([ok[np.arange(n - 1), r[:-1], r[1:]] for r in routes])
    want = np.stack([_kept(task, s, ph[np.arange(n), r], cfx, rules, limits) for r in routes])
    want[:, 0] &= ~((routes[:, 0] == 0) & (routes[:, 1] == 0))
    np.testing.assert_array_equal(got, want)
    # Both kinds occur: the cap binds on some moves and not on others.
    assert got.any() and not got.all()
    # The same function as the ease's check.
    route_check = reference.route_move_check(task, s, cfx, rules, limits)
    for r in routes[:5]:
        np.testing.assert_array_equal(route_check(ph[np.arange(n), r], np.arange(n - 1)),
                                      _kept(task, s, ph[np.arange(n), r], cfx, rules, limits))


def test_the_easing_keeps_the_rules_during_every_move() -> None:
    """Eased at v1000 with the move check, every move keeps the rules within the given route's
    (its cap during the move at most the cap or the given move's); without it, the easing
    breaks some on these seeded routes (the check is what keeps them)."""
    broke_without = 0
    for seed in (9, 21, 1):
        task, s = panel_piece(seed, 30, 3)
        phi, cfx = jagged_reference(task, s, seed)
        dt, _, _, cap, _ = jagged_rules(task, s, phi, cfx, 1.0)
        rules = reference.MoveRules(margin=MARGIN, dt=dt, speeds=2.0, cap=cap)
        limits = reference.move_limits(task, s, phi, cfx, rules)
        check = reference.route_move_check(task, s, cfx, rules, limits)
        eased = reference.ease_corners(task, s, phi, cfx, MARGIN, dt, moves=check)
        assert np.all(_kept(task, s, eased, cfx, rules, limits))
        assert not np.allclose(eased, phi)          # the easing still eases
        free = reference.ease_corners(task, s, phi, cfx, MARGIN, dt)
        broke_without += int(np.sum(~_kept(task, s, free, cfx, rules, limits)))
    assert broke_without > 0


def test_the_easing_prices_the_corners_at_each_speed() -> None:
    """With ``factors``, a change is kept where the speed lost at the corners around it falls
    summed over the speeds: never more lost in total than the route given, at either speed
    counted together (the sum over the corners of the speed lost below 95 %,
    1 - 1/(0.95 sqrt(L)) where positive, L at 1 and 1/2 of dt's speed)."""
    task, s = panel_piece(9, 30, 3)
    phi, cfx = jagged_reference(task, s, 9)
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    dt = ds / 1.0
    acc = np.asarray(task.robot.qdd_max) * reference.CONTROLLER_LIMIT_SHARE

    def lost(p: np.ndarray) -> float:
        a = np.abs(reference.corner_accelerations(s, task.ik(s, p, cfx), dt)) / acc
        L = np.max(a, axis=1)
        total = 0.0
        for g in (0.5, 1.0):
            x = np.maximum(g * g * L * 0.95 ** 2, 1.0)
            total += float(np.sum(1.0 - 1.0 / np.sqrt(x)))
        return total

    eased = reference.ease_corners(task, s, phi, cfx, MARGIN, dt, factors=(0.5, 1.0))
    assert lost(phi) > 0.5
    assert lost(eased) < lost(phi)
    assert math.isfinite(lost(eased))
