"""Motion with limits (rapidgen.controller.motion through the controller) and the paint film.

Checks of issue 14: programmed speed kept exactly where nothing limits it; slowing down where
an axis would pass its limit, with the logged joint speeds and accelerations (finite
differences of the 4 ms log) inside the robot file's limits; the trapezoid's closed form for a
long line between stop points; corner blends within the zone; the film of a straight pass
against the beta profile's closed form, and half the film at twice the speed.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from rapidinterp.controller import Pose, RobTarget, SpeedData, ToolData, WObjData, ZoneData
from rapidinterp.errors import Pos

from rapidgen.controller.model import RobotController
from rapidgen.robot import kinematics
from rapidgen.robot.rotations import quaternion_from_matrix
from rapidgen.robot.spec import load_robot
from rapidgen.sim import film

ROBOT = load_robot()
TOOL0 = ToolData(True, Pose(), name="tool0")
WOBJ0 = WObjData(name="wobj0")
FINE = ZoneData(name="fine")
POS = Pos("t.mod", 1, 1, "")
PERIOD = 0.004


def target(q_deg: list[float]) -> RobTarget:
    T = kinematics.fk(ROBOT, np.radians(q_deg))
    quat = quaternion_from_matrix(T[:3, :3])
    c = kinematics.confdata(ROBOT, np.radians(q_deg))
    return RobTarget(tuple(T[:3, 3] * 1000.0), tuple(float(x) for x in quat),  # type: ignore[arg-type]
                     tuple(int(x) for x in c))  # type: ignore[arg-type]


def line(q0: list[float], q1: list[float], v: float, robot: object = ROBOT
         ) -> RobotController:
    """MoveL from joints q0 to the TCP position of q1, orientation of q0, fine at both ends."""
    ctl = RobotController(robot, start_joints=q0)  # type: ignore[arg-type]
    a, b = target(q0), target(q1)
    goal = RobTarget(b.trans, a.rot, a.robconf)
    ctl.conf_l(False, POS)
    ctl.move_l(goal, SpeedData(v, 500, 5000, 1000), FINE, TOOL0, WOBJ0, time=None, pos=POS)
    ctl.finish()
    return ctl


def fd_within_limits(ctl: RobotController, q0: list[float]) -> tuple[float, float]:
    """Largest |joint speed| / qd_max and |joint acceleration| / qdd_max of the log by finite
    differences (the start pose, at rest, prepended and the end held at rest)."""
    log = ctl.joint_log()
    q = np.radians(np.vstack([q0, log.joints, log.joints[-1:]]))
    qd = np.diff(q, axis=0) / PERIOD
    qdd = np.diff(q, n=2, axis=0) / PERIOD ** 2
    return float(np.max(np.abs(qd) / ROBOT.qd_max)), float(np.max(np.abs(qdd) / ROBOT.qdd_max))


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_line_far_from_singularities_keeps_the_programmed_speed(seed: int) -> None:
    rng = np.random.default_rng(seed)
    q0 = [float(rng.uniform(-20, 20)), float(rng.uniform(0, 20)), float(rng.uniform(0, 20)),
          float(rng.uniform(-20, 20)), float(rng.uniform(40, 70)), 0.0]
    q1 = [q0[0] + float(rng.uniform(10, 20)), *q0[1:]]
    ctl = line(q0, q1, 100.0)
    log = ctl.joint_log()
    cruise = log.limit == 0
    # v / a_tcp = 0.1 / 19.6 s at each end: at most a few samples accelerate.
    assert np.sum(~cruise) <= 6
    np.testing.assert_allclose(log.tcp_speed[cruise][:-1], 100.0, rtol=1e-9)
    step = np.linalg.norm(np.diff(log.xyz, axis=0), axis=1) / PERIOD
    inner = cruise[1:] & cruise[:-1]
    np.testing.assert_allclose(step[inner], 100.0, rtol=1e-6)
    vr, ar = fd_within_limits(ctl, q0)
    assert vr <= 1.0 and ar <= 1.0


def test_line_through_low_manipulability_slows_down_within_the_limits() -> None:
    # Axis 5 at 3 deg: the wrist is near its singularity, axes 4 and 6 race as axis 1 turns.
    q0 = [-15.0, 10.0, 10.0, 0.0, 3.0, 0.0]
    q1 = [15.0, 10.0, 10.0, 0.0, 3.0, 0.0]
    fast = line(q0, q1, 2000.0)
    log = fast.joint_log()
    U = log.manipulability
    assert U.min() < 0.2 * line([*q0[:4], 60.0, 0.0], [*q1[:4], 60.0, 0.0],
                                100.0).joint_log().manipulability.min()
    slow_share = float(np.mean(log.tcp_speed < 0.95 * 2000.0))
    held = set(np.unique(log.limit[log.limit > 0]).tolist())
    print(f"v2000 near the wrist singularity: {slow_share:.1%} of the samples below 95 %; "
          f"lowest {log.tcp_speed[1:-1].min():.0f} mm/s; limits {sorted(held)}")
    assert slow_share > 0.5 and held & {4, 6}
    vr, ar = fd_within_limits(fast, q0)
    print(f"finite differences: speed / limit {vr:.4f}, acceleration / limit {ar:.4f}")
    assert vr <= 1.0 and ar <= 1.0


def test_long_line_between_stop_points_matches_the_trapezoid() -> None:
    # Axes far faster than the TCP limits: the TCP's speed and acceleration bound the motion.
    robot = dataclasses.replace(ROBOT, qd_max=ROBOT.qd_max * 100, qdd_max=ROBOT.qdd_max * 100)
    q0 = [-30.0, 10.0, 10.0, 0.0, 50.0, 0.0]
    q1 = [30.0, 10.0, 10.0, 0.0, 50.0, 0.0]
    for v in (200.0, 1500.0):
        ctl = line(q0, q1, v, robot)
        L = ctl.motions[-1].length_mm / 1000.0
        a, vv = 0.98 * robot.tcp_acc_max, v / 1000.0
        closed = L / vv + vv / a
        rec = ctl.motions[-1]
        print(f"v{v:g}: {rec.motion_time:.5f} s planned, {closed:.5f} s closed form")
        assert rec.motion_time == pytest.approx(closed, abs=0.2 * PERIOD)
        # The clock (and the motion's duration) in whole periods.
        assert ctl.now == pytest.approx(PERIOD * math.ceil(rec.motion_time / PERIOD - 1e-6))
        assert rec.duration == pytest.approx(ctl.now)


def test_zone_blends_the_corner_within_its_radius() -> None:
    q0 = [0.0, 10.0, 10.0, 0.0, 50.0, 0.0]
    ctl = RobotController(start_joints=q0)
    a = target(q0)
    x, y, z = a.trans
    corner = (x, y + 100.0, z)
    end = (x, y + 100.0, z + 100.0)
    zone = ZoneData(False, 20.0, 30.0, 30.0, 3.0, 30.0, 3.0, name="z20")
    ctl.conf_l(False, POS)
    v = SpeedData(300, 500, 5000, 1000)
    ctl.move_l(RobTarget(corner, a.rot, a.robconf), v, zone, TOOL0, WOBJ0, time=None, pos=POS)
    ctl.move_l(RobTarget(end, a.rot, a.robconf), v, FINE, TOOL0, WOBJ0, time=None, pos=POS)
    log = ctl.joint_log()
    d = np.linalg.norm(log.xyz - np.array(corner), axis=1)
    # The parabolic corner passes r / 2 from the corner of a right angle.
    assert d.min() == pytest.approx(10.0 * (1 - 0.5) * math.sqrt(2), rel=0.05)
    near = d < 20.0
    assert log.tcp_speed[near].min() > 0.5 * 300.0  # no stop at the zone point
    assert ctl.motions[0].blend_mm == pytest.approx(20.0)
    # Off the blend, the path is the programmed one: straight along y, then along z.
    before = log.xyz[:, 1] < corner[1] - 20.0 - 1e-6
    assert np.allclose(log.xyz[before, 2], z, atol=1e-6)


def _plate(n: int = 161) -> film.Mesh:
    from rapidgen.sim.film import _grid_faces

    x = np.linspace(-0.4, 0.4, n)
    y = np.linspace(-0.25, 0.25, 101)
    X, Y = np.meshgrid(x, y, indexing="ij")
    v = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    return film.Mesh(v, _grid_faces(n, 101), v[:, :2])


def test_straight_pass_gives_the_profile_cross_section_and_half_at_twice_the_speed() -> None:
    gun = film.Gun(radius=0.12, standoff=0.2, beta=2.5, peak_rate=80.0)
    mesh = _plate()
    c = mesh.centroids()
    mid = np.abs(c[:, 0]) < 0.02
    out = []
    for v in (0.3, 0.6):
        t = np.arange(0.0, 0.7 / v, PERIOD)
        xyz = np.column_stack([-0.35 + v * t, np.zeros_like(t), np.zeros_like(t)]) * 1000.0
        quat = np.tile([0.0, 1.0, 0.0, 0.0], (t.size, 1))  # spray axis -z, onto the plate
        f = film.film_thickness(gun, mesh, xyz, quat, PERIOD)
        ana = film.straight_pass_profile(gun, v, c[mid, 1])
        # A sum over 4 ms samples against the integral: error of order (v dt / R)^2.
        np.testing.assert_allclose(f[mid], ana, atol=1e-4 * ana.max())
        out.append(f[mid])
    np.testing.assert_allclose(out[1], 0.5 * out[0], rtol=1e-3, atol=1e-6 * out[0].max())


def test_gun_file_errors(tmp_path: object) -> None:
    from pathlib import Path

    from rapidgen.errors import UserError

    p = Path(str(tmp_path)) / "gun.json"
    p.write_text('{"profile": {"value": "beta", "unit": "", "source": "x"}}')
    with pytest.raises(UserError, match="lacks field"):
        film.load_gun(p)
    g = film.load_gun()
    assert g.radius == pytest.approx(0.15) and g.beta == pytest.approx(2.5)
    assert all("assumption" in s or "tool" in s for s in (g.sources or {}).values())


def test_run_prints_a_summary_line(tmp_path: object, capsys: pytest.CaptureFixture[str]) -> None:
    from pathlib import Path

    from rapidgen.cli.main import main

    mod = Path(str(tmp_path)) / "t.mod"
    mod.write_text(
        "MODULE T\n  PROC main()\n"
        "    MoveAbsJ [[0,10,10,0,50,0],[9E9,9E9,9E9,9E9,9E9,9E9]], v1000, fine, tool0;\n"
        "    MoveL Offs(CRobT(\\Tool:=tool0), 0, 100, 0), v100, z10, tool0;\n"
        "    MoveL Offs(CRobT(\\Tool:=tool0), 0, 0, 100), v100, fine, tool0;\n"
        "  ENDPROC\nENDMODULE\n")
    assert main(["run", str(mod)]) == 0
    err = capsys.readouterr().err
    assert "cycle time" in err and "3 motions" in err


def test_zone_moves_in_a_program_form_one_chain() -> None:
    """Ten collinear MoveL z10 run through the interpreter: one chain from rest to rest (the
    interpreter's bookkeeping between instructions must not end it), so the time is the
    trapezoid's over the whole line, not ten stops."""
    from rapidgen.sim.runner import run_program

    body = "".join(f"    MoveL Offs(p, 0, {20 * k}, 0), v200, z10, tool0;\n" for k in range(1, 10))
    src = ("MODULE T\n  VAR robtarget p;\n  PROC main()\n"
           "    MoveAbsJ [[-10,10,10,0,50,0],[9E9,9E9,9E9,9E9,9E9,9E9]], v1000, fine, tool0;\n"
           "    p := CRobT(\\Tool:=tool0);\n" + body +
           "    MoveL Offs(p, 0, 200, 0), v200, fine, tool0;\n  ENDPROC\nENDMODULE\n")
    res = run_program({"t.mod": src})
    ctl = res.controller
    lines = [m for m in ctl.motions if m.kind == "MoveL"]
    t_lines = sum(m.duration for m in lines[:-1]) + lines[-1].motion_time
    closed = 0.2 / 0.2 + 0.2 / (0.98 * ROBOT.tcp_acc_max)
    assert t_lines == pytest.approx(closed, abs=2 * PERIOD)
    log = res.log
    inner = log.t > lines[0].t_start + 0.05
    inner &= log.t < lines[-1].t_start + lines[-1].duration - 0.05
    assert log.tcp_speed[inner].min() > 0.99 * 200.0


def test_meshes_from_a_path_and_from_an_stl_file(tmp_path: object) -> None:
    from pathlib import Path

    import trimesh
    from scipy.spatial import cKDTree

    from rapidgen.paths.cardoor import car_door_path

    pts = car_door_path().p
    mesh = film.path_mesh(pts, margin=0.05, cell=0.005)
    # The targets lie on the surface built through them (within the triangles' chords).
    d, _ = cKDTree(mesh.vertices).query(pts)
    assert d.max() < 0.005
    door = film.door_mesh(cell=0.01)
    f = Path(str(tmp_path)) / "door.stl"
    trimesh.Trimesh(door.vertices * 1000.0, door.faces).export(str(f))
    back = film.load_mesh(f)
    assert back.faces.shape == door.faces.shape
    np.testing.assert_allclose(np.sort(back.centroids(), axis=0),
                               np.sort(door.centroids(), axis=0), atol=1e-6)
    bad = Path(str(tmp_path)) / "bad.stl"
    bad.write_text("solid nothing\nendsolid nothing\n")
    from rapidgen.errors import UserError

    with pytest.raises(UserError):
        film.load_mesh(bad)



def test_blend_speed_takes_the_bound_of_the_segment_that_has_one() -> None:
    """A blend between a move that does not reorient (v_ori inf: no bound) and one that does
    keeps the turning move's bound over the whole window, ends included, and never NaN."""
    from rapidgen.controller.motion import blend_speed

    w = np.array([0.0, 0.25, 0.5, 1.0])
    inf = np.full(4, np.inf)
    turn = np.full(4, 0.35)
    assert np.array_equal(blend_speed(inf, turn, w), turn)
    assert np.array_equal(blend_speed(turn, inf, w), turn)
    assert np.all(np.isposinf(blend_speed(inf, inf, w)))
    assert np.allclose(blend_speed(np.full(4, 1.0), np.full(4, 3.0), w), 1.0 + 2.0 * w)
