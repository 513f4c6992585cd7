"""A model of the robot controller behind the RAPID interpreter's motion instructions.

:class:`RobotController` implements :class:`rapidinterp.controller.Controller` for any robot
file of the ortho-parallel, spherical-wrist kind (:mod:`rapidgen.robot`; the IRB 140 by
default). It interpolates every motion at a fixed period, checks what RobotWare checks, keeps
the joint log and the robot state that ``CRobT`` and ``CJointT`` read. Units at this boundary
are RAPID's (mm, deg, s, quaternions ``[q1, q2, q3, q4]`` scalar first); inside, metres and
radians.

Frames. The robot's base frame is the world frame (a station with the robot at the world
origin). A work object's object frame in world is ``uframe * oframe``. A target ``T_obj`` in the
object frame is reached when ``fk(q) * tframe = uframe * oframe * T_obj``. Stationary tools
(``tooldata.robhold`` FALSE, ``wobjdata.robhold`` TRUE) and moving user frames (``ufprog`` FALSE)
are not modelled and are refused with ``ERR_ARGVALERR``.

Interpolation (period ``period``, default 4 ms, the IRC5's interpolation period as DESIGN.md
fixes it). The log has one row per period, at the end of each period (no row for the start
pose, none while standing still in ``WaitTime``). The path:

- ``MoveL``: TCP on the straight segment, orientation slerped, both proportional to the path
  coordinate;
- ``MoveC``: TCP on the circle through start, ``CirPoint`` and ``ToPoint``, orientation slerped
  from start to ``ToPoint`` (the ``CirPoint`` orientation is not used, as with RobotWare's
  default ``CirPathMode \\PathFrame`` it only matters for the end; the difference: PathFrame
  keeps the tool fixed relative to the rotating path frame, this model slerps in the world
  frame);
- ``MoveJ`` and ``MoveAbsJ``: all axes linear in one path coordinate (synchronised axes).

Speed along the path (:mod:`rapidgen.controller.motion`). The programmed time of a motion is the
slowest of TCP path length / ``v_tcp`` and reorientation angle / ``v_ori`` (or ``\\T``); for
``MoveJ`` the TCP term uses the straight distance between start and goal TCP. The motion
follows that programmed speed wherever the robot file's limits allow and is slower where an
axis would pass its speed or acceleration or the TCP its speed or acceleration along the
path: the time-optimal speed profile under those bounds, accelerating from and decelerating to
rest at stop points, sampled exactly at the period. The log's ``tcp_speed`` and ``limit``
columns show the speed and what holds it. A motion that ends at rest lasts whole periods (the
last one partly standing still).

Look-ahead and zones. Cartesian moves are queued until a stop point (``fine``, ``WaitTime``, a
joint move, a tool change, a trigger move, :meth:`finish` at the end; an output change is
not one: it takes effect where the robot enters the corner path, see :meth:`signal_changed`)
and then planned as one chain, so the speed carries through the zone points. At a zone point
the corner is blended within ``blend_mm = min(pzone_tcp, L_prev / 2, L_next / 2)`` (RobotWare
reduces a zone to half the length of the shorter neighbouring segment) and the orientation
within ``pzone_ori`` (at least the path zone, cut the same way); see
:class:`rapidgen.controller.motion.Chain`. A zone point followed by ``WaitTime`` cannot be blended:
RobotWare makes it a stop point and logs event 50024 "Corner path failure"; this model records
the same as a warning (:attr:`RobotController.warnings`). A corner path the arm cannot follow
(out of reach, range or near a singularity) raises :class:`CornerError` when the chain is
planned, naming the zone instruction. Every instruction's own path is checked when it runs
(below), sampled at the period at the programmed speed (finer where the axes race).

Configuration. Along a Cartesian move the IK branch follows by continuity from the current
joints (the branch whose solution at the start is the current joints, each axis unwrapped along
the path). With ``ConfL \\On`` (the default, as after a program start on a real controller) the
configuration reached at the end is checked against the target's ``robconf``: ``cfx`` must be
equal, and axes 1, 4 and 6 must end within 90 deg of their programmed quadrant (``cf1``, ``cf4``,
``cf6`` within one of the programmed value). That is how configuration monitoring of linear
moves is described for IRC5 controllers ("an error if the configuration changes by more than
90 deg": industrialmonitordirect.com, "ABB Robot configL configJ: Configuration Control
Explained"; ABB's own manual page was not retrieved). With ``\\Off`` whatever the path reaches
is accepted. ``MoveJ`` with ``ConfJ \\On`` goes to the IK solution whose confdata is the
target's, with ``\\Off`` to the in-range solution nearest to the current joints (the one the
axes reach soonest). ``CalcJointT`` always honours ``robconf``.

Errors (raised as :class:`~rapidinterp.errors.ControllerError`, which the interpreter reports at
the instruction's source position; the message names the instruction, the target and the reason,
with RobotWare's event number where one exists):

- target or path out of reach: ``ERR_OUTSIDE_REACH``, event 50050 "Position outside reach";
- axis out of range (which axis, by how much): ``ERR_ROBLIMIT``, event 50050, whose text on a
  controller is "Position for <robot> joint <n> is out of working range" (event 50028 "Jog in wrong
  direction" is the jogging counterpart and does not arise from a program);
- configuration mismatch: ``ERR_ROBLIMIT``; no event number was verified for it;
- too close to a singularity during ``MoveL``/``MoveC`` (axis 5 within ``wrist_singularity_deg``
  of 0 or 180 deg, wrist centre within ``shoulder_singularity_mm`` of axis 1, arm stretched, or
  a configuration flip between two steps): ``ERR_ROBLIMIT``, event 50026 "Close to singularity".
  Joint moves pass singularities freely, as on a controller. ``SingArea`` is recorded but the
  orientation deviation RobotWare allows with ``\\Wrist`` is not modelled;
- an orient that is not normalised: RAPID requires ``q1^2 + q2^2 + q3^2 + q4^2 = 1``. The RAPID
  reference entry of ``NOrient`` classifies the normalisation error ``|q1^2 + ... + q4^2 - 1|``:
  above 0.1 the orientation is unusable, between 1e-5 and 0.1 it is "slightly unnormalized" and
  can be normalised. This model follows that: above ``ORIENT_UNUSABLE`` = 0.1 ``ERR_ILLQUAT``;
  between ``ORIENT_SLIGHT`` = 1e-5 and 0.1 the orient is normalised and a warning recorded. (The
  NOrient figures are quoted from ABB's "Technical reference manual - RAPID Instructions,
  Functions and Data types", NOrient; the search tools of this session did not retrieve the
  page, so they are not verified against a current RobotWare.) Programs run through
  :mod:`rapidinterp` meet the interpreter's own check first: it refuses a motion target whose
  ``|q1^2 + ... + q4^2 - 1|`` exceeds 2e-3 with ``ERR_ILLQUAT`` before the controller sees it,
  so there the effective limit is 2e-3 and this model's warning covers 1e-5 .. 2e-3.

Sources of the event numbers: public RAPID programs and event-log exports found with this
session's code search (50024 "Corner path failure" in an event-log table of a production
database; 50050 "Position outside reach" in RAPID program change logs, with the text "Joint 3
outside working area"), and ABB troubleshooting notes for 50026 "Close to singularity" (axis 5
near 0 deg) and 50028 "Jog in wrong direction" (industrialmonitordirect.com knowledge base).

Joint log (:meth:`RobotController.joint_log`): one row per interpolation step, columns
``t, j1..j6`` (s, deg), ``x, y, z`` (mm) and ``q1..q4`` of the TCP of the tool that instruction
used, in the base (world) frame, computed by forward kinematics from the logged joints, and the
manipulability ``U = |det J|`` of paper eq. (13) (:meth:`rapidgen.fit.task.Task.manipulability`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rapidinterp.controller import (
    Controller,
    ControllerError,
    JointTarget,
    RobTarget,
    SpeedData,
    ToolData,
    Trigger,
    WObjData,
    ZoneData,
)
from rapidinterp.errors import Pos

from rapidgen.controller import motion
from rapidgen.fileio import atomic_write_text
from rapidgen.fit.task import Task
from rapidgen.robot import kinematics
from rapidgen.robot.rotations import (
    invert_transform,
    matrix_from_quaternion,
    quaternion_from_matrix,
    quaternion_slerp,
)
from rapidgen.robot.spec import Robot, load_robot
from rapidgen.robot.tooldata import confdata_problem

FloatArray = NDArray[np.float64]

__all__ = [
    "DEFAULT_PERIOD",
    "LOG_COLUMNS",
    "ORIENT_SLIGHT",
    "ORIENT_UNUSABLE",
    "CornerError",
    "JointLog",
    "MotionRecord",
    "RobotController",
    "finish_run",
]

#: The controller's interpolation period (s).
DEFAULT_PERIOD = 0.004
#: Normalisation error |sum q_i^2 - 1| above which an orient is unusable (RAPID NOrient).
ORIENT_UNUSABLE = 0.1
#: Normalisation error above which an orient is "slightly unnormalized" (RAPID NOrient).
ORIENT_SLIGHT = 1e-5
#: The joint log's columns (DESIGN.md, Interfaces).
LOG_COLUMNS: tuple[str, ...] = (
    "t", "j1", "j2", "j3", "j4", "j5", "j6", "x", "y", "z", "q1", "q2", "q3", "q4",
    "manipulability", "tcp_speed", "limit",
)

_MM = 1e-3
_TWO_PI = 2.0 * math.pi
# A joint step this large between two samples (rad) is examined for a configuration flip
# (RobotController._flip): at the final sampling a regular step is at most one period at the
# axis speed (under 2 deg for the shipped arms), so only a singularity makes a large one.
_JUMP = math.radians(30.0)
# |sin(theta3 + phi3)| below this: the arm is stretched (elbow singularity, edge of the reach).
_ELBOW_SING = 1e-3
_MAX_RESAMPLE = 6
# A duration within this fraction of a period above a whole number of periods is rounded down:
# float32 coordinates and speeds (RAPID num) put a segment planned for exactly n periods a
# hair above n; the TCP is then at most 0.1 % of one period's travel faster than programmed.
_STEP_TOL = 1e-3
# Quadrant boundary tolerance of a confdata match (rad). A robtarget's float32 literals move
# its IK solution by up to 2.5e-6 rad (measured on 200 seeded poses, more near a wrist
# singularity): at 1e-7, a target taught with axis 4 jogged to exactly 0 deg stopped with
# "configuration mismatch" on 1 in 6 poses. 1e-4 rad (0.006 deg) is still far below a
# quadrant (90 deg) and below what the arm's own positioning resolves.
_QUADRANT_TOL = 1e-4


class CornerError(ControllerError):
    """A corner path (zone blend) that the arm cannot follow, found when the chain is
    planned: ``pos`` is the zone instruction's position (the error surfaces at the instruction
    that ends the chain, or at the program's end: :meth:`RobotController.finish`)."""

    def __init__(self, errname: str, message: str, pos: Pos) -> None:
        super().__init__(errname, message)
        self.pos = pos


