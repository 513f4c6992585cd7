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
from rapidgen.robot.rotations import (
    matrix_from_quaternion,
    quaternion_from_matrix,
    quaternion_slerp,
)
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
        # A given branch holds at every target: near a wrist singularity the nearest solution
        # can be the wrist-flipped one, which a linear move could not reach.
        if follow is not None:
            ok &= conf_all[i, :, 3] == follow
        if not np.any(ok):
            if policy == "refuse":
                extra = f" in the model's branch cfx = {branch}" if branch is not None else ""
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


#: Points checked inside every linear move by :func:`check_linear_moves` (fractions k / 16).
MOVE_SAMPLES = 16
#: Moves followed at once by :func:`linear_move_joints` (bounds its memory).
MOVE_BLOCK = 512
#: The axes (0-based) :func:`linear_move_joints` follows continuously by whole turns: 4 and 6.
WRIST_TURNS = [3, 5]


def linear_move_joints(robot: Robot, T_tcp: FloatArray, tool_T: FloatArray, q: FloatArray,
                       u: FloatArray) -> FloatArray:
    """Joints (rad) [N - 1, len(u), 6] at fractions ``u`` (increasing, in (0, 1)) of every
    linear move between neighbouring targets ``T_tcp[N, 4, 4]`` (m) with tool ``tool_T``,
    followed as MoveL runs it from the joints ``q[N, 6]`` (rad) reached at the targets: the
    TCP's position linear, its orientation by quaternion slerp, each point taking the IK
    solution nearest the point before (largest axis difference; axes 1, 2, 3 and 5 as they
    come, in range or not, axes 4 and 6 turned on continuously from the point before, past
    +-180 deg and past their range ends as the controller turns them). NaN rows where the TCP
    is out of reach (the next point continues from the last one reached)."""
    n = T_tcp.shape[0]
    u = np.asarray(u, dtype=float)
    out = np.full((max(n - 1, 0), u.size, 6), np.nan)
    # Moves in blocks: all IK solutions of every point at once would take 48 x 6 floats per
    # point (about 350 MB for a 10,000-target path at 15 points per move).
    for lo in range(0, n - 1, MOVE_BLOCK):
        hi = min(lo + MOVE_BLOCK, n - 1)
        out[lo:hi] = _move_block(robot, T_tcp[lo:hi + 1], tool_T, q[lo:hi + 1], u)
    return out



def _move_block(robot: Robot, T_tcp: FloatArray, tool_T: FloatArray, q: FloatArray,
                u: FloatArray) -> FloatArray:
    n = T_tcp.shape[0]
    out = np.full((n - 1, u.size, 6), np.nan)
    quat = quaternion_from_matrix(T_tcp[:, :3, :3])
    Q = quaternion_slerp(quat[:-1, None, :], quat[1:, None, :], u[None, :])
    T = np.zeros((n - 1, u.size, 4, 4))
    T[..., :3, :3] = matrix_from_quaternion(Q)
    T[..., :3, 3] = (T_tcp[:-1, None, :3, 3] * (1 - u)[None, :, None]
                     + T_tcp[1:, None, :3, 3] * u[None, :, None])
    T[..., 3, 3] = 1.0
    sols = ik_tcp(robot, T, tool_T, within_limits=False)          # [n - 1, m, K, 6]
    prev = np.asarray(q[:-1], dtype=float)
    rows = np.arange(n - 1)
    for k in range(u.size):
        with np.errstate(invalid="ignore"):
            diff = sols[:, k] - prev[:, None, :]                           # [n - 1, K, 6]
            # Axes 4 and 6 turn on from where they are, through +-180 deg and past their
            # range ends too (the IK offers only in-range values of them): the controller
            # stopped panel 5021's program with axis 4 at -222 deg, a move this follower had
            # passed by jumping to the in-range value a turn away.
            diff[..., WRIST_TURNS] = np.remainder(diff[..., WRIST_TURNS] + np.pi,
                                                  2 * np.pi) - np.pi
            d = np.max(np.abs(diff), axis=-1)                               # [n - 1, K]
        d = np.where(np.isnan(d), np.inf, d)
        j = np.argmin(d, axis=1)
        cur = sols[rows, k, j].copy()
        cur[:, WRIST_TURNS] = prev[:, WRIST_TURNS] + diff[rows, j][:, WRIST_TURNS]
        out[:, k] = cur
        prev = np.where(np.isfinite(cur), cur, prev)
    return out


def _move_points(robot: Robot, T_tcp: FloatArray, tool_T: FloatArray, q: FloatArray,
                 samples: int) -> tuple[FloatArray, FloatArray, NDArray[np.bool_],
                                        NDArray[np.bool_]]:
    """(u[m], joints [N - 1, m, 6] rad at fractions u of every move, lost [N - 1, m]: the TCP
    out of reach there, out [N - 1, m, 6]: an axis out of its range there)."""
    u = np.arange(1, samples) / samples
    qm = linear_move_joints(robot, T_tcp, tool_T, q, u)              # [n - 1, m, 6]
    lo, hi = np.asarray(robot.q_min), np.asarray(robot.q_max)
    # Out of reach only counts from a target that was itself reached.
    lost = ~np.isfinite(qm).all(axis=-1) & np.all(np.isfinite(q[:-1]), axis=1)[:, None]
    with np.errstate(invalid="ignore"):
        out = (qm < lo - 1e-9) | (qm > hi + 1e-9)                    # [n - 1, m, 6]
    return u, qm, lost, out


