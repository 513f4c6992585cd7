"""A painting path written as a plain RAPID module: named robtargets and a ``main`` of MoveL.

This is the form an offline path planner hands a robot programmer, and the form
``rapidgen fit --path`` and ``rapidgen generate --path`` read back (:mod:`rapidgen.rapidpath`).
The orientations are the path's own (for the built-in car door: phi = 0); the confdata follow
one IK branch continuously (see :func:`_confdata`), and a target that branch cannot reach
within the axis ranges carries a comment saying it is not reachable as programmed. Units: mm
and quaternions scalar first, as RAPID.
"""

from __future__ import annotations

import numpy as np

from rapidgen.paths.taskpath import TaskPath
from rapidgen.rapid.codegen import robtarget_literal
from rapidgen.rapid.formatting import check_identifier, format_num
from rapidgen.rapid.templates import make_environment
from rapidgen.robot import kinematics
from rapidgen.robot.spec import Robot
from rapidgen.robot.tooldata import ToolData


def _confdata(robot: Robot, path: TaskPath, tool: ToolData, cfx: int
              ) -> tuple[np.ndarray, list[str]]:
    """confdata [cf1, cf4, cf6, cfx] per target, and a note per target (empty when reachable).

    One IK branch for the whole path, as a programmer teaches it: the branch (confdata cfx)
    that reaches the most targets within the axis ranges, ``cfx`` on a tie. Along the path
    each target takes the solution of that branch nearest the previous target's joints, so
    that the programmed confdata describe one continuous motion.
    """
    T0 = path.matrices() @ np.linalg.inv(tool.tframe)
    q = kinematics.ik_all(robot, T0, within_limits=True)  # (N, K, 6)
    conf = kinematics.confdata(robot, np.nan_to_num(q))
    ok = np.asarray(np.all(np.isfinite(q), axis=-1), dtype=bool)
    counts = [int(np.sum(np.any(ok & (conf[..., 3] == b), axis=1))) for b in range(8)]
    best = max(range(8), key=lambda b: (counts[b], b == cfx))
    out = np.zeros((len(path), 4), dtype=np.int64)
    notes: list[str] = []
    prev = 0.5 * (robot.q_min + robot.q_max)
    for i in range(len(path)):
        cand = np.flatnonzero(ok[i] & (conf[i, :, 3] == best))
        if cand.size == 0:
            notes.append(f"not reachable as programmed: no configuration of branch cfx={best} "
                         "within the axis ranges")
            out[i] = [0, 0, 0, best]
            continue
        k = cand[np.argmin(np.sum((q[i, cand] - prev) ** 2, axis=1))]
        prev = q[i, k]
        out[i] = conf[i, k]
        notes.append("")
    return out, notes


def render_path_module(path: TaskPath, robot: Robot, tool: ToolData, module: str,
                       tool_name: str = "tSprayGun", prefix: str = "p", cfx: int = 0,
                       header: list[str] | None = None, tool_note: str = "") -> str:
    """The RAPID text of ``path`` as module ``module`` (identifiers checked)."""
    check_identifier(module, "module name")
    check_identifier(tool_name, "tool name")
    width = max(3, len(str(len(path))))
    conf, notes = _confdata(robot, path, tool, cfx)
    targets = []
    for i in range(len(path)):
        name = check_identifier(f"{prefix}{i + 1:0{width}d}", "target name")
        value = robtarget_literal(path.p[i] * 1000.0, path.q[i], [int(c) for c in conf[i]], name)
        targets.append({"name": name, "value": value, "note": notes[i]})
    length = float(np.sum(np.linalg.norm(np.diff(path.p, axis=0), axis=1))) * 1000.0
    duration = float(path.t[-1] - path.t[0]) if path.t is not None else length / 250.0
    env = make_environment()
    return env.get_template("path_module.mod.j2").render(
        module=module, header=header or [], tool=tool_name, tooldata=tool.text,
        tool_note=tool_note or "as given", speed="vPath",
        v_tcp=format_num(round(length / duration, 1), "path speed"),
        duration=format_num(round(duration, 3), "duration"), targets=targets)
