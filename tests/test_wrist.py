"""Issue 20, sixth round: the reference's rounds of move checks (``path_reference``'s
``checked``) on seeded random panels.

- A branch whose rounds leave it no route that keeps the rules during every move hands over to
  the next best branch (seeded panel 5007: the best branch at 2x the axis speeds had none, and
  the reference went on to 4x, through a wrist singularity; the brute-force optimum of
  benchmarks/random_panels.py keeps 2x on the other branch). Checked against a move check
  written here: the controller's linear move sampled at its quarters, closed-form IK, each
  sub-step against its share of the relaxed axis speeds.
- The rounds reuse the ladder's edge costs and nodes: the route is the one computed afresh.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest

from rapidgen.fit import pathfit, reference
from rapidgen.fit.task import Task, choose_task_frame
from rapidgen.paths.random_panels import random_panel, scale_to_reach
from rapidgen.robot import kinematics
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool

ROBOT = load_robot("irb140")
TOOL = default_tool()


def _run(seed: int, a: int = 0, b: int | None = None,
         branches: tuple[int, ...] | None = None) -> tuple[Task, pathfit.PathReferenceRun]:
    """The reference (with its baselines, as ``fit`` computes it) of targets a..b of seeded
    random panel ``seed`` placed for the IRB 140."""
    full = scale_to_reach(random_panel(seed)[1], ROBOT)
    stop = len(full) if b is None else b
    path = dataclasses.replace(full, p=full.p[a:stop], q=full.q[a:stop],
                               t=None if full.t is None else full.t[a:stop])
    T = path.matrices()
    task = Task(robot=ROBOT, tool_T=TOOL.tframe, task_R=choose_task_frame(T[:, :3, :3]))
    s, phi_own = task.task_of_pose(T)
    return task, pathfit.reference_and_baselines(task, path, s, phi_own, branches=branches)


def _move_ratio(task: Task, s: np.ndarray, phi: np.ndarray, cfx: int, dt: np.ndarray,
                factor: float) -> tuple[np.ndarray, np.ndarray]:
    """Per move i -> i + 1 of the route phi[N] (rad) on branch cfx through s[N, 5], written
    apart from the reference: (largest sub-step motion over its share of ``factor`` times the
    axis speeds, whether every point at 1/4, 1/2, 3/4 of the way is the margin inside the
    ranges). s and phi linear along the move; axis 6 by the shorter way round."""
    u = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    su = s[:-1, None, :] * (1 - u[:, None]) + s[1:, None, :] * u[:, None]     # [N-1, 5, 5]
    pu = phi[:-1, None] * (1 - u) + phi[1:, None] * u                          # [N-1, 5]
    inv = np.linalg.inv(np.asarray(task.tool_T, dtype=float))
    q = kinematics.ik(ROBOT, task.pose(su, pu) @ inv)[..., cfx, :]            # [N-1, 5, 6]
    d = np.abs(np.diff(q, axis=1))
    d[..., 5] = np.minimum(d[..., 5], 2 * np.pi - d[..., 5])
    lim = factor * np.asarray(ROBOT.qd_max)[None, None, :] * (dt[:, None, None] * 0.25)
    ratio = np.max(d / lim, axis=(1, 2))
    inside = kinematics.within_limits(ROBOT, q[:, 1:-1], reference.HARD_MARGIN).all(axis=1)
    return np.where(np.isfinite(ratio), ratio, np.inf), np.asarray(inside, dtype=bool)


def test_a_branch_the_rounds_leave_without_route_hands_over_to_the_next(
        monkeypatch: pytest.MonkeyPatch) -> None:
    # The ladder's route itself (the refinement's windows, rapidgen.fit.refine, are another
    # part's and check their steps from point to point).
    monkeypatch.setattr(reference, "path_reference",
                        functools.partial(reference.path_reference, refine_step=None))
    task, pr = _run(5007, branches=(0, 1))
    ref = pr.reference
    # Branch 1, the best at 2x from point to point, has no route that keeps 2x during every
    # move on the grid (its rounds leave it none): the other branch's 2x route, which keeps
    # it, as checked here (before the hand-over the reference went on to 4x on branch 1).
    assert ref.cfx == 0 and ref.speed_factor == 2.0
    grid = np.asarray(ref.grid_phi, dtype=float)
    ratio, inside = _move_ratio(task, pr.s_dense, grid, ref.cfx, pr.dt, 2.0)
    assert np.all(inside)
    assert float(np.max(ratio)) <= reference.HELD_RATIO
    # The branch the reference left: no route in its outcome line, and where it stopped.
    lost = next(b for b in ref.branches if b.cfx == 1)
    assert not np.isfinite(lost.total) and lost.blocked_point >= 0


@pytest.mark.parametrize("seed,a,b", [(3021, 0, 30), (46, 90, 120)])
def test_the_rounds_reuse_of_edges_and_nodes_changes_no_route(
        seed: int, a: int, b: int, monkeypatch: pytest.MonkeyPatch) -> None:
    calls = [0]
    bans = reference._step_bans

    def counted(*args: object, **kw: object) -> np.ndarray:
        calls[0] += 1
        return bans(*args, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(reference, "_step_bans", counted)
    _, kept = _run(seed, a, b)
    assert calls[0] > 0   # the piece has rounds
    monkeypatch.setattr(reference, "EDGE_CACHE_BYTES", 0)
    _, fresh = _run(seed, a, b)
    assert kept.reference.cfx == fresh.reference.cfx
    np.testing.assert_array_equal(kept.reference.grid_phi, fresh.reference.grid_phi)
    np.testing.assert_array_equal(kept.reference.phi, fresh.reference.phi)
