"""A painting path written as a plain RAPID module: named robtargets and a ``main`` of MoveL.

This is the form an offline path planner hands a robot programmer, and the form
``rapidgen fit --path`` and ``rapidgen generate --path`` read back
(:mod:`rapidgen.paths.rapidmodule`).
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
from rapidgen.robot.configurations import nearest_configurations
from rapidgen.robot.spec import Robot
from rapidgen.robot.tooldata import ToolData


def _confdata(robot: Robot, path: TaskPath, tool: ToolData, cfx: int
              ) -> tuple[np.ndarray, list[str]]:
    """confdata [cf1, cf4, cf6, cfx] per target, and a note per target (empty when reachable).

    One IK branch for the whole path, as a programmer teaches it: the branch (confdata cfx)
    that reaches the most targets within the axis ranges, ``cfx`` on a tie; each target takes
    the solution of that branch nearest the previous target's joints, so that the programmed
    confdata describe one continuous motion (the "skip" policy of
    :func:`rapidgen.robot.configurations.nearest_configurations`).
    """
    pc = nearest_configurations(robot, path.matrices(), tool.tframe, cfx, "skip")
    notes = ["" if r else f"not reachable as programmed: no configuration of branch "
             f"cfx={pc.branch} within the axis ranges" for r in pc.reached]
    return pc.conf, notes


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