def finish_run(controller: RobotController) -> None:
    """:meth:`RobotController.finish` after a program's end, with a corner path error raised
    as a :class:`rapidinterp.errors.RapidRuntimeError` at the zone instruction's position."""
    from rapidinterp.errors import RapidRuntimeError
    from rapidinterp.values import ERROR_NUMBERS

    try:
        controller.finish()
    except CornerError as exc:
        raise RapidRuntimeError(exc.message, exc.pos, exc.errname,
                                ERROR_NUMBERS.get(exc.errname, 0)) from None


@dataclass
class MotionRecord:
    """One executed motion instruction.

    ``t_start``, ``duration`` (s), ``steps`` (interpolation periods), ``limited_by`` (which
    limit set the duration: ``"v_tcp"``, ``"v_ori"``, ``"\\T"``, ``"axis N"`` or ``"none"``),
    ``length_mm`` (TCP path length), ``zone`` (the zonedata's name, else ``"fine"`` or
    ``"pzone_tcp N mm"``), ``zone_mm`` (its ``pzone_tcp``), ``fine`` (a stop point),
    ``blend_mm`` (the corner blend radius used at the end of this motion; 0 for a stop point or
    a zone that became one; None while no motion has followed). ``t_start + duration`` is when
    the next motion starts: a motion that ends at rest lasts whole periods (the clock's), of
    which the TCP moves ``motion_time`` (s, the planned time to the end pose); in a blended
    chain a motion spans the programmed time of its segment (``motion_time == duration``).
    """

    kind: str
    pos: Pos
    t_start: float
    duration: float
    steps: int
    limited_by: str
    length_mm: float
    zone: str
    zone_mm: float
    fine: bool
    blend_mm: float | None = None
    motion_time: float = math.nan


@dataclass(frozen=True)
class JointLog:
    """The joint log: one row per interpolation step.

    ``t[N]`` (s), ``joints[N, 6]`` (deg), ``xyz[N, 3]`` (mm) and ``quat[N, 4]`` (the TCP in the
    base frame), ``manipulability[N]`` (``|det J|``, m^3), ``tcp_speed[N]`` (mm/s, the planned
    TCP speed along the path at that instant) and ``limit[N]`` (what holds the speed below the
    programmed one there: 0 none, 1..6 that axis's speed or acceleration, 7 the robot's TCP
    speed or acceleration; :data:`rapidgen.controller.motion.LIMIT_NAMES`). ``signals``: one column
    per output signal the program changed, by its name (0/1, or the analog/group value at each
    row's time), in the order of their first change.
    """

    t: FloatArray
    joints: FloatArray
    xyz: FloatArray
    quat: FloatArray
    manipulability: FloatArray
    tcp_speed: FloatArray
    limit: NDArray[np.int64]
    signals: dict[str, FloatArray] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def columns(self) -> dict[str, FloatArray]:
        """The log as named columns (:data:`LOG_COLUMNS`)."""
        cols: dict[str, FloatArray] = {"t": self.t}
        for i in range(6):
            cols[f"j{i + 1}"] = self.joints[:, i]
        for i, c in enumerate("xyz"):
            cols[c] = self.xyz[:, i]
        for i in range(4):
            cols[f"q{i + 1}"] = self.quat[:, i]
        cols["manipulability"] = self.manipulability
        cols["tcp_speed"] = self.tcp_speed
        cols["limit"] = self.limit.astype(np.float64)
        cols.update(self.signals)
        return cols

    def as_array(self) -> FloatArray:
        """The log as one array ``[N, 17]`` in the order of :data:`LOG_COLUMNS`."""
        return np.column_stack([self.t, self.joints, self.xyz, self.quat, self.manipulability,
                                self.tcp_speed, self.limit.astype(np.float64)])

    def csv_text(self) -> str:
        """CSV with a header line: times to 1 us, angles to 1e-6 deg, lengths to 1e-6 mm,
        quaternions to 9 decimals, the manipulability to 9 significant digits, the TCP speed
        to 1e-3 mm/s, the limit code as an integer."""
        data = self.as_array()
        fmt = ["%.6f"] + ["%.6f"] * 6 + ["%.6f"] * 3 + ["%.9f"] * 4 + ["%.9g", "%.3f", "%d"]
        if self.signals:
            data = np.column_stack([data, *self.signals.values()])
            fmt += ["%.9g"] * len(self.signals)
        lines = [",".join([*LOG_COLUMNS, *self.signals])]
        if data.shape[0]:
            row = ",".join(fmt)
            # One C-level formatting pass over the whole table (15,000 rows in well under 0.1 s).
            body = "\n".join([row] * data.shape[0]) % tuple(data.ravel())
            lines.append(body)
        return "\n".join(lines) + "\n"

    def write_csv(self, path: str | Path) -> None:
        """Write :meth:`csv_text` to ``path`` atomically."""
        atomic_write_text(path, self.csv_text())


def _wrap(a: FloatArray) -> FloatArray:
    """Angles (rad) into (-pi, pi]."""
    out = np.remainder(a + math.pi, _TWO_PI) - math.pi
    return np.where(out <= -math.pi, out + _TWO_PI, out)


def _floats(v: Sequence[float]) -> tuple[float, ...]:
    return tuple(float(c) for c in v)


def _unit(rot: Sequence[float]) -> tuple[float, float, float, float]:
    """A quaternion normalised, as Python floats (single poses: cheaper than numpy)."""
    w, x, y, z = (float(c) for c in rot)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    return w / n, x / n, y / n, z / n


def _qmul(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float, float]:
    """Quaternion product ``a * b`` (scalar first): the rotation ``a`` then, locally, ``b``."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def _qangle(a: Sequence[float], b: Sequence[float]) -> float:
    """Angle (rad) between the rotations of unit quaternions ``a`` and ``b`` (q, -q alike)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    # conj(a) * b; atan2 of its vector and scalar parts stays accurate near 0.
    w = aw * bw + ax * bx + ay * by + az * bz
    x = aw * bx - ax * bw - ay * bz + az * by
    y = aw * by + ax * bz - ay * bw - az * bx
    z = aw * bz - ax * by + ay * bx - az * bw
    return 2.0 * math.atan2(math.sqrt(x * x + y * y + z * z), abs(w))


