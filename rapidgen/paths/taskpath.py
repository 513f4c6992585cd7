"""The painting path as data: a sequence of TCP poses in the robot base frame.

Units: positions in metres, times in seconds; orientations are unit quaternions, scalar first
``[w, x, y, z]`` (RAPID ``orient`` order). Every reader (CSV, RAPID module, the built-in car
door) produces a :class:`TaskPath`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from rapidgen.robot.rotations import matrix_from_quaternion, transform

#: Largest deviation of |q| from 1 accepted in a path file. RobotWare refuses robtargets whose
#: orient is not normalised; the controller helper cites the exact tolerance it applies.
QUAT_NORM_TOL = 1e-3

@dataclass
class TaskPath:
    """A sequence of TCP poses in the robot base frame.

    ``p``: positions, shape (N, 3), metres. ``q``: orientations, shape (N, 4), unit quaternions
    scalar first. ``t``: times, shape (N,), seconds, or None when the file gave none.
    """

    p: NDArray[np.float64]
    q: NDArray[np.float64]
    t: NDArray[np.float64] | None = None
    name: str = "path"
    source: str | None = None
    #: For paths read from RAPID: the robtarget names in order of use (empty otherwise).
    target_names: list[str] = field(default_factory=list)

    def __len__(self) -> int:
        return int(self.p.shape[0])

    def matrices(self) -> NDArray[np.float64]:
        """The TCP poses as homogeneous transforms, shape (N, 4, 4), metres."""
        return transform(matrix_from_quaternion(self.q), self.p)