def moves_leaving_range(robot: Robot, T_tcp: FloatArray, tool_T: FloatArray, q: FloatArray,
                        samples: int = MOVE_SAMPLES) -> NDArray[np.bool_]:
    """[N - 1]: True where the linear move from target i to i + 1 (``T_tcp[N, 4, 4]`` m,
    reached with joints ``q[N, 6]`` rad) takes an axis out of its range or the TCP out of
    reach on the way, followed as :func:`check_linear_moves` follows it."""
    if T_tcp.shape[0] < 2:
        return np.zeros(0, dtype=bool)
    _, _, lost, out = _move_points(robot, T_tcp, tool_T, q, samples)
    return np.asarray((lost | out.any(axis=-1)).any(axis=1), dtype=bool)


def first_move_out(robot: Robot, T_tcp: FloatArray, tool_T: FloatArray, q: FloatArray,
                   samples: int = MOVE_SAMPLES) -> tuple[int, str] | None:
    """The first linear move (index i: target i -> i + 1, 0-based) that takes an axis out of
    its range or the TCP out of reach on the way (:func:`check_linear_moves`), and what
    happens there in words; None when every move stays in range."""
    n = T_tcp.shape[0]
    if n < 2:
        return None
    u, qm, lost, out = _move_points(robot, T_tcp, tool_T, q, samples)
    lo, hi = np.asarray(robot.q_min), np.asarray(robot.q_max)
    bad = lost | out.any(axis=-1)
    if not np.any(bad):
        return None
    # The first point along the moves (the earliest fraction, then the earliest move).
    k = int(np.argmax(bad.any(axis=0)))
    i = int(np.argmax(bad[:, k]))
    where = f"{u[k]:.0%} of the way"
    if lost[i, k]:
        return i, f"the TCP would leave the {robot.name}'s reach {where}"
    a = int(np.argmax(out[i, k]))
    v = float(np.degrees(qm[i, k, a]))
    end = float(np.degrees(hi[a] if qm[i, k, a] > hi[a] else lo[a]))
    # The deepest point of that move beyond that end: what the controller would meet.
    beyond = np.where(np.isfinite(qm[i, :, a]), np.degrees(
        qm[i, :, a] - hi[a] if v > end else lo[a] - qm[i, :, a]), -np.inf)
    j = int(np.argmax(beyond))
    wrist = ""
    if a in WRIST_TURNS:
        # A wrist axis far beyond its end is most often the wrist singularity (axis 5 through
        # 0), where the controller turns axes 4 and 6 fastest: say how close axis 5 comes.
        # (the followed values only: the target's own axis 4 may sit a turn away)
        path_a = np.degrees(np.concatenate([[q[i, a]], qm[i, :, a]]))
        a5 = np.degrees(np.abs(np.concatenate([[q[i, 4]], qm[i, :, 4], [q[i + 1, 4]]])))
        turn = float(np.nanmax(path_a) - np.nanmin(path_a))
        wrist = (f"; on this move axis {a + 1} turns through {turn:.0f} deg while axis 5 comes "
                 f"within {float(np.nanmin(a5)):.1f} deg of 0 (the wrist singularity)")
    return i, (f"axis {a + 1} would be at {v:.2f} deg, {abs(v - end):.2f} deg beyond "
               f"its range {np.degrees(lo[a]):g}..{np.degrees(hi[a]):g} deg, {where}"
               + (f" (up to {float(beyond[j]):.2f} deg beyond, {u[j]:.0%} of the way)"
                  if j != k else "") + wrist)


def check_linear_moves(robot: Robot, T_tcp: FloatArray, tool_T: FloatArray, q: FloatArray,
                       samples: int = MOVE_SAMPLES) -> None:
    """Raise :class:`UserError` where a linear move between neighbouring targets takes an axis
    out of its range or the TCP out of reach on the way.

    ``T_tcp[N, 4, 4]`` (m) are the targets, ``q[N, 6]`` (rad) the joints the controller
    reaches at them (:func:`nearest_configurations`). Each move is followed as MoveL runs it
    (:func:`linear_move_joints`) at ``samples - 1`` points inside it. A target pose within the
    ranges does not make the move between two of them so: the controller stops there (50050
    "position outside reach") and the paint line with it. ``rapidgen fit`` runs the same
    check on the program it fits for (and refuses the path when no route passes it), so a
    model it delivers passes here.
    """
    got = first_move_out(robot, T_tcp, tool_T, q, samples)
    if got is None:
        return
    i, what = got
    raise UserError(
        f"path target {i + 1} -> {i + 2}: the linear move between them (MoveL) passes "
        f"outside the arm's range although both targets are inside: {what}; the "
        "controller would stop there (50050 position outside reach), so no program is "
        "written. `rapidgen fit` checks every move of the program it fits for (online with "
        "the reference where p(s) does not serve, or --baked) on its own path and refuses "
        "a path where no route keeps them in range: fit the model on this path, or "
        "generate without --online-only")
