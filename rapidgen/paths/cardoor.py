"""Painting paths: the built-in car-door S path, and paths read from CSV or RAPID files.

Units: inside Python, positions in metres and time in seconds; orientations are unit
quaternions, scalar first ``[w, x, y, z]`` (RAPID ``orient`` order), of the TCP frame in the
robot base frame. Path files use millimetres (see ``DESIGN.md``, Path file).

The built-in car door
---------------------
A smooth panel 0.70 m wide (base-frame y from -0.35 to 0.35 m) and 0.50 m tall, in front of the
IRB 140 with its outer skin bulging towards the robot. In the panel's own coordinates, y across
(the base y axis) and v up the panel from its centre line, the skin lies at depth

    w(y, v) = KY * y**2 + KZ * v**2       (m)

behind the tangent plane at its centre (X0, 0, ZC). The panel is tilted by TILT about the base
y axis through that centre: its top leans towards the robot by 30 deg, so the spray axis at the
centre rises 30 deg above the horizontal, and the path spans base x about 0.57 to 0.82 m and z
about 0.37 to 0.81 m. A base-frame point of the skin is

    p(y, v) = C + w(y, v) * n0 + y * ey + v * e_up,   C = (X0, 0, ZC),
    n0 = (cos TILT, 0, -sin TILT),   e_up = (sin TILT, 0, cos TILT),   ey = (0, 1, 0).

Why this placement (measured with benchmarks/fit_quality.py and 5000 samples, seeds 1-3): with
the default gun (spray axis 60 deg off the flange axis) an upright panel at x = 0.52 m, z 0.40 to
0.90 m put the family of maxima of U(phi) on axis 3's +50 deg range end at the bottom turn,
where phi* jumps 40 deg within a few cm, and the other family of maxima was the higher one over
the last pass: the fit's held-out RMS was about 10 deg and U(fit)/U(phi*) fell to 0.94. Facing
the panel down towards the robot and moving it back keeps the followed family clear of every
range end along the path (the closest is axis 5, 13 deg away): the held-out RMS is about 2.2 deg
and U(fit)/U(phi*) stays above 0.99 at every pose. The held-out RMS is sensitive to the
placement: with the panel 4 cm higher it jumps back to 5.7 deg, and 2 cm higher with 3 deg less
tilt to 6.7 deg. The price is the baseline: phi = 0 puts axis 5 out of range at most of these
poses (105 of 121).

The painting path is an S: three vertical passes at y = +0.25, 0 and -0.25 m (the robot's left to
right), top to bottom, bottom to top, top to bottom, joined by two half-circle turns of radius
0.125 m (drawn in the (y, v) coordinates), all on the surface. It is covered at constant speed
in 6 s. The spray axis (the TCP frame's z axis) points into the surface along its normal, and
the TCP lies on the surface: the standoff is part of the tool (see ``rapidgen.robot.tooldata``). The
rotation about the spray axis is the ZYZ angle phi = 0, the paper's baseline.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from rapidgen.errors import UserError
from rapidgen.paths.taskpath import TaskPath
from rapidgen.robot.rotations import matrix_from_zyz, quaternion_from_matrix

# The car door's geometry (m, rad), see the module docstring.
X0 = 0.68
ZC = 0.58
KY = 0.30
KZ = 0.20
TILT = math.radians(-30.0)
#: The panel's extent across (base y) and up the panel (v, from its centre line), m.
DOOR_Y = (-0.35, 0.35)
DOOR_V = (-0.25, 0.25)
#: The passes' y (m) and the v (m) at which each pass meets its turns.
PASS_Y = (0.25, 0.0, -0.25)
PASS_V = (-0.125, 0.125)
TURN_RADIUS = 0.125
DURATION = 6.0

def _panel_axes() -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The panel's unit axes in the base frame: n0 (into the panel at its centre), ey, e_up."""
    c, s = math.cos(TILT), math.sin(TILT)
    return np.array([c, 0.0, -s]), np.array([0.0, 1.0, 0.0]), np.array([s, 0.0, c])


