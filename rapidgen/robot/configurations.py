"""Joint solutions along a path of TCP poses, as a controller follows it: at each target the
in-range IK solution nearest the previous target's joints.

One routine, two policies (:data:`Policy`):

``"refuse"``
    What a generated program needs: every target must be reachable and the arm must keep one
    configuration (confdata ``cfx``) along the path; the first target takes branch ``branch``
    (any branch when None) nearest the start joints. A target with no in-range solution, or a
    change of ``cfx`` between two targets (the arm would pass a singularity between two linear
    moves), raises :class:`~rapidgen.errors.UserError`.
``"skip"``
    What describing a taught path needs: the whole path on one branch, the one that reaches the
    most targets (``branch`` on a tie); a target that branch cannot reach is marked and skipped,
    and the next target continues from the last reached one.

"Nearest" is the largest axis difference (the axis that has to move furthest decides), the
measure of a controller that moves every axis at once. Units: poses in metres (base frame),
joints in radians (ABB convention).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from rapidgen.errors import UserError
from rapidgen.robot.kinematics import confdata, ik_tcp
from rapidgen.robot.spec import Robot

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Policy = Literal["refuse", "skip"]


@dataclass
class PathConfigurations:
    """The joints and confdata along a path.

    ``q[N, 6]`` rad (NaN rows where a target was skipped), ``conf[N, 4]`` confdata (for a skipped
    target ``[0, 0, 0, branch]``), ``reached[N]`` and ``branch`` (the cfx followed, or of the
    first target under "refuse").
    """

    q: FloatArray
    conf: IntArray
    reached: NDArray[np.bool_]
    branch: int


def nearest_configurations(robot: Robot, T_tcp: FloatArray, tool_T: FloatArray,
                           branch: int | None, policy: Policy,
                           start: FloatArray | None = None) -> PathConfigurations:
    """Follow the path ``T_tcp[N, 4, 4]`` (m) with tool ``tool_T`` (TCP in tool0) under ``policy``.

    ``start`` (rad): the joints before the first target; default the robot file's home under
    "refuse", the middle of the axis ranges under "skip".
    """
    qa = ik_tcp(robot, T_tcp, tool_T, within_limits=True)  # [N, K, 6]
    valid = ~np.isnan(qa[..., 0])
    conf_all = confdata(robot, np.where(valid[..., None], qa, 0.0))
    n = qa.shape[0]
    if policy == "skip":
        counts = [int(np.sum(np.any(valid & (conf_all[..., 3] == b), axis=1))) for b in range(8)]
        follow: int | None = max(range(8), key=lambda b: (counts[b], b == branch))
        prev = 0.5 * (robot.q_min + robot.q_max) if start is None else np.asarray(start)
    else:
        follow = branch
        prev = robot.home if start is None else np.asarray(start)
    q = np.full((n, 6), np.nan)
    conf = np.zeros((n, 4), dtype=np.int64)
    reached = np.zeros(n, dtype=bool)
    k_prev = -1
    for i in range(n):  # sequential by nature: each choice depends on the previous one
        ok = valid[i].copy()
        if follow is not None and (policy == "skip" or i == 0):
            ok &= conf_all[i, :, 3] == follow
        if not np.any(ok):
            if policy == "refuse":
                extra = f" in the model's branch cfx = {branch}" if i == 0 and branch is not None \
                    else ""
                raise UserError(f"path target {i + 1}: with the fitted phi no configuration"
                                f"{extra} is within the {robot.name}'s axis ranges")
            conf[i] = [0, 0, 0, follow if follow is not None else 0]
            continue
        dist = np.where(ok, np.max(np.abs(qa[i] - prev), axis=-1), np.inf)
        k = int(np.argmin(dist))
        if policy == "refuse" and i > 0 and conf_all[i, k, 3] != conf_all[i - 1, k_prev, 3]:
            raise UserError(f"path target {i + 1}: the arm configuration (cfx) would change "
                            f"between targets {i} and {i + 1}; the path crosses a singularity "
                            f"or an axis range with the fitted phi")
        q[i] = qa[i, k]
        conf[i] = conf_all[i, k]
        reached[i] = True
        prev = q[i]
        k_prev = k
    first = int(conf[0, 3]) if n else 0
    return PathConfigurations(q=q, conf=conf, reached=reached,
                              branch=follow if follow is not None else first)
