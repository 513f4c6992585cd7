"""The built-in car-door path and path files (CSV)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from rapidgen.errors import UserError
from rapidgen.paths.cardoor import DOOR_V, DOOR_Y, KY, KZ, PASS_V, TILT, X0, ZC, car_door_path
from rapidgen.paths.csvfile import parse_path_csv, path_to_csv, write_path_csv
from rapidgen.paths.load import load_path
from rapidgen.robot.rotations import matrix_from_quaternion


def _panel_coordinates(p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    # Written out again here so that the test does not lean on the module's own functions:
    # undo the tilt about the base y axis through the panel's centre (X0, 0, ZC).
    dx, dz = p[:, 0] - X0, p[:, 2] - ZC
    c, s = math.cos(TILT), math.sin(TILT)
    depth = c * dx - s * dz
    v = s * dx + c * dz
    return depth, p[:, 1], v


def _skin(y: np.ndarray, v: np.ndarray) -> np.ndarray:
    w = KY * y * y + KZ * v * v
    c, s = math.cos(TILT), math.sin(TILT)
    return np.column_stack([X0 + c * w + s * v, y, ZC - s * w + c * v])


def test_car_door_poses_lie_on_the_surface_with_the_spray_axis_along_the_normal() -> None:
    path = car_door_path(121)
    depth, y, v = _panel_coordinates(path.p)
    np.testing.assert_allclose(depth, KY * y * y + KZ * v * v, atol=1e-12)
    # Normal from the parametrisation's tangents (central differences), pointing away from
    # the robot (positive x).
    h = 1e-6
    t_y = (_skin(y + h, v) - _skin(y - h, v)) / (2 * h)
    t_v = (_skin(y, v + h) - _skin(y, v - h)) / (2 * h)
    n = np.cross(t_y, t_v)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    assert np.all(n[:, 0] > 0)
    spray = matrix_from_quaternion(path.q)[:, :, 2]
    np.testing.assert_allclose(spray, n, atol=1e-7)
    # The panel faces down towards the robot: the spray axis rises by -TILT at its centre.
    centre = int(np.argmin(np.hypot(y, v)))
    assert abs(y[centre]) < 1e-9 and abs(v[centre]) < 0.01
    assert math.degrees(math.asin(spray[centre, 2])) == pytest.approx(-math.degrees(TILT),
                                                                      abs=0.5)


def test_car_door_is_an_s_of_three_passes_in_six_seconds_within_the_panel() -> None:
    path = car_door_path(241)
    assert path.t is not None
    assert path.t[0] == 0.0 and path.t[-1] == pytest.approx(6.0)
    _, y, v = _panel_coordinates(path.p)
    assert DOOR_Y[0] <= y.min() and y.max() <= DOOR_Y[1]
    assert DOOR_V[0] - 1e-9 <= v.min() and v.max() <= DOOR_V[1] + 1e-9
    # Left to right: y never increases, and it ends on the right-hand pass.
    assert np.all(np.diff(y) <= 1e-12)
    assert y[0] == pytest.approx(0.25) and y[-1] == pytest.approx(-0.25)
    # Three passes: the direction up the panel changes sign twice.
    dv = np.sign(np.diff(v))
    dv = dv[dv != 0]
    assert int(np.sum(dv[1:] != dv[:-1])) == 2
    # Constant speed: equal spacing on the surface.
    step = np.linalg.norm(np.diff(path.p, axis=0), axis=1)
    assert step.max() - step.min() < 1e-3 * step.mean()
    # Panel size the issue asks for: about 0.7 m by 0.5 m.
    assert DOOR_Y[1] - DOOR_Y[0] == pytest.approx(0.7)
    assert DOOR_V[1] - DOOR_V[0] == pytest.approx(0.5)
    # In front of the robot (reachability on the fit's IK branch: tests/test_reference.py).
    assert path.p[:, 0].min() > 0.5 and abs(path.p[:, 1].mean()) < 1e-9


def test_csv_round_trip_keeps_poses_and_times(tmp_path: pytest.TempPathFactory) -> None:
    path = car_door_path(31)
    f = tmp_path / "door.csv"  # type: ignore[operator]
    write_path_csv(path, f)
    back = load_path(f)
    np.testing.assert_allclose(back.p, path.p, atol=1e-7)
    angle = 2 * np.arccos(np.clip(np.abs(np.sum(back.q * path.q, axis=1)), 0, 1))
    assert angle.max() < 1e-7
    assert back.t is not None and path.t is not None
    np.testing.assert_allclose(back.t, path.t, atol=1e-6)
    assert path_to_csv(path).splitlines()[0] == "x,y,z,q1,q2,q3,q4,t"


def test_csv_without_t_is_accepted_and_units_are_mm() -> None:
    p = parse_path_csv("x,y,z,q1,q2,q3,q4\n500,0,700,1,0,0,0\n510,0,700,0,1,0,0\n", "a.csv")
    assert p.t is None
    np.testing.assert_allclose(p.p[0], [0.5, 0.0, 0.7])


@pytest.mark.parametrize(
    ("text", "line", "col", "words"),
    [
        ("", 1, 1, "empty path file"),
        ("x,y,z,q1,q2,q3\n", 1, 1, "lacks column(s) q4"),
        ("x,y,z,q1,q2,q3,q4,w\n", 1, 19, "unknown path column 'w'"),
        ("x,y,z,q1,q2,q3,q4\n500,0,abc,1,0,0,0\n", 2, 7, "'abc' is not a number"),
        ("x,y,z,q1,q2,q3,q4\n500,0,700,1,0,0\n", 2, 1, "expected 7 values, found 6"),
        ("x,y,z,q1,q2,q3,q4\n500,0,700,0.9,0,0,0\n", 2, 11, "norm 0.900000, not 1"),
        ("x,y,z,q1,q2,q3,q4\n500,0,nan,1,0,0,0\n", 2, 7, "not a finite number"),
        ("x,y,z,q1,q2,q3,q4,t\n500,0,700,1,0,0,0,1\n500,0,700,1,0,0,0,0.5\n", 3, 19,
         "time t must increase"),
        ("x,y,z,q1,q2,q3,q4\n", 1, 1, "no poses"),
    ],
)
def test_csv_errors_name_line_and_column(text: str, line: int, col: int, words: str) -> None:
    with pytest.raises(UserError) as exc:
        parse_path_csv(text, "bad.csv")
    err = exc.value
    assert words in err.message
    assert (err.pos.file, err.pos.line, err.pos.column) == ("bad.csv", line, col)
    assert err.format().startswith(f"bad.csv:{line}:{col}: error: ")


def test_missing_file_is_a_user_error(tmp_path: pytest.TempPathFactory) -> None:
    with pytest.raises(UserError, match="path file does not exist"):
        load_path(tmp_path / "nope.csv")  # type: ignore[operator]


def test_turn_radius_matches_half_the_pass_spacing() -> None:
    path = car_door_path(601)
    _, y, v = _panel_coordinates(path.p)
    bottom = v < PASS_V[0] - 1e-9
    # Points of the bottom turn lie on a circle of radius 0.125 m about (0.125, PASS_V[0]) in
    # the panel's (y, v) coordinates, and reach the panel's lower edge.
    r = np.hypot(y[bottom] - 0.125, v[bottom] - PASS_V[0])
    np.testing.assert_allclose(r, 0.125, atol=1e-9)
    assert math.isclose(v.min(), DOOR_V[0], abs_tol=2e-4)


# ----------------------------------------------------------------------------- RAPID modules

DATA = Path(__file__).parent / "data"


def test_rapid_module_gives_its_robtargets_in_order_of_use_in_the_base_frame() -> None:
    p = load_path(DATA / "door_paint.mod")
    # main: MoveJ p10, then pass1 (MoveL p20), then MoveL Offs(p20, 0, -50, 0) \WObj:=wdoor,
    # whose uframe is shifted 100 mm along x.
    np.testing.assert_allclose(p.p * 1000, [[520, 250, 775], [520, 250, 525], [620, 200, 525]],
                               atol=1e-9)
    assert p.target_names[:2] == ["p10", "p20"]
    np.testing.assert_allclose(p.q[1], [0.70710678, 0, 0.70710678, 0], atol=1e-8)
    assert p.t is None


def test_rapid_data_module_without_moves_gives_declaration_order() -> None:
    text = (
        "MODULE Data\n"
        "  CONST robtarget b := [[1,2,3],[1,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n"
        "  CONST robtarget a := [[4,5,-6],[0,1,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n"
        "ENDMODULE\n")
    from rapidgen.paths.rapidmodule import path_from_rapid

    p = path_from_rapid(text, "data.mod")
    assert p.target_names == ["b", "a"]
    np.testing.assert_allclose(p.p * 1000, [[1, 2, 3], [4, 5, -6]])


@pytest.mark.parametrize(
    ("body", "line", "col", "words"),
    [
        ("  PROC main()\n    MoveL nowhere, v100, fine, tool0;\n  ENDPROC\n", 3, 11,
         "'nowhere' is not a value declared"),
        ("  CONST robtarget p := [[1,2,3],[0.5,0,0,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n"
         "  PROC main()\n    MoveL p, v100, fine, tool0;\n  ENDPROC\n", 2, 24, "norm 0.500000"),
        ("  PROC main()\n    MoveL p \\WObj:=w;\n", 4, 1, ""),
    ],
)
def test_rapid_path_errors_have_positions(body: str, line: int, col: int, words: str) -> None:
    from rapidgen.paths.rapidmodule import path_from_rapid

    with pytest.raises(UserError) as exc:
        path_from_rapid("MODULE M\n" + body + "ENDMODULE\n", "m.mod")
    err = exc.value
    assert words in err.message
    assert err.pos.file == "m.mod" and err.pos.line == line
    if words:
        assert err.pos.column == col