def door_point(y: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Base-frame point (m) of the car door's skin at panel coordinates (y, v) (m), shape
    (..., 3): y across the panel (the base y axis), v up the panel from its centre line."""
    n0, ey, e_up = _panel_axes()
    w = KY * y**2 + KZ * v**2
    centre = np.array([X0, 0.0, ZC])
    return np.asarray(centre + w[..., None] * n0 + y[..., None] * ey + v[..., None] * e_up,
                      dtype=np.float64)


def door_spray_axis(y: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit spray axis (into the surface, along its normal) at panel coordinates (y, v) (m),
    shape (..., 3)."""
    n0, ey, e_up = _panel_axes()
    g = (np.ones_like(y)[..., None] * n0 - (2.0 * KY * y)[..., None] * ey
         - (2.0 * KZ * v)[..., None] * e_up)
    return np.asarray(g / np.linalg.norm(g, axis=-1, keepdims=True), dtype=np.float64)


def _s_curve_yv(u: NDArray[np.float64]) -> NDArray[np.float64]:
    """Panel coordinates (y, v) (m) of the S path at arc length u (m, in the (y, v) plane)."""
    seg_straight = PASS_V[1] - PASS_V[0]
    seg_turn = math.pi * TURN_RADIUS
    # Segments: pass down at y0, turn at the bottom, pass up at y1, turn at the top, pass down.
    bounds = np.cumsum([0.0, seg_straight, seg_turn, seg_straight, seg_turn, seg_straight])
    out = np.empty((*u.shape, 2))
    for k in range(5):
        lo, hi = bounds[k], bounds[k + 1]
        m = (u >= lo) & (u <= hi) if k == 4 else (u >= lo) & (u < hi)
        w = u[m] - lo
        if k in (0, 2, 4):
            y = PASS_Y[k // 2]
            going_down = k != 2
            v = PASS_V[1] - w if going_down else PASS_V[0] + w
            out[m, 0] = y
            out[m, 1] = v
        else:
            # Half circle between two passes, centred between them, bulging outwards.
            y_from, y_to = PASS_Y[k // 2], PASS_Y[k // 2 + 1]
            yc = 0.5 * (y_from + y_to)
            at_bottom = k == 1
            vc = PASS_V[0] if at_bottom else PASS_V[1]
            a = w / TURN_RADIUS  # 0..pi
            # Start at y_from (angle pi from the centre's +y direction, since y_from > y_to).
            out[m, 0] = yc + TURN_RADIUS * np.cos(a)
            out[m, 1] = vc - TURN_RADIUS * np.sin(a) if at_bottom else vc + TURN_RADIUS * np.sin(a)
    return out


def car_door_path(n_points: int = 121, duration: float = DURATION) -> TaskPath:
    """The built-in S path on the car door, ``n_points`` poses covered in ``duration`` seconds.

    Poses are equally spaced in arc length on the surface, so a constant TCP speed along the
    path gives equally spaced times.
    """
    if n_points < 2:
        raise UserError(f"the car-door path needs at least 2 points, not {n_points}")
    # Fine sampling in projected arc length, then re-parametrise by true arc length on the
    # surface (the bulge adds a little length where x changes).
    total_proj = 3 * (PASS_V[1] - PASS_V[0]) + 2 * math.pi * TURN_RADIUS
    u_fine = np.linspace(0.0, total_proj, 20001)
    yv = _s_curve_yv(u_fine)
    pts = door_point(yv[:, 0], yv[:, 1])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s_true = np.concatenate([[0.0], np.cumsum(seg)])
    s_wanted = np.linspace(0.0, s_true[-1], n_points)
    u = np.interp(s_wanted, s_true, u_fine)
    yv = _s_curve_yv(u)
    y, v = yv[:, 0], yv[:, 1]
    p = door_point(y, v)
    axis = door_spray_axis(y, v)
    psi = np.arctan2(axis[:, 1], axis[:, 0])
    theta = np.arccos(np.clip(axis[:, 2], -1.0, 1.0))
    R = matrix_from_zyz(np.column_stack([psi, theta, np.zeros_like(psi)]))
    q = quaternion_from_matrix(R)
    t = np.linspace(0.0, duration, n_points)
    return TaskPath(p=p, q=q, t=t, name="car_door", source="built-in")
