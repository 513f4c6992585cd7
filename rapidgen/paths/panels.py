"""Two more painting paths for tests and the quality benchmark: a hood and a side panel.

Both are raster ("S") paths on gently curved panels, TCP on the surface, spray axis (TCP z) into
the surface along its normal, like the built-in car door of :mod:`rapidgen.paths`. Units: m,
s; orientations are unit quaternions, scalar first.

``hood_path``
    A horizontal panel like a car hood, 0.36 m by 0.40 m, in front of the robot and below the
    shoulder, bulging upwards. The spray axis points nearly straight down, theta ~ 180 deg in
    the base frame, where ZYZ is singular: the fit has to use a task frame
    (:func:`rapidgen.fit.task.choose_task_frame`).
``side_path``
    A vertical panel off to the robot's left (base +y), facing it: the spray axis points along
    +y, away from the robot into the panel, psi ~ +90 deg.

The placements were chosen so that every pose is reachable within the IRB 140's axis ranges
with the default tool (tests/test_reference.py checks it).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from rapidgen.paths.taskpath import TaskPath
from rapidgen.robot.rotations import quaternion_from_matrix

FloatArray = NDArray[np.float64]

# Hood: z(x, y) = HOOD_Z0 - HOOD_K * ((x - HOOD_XC)^2 + y^2) (m), an upward bulge.
HOOD_Z0 = 0.30
HOOD_K = 0.4
HOOD_XC = 0.62
HOOD_X = (0.44, 0.80)
HOOD_Y = (-0.20, 0.20)

# Side panel: y(x, z) = SIDE_Y0 - SIDE_K * ((x - SIDE_XC)^2 + (z - SIDE_ZC)^2) (m).
SIDE_Y0 = 0.55
SIDE_K = 0.3
SIDE_XC = 0.25
SIDE_ZC = 0.60
SIDE_X = (0.10, 0.40)
SIDE_Z = (0.45, 0.75)


def _frames(axis: FloatArray, ref: FloatArray) -> FloatArray:
    """Rotation matrices with z = axis and x = ref made orthogonal to it, shape (N, 3, 3)."""
    z = axis / np.linalg.norm(axis, axis=1, keepdims=True)
    x = ref - np.sum(ref * z, axis=1, keepdims=True) * z
    x = x / np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=-1)


def _raster(a_range: tuple[float, float], b_range: tuple[float, float], passes: int,
            n_points: int) -> tuple[FloatArray, FloatArray]:
    """(a, b) along a boustrophedon: ``passes`` straight passes along b at equally spaced a,
    joined by half circles; equally spaced in projected arc length."""
    a_vals = np.linspace(a_range[0], a_range[1], passes)
    r = 0.5 * (a_vals[1] - a_vals[0]) if passes > 1 else 0.0
    b_lo, b_hi = b_range[0] + r, b_range[1] - r
    seg = [b_hi - b_lo, np.pi * r] * (passes - 1) + [b_hi - b_lo]
    bounds = np.concatenate([[0.0], np.cumsum(seg)])
    u = np.linspace(0.0, bounds[-1], n_points)
    a = np.empty(n_points)
    b = np.empty(n_points)
    for k in range(len(seg)):
        m = (u >= bounds[k]) & ((u < bounds[k + 1]) if k < len(seg) - 1 else (u <= bounds[k + 1]))
        w = u[m] - bounds[k]
        i = k // 2
        forward = i % 2 == 0
        if k % 2 == 0:
            a[m] = a_vals[i]
            b[m] = b_lo + w if forward else b_hi - w
        else:
            ang = w / r
            ac = 0.5 * (a_vals[i] + a_vals[i + 1])
            a[m] = ac - r * np.cos(ang)
            b[m] = (b_hi + r * np.sin(ang)) if forward else (b_lo - r * np.sin(ang))
    return a, b


def hood_path(n_points: int = 121, duration: float = 6.0) -> TaskPath:
    """A hood-like horizontal panel, spray axis nearly straight down (module docstring)."""
    x, y = _raster(HOOD_X, HOOD_Y, 3, n_points)
    z = HOOD_Z0 - HOOD_K * ((x - HOOD_XC) ** 2 + y ** 2)
    # The outward normal of z = f(x, y) is (-f_x, -f_y, 1); the spray axis points into it.
    fx = -2 * HOOD_K * (x - HOOD_XC)
    fy = -2 * HOOD_K * y
    axis = -np.stack([-fx, -fy, np.ones_like(x)], axis=1)
    R = _frames(axis, np.tile([1.0, 0.0, 0.0], (n_points, 1)))
    return TaskPath(p=np.stack([x, y, z], axis=1), q=quaternion_from_matrix(R),
                    t=np.linspace(0.0, duration, n_points), name="hood", source="built-in")


def side_path(n_points: int = 121, duration: float = 6.0) -> TaskPath:
    """A vertical panel off to the robot's left, spray axis along +y (module docstring)."""
    x, z = _raster(SIDE_X, SIDE_Z, 3, n_points)
    y = SIDE_Y0 - SIDE_K * ((x - SIDE_XC) ** 2 + (z - SIDE_ZC) ** 2)
    gx = -2 * SIDE_K * (x - SIDE_XC)
    gz = -2 * SIDE_K * (z - SIDE_ZC)
    # Surface y = g(x, z) bulging towards the robot (y < SIDE_Y0); the spray axis is its
    # normal pointing away from the robot, into the panel: (-g_x, 1, -g_z).
    axis = np.stack([-gx, np.ones_like(x), -gz], axis=1)
    R = _frames(axis, np.tile([0.0, 0.0, 1.0], (n_points, 1)))
    return TaskPath(p=np.stack([x, y, z], axis=1), q=quaternion_from_matrix(R),
                    t=np.linspace(0.0, duration, n_points), name="side", source="built-in")