def _pose_matrix(trans: Sequence[float], rot: Sequence[float]) -> FloatArray:
    """4x4 transform (m) of a RAPID pose: ``trans`` mm, ``rot`` quaternion (normalised here)."""
    w, x, y, z = _unit(rot)
    return np.array([
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
         float(trans[0]) * _MM],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
         float(trans[1]) * _MM],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y),
         float(trans[2]) * _MM],
        [0.0, 0.0, 0.0, 1.0],
    ])


def _fmt(v: Sequence[float] | FloatArray, digits: int = 2) -> str:
    return "[" + ", ".join(f"{float(x):.{digits}f}" for x in v) + "]"


class RobotController(Controller):
    """The robot controller model (module docstring), for any robot file of the kind.

    ``robot``: a :class:`~rapidgen.robot.Robot` or a name/path for :func:`load_robot`.
    ``period``: interpolation period (s). ``start_joints``: joints at program start (deg),
    default the robot file's home. ``wrist_singularity_deg``: how close axis 5 may come to 0 (or
    180) deg during a Cartesian move. ``shoulder_singularity_mm``: how close the wrist centre may
    come to axis 1. ``log``: keep the joint log (turn off to save memory on very long runs).

    After a run: :meth:`joint_log`, :attr:`motions` (one :class:`MotionRecord` per motion),
    :attr:`warnings` (``(pos, message)`` pairs), :attr:`now` (the simulated clock, s).
    """

    def __init__(
        self,
        robot: Robot | str | Path = "irb140",
        *,
        period: float = DEFAULT_PERIOD,
        start_joints: Sequence[float] | None = None,
        wrist_singularity_deg: float = 0.5,
        shoulder_singularity_mm: float = 5.0,
        log: bool = True,
    ) -> None:
        super().__init__()
        if not (period > 0.0 and math.isfinite(period)):
            raise ValueError(f"interpolation period must be > 0 s, got {period}")
        self.robot = robot if isinstance(robot, Robot) else load_robot(robot)
        self.period = float(period)
        home = self.robot.home if start_joints is None else np.radians(
            np.asarray(start_joints, dtype=np.float64))
        if home.shape != (6,):
            raise ValueError("start_joints needs 6 values (deg)")
        if not kinematics.within_limits(self.robot, home):
            raise ValueError(f"start_joints {np.degrees(home).tolist()} deg are outside the "
                             "robot's axis ranges")
        self.q: FloatArray = np.array(home, dtype=np.float64)
        self.conf_j_on = True
        self.conf_l_on = True
        self.sing_mode = "Off"
        self.wrist_sing = math.sin(math.radians(wrist_singularity_deg))
        self.shoulder_sing = shoulder_singularity_mm * _MM
        self.keep_log = log
        self.motions: list[MotionRecord] = []
        self.warnings: list[tuple[Pos, str]] = []
        self._tools: list[FloatArray] = []
        # Frames by value (the dataclasses may carry lists, which do not hash).
        self._tool_index: dict[tuple[object, ...], int] = {}
        self._tool_inv: list[FloatArray] = []
        self._wobj_cache: dict[tuple[object, ...],
                               tuple[FloatArray, tuple[float, float, float, float]]] = {}
        # The TCP pose in world after the last move, when it is known exactly: (tool index,
        # T (m), unit quaternion). It saves a forward kinematics per move and keeps a chain of
        # MoveL starting exactly where the previous one was programmed to end.
        self._pose: tuple[int, FloatArray, tuple[float, float, float, float]] | None = None
        self._chunks_t: list[FloatArray] = []
        self._chunks_q: list[FloatArray] = []
        self._chunks_tool: list[int] = []
        self._chunks_speed: list[FloatArray] = []
        self._chunks_limit: list[NDArray[np.int64]] = []
        self._log_cache: JointLog | None = None
        self.limits = motion.Limits.of(self.robot)
        # Motions queued until the next stop point (module docstring, "Look-ahead"): the
        # segments, their records and the joints where the chain starts.
        self._pending: list[motion.Segment] = []
        self._pending_rec: list[MotionRecord] = []
        self._pending_tool = -1
        self._pending_q0: FloatArray = self.q.copy()
        # Output changes made while moves are queued, applied when the chain runs: (index of
        # the queued move they follow, name, value, time reported (s), delay after the
        # instruction ran (s, \SDelay or a pulse's end)).
        self._deferred: list[tuple[int, str, float, float, float]] = []
        # Steps of the running TriggL/J/C: (time before, q before (rad), path (rad), tool index).
        self._profile: list[tuple[float, FloatArray, FloatArray, int]] | None = None
        self._task = Task(self.robot, np.eye(4))
        # Sampled TCP poses and their IK of MoveL segments announced by :meth:`prefetch_moves`,
        # by the exact inputs of that computation (see :meth:`_cartesian`).
        self._prefetched: dict[tuple[object, ...], tuple[FloatArray, FloatArray]] = {}
        r = self.robot
        self._phi3 = math.atan2(float(r.d[3]), float(r.a[2]))

    # ------------------------------------------------------------------------------ frames
    def _tool(self, tool: ToolData, what: str) -> tuple[int, FloatArray]:
        """Index and transform (m) of a tool; a stationary tool is refused."""
        key = (tool.robhold, *_floats(tool.tframe.trans), *_floats(tool.tframe.rot))
        idx = self._tool_index.get(key)
        if idx is None:
            if not tool.robhold:
                raise ControllerError(
                    "ERR_ARGVALERR",
                    f"{what}: tool {tool.name or '(unnamed)'} has robhold FALSE (a stationary "
                    "tool); this controller model supports robot-held tools only")
            self._check_quat(tool.tframe.rot, f"{what}: tool {tool.name} tframe.rot", None)
            Tt = _pose_matrix(tool.tframe.trans, tool.tframe.rot)
            self._tools.append(Tt)
            self._tool_inv.append(invert_transform(Tt))
            idx = len(self._tools) - 1
            self._tool_index[key] = idx
        return idx, self._tools[idx]

    def _wobj(self, wobj: WObjData, what: str) -> FloatArray:
        """Object frame in world, ``uframe * oframe`` (m)."""
        return self._wobj_frame(wobj, what)[0]

    def _wobj_frame(self, wobj: WObjData,
                    what: str) -> tuple[FloatArray, tuple[float, float, float, float]]:
        """Object frame in world (m) and its rotation as a unit quaternion."""
        key = (wobj.robhold, wobj.ufprog, *_floats(wobj.uframe.trans), *_floats(wobj.uframe.rot),
               *_floats(wobj.oframe.trans), *_floats(wobj.oframe.rot))
        hit = self._wobj_cache.get(key)
        if hit is not None:
            return hit
        if wobj.robhold or not wobj.ufprog:
            raise ControllerError(
                "ERR_ARGVALERR",
                f"{what}: work object {wobj.name or '(unnamed)'} is robot-held or has a moving "
                "user frame (ufprog FALSE); this controller model supports fixed work objects only")
        self._check_quat(wobj.uframe.rot, f"{what}: work object {wobj.name} uframe.rot", None)
        self._check_quat(wobj.oframe.rot, f"{what}: work object {wobj.name} oframe.rot", None)
        W = _pose_matrix(wobj.uframe.trans, wobj.uframe.rot) @ _pose_matrix(
            wobj.oframe.trans, wobj.oframe.rot)
        out = (W, _qmul(_unit(wobj.uframe.rot), _unit(wobj.oframe.rot)))
        self._wobj_cache[key] = out
        return out

    def _check_quat(self, rot: Sequence[float], what: str, pos: Pos | None) -> None:
        n2 = float(sum(float(c) * float(c) for c in rot))
        err = abs(n2 - 1.0)
        if err > ORIENT_UNUSABLE or not math.isfinite(err):
            raise ControllerError(
                "ERR_ILLQUAT",
                f"{what} {_fmt(rot, 6)} is not normalised: q1^2+q2^2+q3^2+q4^2 = {n2:.6g}; "
                f"an error above {ORIENT_UNUSABLE:g} makes an orientation unusable "
                "(RAPID NOrient)")
        if err > ORIENT_SLIGHT and pos is not None:
            self.warnings.append((pos, f"{what} {_fmt(rot, 6)} is slightly unnormalised "
                                       f"(q1^2+..+q4^2 = {n2:.7g}); normalised"))

    def _target_matrix(self, target: RobTarget, wobj: WObjData, what: str, pos: Pos) -> FloatArray:
        self._check_quat(target.rot, f"{what}: orient", pos)
        bad_conf = confdata_problem(target.robconf)
        if bad_conf is not None:
            # RobotWare's own error number for it was not found; the argument is wrong.
            raise ControllerError("ERR_ARGVALERR", f"{what}: robconf {_fmt(target.robconf, 3)}: "
                                  f"{bad_conf}")
        return self._wobj(wobj, what) @ _pose_matrix(target.trans, target.rot)

    @staticmethod
    def _describe(target: RobTarget) -> str:
        return (f"target {_fmt(target.trans)} mm, orient {_fmt(target.rot, 5)}, "
                f"robconf {list(target.robconf)}")

    # ------------------------------------------------------------------------------ checks
    def _range_violation(self, q: FloatArray) -> tuple[int, int, float, float] | None:
        """First (sample, axis, value rad, excess rad) out of range in ``q[n, 6]``, or None."""
        lo, hi = self.robot.q_min, self.robot.q_max
        excess = np.maximum(lo - q, q - hi)  # > 0 outside
        bad = excess > 1e-9
        if not bad.any():
            return None
        k = int(np.argmax(bad.any(axis=1)))
        j = int(np.argmax(excess[k]))
        # Report the worst excess of that axis over the whole path: "by how much".
        worst = int(np.argmax(excess[:, j]))
        return k, j, float(q[worst, j]), float(excess[worst, j])

    def _range_message(self, j: int, value: float, excess: float) -> str:
        r = self.robot
        return (f"50050 Position outside reach: axis {j + 1} would be at "
                f"{math.degrees(value):.2f} deg, {math.degrees(excess):.2f} deg beyond its "
                f"working range {math.degrees(r.q_min[j]):.0f}..{math.degrees(r.q_max[j]):.0f} deg")

    def _singular(self, q: FloatArray) -> tuple[int, str] | None:
        """First sample of ``q[n, 6]`` (rad) too close to a singularity, with the reason."""
        r = self.robot
        th = q + r.theta_offset
        wrist = np.abs(np.sin(th[:, 4]))
        t2, t3 = th[:, 1], th[:, 2]
        t23 = t2 + t3
        rc = r.a[0] + r.a[1] * np.cos(t2) + r.a[2] * np.cos(t23) - r.d[3] * np.sin(t23)
        elbow = np.abs(np.sin(t3 + self._phi3))
        bad_w = wrist < self.wrist_sing
        bad_s = np.abs(rc) < self.shoulder_sing
        bad_e = elbow < _ELBOW_SING
        bad = bad_w | bad_s | bad_e
        if not bad.any():
            return None
        k = int(np.argmax(bad))
        if bad_w[k]:
            why = (f"axis 5 at {math.degrees(q[k, 4]):.2f} deg is within "
                   f"{math.degrees(math.asin(self.wrist_sing)):.2f} deg of the wrist singularity")
        elif bad_s[k]:
            why = (f"the wrist centre passes {abs(rc[k]) / _MM:.1f} mm from axis 1 "
                   "(shoulder singularity)")
        else:
            why = "the arm is stretched out (elbow singularity)"
        return k, f"50026 Close to singularity: {why}"

    def _flip(self, path: FloatArray, s: FloatArray, poses: Callable[[FloatArray], FloatArray],
              branch: int) -> tuple[int, str] | None:
        """A configuration flip between two samples of ``path[n+1, 6]`` (rad), or None.

        A step above ``_JUMP`` is either fast motion sampled coarsely (the axis-speed resampling
        will shrink it) or a discontinuity of the branch, where the path crosses a singularity
        between two samples. Resampling that one step 64 times finer tells them apart: a
        discontinuity keeps a large step however fine the sampling."""
        steps = np.abs(np.diff(path, axis=0)).max(axis=1)
        big = np.nonzero(steps > _JUMP)[0]
        if big.size == 0:
            return None
        k = int(big[0])
        sub = np.linspace(s[k], s[k + 1], 65)
        q8 = kinematics.ik(self.robot, poses(sub))
        qb = q8[:, branch]
        fine_steps = np.abs(_wrap(np.diff(qb, axis=0)))
        if not np.isnan(qb).any() and fine_steps.max() <= 0.5 * _JUMP:
            return None
        j = int(np.argmax(np.abs(path[k + 1] - path[k])))
        jump = math.degrees(abs(float(path[k + 1, j] - path[k, j])))
        return k + 1, (f"50026 Close to singularity: the configuration flips, axis {j + 1} "
                       f"jumps {jump:.1f} deg between two steps (the path crosses a singularity)")

    # ------------------------------------------------------------------------------ log
    def _commit(self, path: FloatArray, tool_idx: int, speed: FloatArray,
                limit: NDArray[np.int64]) -> None:
        """Append the steps ``path[n, 6]`` (rad, one per period) with their TCP speed (m/s)
        and limit codes, and advance the clock by ``n`` periods."""
        n = path.shape[0]
        if n == 0:
            return
        if self._profile is not None:
            # A TriggL/J/C is running: keep its steps for the trigger times.
            self._profile.append((self.now, self.q.copy(), path, tool_idx))
        if self.keep_log:
            self._chunks_t.append(self.now + self.period * np.arange(1, n + 1))
            self._chunks_q.append(path)
            self._chunks_tool.append(tool_idx)
            self._chunks_speed.append(np.asarray(speed, dtype=np.float64) / _MM)
            self._chunks_limit.append(np.asarray(limit, dtype=np.int64))
            self._log_cache = None
        self.now += n * self.period
        self.q = path[-1].copy()

    def _record(self, kind: str, pos: Pos, t0: float, steps: int, limited: str,
                length_m: float, zone: ZoneData) -> MotionRecord:
        prev = self.motions[-1] if self.motions else None
        rec = MotionRecord(kind=kind, pos=pos, t_start=t0, duration=steps * self.period,
                           steps=steps, limited_by=limited, length_mm=length_m / _MM,
                           zone=zone.name or ("fine" if zone.finep
                                              else f"pzone_tcp {float(zone.pzone_tcp):g} mm"),
                           zone_mm=0.0 if zone.finep else float(zone.pzone_tcp),
                           fine=bool(zone.finep), blend_mm=0.0 if zone.finep else None)
        if prev is not None and prev.blend_mm is None:
            # RobotWare halves the zone on short segments (half the shorter neighbour).
            prev.blend_mm = min(prev.zone_mm, prev.length_mm / 2.0, rec.length_mm / 2.0)
        self.motions.append(rec)
        return rec

    # ------------------------------------------------------------------------------ clock
    def signal_changed(self, name: str, value: float, t: float) -> None:
        """An output changed at ``t`` (s, the interpreter's clock). While moves are queued that
        clock stands at the end of the executed motion. RobotWare runs a logical instruction
        after a move with a fly-by point as the robot enters that move's corner path (the
        zone), after a stop point (``fine``) when the robot stands, and does not stop the
        path for it (issue 18 quotes the zonedata page, "a corner path is generated as soon
        as the edge of the zone is reached"; the RAPID Reference Manual, Motion and I/O
        Principles, "Synchronization with logical instructions", BaseWare OS 3.x, p. 6-28 as
        retrieved at yumpu.com/en/document/view/5679047, states the stop-point case and, for
        ``\\Conc``, execution a planning time before the zone; the sequential sentence itself
        was not retrieved). So the change waits here, without
        stopping the chain, and takes effect when the chain runs (:meth:`_flush`): at the
        time the TCP is the move's corner-path radius before its target (the zone, halved on
        short segments as the blend is; where this model stops the chain there, the same
        distance before the stop), plus any delay the change had after the instruction.
        The interpreter's signal history is moved to the same time (``on_retime``)."""
        if not self._pending:
            super().signal_changed(name, value, t)
            return
        k = len(self._pending) - 1
        d = self._deferred
        entry = (k, name, value, t, max(t - self.now, 0.0))
        if len(d) > 1 and d[-1][:2] == (k, name) and d[-2][:2] == (k, name) \
                and d[-1][3] == t and d[-2][3] == t:
            d[-1] = entry  # of a run of changes at one instant the first and the last count
        else:
            d.append(entry)

    def _corner_entry(self, chain: motion.Chain, plan: motion.Plan, i: int) -> float:
        """When (s from the chain's start) the TCP enters the corner path at the end of the
        chain's segment ``i``: the blend's start; at the chain's last segment (a stop), the
        same distance before its target (its zone, at most half its length)."""
        if i < chain.m - 1:
            tau_a = float(chain.ta[i])
        else:
            L = float(chain.length[i])
            r = min(float(chain.segments[i].zone), 0.5 * L)
            tau_a = float(chain.T[i + 1]) - (r / L if L > 0 else 0.0) * float(chain.tau_seg[i])
        return float(np.interp(tau_a, plan.profile.tau, plan.profile.t))

    # ------------------------------------------------------------------------------ look-ahead
    def _queue(self, seg: motion.Segment, rec: MotionRecord, tool_idx: int, what: str,
               q_before: FloatArray) -> None:
        """Queue a validated Cartesian segment that starts at joints ``q_before`` (rad). The
        corner paths are checked when the chain is planned (:meth:`_flush`)."""
        if self._pending and tool_idx != self._pending_tool:
            self._flush()
        if not self._pending:
            self._pending_q0 = q_before.copy()
            self._pending_tool = tool_idx
        self._pending.append(seg)
        self._pending_rec.append(rec)

    def _check_corners(self, plan: motion.Plan, recs: list[MotionRecord]) -> None:
        """Axis ranges and singularities along the blended parts of a planned chain (the
        exact parts were checked when their instructions ran)."""
        k = np.flatnonzero(plan.grid_blend)
        if k.size == 0:
            return
        q = plan.grid_q[k]
        viol = self._range_violation(q)
        sing = self._singular(q)
        if viol is None and sing is None:
            return
        if viol is not None:
            i, j, value, excess = viol
            why = self._range_message(j, value, excess)
        else:
            assert sing is not None
            i, why = sing
        rec = recs[int(plan.grid_seg[k[i]])]
        raise CornerError("ERR_ROBLIMIT",
                          f"the corner path at the zone of {rec.kind} at {rec.pos}: {why}",
                          rec.pos)

    def _flush(self) -> None:
        """Plan and execute the queued chain (:mod:`rapidgen.controller.motion`): split at corners
        that cannot be blended, each part from rest to rest."""
        if not self._pending:
            return
        segs, recs, tool_idx = self._pending, self._pending_rec, self._pending_tool
        self._pending, self._pending_rec = [], []
        deferred, self._deferred = self._deferred, []
        applied: list[tuple[float, str, float, float]] = []
        q_end = self.q.copy()
        self.q = self._pending_q0.copy()
        stops = motion.Chain(segs).stops() if len(segs) > 1 else np.zeros(0, dtype=np.int64)
        bounds = [0, *(int(c) + 1 for c in stops), len(segs)]
        for a, b in itertools.pairwise(bounds):
            part = segs[a:b]
            chain = motion.Chain(part)
            try:
                plan = motion.plan_chain(self.robot, chain, self.q, self.limits, self.period,
                                         with_samples=True)
            except motion.PathError as exc:
                rec = recs[a + exc.segment]
                raise CornerError("ERR_OUTSIDE_REACH",
                                  f"50050 Position outside reach: the corner path at the zone "
                                  f"of {rec.kind} at {rec.pos}: {exc} (TCP "
                                  f"{_fmt(exc.where / _MM)} mm in world)", rec.pos) from None
            self._check_corners(plan, recs[a:b])
            t0 = self.now
            for k, name, value, t_rep, delay in deferred:
                if a <= k < b:
                    applied.append((t0 + self._corner_entry(chain, plan, k - a) + delay,
                                    name, value, t_rep))
            n = plan.q.shape[0]
            # Rows (end of each period) that fall into each segment's programmed span.
            edges = np.searchsorted(self.period * np.arange(1, n + 1), plan.t_corner[1:-1],
                                    side="left")
            first = np.concatenate([[0], edges])
            last = np.concatenate([edges, [n]])
            for i, rec in enumerate(recs[a:b]):
                rec.t_start = t0 + float(plan.t_corner[i])
                rec.motion_time = float(plan.t_corner[i + 1] - plan.t_corner[i])
                end = n * self.period if i == b - a - 1 else float(plan.t_corner[i + 1])
                rec.duration = end - float(plan.t_corner[i])
                rec.steps = int(last[i] - first[i])
                # What held the speed for most of the segment (the programmed speed if none).
                held = motion.dominant_limit(plan.limit[first[i]:last[i]])
                if held > 0:
                    rec.limited_by = motion.limit_name(held)
            self._commit(plan.q, tool_idx, plan.tcp_speed, plan.limit)
            if n:
                # The end of a chain is the target itself (its validated joints).
                self.q = plan.q[-1].copy()
        self.q = q_end
        for t_act, name, value, t_rep in applied:
            super().signal_changed(name, value, t_act)
            if self.on_retime is not None:
                self.on_retime(name, t_rep, value, t_act)

    def finish(self) -> None:
        """Execute the motions still queued (the last zone point becomes a stop point, as at
        a program's end). :meth:`joint_log` calls it; call it before reading :attr:`now` or
        :attr:`motions` after a run. A corner path that cannot be followed raises
        :class:`CornerError`; :func:`finish_run` turns it into the interpreter's positioned
        error."""
        self._flush()

    def joint_log(self) -> JointLog:
        """The joint log so far (module docstring); empty when ``log=False``. Executes the
        queued motions first (:meth:`finish`)."""
        self._flush()
        if self._log_cache is not None:
            return self._log_cache
        if not self._chunks_q:
            z = np.zeros((0,))
            log = JointLog(z, np.zeros((0, 6)), np.zeros((0, 3)), np.zeros((0, 4)), z.copy(),
                           z.copy(), np.zeros((0,), dtype=np.int64))
        else:
            q = np.concatenate(self._chunks_q)
            t = np.concatenate(self._chunks_t)
            idx = np.concatenate([np.full(c.shape[0], i, dtype=np.int64)
                                  for c, i in zip(self._chunks_q, self._chunks_tool, strict=True)])
            tools = np.stack(self._tools)
            T = kinematics.fk(self.robot, q) @ tools[idx]
            log = JointLog(
                t=t,
                joints=np.degrees(q),
                xyz=T[:, :3, 3] / _MM,
                quat=quaternion_from_matrix(T[:, :3, :3]),
                manipulability=self._task.manipulability(q),
                tcp_speed=np.concatenate(self._chunks_speed),
                limit=np.concatenate(self._chunks_limit),
                signals=self._signal_columns(t),
            )
        self._log_cache = log
        return log

    def _signal_columns(self, t: FloatArray) -> dict[str, FloatArray]:
        """Each changed output's value at the log times ``t`` (s): the last change at or
        before the row's time (changes reported by the interpreter, possibly out of order)."""
        cols: dict[str, FloatArray] = {}
        changes = sorted(self.signal_log, key=lambda c: c[0])
        for name in dict.fromkeys(n for _, n, _ in changes):
            ts = np.array([c[0] for c in changes if c[1] == name])
            vs = np.array([c[2] for c in changes if c[1] == name])
            idx = np.searchsorted(ts, t + 1e-12, side="right") - 1
            # Before its first change an output has its initial value (the signal file's).
            cols[name] = np.where(idx >= 0, vs[np.maximum(idx, 0)],
                                  self.signal_initial.get(name, 0.0))
        return cols

    # ------------------------------------------------------------------------------ triggers
    def trigg_move(self, kind: str, to_point: RobTarget, speed: SpeedData, zone: ZoneData,
                   tool: ToolData, wobj: WObjData, *, cir_point: RobTarget | None = None,
                   time: float | None, triggers: tuple[Trigger, ...], pos: Pos) -> list[float]:
        """``TriggL/J/C``: the move, then each trigger's firing time at an interpolation step
        (s) from the steps this motion produced (:meth:`motion_profile`)."""
        self._flush()  # the trigger's t0 is the end of what is queued before it
        self._profile = []
        try:
            return super().trigg_move(kind, to_point, speed, zone, tool, wobj,
                                      cir_point=cir_point, time=time, triggers=triggers, pos=pos)
        finally:
            self._profile = None

    def motion_profile(self, t0: float) -> tuple[list[float], list[float]]:
        """The steps of the motion since ``t0`` (s): their times and the TCP path length (mm)
        reached at each, from the TCP position at ``t0``. The trigger's motion is executed
        first (it ends its chain: a zone at a TriggL/J/C acts as a stop point)."""
        self._flush()
        chunks = self._profile or []
        if not chunks:
            return [t0, self.now], [0.0, 0.0]
        times = [chunks[0][0]]
        qs = [chunks[0][1][None, :]]
        tools = [chunks[0][3]]
        for t_before, _, path, tool_idx in chunks:
            times.extend((t_before + self.period * np.arange(1, path.shape[0] + 1)).tolist())
            qs.append(path)
            tools.extend([tool_idx] * path.shape[0])
        q = np.concatenate(qs)
        T = kinematics.fk(self.robot, q) @ np.stack(self._tools)[np.asarray(tools)]
        xyz = T[:, :3, 3] / _MM
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xyz, axis=0), axis=1))])
        return times, s.tolist()

    # ------------------------------------------------------------------------------ timing
    def _steps(self, seconds: float) -> int:
        """Whole periods covering ``seconds`` (``_STEP_TOL`` absorbs float32 rounding)."""
        if seconds <= 0.0:
            return 0
        self.check_time(seconds)  # the run's time budget, before anything is allocated
        return max(1, math.ceil(seconds / self.period - _STEP_TOL))

    def _programmed_time(self, what: str, length: float, angle: float, speed: SpeedData,
                         time: float | None) -> tuple[float, str]:
        """Duration (s) from TCP length (m) and reorientation (rad), or ``\\T``."""
        if time is not None:
            if not (time >= 0.0 and math.isfinite(time)):
                raise ControllerError("ERR_ARGVALERR", f"{what}: \\T must be >= 0 s, got {time}")
            return float(time), "\\T"
        t_tcp = t_ori = 0.0
        if length > 1e-12:
            if not speed.v_tcp > 0.0:
                raise ControllerError(
                    "ERR_ARGVALERR", f"{what}: speeddata v_tcp must be > 0 mm/s, got {speed.v_tcp}")
            t_tcp = length / (speed.v_tcp * _MM)
        if angle > 1e-12:
            if not speed.v_ori > 0.0:
                raise ControllerError(
                    "ERR_ARGVALERR",
                    f"{what}: speeddata v_ori must be > 0 deg/s, got {speed.v_ori}")
            t_ori = angle / math.radians(speed.v_ori)
        if t_tcp == 0.0 and t_ori == 0.0:
            return 0.0, "none"
        return (t_tcp, "v_tcp") if t_tcp >= t_ori else (t_ori, "v_ori")

    # ------------------------------------------------------------------------------ motion
    def move_l(self, to_point: RobTarget, speed: SpeedData, zone: ZoneData, tool: ToolData,
               wobj: WObjData, *, time: float | None, pos: Pos) -> None:
        """``MoveL``: straight TCP line, slerped orientation (module docstring)."""
        self._cartesian("MoveL", None, to_point, speed, zone, tool, wobj, time, pos)

    def move_c(self, cir_point: RobTarget, to_point: RobTarget, speed: SpeedData,
               zone: ZoneData, tool: ToolData, wobj: WObjData, *, time: float | None,
               pos: Pos) -> None:
        """``MoveC``: circle through ``cir_point`` to ``to_point`` (module docstring)."""
        self._cartesian("MoveC", cir_point, to_point, speed, zone, tool, wobj, time, pos)

    def _cartesian(self, instr: str, via: RobTarget | None, target: RobTarget,
                   speed: SpeedData, zone: ZoneData, tool: ToolData, wobj: WObjData,
                   time: float | None, pos: Pos) -> None:
        what = f"{instr} to {self._describe(target)}"
        tool_idx, _ = self._tool(tool, instr)
        T_goal = self._target_matrix(target, wobj, instr, pos)
        quat1 = _qmul(self._wobj_frame(wobj, instr)[1], _unit(target.rot))
        T_start, quat0 = self._start_pose(tool_idx)
        p0, p1 = T_start[:3, 3], T_goal[:3, 3]
        if via is None:
            length = float(np.linalg.norm(p1 - p0))

            def positions(s: FloatArray) -> FloatArray:
                return np.asarray(p0 + s[:, None] * (p1 - p0), dtype=np.float64)
        else:
            self._check_quat(via.rot, f"{instr}: CirPoint orient", pos)
            pv = (self._wobj(wobj, instr) @ _pose_matrix(via.trans, via.rot))[:3, 3]
            centre, u, v, radius, sweep = _circle(p0, pv, p1, what)
            length = radius * sweep

            def positions(s: FloatArray) -> FloatArray:
                a = s * sweep
                return np.asarray(centre + radius * (np.cos(a)[:, None] * u
                                                     + np.sin(a)[:, None] * v), dtype=np.float64)
        angle = _qangle(quat0, quat1)
        t_prog, prog_kind = self._programmed_time(what, length, angle, speed, time)
        n = self._steps(t_prog)
        Tt_inv = self._tool_inv[tool_idx]
        qd_max = self.robot.qd_max
        branch = -1
        path = self.q[None, :]

        def tcp_poses(s: FloatArray) -> FloatArray:
            T = np.zeros((s.shape[0], 4, 4))
            T[:, :3, :3] = matrix_from_quaternion(quaternion_slerp(quat0, quat1, s))
            T[:, :3, 3] = positions(s)
            T[:, 3, 3] = 1.0
            return T

        def tool0_poses(s: FloatArray) -> FloatArray:
            return np.asarray(tcp_poses(s) @ Tt_inv, dtype=np.float64)

        pre = (self._prefetched.pop(_segment_key(tool_idx, n, T_start, T_goal, quat0, quat1),
                                    None) if self._prefetched and via is None else None)
        for _ in range(_MAX_RESAMPLE):
            s = np.arange(n + 1, dtype=np.float64) / max(n, 1)
            if pre is not None:
                # The same poses and IK, computed for many segments at once.
                T, q8 = pre
                pre = None
            else:
                T = tcp_poses(s)
                if n > 0:
                    T[-1] = T_goal  # the end is the target itself, not its reconstruction
                q8 = kinematics.ik(self.robot, T @ Tt_inv)
            if branch < 0:
                branch = self._start_branch(q8[0], what)
            path = self._continue(q8[:, branch])
            bad = np.asarray(np.isnan(path).any(axis=1), dtype=np.bool_)
            if bad.any():
                self._raise_reach(what, q8, bad, T, n)
            sing = self._singular(path)
            if sing is None and n > 0:
                sing = self._flip(path, s, tool0_poses, branch)
            if sing is not None:
                k, why = sing
                raise ControllerError("ERR_ROBLIMIT", f"{what}: {why}, at "
                                      f"{100.0 * k / max(n, 1):.0f}% of the path (TCP "
                                      f"{_fmt(T[k, :3, 3] / _MM)} mm in world)")
            if n == 0:
                break
            rates = np.max(np.abs(np.diff(path, axis=0)), axis=0) / qd_max
            need_n = self._steps(float(np.max(rates)) * n)
            if need_n <= n:
                break
            n = need_n
        viol = self._range_violation(path)
        if viol is not None:
            k, j, value, excess = viol
            raise ControllerError("ERR_ROBLIMIT", f"{what}: {self._range_message(j, value, excess)}"
                                  f" (first at {100.0 * k / max(n, 1):.0f}% of the path)")
        if self.conf_l_on:
            reached = [int(c) for c in kinematics.confdata(self.robot, path[-1])]
            want = [int(c) for c in target.robconf]
            off = [abs(a - b) for a, b in zip(reached[:3], want[:3], strict=True)]
            if reached[3] != want[3] or max(off) > 1:
                raise ControllerError(
                    "ERR_ROBLIMIT",
                    f"{what}: configuration mismatch: the {instr} path reaches confdata "
                    f"{reached}, the target asks for {want} (ConfL \\On: cfx must match and "
                    "axes 1, 4, 6 must end within 90 deg of their programmed quadrant; ConfL "
                    "\\Off accepts the reached configuration)")
        self.q = path[-1].copy()
        self._pose = (tool_idx, T_goal, quat1)
        rec = self._record(instr, pos, math.nan, 0, prog_kind, length, zone)
        if t_prog <= 0.0:
            # Nothing to move (the target is the current pose).
            rec.t_start, rec.duration, rec.motion_time = self.now, 0.0, 0.0
            if self._pending:
                self._flush()
            return
        seg = motion.Segment(
            kind="L" if via is None else "C", p0=np.array(p0), p1=np.array(p1),
            quat0=np.array(quat0), quat1=np.array(quat1), length=length, angle=angle,
            tau=t_prog, tool_inv=Tt_inv, branch=branch,
            t_min=float(np.max(np.sum(np.abs(np.diff(path, axis=0)), axis=0) / qd_max)),
            v_ori=0.0 if time is not None else math.radians(speed.v_ori),
            zone=0.0 if zone.finep else float(zone.pzone_tcp) * _MM,
            zone_ori=0.0 if zone.finep else float(zone.pzone_ori) * _MM)
        if via is not None:
            seg.centre, seg.eu, seg.ev, seg.radius, seg.sweep = (centre, u, v, radius,
                                                                  sweep)
        self._queue(seg, rec, tool_idx, what, path[0])
        if zone.finep:
            self._flush()

    def prefetch_moves(self, targets: Sequence[RobTarget], speed: SpeedData, tool: ToolData,
                       wobj: WObjData) -> None:
        """Announce a run of ``MoveL`` to ``targets`` (in order, from the current pose, at
        ``speed`` without ``\\T``): the sampled TCP poses of every segment and their inverse
        kinematics are computed here in one batch instead of per instruction (numpy's cost per
        call dominates a short segment). :meth:`_cartesian` takes a segment's result only when
        its inputs (tool, steps, start and end pose) are exactly the ones computed here, so a
        run that goes otherwise is computed as usual; the arithmetic per pose is the same, and
        the results are identical. Nothing is checked or changed here besides that store."""
        if not targets:
            return
        tool_idx, _ = self._tool(tool, "MoveL")
        W, wq = self._wobj_frame(wobj, "MoveL")
        Tt_inv = self._tool_inv[tool_idx]
        T_start, quat0 = self._start_pose(tool_idx)
        keys, q0s, q1s, p0s, p1s, us, goals, ends = [], [], [], [], [], [], [], []
        for target in targets:
            T_goal = W @ _pose_matrix(target.trans, target.rot)
            quat1 = _qmul(wq, _unit(target.rot))
            p0, p1 = T_start[:3, 3], T_goal[:3, 3]
            try:
                t_prog, _ = self._programmed_time("MoveL", float(np.linalg.norm(p1 - p0)),
                                                  _qangle(quat0, quat1), speed, None)
            except ControllerError:
                break  # the instruction itself will report it
            n = self._steps(t_prog)
            if n > 0:
                keys.append(_segment_key(tool_idx, n, T_start, T_goal, quat0, quat1))
                u = np.arange(n + 1, dtype=np.float64) / n
                us.append(u)
                q0s.append(quat0)
                q1s.append(quat1)
                p0s.append(p0)
                p1s.append(p1 - p0)
                goals.append(T_goal)
                ends.append(n + 1)
            T_start, quat0 = T_goal, quat1
        if not keys:
            return
        u = np.concatenate(us)
        # Every segment's start, end and direction, repeated for each of its samples.
        counts = np.asarray(ends)

        def per_sample(v: list[Any]) -> FloatArray:
            return np.repeat(np.asarray(v, dtype=np.float64), counts, axis=0)

        T = np.zeros((u.size, 4, 4))
        T[:, :3, :3] = matrix_from_quaternion(quaternion_slerp(per_sample(q0s), per_sample(q1s),
                                                               u))
        T[:, :3, 3] = per_sample(p0s) + u[:, None] * per_sample(p1s)
        T[:, 3, 3] = 1.0
        last = np.cumsum(ends) - 1
        T[last] = np.stack(goals)  # each segment ends at its target itself
        q8 = kinematics.ik(self.robot, T @ Tt_inv)
        for key, a, b in zip(keys, last - np.asarray(ends) + 1, last + 1, strict=True):
            self._prefetched[key] = (T[a:b], q8[a:b])

    def _start_pose(self, tool_idx: int) -> tuple[FloatArray, tuple[float, float, float, float]]:
        """The current TCP pose in world (m) and its unit quaternion, for tool ``tool_idx``."""
        if self._pose is not None and self._pose[0] == tool_idx:
            return self._pose[1], self._pose[2]
        T = kinematics.fk(self.robot, self.q) @ self._tools[tool_idx]
        q = quaternion_from_matrix(T[:3, :3])
        return T, (float(q[0]), float(q[1]), float(q[2]), float(q[3]))

    def _start_branch(self, q8_start: FloatArray, what: str) -> int:
        """The IK branch whose solution at the start pose is the current joints."""
        d = np.abs(_wrap(q8_start - self.q[None, :]))
        dist = np.where(np.isnan(d).any(axis=1), np.inf, d.max(axis=1))
        b = int(np.argmin(dist))
        if not dist[b] < 1e-6:
            # Only at a singularity (axes 4 and 6 not separable) does no branch reproduce the
            # current joints; a Cartesian move cannot start there.
            raise ControllerError("ERR_ROBLIMIT", f"{what}: 50026 Close to singularity: the move "
                                  f"starts in a singular configuration "
                                  f"{_fmt(np.degrees(self.q))} deg")
        return b

    def _continue(self, qb: FloatArray) -> FloatArray:
        """Unwrap a branch's samples ``qb[n+1, 6]`` (rad) so they continue the current joints."""
        steps = _wrap(np.diff(qb, axis=0))
        first = _wrap(qb[0] - self.q)  # ~0: the start is the current pose
        out = np.empty_like(qb)
        out[0] = self.q + first
        out[1:] = out[0] + np.cumsum(steps, axis=0)
        return out

    def _raise_reach(self, what: str, q8: FloatArray, bad: NDArray[np.bool_], T: FloatArray,
                     n: int) -> None:
        if np.isnan(q8[-1]).all():
            raise ControllerError("ERR_OUTSIDE_REACH",
                                  f"{what}: 50050 Position outside reach: the target is beyond "
                                  "the arm's reach")
        k = int(np.argmax(bad))
        if np.isnan(q8[k]).all():
            raise ControllerError(
                "ERR_OUTSIDE_REACH",
                f"{what}: 50050 Position outside reach: the path leaves the arm's reach at "
                f"{100.0 * k / max(n, 1):.0f}% (TCP {_fmt(T[k, :3, 3] / _MM)} mm in world)")
        raise ControllerError(
            "ERR_ROBLIMIT",
            f"{what}: the configuration followed from the start cannot continue at "
            f"{100.0 * k / max(n, 1):.0f}% of the path (TCP {_fmt(T[k, :3, 3] / _MM)} mm in "
            "world); the target is reachable only in another configuration")

    def move_j(self, to_point: RobTarget, speed: SpeedData, zone: ZoneData, tool: ToolData,
               wobj: WObjData, *, time: float | None, pos: Pos) -> None:
        """``MoveJ``: axis-interpolated move to the IK solution of the target."""
        what = f"MoveJ to {self._describe(to_point)}"
        tool_idx, Tt = self._tool(tool, "MoveJ")
        T_tool0 = self._target_matrix(to_point, wobj, "MoveJ", pos) @ invert_transform(Tt)
        conf = to_point.robconf if self.conf_j_on else None
        q_goal = self._solve(T_tool0, conf, what, near=self.q)
        self._joint_move("MoveJ", q_goal, speed, zone, tool_idx, time, pos)
        self._pose = (tool_idx, T_tool0 @ Tt,
                      _qmul(self._wobj_frame(wobj, "MoveJ")[1], _unit(to_point.rot)))

    def move_abs_j(self, to_joint: JointTarget, speed: SpeedData, zone: ZoneData,
                   tool: ToolData, wobj: WObjData, *, time: float | None, pos: Pos) -> None:
        """``MoveAbsJ``: axis-interpolated move to joint angles (deg)."""
        tool_idx, _ = self._tool(tool, "MoveAbsJ")
        self._wobj(wobj, "MoveAbsJ")
        q_goal = np.radians(np.asarray(to_joint.robax, dtype=np.float64))
        viol = self._range_violation(q_goal[None, :])
        if viol is not None:
            _, j, value, excess = viol
            raise ControllerError("ERR_ROBLIMIT", f"MoveAbsJ to {_fmt(to_joint.robax)} deg: "
                                  f"{self._range_message(j, value, excess)}")
        self._joint_move("MoveAbsJ", q_goal, speed, zone, tool_idx, time, pos)

    def _joint_move(self, instr: str, q_goal: FloatArray, speed: SpeedData, zone: ZoneData,
                    tool_idx: int, time: float | None, pos: Pos) -> None:
        # A joint move is planned on its own, from rest to rest: a zone before it becomes a
        # stop point (module docstring, "Zones").
        self._flush()
        prev = self.motions[-1] if self.motions else None
        if prev is not None and prev.blend_mm is None:
            prev.blend_mm = 0.0
        Tt = self._tools[tool_idx]
        ends = kinematics.fk(self.robot, np.stack([self.q, q_goal])) @ Tt
        length = float(np.linalg.norm(ends[1, :3, 3] - ends[0, :3, 3]))
        quats = quaternion_from_matrix(ends[:, :3, :3])
        angle = _qangle(tuple(float(c) for c in quats[0]), tuple(float(c) for c in quats[1]))
        t_prog, limited = self._programmed_time(instr, length, angle, speed, time)
        dq = q_goal - self.q
        t0 = self.now
        n = 0
        if np.any(dq != 0.0):
            plan = motion.plan_joint_move(self.robot, self.q, q_goal, t_prog, Tt, self.limits,
                                          self.period)
            n = plan.q.shape[0]
            held = motion.dominant_limit(plan.limit)
            if held > 0:
                limited = motion.limit_name(held)
            self._commit(plan.q, tool_idx, plan.tcp_speed, plan.limit)
        self.q = q_goal.copy()
        self._pose = None
        rec = self._record(instr, pos, t0, n, limited, length, zone)
        rec.blend_mm = 0.0
        rec.motion_time = plan.duration if n else 0.0

    def _conf_match(self, q: FloatArray, want: NDArray[np.int64]) -> NDArray[np.bool_]:
        """Which rows of ``q[K, 6]`` (rad) have confdata ``want``. An axis within
        ``_QUADRANT_TOL`` of a quadrant boundary counts for both quadrants: IK puts an axis
        that is exactly at 0 deg at -1e-16 as readily as at +1e-16."""
        c = kinematics.confdata(self.robot, q)
        ok = c[:, 3] == want[3]
        for col, axis in enumerate((0, 3, 5)):
            a = q[:, axis]
            lo = np.floor((a - _QUADRANT_TOL) / (0.5 * math.pi))
            hi = np.floor((a + _QUADRANT_TOL) / (0.5 * math.pi))
            ok &= (lo == want[col]) | (hi == want[col])
        return np.asarray(ok & ~np.isnan(q).any(axis=1), dtype=np.bool_)

    def _solve(self, T_tool0: FloatArray, conf: Sequence[int] | None, what: str,
               near: FloatArray) -> FloatArray:
        """In-range IK solution (rad) of a tool0 pose (m): the one with confdata ``conf``, or
        with ``conf`` None the one the axes reach soonest from ``near``. Raises with the reason
        (reach, axis range, configuration) when there is none."""
        r = self.robot
        cands = kinematics.ik_all(r, T_tool0, within_limits=True)
        ok = ~np.isnan(cands).any(axis=1)
        if conf is not None:
            want = np.asarray([int(c) for c in conf], dtype=np.int64)
            ok &= self._conf_match(cands, want)
        if ok.any():
            cost = np.max(np.abs(cands - near[None, :]) / r.qd_max, axis=1)
            cost = np.where(ok, cost, np.inf)
            return np.asarray(cands[int(np.argmin(cost))], dtype=np.float64)
        # Why not: out of reach, out of range, or only other configurations.
        if np.isnan(kinematics.ik(r, T_tool0)).all():
            raise ControllerError("ERR_OUTSIDE_REACH", f"{what}: 50050 Position outside reach: "
                                  "the target is beyond the arm's reach")
        every = kinematics.ik_all(r, T_tool0, within_limits=False)
        valid = ~np.isnan(every).any(axis=1)
        if conf is not None:
            same = valid & self._conf_match(every, want)
            if same.any():
                q = every[int(np.argmax(same))]
                viol = self._range_violation(q[None, :])
                assert viol is not None  # in range it would have been found above
                _, j, value, excess = viol
                raise ControllerError("ERR_ROBLIMIT", f"{what}: with confdata {list(conf)}: "
                                      f"{self._range_message(j, value, excess)}")
            in_range = kinematics.ik_all(r, T_tool0, within_limits=True)
            ok_any = ~np.isnan(in_range).any(axis=1)
            if ok_any.any():
                confs = sorted({tuple(int(c) for c in kinematics.confdata(r, q))
                                for q in in_range[ok_any]})
                raise ControllerError(
                    "ERR_ROBLIMIT",
                    f"{what}: configuration mismatch: no solution with confdata {list(conf)}; "
                    f"reachable configurations: {', '.join(str(list(c)) for c in confs)}")
        # Every reachable solution is out of range: report the one that misses least.
        miss = np.maximum(r.q_min - every, every - r.q_max).max(axis=1)
        miss = np.where(valid, miss, np.inf)
        q = every[int(np.argmin(miss))]
        viol = self._range_violation(q[None, :])
        assert viol is not None
        _, j, value, amount = viol
        raise ControllerError("ERR_ROBLIMIT", f"{what}: {self._range_message(j, value, amount)}")

    # ------------------------------------------------------------------------------ clock
    def wait_time(self, seconds: float, pos: Pos) -> None:
        """``WaitTime``: the robot stands still; a zone point before it becomes a stop point."""
        self._flush()
        prev = self.motions[-1] if self.motions else None
        if prev is not None and prev.blend_mm is None:
            prev.blend_mm = 0.0
            self.warnings.append((prev.pos, f"50024 Corner path failure: {prev.kind} ends in a "
                                            f"zone ({prev.zone}) but is followed by WaitTime, so "
                                            "it becomes a stop point"))
        super().wait_time(seconds, pos)

    # ------------------------------------------------------------------------------ settings
    def conf_j(self, on: bool, pos: Pos) -> None:
        """``ConfJ \\On|\\Off``."""
        self.conf_j_on = bool(on)

    def conf_l(self, on: bool, pos: Pos) -> None:
        """``ConfL \\On|\\Off``."""
        self.conf_l_on = bool(on)

    def sing_area(self, mode: str, pos: Pos) -> None:
        """``SingArea``: recorded; the singularity checks apply in every mode (module docstring)."""
        self.sing_mode = mode

    # ------------------------------------------------------------------------------ state
    def _robtarget(self, q: FloatArray, tool: ToolData, wobj: WObjData, what: str) -> RobTarget:
        _, Tt = self._tool(tool, what)
        T = invert_transform(self._wobj(wobj, what)) @ kinematics.fk(self.robot, q) @ Tt
        p = T[:3, 3] / _MM
        quat = quaternion_from_matrix(T[:3, :3])
        c = kinematics.confdata(self.robot, q)
        return RobTarget(
            trans=(float(p[0]), float(p[1]), float(p[2])),
            rot=(float(quat[0]), float(quat[1]), float(quat[2]), float(quat[3])),
            robconf=(int(c[0]), int(c[1]), int(c[2]), int(c[3])),
        )

    def c_rob_t(self, tool: ToolData, wobj: WObjData, pos: Pos) -> RobTarget:
        """``CRobT``: the current TCP pose in the work object (mm), with its confdata."""
        return self._robtarget(self.q, tool, wobj, "CRobT")

    def c_joint_t(self, pos: Pos) -> JointTarget:
        """``CJointT``: the current joints (deg)."""
        d = np.degrees(self.q)
        return JointTarget(robax=(float(d[0]), float(d[1]), float(d[2]), float(d[3]),
                                  float(d[4]), float(d[5])))

    def calc_rob_t(self, joints: JointTarget, tool: ToolData, wobj: WObjData,
                   pos: Pos) -> RobTarget:
        """``CalcRobT``: forward kinematics of a jointtarget (deg) to a robtarget (mm)."""
        q = np.radians(np.asarray(joints.robax, dtype=np.float64))
        return self._robtarget(q, tool, wobj, "CalcRobT")

    def calc_joint_t(self, target: RobTarget, tool: ToolData, wobj: WObjData,
                     pos: Pos) -> JointTarget:
        """``CalcJointT``: the in-range IK solution with the target's confdata (deg)."""
        what = f"CalcJointT of {self._describe(target)}"
        _, Tt = self._tool(tool, "CalcJointT")
        T_tool0 = self._target_matrix(target, wobj, "CalcJointT", pos) @ invert_transform(Tt)
        q = np.degrees(self._solve(T_tool0, target.robconf, what, near=self.q))
        return JointTarget(robax=(float(q[0]), float(q[1]), float(q[2]), float(q[3]),
                                  float(q[4]), float(q[5])))


