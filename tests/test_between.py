"""Issue 20, fifth round: the reference keeps its rules during each move between its points, not
only at the points: every axis within its speed (times the stage-2 factor where relaxed, up to
1 / HELD_SHARE) and the margin inside its range at 1/4, 1/2 and 3/4 of each move, as the
controller's linear move runs it (the TCP linear, the orientation slerped), as the brute-force
optimum of benchmarks/random_panels.py checks them.

Checked against the moves computed here: the geodesic (slerp, scipy) between the two targets'
orientations and the arm's closed-form IK, and a dynamic programme over every pair of nodes
of a coarse grid with the joints at the quarters of every move.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from rapid_values import consecutive_piece
from scipy.spatial.transform import Rotation

from rapidgen.fit import reference
from rapidgen.fit.task import Task
from rapidgen.robot import kinematics
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool

ROBOT = load_robot()
TOOL = default_tool()
QD = np.asarray(ROBOT.qd_max, dtype=float)
U = np.array([0.0, 0.25, 0.5, 0.75, 1.0])


def _piece(seed: int, n: int) -> tuple[Task, np.ndarray, np.ndarray, np.ndarray]:
    """(task, s[n, 5], the path's own phi[n], dt[n - 1] at v500) of n consecutive targets of
    seeded random panel ``seed``, from a seeded random start."""
    task, s, phi, ds = consecutive_piece(seed, n)
    return task, s, phi, ds / 0.5


def _moves(task: Task, s: np.ndarray, phi: np.ndarray, cfx: int) -> np.ndarray:
    """Joints (rad) [N - 1, 5, 6] at 0, 1/4, 1/2, 3/4, 1 of each linear move between the poses
    (s, phi) (:func:`_linear_moves` of its neighbours)."""
    return _linear_moves(task, s[:-1], s[1:], phi[:-1], phi[1:], cfx)


def _linear_moves(task: Task, sa: np.ndarray, sb: np.ndarray, pa: np.ndarray, pb: np.ndarray,
                  cfx: int) -> np.ndarray:
    """Joints (rad) [P, 5, 6] at 0, 1/4, 1/2, 3/4, 1 of the linear moves from the poses
    (sa[P, 5], pa[P]) to (sb, pb): the TCP position linear, the orientation along the
    geodesic between the two (scipy: Ra * exp(u log(Ra^-1 Rb)), the slerp), branch cfx of the
    closed-form IK."""
    Ta, Tb = task.pose(sa, pa), task.pose(sb, pb)
    Ra, Rb = Rotation.from_matrix(Ta[:, :3, :3]), Rotation.from_matrix(Tb[:, :3, :3])
    rel = (Ra.inv() * Rb).as_rotvec()                                     # [P, 3]
    M = np.zeros((sa.shape[0], U.size, 4, 4))
    for k, u in enumerate(U):
        M[:, k, :3, :3] = (Ra * Rotation.from_rotvec(u * rel)).as_matrix()
        M[:, k, :3, 3] = (1 - u) * Ta[:, :3, 3] + u * Tb[:, :3, 3]
    M[..., 3, 3] = 1.0
    return np.asarray(kinematics.ik(ROBOT, M @ np.linalg.inv(TOOL.tframe))[..., cfx, :])


def _speed_ratio(q: np.ndarray, dt: np.ndarray) -> np.ndarray:
    """Per move of q[N - 1, 5, 6]: the largest sub-step axis motion over what its speed allows
    in a quarter of the move's time dt[N - 1] (axis 6 modulo a turn; nan: out of reach)."""
    d = np.abs(np.diff(q, axis=1))
    d[..., 5] = np.minimum(d[..., 5], 2 * math.pi - d[..., 5])
    return np.asarray(np.max(d / (QD * dt[:, None, None] / 4), axis=(1, 2)))


def _inside(q: np.ndarray, margin: float) -> np.ndarray:
    """Per move of q[N - 1, 5, 6]: every axis ``margin`` inside its range at the quarters."""
    return np.asarray(kinematics.within_limits(ROBOT, q[:, 1:4], margin).all(axis=1))


def _random_route(task: Task, s: np.ndarray, phi: np.ndarray, rng: np.random.Generator
                  ) -> tuple[np.ndarray, int]:
    """A random walk of phi about the path's own (up to ~20 deg a step) on a branch that
    reaches every point."""
    walk = phi + np.cumsum(rng.normal(0.0, math.radians(8.0), phi.size))
    for cfx in range(8):
        if np.isfinite(task.ik(s, walk, cfx)).all():
            return walk, cfx
    raise AssertionError("no branch reaches the walk")


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_check_during_a_move_is_the_controllers_linear_move(seed: int) -> None:
    task, s, phi, dt = _piece(seed, 16)
    rng = np.random.default_rng(seed)
    walk, cfx = _random_route(task, s, phi, rng)
    q = _moves(task, s, walk, cfx)
    want = _speed_ratio(q, dt)
    hard, cap = reference._moves_excess(
        task, s, walk, cfx, reference.MoveRules(margin=0.0, dt=dt, speeds=1.0, cap=3.0))
    fin = np.isfinite(hard)
    assert np.array_equal(fin, _inside(q, 0.0) & np.isfinite(want))
    # Within a hundredth of a degree of the slerped move (the task's angles linear instead).
    assert np.allclose(hard[fin], want[fin], rtol=0.02, atol=1e-3)
    dq = np.abs(np.diff(q, axis=1))
    dq[..., 5] = np.minimum(dq[..., 5], 2 * math.pi - dq[..., 5])
    norm = np.max(np.linalg.norm(dq, axis=2) / (3.0 * dt[:, None] / 4), axis=1)
    assert np.allclose(cap[fin], norm[fin], rtol=0.02, atol=1e-3)
    # A step's ban is its move's verdict, read at the route's own edge.
    G = 180
    phis = reference.phi_grid(G)
    step = 2 * math.pi / G
    j = np.rint((walk + math.pi) / step).astype(int)
    grid = -math.pi + step * j
    offs = np.arange(-12, 13)
    jumps = np.diff(j)
    e = np.flatnonzero(np.abs(jumps) <= 12)
    rules = reference.MoveRules(margin=reference.HARD_MARGIN, dt=dt, speeds=1.0)
    bans = reference._step_bans(task, s, e, phis, offs, cfx, rules, nodes_in=False)
    got = bans[np.arange(e.size), np.mod(j[e + 1], G), jumps[e] + 12]
    h_grid, _ = reference._moves_excess(task, s, grid, cfx, rules)
    assert np.array_equal(np.isinf(got), ~(h_grid[e] <= reference.HELD_RATIO))
    assert 0 < np.sum(np.isinf(got)) < e.size      # both kinds of step


def _tight(seed: int) -> tuple[Task, np.ndarray, np.ndarray, np.ndarray]:
    """A piece of a seeded panel at 3x v500, where the axis speeds bind."""
    task, s, phi, dt = _piece(seed, 14)
    return task, s, phi, dt / 3.0


def test_the_route_keeps_its_rules_during_every_move(monkeypatch: pytest.MonkeyPatch) -> None:
    # Pieces of seeded panels at 3x v500, where the axis speeds bind: the route (smoothed and
    # eased, as fit uses it) keeps every axis within its speed on every quarter of every move
    # (up to 1 / HELD_SHARE) and the margin at the quarters.
    cases = [_tight(seed) for seed in (1, 2, 3, 4, 9)]
    for task, s, _, dt in cases:
        ref = reference.path_reference(task, s, dt)
        assert ref.speed_limited and "during every move" not in ref.speed_note
        q = _moves(task, s, ref.phi, ref.cfx)
        assert np.all(_speed_ratio(q, dt) <= reference.HELD_RATIO * 1.01)
        assert np.all(_inside(q, reference.HARD_MARGIN * 0.99))
    # The check during the moves is what does it: without it (each step checked from point to
    # point only, as before; every check during the moves, the rounds', the refinement's price,
    # the corner route's and the easing's, goes through _sub_steps) some route turns an axis
    # faster during a move.
    monkeypatch.setattr(reference, "_sub_steps", lambda robot, chain, rules, dt, allow, own=None: (
        np.zeros(chain.shape[:-2]), np.zeros(chain.shape[:-2])))
    worst = 0.0
    for task, s, _, dt in cases:
        old = reference.path_reference(task, s, dt)
        assert old.speed_limited
        worst = max(worst, float(np.max(_speed_ratio(_moves(task, s, old.phi, old.cfx), dt))))
    assert worst > reference.HELD_RATIO * 1.03


@pytest.mark.parametrize(("seed", "faster"), [(2, 2.0), (9, 3.0)])
def test_the_route_is_the_best_that_keeps_them(seed: int, faster: float) -> None:
    # Pieces of seeded panels at 2x and 3x v500. A dynamic programme over every pair of nodes
    # of a 6-deg grid (within the ladder's band of phi steps), each move's joints at its
    # quarters from the slerped move: the least sum of
    # node costs of a route keeping every axis within its speed from point to point (plus the
    # grid's slack, the ladder's own rule) and within 1 / HELD_SHARE of it on every sub-step,
    # every axis the margin inside its range at the quarters.
    G = 60
    task, s, _, dt = _piece(seed, 12)
    dt = dt / faster
    n = s.shape[0]
    ref = reference.path_reference(task, s, dt, n_grid=G, smooth_length=0.0, ease=False,
                                   refine_step=None)  # the ladder's own route
    assert ref.speed_limited and "during every move" not in ref.speed_note
    step = 2 * math.pi / G
    phis = -math.pi + step * np.arange(G)
    seg = np.concatenate([[0.0], np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1), [0.0]])
    w = 0.5 * (seg[:-1] + seg[1:])
    w = np.maximum(w / w.mean(), 1e-3)
    h = math.ceil(math.sqrt(6) * float(np.max(QD)) * float(np.max(dt)) / step) + 1
    best = free = math.inf
    for b in range(8):
        W, _, q = task.criterion_at(s[:, None, :], phis[None, :], b)        # [n, G]
        ok = kinematics.within_limits(ROBOT, q, reference.HARD_MARGIN) & (W > 0)
        with np.errstate(divide="ignore"):
            cost = np.where(ok, -np.log(np.where(ok, W, 1.0)) * w[:, None], np.inf)
        if not np.isfinite(cost).any(axis=1).all():
            continue
        grid = np.abs(np.diff(q[:, np.r_[np.arange(G), 0]], axis=1))
        grid = (grid + math.pi) % (2 * math.pi) - math.pi
        slack = reference.SLACK * np.fmax(np.abs(grid), np.roll(np.abs(grid), 1, axis=1))
        V = cost[0].copy()
        V0 = cost[0].copy()      # the same without the rule during the moves
        d_all = np.arange(-h, h + 1)
        for i in range(n - 1):
            pairs = np.meshgrid(np.flatnonzero(np.isfinite(V0)), d_all, indexing="ij")
            ja, dd = pairs[0].ravel(), pairs[1].ravel()
            jb = np.mod(ja + dd, G)
            dq = np.abs(q[i + 1, jb] - q[i, ja])
            dq[:, 5] = np.minimum(dq[:, 5], 2 * math.pi - dq[:, 5])
            ok0 = np.isfinite(cost[i + 1, jb]) & np.all(dq <= QD * dt[i] + slack[i, ja], axis=1)
            mv = _linear_moves(task, np.repeat(s[i:i + 1], ja.size, axis=0),
                               np.repeat(s[i + 1:i + 2], ja.size, axis=0), phis[ja],
                               phis[ja] + dd * step, b)
            with np.errstate(invalid="ignore"):
                ok = (ok0 & np.isfinite(V[ja])
                      & (_speed_ratio(mv, np.full(ja.size, dt[i])) <= reference.HELD_RATIO)
                      & _inside(mv, reference.HARD_MARGIN))
            nxt = np.full(G, np.inf)
            nxt0 = np.full(G, np.inf)
            np.minimum.at(nxt0, jb[ok0], V0[ja[ok0]] + cost[i + 1, jb[ok0]])
            np.minimum.at(nxt, jb[ok], V[ja[ok]] + cost[i + 1, jb[ok]])
            V, V0 = nxt, nxt0
        best = min(best, float(np.min(V)))
        free = min(free, float(np.min(V0)))
    j = np.mod(np.rint((ref.grid_phi + math.pi) / step).astype(int), G)
    W, _, _ = task.criterion_at(s, phis[j], ref.cfx)
    got = float(np.sum(-np.log(W) * w))
    assert math.isfinite(best)
    assert got == pytest.approx(best, rel=1e-4, abs=1e-3)
    assert best > free + 0.01          # the rule during the moves binds here


