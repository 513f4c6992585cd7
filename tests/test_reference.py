"""The per-point reference phi*(s): direct search, family continuation, the extra paths."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rapidgen.fit import reference as ref
from rapidgen.fit.task import Task, choose_task_frame
from rapidgen.paths.cardoor import car_door_path
from rapidgen.paths.panels import hood_path, side_path
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool

ROBOT = load_robot()
TOOL = default_tool().tframe


def _door() -> tuple[Task, np.ndarray]:
    task = Task(ROBOT, TOOL)
    s, _ = task.task_of_pose(car_door_path().matrices())
    return task, s


@pytest.fixture(scope="module")
def door_family() -> tuple[Task, np.ndarray, ref.Family]:
    task, s = _door()
    coarse = ref.choose_family(task, s)
    fam = ref.follow_family(task, s, coarse.cfx, 0, coarse.seed_phi, seed_rank=coarse.seed_rank,
                            seed_count=coarse.seed_count)
    return task, s, fam


def test_refine_maximum_agrees_with_a_brute_force_grid() -> None:
    task, s = _door()
    pts = s[[0, 40, 80]]
    phis, W, _ = ref.grid_criterion(task, pts, 0, 360)
    j = np.argmax(W, axis=1)
    phi, Wr = ref.refine_maximum(task, pts, phis[j], 0, half_width=math.radians(1.0))
    for k in range(3):
        fine = phis[j[k]] + np.radians(np.linspace(-1.0, 1.0, 20001))
        Wf = task.criterion_at(pts[k], fine, 0)[0]
        assert abs(phi[k] - fine[np.argmax(Wf)]) < math.radians(2e-4)
        assert Wr[k] >= Wf.max() * (1 - 1e-12)


def test_the_followed_family_is_continuous_and_a_local_maximum_everywhere(
        door_family: tuple[Task, np.ndarray, ref.Family]) -> None:
    task, s, fam = door_family
    assert fam.clean
    assert np.all(fam.W > 0)
    # Neighbouring path points are ~15 mm apart: phi* moves by a few degrees, never jumps.
    assert np.max(np.abs(np.diff(fam.phi))) < math.radians(20)
    d = math.radians(0.5)
    assert np.all(task.criterion_at(s, fam.phi - d, fam.cfx)[0] < fam.W)
    assert np.all(task.criterion_at(s, fam.phi + d, fam.cfx)[0] < fam.W)
    # Reported: which maximum it is.
    text = fam.describe()
    assert f"cfx={fam.cfx}" in text and "path point 0" in text


def test_the_chosen_family_beats_every_other_clean_family_at_the_first_point(
        door_family: tuple[Task, np.ndarray, ref.Family]) -> None:
    task, s, fam = door_family
    for cfx in (0, 2, 4, 6):
        phis, W, _ = ref.grid_criterion(task, s, cfx, 180)
        for j in ref.local_maxima(W[:1])[0]:
            other = ref.follow_family(task, s, cfx, 0, float(phis[j]))
            if other.clean:
                assert np.mean(other.W) <= np.mean(fam.W) * (1 + 1e-3)


def test_two_mirror_maxima_at_the_door_centre() -> None:
    """DESIGN.md, Hazards: at y = 0, psi = 0 the two maxima of U(phi) are mirror images (about
    phi = 0 for the flange-aligned TCP frame; the default frame is that one turned)."""
    from rapidgen.robot.tooldata import parse_tooldata

    task = Task(ROBOT, parse_tooldata("[TRUE,[[173.205,0,200],[0.866025,0,0.5,0]],"
                                      "[1.5,[60,0,80],[1,0,0,0],0,0,0]]").tframe)
    s, _ = task.task_of_pose(car_door_path().matrices())
    centre = s[np.argmin(np.abs(s[:, 1]) + np.abs(s[:, 3]) + np.abs(s[:, 2] - 0.65))]
    assert abs(centre[1]) < 1e-9 and abs(centre[3]) < 1e-9
    phis, W, _ = ref.grid_criterion(task, centre[None], 0, 720)
    top = ref.local_maxima(W)[0][:2]
    assert top.size == 2
    np.testing.assert_allclose(phis[top[0]], -phis[top[1]], atol=math.radians(0.6))
    np.testing.assert_allclose(W[0, top[0]], W[0, top[1]], rtol=1e-3)


def test_phi_zero_reaches_the_door_with_the_default_tool_and_not_with_the_flange_aligned_one(
        ) -> None:
    """The default tool's frame is turned +105 deg about the spray axis (rapidgen.robot.tooldata)
    so that phi = 0 reaches every target of the door on some branch; with the flange-aligned
    frame it is infeasible on part of the door on every branch."""
    from rapidgen.robot.tooldata import parse_tooldata

    door = car_door_path().matrices()
    flange = parse_tooldata("[TRUE,[[173.205,0,200],[0.866025,0,0.5,0]],"
                            "[1.5,[60,0,80],[1,0,0,0],0,0,0]]").tframe
    for tool, whole in ((TOOL, True), (flange, False)):
        task = Task(ROBOT, tool)
        s, _ = task.task_of_pose(door)
        ok = np.stack([task.within_limits(task.ik(s, np.zeros(len(s)), c)) for c in range(8)])
        assert bool(ok.all(axis=1).any()) == whole
        if not whole:
            assert 0 < np.sum(~ok.any(axis=0)) < len(s) or not ok.all(axis=1).any()


@pytest.mark.parametrize("make", [hood_path, side_path])
def test_the_extra_paths_are_reachable_with_one_clean_family(make: object) -> None:
    path = make()  # type: ignore[operator]
    T = path.matrices()
    R = choose_task_frame(T[:, :3, :3])
    task = Task(ROBOT, TOOL, task_R=R)
    s, _ = task.task_of_pose(T)
    assert np.all(np.abs(s[:, 4] - math.pi / 2) < math.radians(40))
    fam = ref.choose_family(task, s)
    assert fam.clean
    assert np.all(task.within_limits(fam.q))


def test_densify_keeps_the_original_points() -> None:
    s = np.arange(15.0).reshape(3, 5)
    d = ref.densify(s, 4)
    assert d.shape == (9, 5)
    np.testing.assert_array_equal(d[::4], s)
    np.testing.assert_allclose(d[2], 0.5 * (s[0] + s[1]))


def test_track_phi_finds_the_nearby_maximum(
        door_family: tuple[Task, np.ndarray, ref.Family]) -> None:
    task, s, fam = door_family
    phi, _ = ref.track_phi(task, s, fam.phi + math.radians(8), fam.cfx)
    np.testing.assert_allclose(phi, fam.phi, atol=math.radians(0.01))