def _segment_key(tool_idx: int, n: int, T_start: FloatArray, T_goal: FloatArray,
                 quat0: Sequence[float], quat1: Sequence[float]) -> tuple[object, ...]:
    """The exact inputs of a MoveL segment's sampled poses (:meth:`RobotController.
    prefetch_moves`): tool, steps, start position, end pose and both quaternions."""
    return (tool_idx, n, T_start[:3, 3].tobytes(), T_goal.tobytes(), tuple(quat0),
            tuple(quat1))


def _circle(p0: FloatArray, pv: FloatArray, p1: FloatArray,
            what: str) -> tuple[FloatArray, FloatArray, FloatArray, float, float]:
    """Circle through ``p0``, ``pv``, ``p1`` (m): centre, in-plane unit axes ``u`` (towards
    ``p0``) and ``v`` (direction of travel at ``p0``), radius (m) and the sweep angle (rad) from
    ``p0`` through ``pv`` to ``p1``."""
    a = pv - p0
    b = p1 - p0
    nvec = np.cross(a, b)
    nn = float(np.dot(nvec, nvec))
    la, lb, lc = float(np.linalg.norm(a)), float(np.linalg.norm(b)), float(np.linalg.norm(p1 - pv))
    if min(la, lb, lc) < 1e-4 or math.sqrt(nn) < 1e-6 * la * lb:
        raise ControllerError(
            "ERR_ARGVALERR",
            f"{what}: the circle is undefined: start, CirPoint and ToPoint coincide within "
            "0.1 mm or lie on one line")
    # Circumcentre relative to p0: ((|a|^2 b - |b|^2 a) x (a x b)) / (2 |a x b|^2).
    rel = np.cross(float(np.dot(a, a)) * b - float(np.dot(b, b)) * a, nvec) / (2.0 * nn)
    centre = p0 + rel
    radius = float(np.linalg.norm(rel))
    u = -rel / radius
    w = nvec / math.sqrt(nn)
    v = np.cross(w, u)
    e = p1 - centre
    sweep = math.atan2(float(np.dot(e, v)), float(np.dot(e, u)))
    if sweep <= 0.0:
        sweep += _TWO_PI
    return centre, u, v, radius, sweep

