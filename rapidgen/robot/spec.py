"""A robot arm as data: the DH table, joint offsets, axis ranges and speeds, with sources.

A robot file (``rapidgen/robot/data/<name>.json``) stores numbers as data sheets give them
(mm, deg, deg/s), each field as ``{"value": ..., "unit": ..., "source": ...}``. The loader
converts to metres, radians and rad/s. The kinematics of :mod:`rapidgen.robot.kinematics` handle any
arm of this kind: six revolute axes, standard DH, ortho-parallel base and spherical wrist, i.e.

- ``alpha = [-90, 0, -90, 90, -90, 0]`` deg,
- ``a4 = a5 = a6 = 0`` and ``d2 = d3 = d5 = 0`` (``a3``, the elbow offset, may be non-zero),

so another ABB arm of this family is a new data file, not new code. A file that does not have
this structure is refused with a :class:`~rapidgen.errors.UserError`.

Joint angles ``q`` are in ABB's convention (what a jointtarget holds); the DH angle of axis i
is ``theta_i = q_i + theta_offset_i``. The base frame is ABB's (on the floor, at axis 1): the DH
chain starts ``base_height + d1`` above it (the paper's table has ``d1 = 0``, a frame at shoulder
height; the IRB 140 file gives the 352 mm separately as ``base_height``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rapidgen.errors import SourcePos, UserError

FloatArray = NDArray[np.float64]

_LENGTH = {"mm": 1e-3, "m": 1.0}
_ANGLE = {"deg": np.pi / 180.0, "rad": 1.0}
_SPEED = {"deg/s": np.pi / 180.0, "rad/s": 1.0}
_ACCEL = {"deg/s^2": np.pi / 180.0, "rad/s^2": 1.0}
_TCP_SPEED = {"mm/s": 1e-3, "m/s": 1.0}
_TCP_ACCEL = {"mm/s^2": 1e-3, "m/s^2": 1.0}
_REQUIRED_ALPHA_DEG = np.array([-90.0, 0.0, -90.0, 90.0, -90.0, 0.0])


@dataclass(frozen=True, eq=False)
class Robot:
    """A 6R arm with spherical wrist (see module docstring). SI units throughout.

    ``a``, ``d`` (m), ``alpha`` (rad): standard DH, arrays of 6. ``theta_offset`` (rad):
    ``theta_i = q_i + theta_offset_i``. ``base_height`` (m): height of the DH chain's first frame
    above the base frame. ``q_min``, ``q_max`` (rad): axis ranges. ``qd_max`` (rad/s): axis
    speeds. ``home`` (rad): home jointtarget. ``qdd_max`` (rad/s^2): axis accelerations.
    ``tcp_speed_max`` (m/s), ``tcp_acc_max`` (m/s^2): the TCP's speed and acceleration along
    the path. ``sources``: field name -> citation (or the word "assumption" and why).
    """

    name: str
    a: FloatArray
    d: FloatArray
    alpha: FloatArray
    theta_offset: FloatArray
    base_height: float
    q_min: FloatArray
    q_max: FloatArray
    qd_max: FloatArray
    home: FloatArray
    qdd_max: FloatArray = field(default_factory=lambda: np.full(6, np.inf))
    tcp_speed_max: float = float("inf")
    tcp_acc_max: float = float("inf")
    sources: dict[str, str] = field(default_factory=dict)

    @property
    def d1(self) -> float:
        """Height of the shoulder (axis 2) above the base frame (m)."""
        return float(self.base_height + self.d[0])


def _field(data: dict[str, Any], path: list[str], where: str) -> dict[str, Any]:
    node: Any = data
    for key in path:
        if not isinstance(node, dict) or key not in node:
            raise UserError(f"robot file lacks field '{'.'.join(path)}'", SourcePos(file=where))
        node = node[key]
    if not isinstance(node, dict) or "value" not in node or "unit" not in node:
        raise UserError(
            f"robot field '{'.'.join(path)}' must be an object with 'value', 'unit' and "
            "'source'",
            SourcePos(file=where),
        )
    if not isinstance(node.get("source"), str) or not node["source"].strip():
        raise UserError(f"robot field '{'.'.join(path)}' has no source", SourcePos(file=where))
    return node


def _vector(node: dict[str, Any], name: str, units: dict[str, float], where: str) -> FloatArray:
    unit = node["unit"]
    if unit not in units:
        raise UserError(
            f"robot field '{name}': unit '{unit}' is not one of {sorted(units)}",
            SourcePos(file=where),
        )
    try:
        v = np.asarray(node["value"], dtype=np.float64)
    except (TypeError, ValueError):
        raise UserError(f"robot field '{name}' must hold numbers", SourcePos(file=where)) from None
    if v.shape != (6,) or not np.all(np.isfinite(v)):
        raise UserError(f"robot field '{name}' must hold 6 finite numbers", SourcePos(file=where))
    return v * units[unit]


def _resolve(name_or_path: str | Path) -> tuple[str, str]:
    """Return (text, display name) of a robot file given a built-in name or a path."""
    p = Path(name_or_path)
    if p.suffix == ".json" or p.exists():
        from rapidgen.fileio import read_text_file

        return read_text_file(p, "robot file"), str(p)
    name = str(name_or_path)
    res = resources.files("rapidgen.robot").joinpath("data", f"{name}.json")
    if not res.is_file():
        known = sorted(
            f.name[:-5] for f in resources.files("rapidgen.robot").joinpath("data").iterdir()
            if f.name.endswith(".json")
        )
        raise UserError(f"unknown robot '{name}' (built-in: {', '.join(known)})")
    return res.read_text(encoding="utf-8"), f"rapidgen/robot/data/{name}.json"


def load_robot(name_or_path: str | Path = "irb140") -> Robot:
    """Load a robot from a built-in name (``rapidgen/robot/data/<name>.json``) or a JSON file path.

    Converts mm -> m, deg -> rad, deg/s -> rad/s, and checks that the arm is of the kind the
    closed-form kinematics handle (module docstring).
    """
    text, where = _resolve(name_or_path)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserError(
            f"robot file is not valid JSON: {exc.msg}",
            SourcePos(file=where, line=exc.lineno, column=exc.colno),
        ) from None
    if not isinstance(data, dict):
        raise UserError("robot file must hold a JSON object", SourcePos(file=where))

    spec = {
        "a": (["dh", "a"], _LENGTH),
        "d": (["dh", "d"], _LENGTH),
        "alpha": (["dh", "alpha"], _ANGLE),
        "theta_offset": (["dh", "theta_offset"], _ANGLE),
        "q_min": (["q_min"], _ANGLE),
        "q_max": (["q_max"], _ANGLE),
        "qd_max": (["qd_max"], _SPEED),
        "qdd_max": (["qdd_max"], _ACCEL),
        "home": (["home"], _ANGLE),
    }
    values: dict[str, FloatArray] = {}
    sources: dict[str, str] = {}
    for key, (path, units) in spec.items():
        node = _field(data, path, where)
        values[key] = _vector(node, key, units, where)
        sources[key] = node["source"]
    bh = _field(data, ["base_height"], where)
    if bh["unit"] not in _LENGTH or not isinstance(bh["value"], int | float):
        raise UserError("robot field 'base_height' must be one length in mm or m",
                        SourcePos(file=where))
    base_height = float(bh["value"]) * _LENGTH[bh["unit"]]
    sources["base_height"] = bh["source"]
    tcp: dict[str, float] = {}
    for key, units in (("tcp_speed_max", _TCP_SPEED), ("tcp_acc_max", _TCP_ACCEL)):
        node = _field(data, [key], where)
        value = node["value"]
        if (node["unit"] not in units or not isinstance(value, int | float)
                or isinstance(value, bool) or not value > 0):
            raise UserError(f"robot field '{key}' must be one positive number in "
                            f"{' or '.join(units)}", SourcePos(file=where))
        tcp[key] = float(value) * units[node["unit"]]
        sources[key] = node["source"]

    alpha_deg = np.degrees(values["alpha"])
    a, d = values["a"], values["d"]
    if (
        not np.allclose(alpha_deg, _REQUIRED_ALPHA_DEG, atol=1e-9)
        or np.any(np.abs(a[3:]) > 0.0)
        or np.any(np.abs(d[[1, 2, 4]]) > 0.0)
    ):
        raise UserError(
            "robot is not a 6R arm with ortho-parallel base and spherical wrist in the expected "
            "DH form (alpha = [-90, 0, -90, 90, -90, 0] deg, a4 = a5 = a6 = 0, d2 = d3 = d5 = 0)",
            SourcePos(file=where),
        )
    if a[1] <= 0.0 or d[3] <= 0.0:
        raise UserError("robot needs a2 > 0 and d4 > 0", SourcePos(file=where))
    if np.any(values["q_min"] >= values["q_max"]):
        raise UserError("robot axis ranges need q_min < q_max", SourcePos(file=where))
    if np.any(values["qd_max"] <= 0.0):
        raise UserError("robot axis speeds must be positive", SourcePos(file=where))
    if np.any(values["qdd_max"] <= 0.0):
        raise UserError("robot axis accelerations must be positive", SourcePos(file=where))

    for v in values.values():
        # A Robot is shared by every part of rapidgen: its arrays must not change under them.
        v.flags.writeable = False
    name = data.get("name", str(name_or_path))
    return Robot(
        name=str(name),
        a=a,
        d=d,
        alpha=values["alpha"],
        theta_offset=values["theta_offset"],
        base_height=base_height,
        q_min=values["q_min"],
        q_max=values["q_max"],
        qd_max=values["qd_max"],
        home=values["home"],
        qdd_max=values["qdd_max"],
        tcp_speed_max=tcp["tcp_speed_max"],
        tcp_acc_max=tcp["tcp_acc_max"],
        sources=sources,
    )