def test_a_changed_route_gives_way_to_the_grid_route_where_it_breaks_a_move() -> None:
    # The smoothing and the corner easing change the grid route point by point: where the
    # changed route breaks a move the grid route keeps, the grid route's rotations come back
    # at that move's ends, and nowhere else.
    task, s, _, dt = _tight(3)
    ref = reference.path_reference(task, s, dt, smooth_length=0.0, ease=False)
    base = ref.grid_phi
    bent = base + np.random.default_rng(5).normal(0.0, math.radians(3.0), base.size)
    rules = reference.MoveRules(margin=reference.HARD_MARGIN, dt=dt, speeds=1.0)
    out = reference._keep_moves(task, s, bent, base, ref.cfx, rules)
    r_base = _speed_ratio(_moves(task, s, base, ref.cfx), dt)
    r_bent = _speed_ratio(_moves(task, s, bent, ref.cfx), dt)
    r_out = _speed_ratio(_moves(task, s, out, ref.cfx), dt)
    assert np.any(r_bent > reference.HELD_RATIO * 1.05)
    assert np.all(r_out <= np.maximum(r_base, reference.HELD_RATIO) * 1.01)
    back = out != bent
    assert np.all((out == base) | ~back) and back.any() and not back.all()
    # A point comes back at an end of a move the changed route broke, or next to a point that
    # came back (its other move changed with it).
    bad = np.flatnonzero(r_bent > np.maximum(r_base, reference.HELD_RATIO) * 0.99)
    first = np.zeros(base.size, dtype=bool)
    first[np.concatenate([bad, bad + 1])] = True
    beside = np.zeros(base.size, dtype=bool)
    beside[1:] |= back[:-1]
    beside[:-1] |= back[1:]
    assert np.all(first[back] | beside[back])
    assert np.all(back[first & ~np.isclose(bent, base)])
