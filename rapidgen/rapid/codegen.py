"""RAPID code generation: the redundancy module and the painting program (paper Fig. 5, 7.2).

The generated code is rendered from the Jinja templates in ``templates/`` (shipped as the
package ``rapidgen.templates``). Every number is written by
:func:`rapidgen.rapid.formatting.format_num` (float32-exact shortest literals) and every
name is checked by :mod:`rapidgen.rapid.formatting`; the templates hold RAPID text and no
arithmetic.

What is generated
-----------------
The redundancy module (``redundancy.mod.j2``, default name ``Redundancy``):

- ``RedP(x, y, z, psi, theta)``: the fitted p(s) of ``docs/model-format.md`` in *degrees*, for
  the TCP position x, y, z in the robot base frame (mm) and the ZYZ angles psi, theta of the TCP
  frame in the task frame (deg). The unit changes are folded into the constants at generation
  time: centres and scales in mm and deg, Fourier frequencies multiplied by 180/pi (RAPID's
  ``Sin``/``Cos`` take degrees), coefficients multiplied by 180/pi. Single precision: every
  centre is written as the sum of two float32 literals, so ``(s - hi) - lo`` is exact to
  float32 relative to the difference (one rounded centre would cost 4e-6 deg at theta = 90 deg,
  i.e. 4e-5 in u on a 0.1 deg wide domain side, over 0.01 deg in p with strong terms). For
  psi the centre is taken in the turn nearest psi (``PsiOffset``): the unwrapping of the fit,
  without the rounding of a ``psi + 360``.
- ``RedInDomain(...)``: whether s lies in the fitted box ``domain`` (bounds rounded outwards to
  float32, so a target on the boundary of the fit is not refused by a rounding).
- ``RedZYZFromQuat(orient)`` and ``RedZYZToQuat(psi, theta, phi)``: quaternion <-> ZYZ, written
  for float32 (see the template's comments): with q = qz(psi) qy(theta) qz(phi),
  ``w = c cos((psi+phi)/2)``, ``z = c sin((psi+phi)/2)``, ``x = -s sin((psi-phi)/2)``,
  ``y = s cos((psi-phi)/2)`` (c, s = cos, sin of theta/2), so each of theta/2, (psi+phi)/2 and
  (psi-phi)/2 is one ``ATan2`` of two components: accurate at every theta, with no ``ACos`` of
  a value near 1. q and -q give the same psi, theta, phi (the sum shifts by 360, which the
  wrap into (-180, 180] removes). Where sin(theta/2) < 1E-7 cos(theta/2) (theta = 0) or the
  reverse (theta = 180), psi and phi are not separable: phi = 0 and psi carries the rotation,
  as in :mod:`rapidgen.robot.rotations`.
- ``RedTarget(Target, Tool \\WObj)``: the robtarget with phi replaced by -p(s): position, spray
  axis, confdata and external axes unchanged, orient normalised (w >= 0). s is computed in the
  robot base frame, taking the work object's user and object frames into account (world frame =
  robot base frame assumed, as in a station with the robot at the world origin). It refuses
  (error ``RED_ERR_INPUT``) a tool held by the robot whose TCP differs from the model's by more
  than 1 mm or 0.5 deg, a stationary tool, a moving work object and a zero orient; and a target
  outside the domain (error ``RED_ERR_DOMAIN``). Both are fixed error numbers in the range 1..90
  that ``RAISE`` accepts for user errors (RAPID reference manual, Basic characteristics, Error
  recovery: "Error numbers 1-90 may be used in the raise instruction"), default 71 and 72, and
  both write an event-log warning (``ErrWrite \\W``) before they are raised, so a caller's
  ``ERROR`` handler can test ``ERRNO = RED_ERR_DOMAIN``.

The painting program (``paint_program.mod.j2``): the tooldata and wobjdata as ``PERS`` (motion
instructions take them as ``PERS`` arguments), the path's robtargets as ``CONST`` arrays, and a
``main`` that first evaluates ``RedTarget`` on every target (so that a target outside the fitted
domain stops the program before the robot moves, not halfway along the path), then runs the
path: ``MoveJ`` to the first target (``fine``), ``MoveL`` through the others with the chosen
speed and zone, ``fine`` at the last one. p is applied before the interpolator, as in the paper.

Configuration. Changing phi moves axes 4 and 6 and so can change cf4 and cf6 (and, on a real
path, cf1 and cfx stay). rapidgen computes the confdata of every target *offline* for the
rewritten pose (IK of the model's arm, the branch of the model's ``branch.cfx``, each target
the in-range solution nearest the previous one) and keeps ``ConfL \\On``/``ConfJ \\On``, so the
controller still checks that the configuration it reaches is the planned one; a target that has
no in-range solution continuing the previous one is refused at generation time. The robtargets
of the online program therefore hold the path's own orient with the confdata of the rewritten
pose (``RedTarget`` keeps confdata as given). The baked variant (``baked=True``) holds the
rewritten orient as well and calls no function per target.

Long paths. No RobotWare limit on the number of elements of a RAPID array or the size of a
module was found in ABB's public documents (searched: RAPID overview, kernel manual excerpts,
RobotStudio forums); program memory is the binding limit, and commercial offline programmers
split long programs into several files by a configurable maximum number of lines (RoboDK's post
processors: 2,500 to 9,999 by default). rapidgen keeps at most ``max_targets_per_module``
(default 1000) robtargets per module: a path longer than that becomes one data module per chunk
(``<Name>_1``, ``<Name>_2``, ...), each with its robtarget array and the routines that check and
run its part, called in order from ``main``.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rapidgen import __version__
from rapidgen.errors import SourcePos, UserError
from rapidgen.fit.modelfile import Model, Segment, dumps_model, task_of_pose
from rapidgen.paths.taskpath import TaskPath
from rapidgen.rapid.formatting import (
    UNUSED_EXTAX,
    check_identifier,
    check_unique,
    format_bool,
    format_int,
    format_num,
    format_string,
    sanitise_identifier,
    to_float32,
)
from rapidgen.rapid.templates import make_environment
from rapidgen.robot.configurations import check_linear_moves, nearest_configurations
from rapidgen.robot.rotations import (
    matrix_from_quaternion,
    matrix_from_zyz,
    quaternion_from_matrix,
)
from rapidgen.robot.spec import Robot, load_robot
from rapidgen.robot.tooldata import (
    SAME_TOOL_DEG,
    SAME_TOOL_MM,
    ToolData,
    WObjData,
    parse_tooldata,
    parse_wobjdata,
    tool_difference,
)

FloatArray = NDArray[np.float64]

RAD2DEG = 180.0 / math.pi

#: Predefined speeddata and zonedata of RobotWare (RAPID reference manual, "speeddata" and
#: "zonedata", predefined data) accepted by ``--speed`` and ``--zone``.
PREDEFINED_SPEEDS = ("v5", "v10", "v20", "v30", "v40", "v50", "v60", "v80", "v100", "v150",
                     "v200", "v300", "v400", "v500", "v600", "v800", "v1000", "v1500", "v2000",
                     "v2500", "v3000", "v4000", "v5000", "v6000", "v7000", "vmax")
PREDEFINED_ZONES = ("fine", "z0", "z1", "z5", "z10", "z15", "z20", "z30", "z40", "z50", "z60",
                    "z80", "z100", "z150", "z200")

#: Default user error numbers raised by the redundancy module (RAISE accepts 1..90).
DEFAULT_ERRNO = 71

#: Tolerances of RedTarget's tool check: the TCP may differ from the model's by this much.
TOOL_TOL_MM = SAME_TOOL_MM
TOOL_TOL_DEG = SAME_TOOL_DEG

#: Below this ratio sin(theta/2) / cos(theta/2) (or the reverse) psi and phi are not separable.
ZYZ_EPS = 1e-7

DEFAULT_MAX_TARGETS_PER_MODULE = 1000

#: Sources of a baked program's orientations (ProgramOptions.bake).
BAKE_SOURCES = ("reference", "fit")


# ----------------------------------------------------------------------------- the model


def model_sha256(model: Model) -> str:
    """sha256 (hex) of the model's canonical JSON: keys sorted, no whitespace, UTF-8.

    It identifies the model independently of how its file was indented; it equals
    ``hashlib.sha256(json.dumps(json.load(f), sort_keys=True, separators=(",", ":"),
    ensure_ascii=False).encode()).hexdigest()`` of the file ``f`` written by ``save_model``.
    """
    doc = json.loads(dumps_model(model))
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


# ----------------------------------------------------------------------------- numbers


def _outward(value: float, up: bool, what: str) -> str:
    """``value`` as a float32 literal rounded towards +inf (``up``) or -inf."""
    f = to_float32(value, what)
    if up and float(f) < value:
        f = np.nextafter(f, np.float32(np.inf))
    elif not up and float(f) > value:
        f = np.nextafter(f, np.float32(-np.inf))
    return format_num(float(f), what)


_SI_TO_RAPID = np.array([1000.0, 1000.0, 1000.0, RAD2DEG, RAD2DEG])


def si_to_rapid(s: FloatArray) -> FloatArray:
    """Task coordinates (x, y, z, psi, theta) from m and rad to RAPID's mm and deg."""
    return np.asarray(s, dtype=float) * _SI_TO_RAPID


_U_NAMES = ("ux", "uy", "uz", "ups", "uth")


def _p_function_body(model: Model | Segment, psi_offset: str = "PsiOffset") -> dict[str, Any]:
    """The statements of RedP as RAPID text pieces (numbers already formatted).

    Units are folded into the constants: u = (s_rapid - centre_rapid) / scale_rapid is the same
    dimensionless u as in docs/model-format.md; cos(w u) becomes Cos((w * 180/pi) * u) since
    RAPID's Cos takes degrees; the coefficients are multiplied by 180/pi so p comes out in deg.
    """
    terms, coefs = model.terms, model.coefs
    max_pow = [0, 0, 0]
    psi_f: dict[tuple[str, float], str] = {}
    th_f: dict[tuple[str, float], str] = {}
    for t in terms:
        for i in range(3):
            max_pow[i] = max(max_pow[i], int(t.powers[i]))
        if t.psi[0] != "one":
            psi_f.setdefault((t.psi[0], float(t.psi[1])), f"fps{len(psi_f) + 1}")
        if t.theta[0] != "one":
            th_f.setdefault((t.theta[0], float(t.theta[1])), f"fth{len(th_f) + 1}")
    used = [max_pow[0] > 0, max_pow[1] > 0, max_pow[2] > 0, bool(psi_f), bool(th_f)]
    c_r = si_to_rapid(model.normalisation.center)
    h_r = si_to_rapid(model.normalisation.scale)
    comp = ("x", "y", "z", "psi", "theta")
    norm_lines = []
    for i in range(5):
        if not used[i]:
            continue
        scale = format_num(h_r[i], f"{comp[i]} scale")
        if i == 3:
            norm_lines.append(f"ups := {psi_offset}(psi) / {scale};")
            continue
        norm_lines.append(f"{_U_NAMES[i]} := {_offset_expr(comp[i], c_r[i])} / {scale};")
    psi_centres = []
    if used[3]:
        # psi - centre with the centre in its own turn, then (for psi more than half a turn
        # above it) the turn above, then (half a turn below) the turn below.
        psi_centres = [_offset_expr("psi", c_r[3] + turn) for turn in (0.0, 360.0, -360.0)]
    power_lines = []
    power_vars = []
    for i in range(3):
        for a in range(2, max_pow[i] + 1):
            name = f"{_U_NAMES[i]}{a}"
            prev = _U_NAMES[i] if a == 2 else f"{_U_NAMES[i]}{a - 1}"
            power_vars.append(name)
            power_lines.append(f"{name} := {prev} * {_U_NAMES[i]};")
    factor_lines = []
    for facs, u in ((psi_f, "ups"), (th_f, "uth")):
        for (kind, w), name in facs.items():
            fn = "Cos" if kind == "cos" else "Sin"
            factor_lines.append(
                f"{name} := {fn}({format_num(w * RAD2DEG, 'Fourier frequency')} * {u});")
    term_lines = []
    for k, (t, c) in enumerate(zip(terms, coefs, strict=True)):
        parts = [format_num(float(c) * RAD2DEG, f"term {k + 1} coefficient")]
        for i in range(3):
            a = int(t.powers[i])
            if a == 1:
                parts.append(_U_NAMES[i])
            elif a > 1:
                parts.append(f"{_U_NAMES[i]}{a}")
        if t.psi[0] != "one":
            parts.append(psi_f[(t.psi[0], float(t.psi[1]))])
        if t.theta[0] != "one":
            parts.append(th_f[(t.theta[0], float(t.theta[1]))])
        expr = " * ".join(parts)
        # "p + -1.5 * ux" is legal RAPID but reads badly: write "p - 1.5 * ux".
        term_lines.append(f"p := p - {expr[1:]};" if expr.startswith("-") else
                          f"p := p + {expr};")
    local_vars = [n for n, u in zip(_U_NAMES, used, strict=True) if u]
    local_vars += power_vars + list(psi_f.values()) + list(th_f.values())
    return {"norm_lines": norm_lines, "power_lines": power_lines,
            "factor_lines": factor_lines, "term_lines": term_lines, "local_vars": local_vars,
            "psi_centres": psi_centres}


def _split_f32(value: float, what: str) -> tuple[str, str]:
    """``value`` as two float32 literals ``hi + lo`` whose sum is ``value`` to about 1e-14.

    A centre rounded to one float32 is off by up to 6e-8 of its magnitude (4e-6 deg at 90 deg),
    which a narrow domain side (scale 0.1 deg) turns into an error of 4e-5 in u. With the
    centre as hi + lo, ``(s - hi) - lo`` is exact to single precision relative to the
    difference itself (s - hi is exact when s is near the centre).
    """
    hi = to_float32(value, what)
    lo = to_float32(value - float(hi), what)
    return format_num(float(hi), what), format_num(float(lo), what)


def _offset_expr(var: str, centre: float) -> str:
    """RAPID text of ``var - centre``, exact to single precision (see :func:`_split_f32`).

    Zero parts are left out and a negative part is added (``psi + 360``, not ``psi - -360``);
    the result is parenthesised when it is more than the variable.
    """
    text = var
    for part in _split_f32(centre, f"{var} centre"):
        if part == "0":
            continue
        text = f"{text} + {part[1:]}" if part.startswith("-") else f"{text} - {part}"
        text = f"({text})"
    return text


def _parse_tool(model: Model, source: str) -> ToolData:
    tool = parse_tooldata(model.tooldata, source=f"{source}: tool.tooldata")
    if not tool.robhold:
        raise UserError(f"{source}: the model's tool is stationary (robhold FALSE); rapidgen "
                        f"generates code for tools held by the robot")
    return tool


def _parse_wobj(model: Model, source: str) -> WObjData | None:
    if model.wobjdata is None:
        return None
    wobj = parse_wobjdata(model.wobjdata, source=f"{source}: wobj.wobjdata")
    if wobj.robhold or not wobj.ufprog:
        raise UserError(f"{source}: the model's work object must be fixed (robhold FALSE, "
                        f"ufprog TRUE)")
    return wobj


def _pose_literal(T: FloatArray, what: str) -> str:
    """``[[x,y,z],[q1,q2,q3,q4]]`` of a 4x4 transform (m), in mm."""
    t = T[:3, 3] * 1000.0
    q = quaternion_from_matrix(T[:3, :3])
    return (f"[[{','.join(format_num(v, what) for v in t)}],"
            f"[{','.join(format_num(v, what) for v in q)}]]")


def tooldata_literal(tool: ToolData) -> str:
    """The tooldata as a RAPID aggregate, every number through the one number filter."""
    cog = tool.cog * 1000.0
    load = (f"[{format_num(tool.mass, 'tool mass')},"
            f"[{','.join(format_num(v, 'tool cog') for v in cog)}],"
            f"[{','.join(format_num(v, 'tool aom') for v in tool.aom)}],"
            f"{','.join(format_num(v, 'tool inertia') for v in tool.inertia)}]")
    return f"[{format_bool(tool.robhold)},{_pose_literal(tool.tframe, 'tool frame')},{load}]"


def wobjdata_literal(wobj: WObjData | None) -> str:
    """The wobjdata as a RAPID aggregate (``wobj0``'s value when there is none)."""
    if wobj is None:
        return '[FALSE,TRUE,"",[[0,0,0],[1,0,0,0]],[[0,0,0],[1,0,0,0]]]'
    return (f"[{format_bool(wobj.robhold)},{format_bool(wobj.ufprog)},"
            f"{format_string(wobj.ufmec, 'wobj ufmec')},"
            f"{_pose_literal(wobj.uframe, 'user frame')},"
            f"{_pose_literal(wobj.oframe, 'object frame')}]")


# ----------------------------------------------------------------------------- output


@dataclass(frozen=True)
class GeneratedModule:
    """One RAPID module: its name and its text (the file is ``<name>.mod``)."""

    name: str
    text: str
    #: What the user should know about the program (e.g. targets holding the reference).
    notes: tuple[str, ...] = ()

    @property
    def filename(self) -> str:
        """The file name: the module's name with ``.mod``, as RobotStudio saves modules."""
        return f"{self.name}.mod"


@dataclass(frozen=True)
class RedundancyNames:
    """Global names the redundancy module declares (the program refers to them)."""

    module: str = "Redundancy"
    p: str = "RedP"
    in_domain: str = "RedInDomain"
    zyz_from_quat: str = "RedZYZFromQuat"
    zyz_to_quat: str = "RedZYZToQuat"
    target: str = "RedTarget"
    record: str = "redzyz"
    err_domain: str = "RED_ERR_DOMAIN"
    err_input: str = "RED_ERR_INPUT"
    domain_min: str = "RedDomainMin"
    domain_max: str = "RedDomainMax"

    def all(self) -> list[str]:
        """Every global name of the module, for the identifier and uniqueness checks."""
        return [self.module, self.p, self.in_domain, self.zyz_from_quat, self.zyz_to_quat,
                self.target, self.record, self.err_domain, self.err_input, self.domain_min,
                self.domain_max]

    def check(self) -> None:
        """Refuse invalid or clashing names (UserError)."""
        for n in self.all():
            check_identifier(n, "redundancy module name")
        check_unique(self.all(), "redundancy module names")


def _ascii(line: str) -> str:
    # A comment runs to the end of its line; printable ASCII reads the same in every code page.
    return "".join(c if 32 <= ord(c) < 127 else "?" for c in line)


def _model_header(model: Model, source: str) -> list[str]:
    rms = model.errors.get("rms_deg")
    mx = model.errors.get("max_deg")
    known = all(isinstance(v, int | float) and math.isfinite(v) for v in (rms, mx))
    fit = f"RMS {rms:.3g} deg, max {mx:.3g} deg" if known else "not recorded in the model"
    return [
        f"Generated by rapidgen {__version__}. Regenerate from the model; do not edit.",
        f"Model: {Path(source).name} (created {model.created or '?'}, "
        f"rapidgen {model.rapidgen_version or '?'})",
        f"Model sha256 (canonical JSON): {model_sha256(model)}",
        f"Robot: {model.robot_name} ({model.robot_file})",
        f"Tool the model was fitted for: {model.tooldata}",
        f"Fit error of phi on held-out samples: {fit}",
        "Units: positions mm, angles deg (RAPID); num is IEEE single precision.",
        "Assumed: world frame = robot base frame (the model's x, y, z are base-frame).",
    ]


def render_redundancy(model: Model, source: str = "<model>",
                      names: RedundancyNames | None = None,
                      errno: int = DEFAULT_ERRNO) -> GeneratedModule:
    """The redundancy module for a model (see the module docstring). ``source`` names the model
    file in messages and in the header."""
    names = names or RedundancyNames()
    names.check()
    if not (1 <= errno <= 89):
        raise UserError(f"error number {errno}: RAISE takes user error numbers 1..90 and the "
                        f"module needs two consecutive ones, so give 1..89")
    if model.domain_max[3] - model.domain_min[3] >= 2 * math.pi:
        raise UserError(f"{source}: the domain's psi range spans a full turn or more")
    tool = _parse_tool(model, source)
    tool_trans = tool.tframe[:3, 3] * 1000.0
    tool_rot = quaternion_from_matrix(tool.tframe[:3, :3])
    dmin_r = si_to_rapid(model.domain_min)
    dmax_r = si_to_rapid(model.domain_max)
    c = si_to_rapid(model.normalisation.center)
    h = si_to_rapid(model.normalisation.scale)
    terms_comment = ["u = (s - centre) / scale, s = (x, y, z [mm], psi, theta [deg]):"]
    for i, nm in enumerate(("x", "y", "z", "psi", "theta")):
        terms_comment.append(f"  {nm:<6} centre {c[i]:.7g}, scale {h[i]:.7g}")
    terms_comment += [
        f"p(s) = sum of {len(model.terms)} terms coef * ux^a uy^b uz^c f(ups) g(uth), with",
        "f, g = 1, cos(w u) or sin(w u), u in radians; coefficients here in deg.",
    ]
    tcp = (f"Model TCP: [[{','.join(format_num(v) for v in tool_trans)}],"
           f"[{','.join(format_num(v) for v in tool_rot)}]]")
    ctx = {
        "module": names.module,
        "n": names,
        "header": [_ascii(x) for x in
                   ["Redundancy resolution of the spray gun's rotation phi about its axis.",
                    *_model_header(model, source)]],
        "terms_comment": [_ascii(x) for x in terms_comment],
        "errno_domain": format_int(errno),
        "errno_input": format_int(errno + 1),
        "dmin": [_outward(v, False, "domain min") for v in dmin_r],
        "dmax": [_outward(v, True, "domain max") for v in dmax_r],
        "dmin_human": [f"{v:.6g}" for v in dmin_r],
        "dmax_human": [f"{v:.6g}" for v in dmax_r],
        "psi_mid": format_num(0.5 * (dmin_r[3] + dmax_r[3]), "psi centre"),
        "task_q": [format_num(v, "task frame") for v in model.task_quaternion],
        "tool_trans": [format_num(v, "tool frame") for v in tool_trans],
        "tool_rot": [format_num(v, "tool frame") for v in tool_rot],
        "tool_tcp_text": format_string(tcp if len(tcp) <= 80 else
                                       f"Model TCP: see toolFrame in module {names.module}"),
        "tool_tol_mm": format_num(TOOL_TOL_MM),
        "tool_tol_deg": format_num(TOOL_TOL_DEG),
        # |<q_model, q_tool>| >= cos(tol / 2) |q_tool| for rotations within tol of each other.
        "tool_cos": format_num(math.cos(math.radians(TOOL_TOL_DEG) / 2)),
        "zyz_eps": format_num(ZYZ_EPS),
        "p": _p_function_body(model),
        "segs": _segment_ctx_list(model, names),
        "seg_min": [_bounds(sg.domain_min, False) for sg in model.segments],
        "seg_max": [_bounds(sg.domain_max, True) for sg in model.segments],
    }
    text = make_environment().get_template("redundancy.mod.j2").render(**ctx)
    return GeneratedModule(names.module, text)


def _bounds(v: FloatArray, up: bool) -> str:
    """A domain bound (m, rad) as a RAPID array row in mm and deg, rounded outwards."""
    what = "domain max" if up else "domain min"
    return "[" + ",".join(_outward(x, up, what) for x in si_to_rapid(v)) + "]"


def _segment_ctx_list(model: Model, names: RedundancyNames) -> list[dict[str, Any]]:
    """Template context of the segments after the first ([] for a one-segment model)."""
    out = []
    for k, sg in enumerate(model.extra_segments, start=2):
        name = f"{names.p}_{k}"
        psi_off = f"PsiOffset_{k}"
        check_identifier(name, "segment function name")
        c = si_to_rapid(sg.normalisation.center)
        h = si_to_rapid(sg.normalisation.scale)
        body = _p_function_body(sg, psi_off)
        body["terms_comment"] = [_ascii(
            f"{nm}: centre {c[i]:.7g}, scale {h[i]:.7g}")
            for i, nm in enumerate(("x", "y", "z", "psi", "theta"))]
        tg = sg.info.get("targets") if isinstance(sg.info, dict) else None
        out.append({"number": format_int(k), "name": name, "psi_offset": psi_off, "p": body,
                    "targets": (f"{tg[0]} to {tg[1]}" if isinstance(tg, list) and len(tg) == 2
                                else "?")})
    return out


# ----------------------------------------------------------------------------- Python mirror


def task_coordinates(model: Model, T_base: FloatArray) -> FloatArray:
    """s[..., 5] (m, rad) of TCP poses ``T_base[..., 4, 4]`` (m) in the robot base frame.

    psi, theta are the ZYZ angles of R_task^T R_tcp; psi is taken in the turn nearest the
    domain's centre, as the generated RAPID does (``WrapPsi``).
    """
    return task_of_pose(model, np.asarray(T_base, dtype=float))[0]


def outside_domain(model: Model, s: FloatArray) -> NDArray[np.bool_]:
    """True where s[..., 5] (m, rad) is outside the model's domain box."""
    return np.any((s < model.domain_min) | (s > model.domain_max), axis=-1)


def _domain_message(model: Model, s: FloatArray, k: int) -> str:
    names = ("x", "y", "z", "psi", "theta")
    r, lo, hi = si_to_rapid(s), si_to_rapid(model.domain_min), si_to_rapid(model.domain_max)
    bad = [f"{names[i]} = {r[i]:.4g} not in [{lo[i]:.4g}, {hi[i]:.4g}]"
           for i in range(5) if not (model.domain_min[i] <= s[i] <= model.domain_max[i])]
    return (f"path target {k + 1} is outside the domain the model was fitted on "
            f"({'; '.join(bad)}; mm and deg): fit the model on this path")


def rewrite_poses(model: Model, T_base: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The poses with phi replaced by -p(s), as ``RedTarget`` does, in numpy (float64).

    ``T_base[N, 4, 4]`` (m): TCP poses in the robot base frame. Returns ``(T_new, s)``: the
    rewritten poses (same positions and spray axes) and their task coordinates (m, rad).
    Raises :class:`UserError` naming the first target outside the domain.
    """
    T_base = np.asarray(T_base, dtype=float)
    s = task_coordinates(model, T_base)
    out = outside_domain(model, s)
    if np.any(out):
        k = int(np.argmax(out))
        raise UserError(_domain_message(model, s[k], k))
    phi = -model.p(s)
    R_task = matrix_from_quaternion(model.task_quaternion)
    T_new = T_base.copy()
    T_new[..., :3, :3] = R_task @ matrix_from_zyz(np.stack([s[..., 3], s[..., 4], phi], axis=-1))
    return T_new, s


def program_poses(model: Model, path: TaskPath, baked: bool, robot: Robot,
                  fallback: bool = True) -> tuple[FloatArray, NDArray[np.int64], int | None]:
    """The TCP poses a program runs (m, base frame), each target's model segment (0-based, or
    :data:`rapidgen.fit.segments.BAKED` where the path-level reference is stored in the
    program) and the IK branch to plan on.

    Online: phi = -p(s) with the segment of every target chosen offline, and the reference
    where no segment is good enough (:func:`rapidgen.fit.strategies.program_choice`); with
    ``fallback`` False (``generate --online-only``) p(s) at every target, the segment that
    follows the reference, and a target no segment serves within the axis margin is refused,
    naming it. Baked: the path-level reference for this path (what the fit was fitted to), on
    its branch.
    """
    from rapidgen.fit.strategies import (
        program_choice,
        reference_phi,
        rotation_with_phi,
        task_for_model,
    )

    T_base = path.matrices()
    if baked:
        phi, cfx_ref = reference_phi(model, path, robot)
        s = task_coordinates(model, T_base)
        T_new = T_base.copy()
        T_new[:, :3, :3] = rotation_with_phi(task_for_model(model, robot), s, phi)
        return T_new, np.zeros(len(path), dtype=np.int64), cfx_ref
    if not fallback:
        return _online_only_poses(model, path, robot)
    choice, task, s = program_choice(model, path, robot)
    # Most targets outside every segment's domain: the model was fitted for another path, and
    # storing the reference there (\Seg:=0) would hide that behind a program that hardly uses
    # p(s). A few such targets (an edited path) hold the reference, as the README says.
    served = np.zeros(len(path), dtype=np.bool_)
    for i in range(len(model.segments)):
        served |= model.in_segment(s, i, 1e-6)
    if np.sum(~served) > MAX_SHARE_OUTSIDE_DOMAIN * len(path):
        k = int(np.argmin(served))
        raise UserError(_domain_message(model, s[k], k)
                        + f" ({int(np.sum(~served))} of {len(path)} targets are outside it)")
    T_new = T_base.copy()
    T_new[:, :3, :3] = rotation_with_phi(task, s, choice.phi)
    return T_new, choice.seg, choice.cfx


def _online_only_poses(model: Model, path: TaskPath, robot: Robot
                       ) -> tuple[FloatArray, NDArray[np.int64], int | None]:
    """:func:`program_poses` without the reference as a fallback (``--online-only``)."""
    T_new, seg, cfx_i, usable, why = online_poses(model, path, robot)
    if not np.all(usable):
        k = int(np.argmin(usable))
        raise UserError(f"path target {k + 1}: {why[k]}; fit the model on this path (rapidgen "
                        "generate without --online-only stores the path-level reference at "
                        "such a target)")
    return T_new, seg, cfx_i


def online_poses(model: Model, path: TaskPath, robot: Robot
                 ) -> tuple[FloatArray, NDArray[np.int64], int | None, NDArray[np.bool_],
                            list[str]]:
    """p(s) at every target (m, base frame), the segment that follows the path-level
    reference, the IK branch, whether a segment serves each target within the axis margin,
    and why not where none does (a target not served keeps its programmed pose here)."""
    from rapidgen.fit.segments import choose_segments, model_margin
    from rapidgen.fit.strategies import reference_phi, rotation_with_phi, task_for_model

    T_base = path.matrices()
    n = len(path)
    cfx = model.branch.get("cfx")
    cfx_i = int(cfx) if isinstance(cfx, int) else None
    if not model.extra_segments:
        T_new, s = rewrite_poses(model, T_base)
        return T_new, np.zeros(n, dtype=np.int64), cfx_i, np.ones(n, dtype=np.bool_), [""] * n
    task = task_for_model(model, robot)
    s = task_coordinates(model, T_base)
    # The segment of each target follows the path-level reference for this path.
    phi_ref, _ = reference_phi(model, path, robot)
    margin = model_margin(model)
    seg, usable = choose_segments(model, task, s, cfx_i if cfx_i is not None else 0,
                                  margin, phi_ref=phi_ref)
    why = [""] * n
    for k in np.flatnonzero(~usable):
        inside = [i for i in range(len(model.segments)) if model.in_segment(s[k], i, 1e-6)]
        why[k] = ("it is outside the domain of every segment of the model" if not inside else
                  f"the fitted phi of segment(s) {', '.join(str(i + 1) for i in inside)} puts "
                  f"an axis within {math.degrees(margin):g} deg of its range end")
    phi = -model.p_segment(s, seg)
    T_new = T_base.copy()
    T_new[:, :3, :3] = rotation_with_phi(task, s, phi)
    T_new[~usable] = T_base[~usable]
    return T_new, seg, cfx_i, np.asarray(usable, dtype=np.bool_), why


def plan_configurations(robot: Robot, T_tcp: FloatArray, tool_T: FloatArray,
                        cfx: int | None) -> tuple[FloatArray, NDArray[np.int64]]:
    """Joint angles and confdata along a path of TCP poses, as a controller would follow it.

    ``T_tcp[N, 4, 4]`` (m, base frame), ``tool_T`` the TCP in tool0; the first target on branch
    ``cfx`` (any if None). Returns ``(q[N, 6] rad, conf[N, 4])``; the "refuse" policy of
    :func:`rapidgen.robot.configurations.nearest_configurations` (an unreachable target or a
    change of cfx raises :class:`UserError`).
    """
    pc = nearest_configurations(robot, T_tcp, tool_T, cfx, "refuse")
    return pc.q, pc.conf


# ----------------------------------------------------------------------------- the program


@dataclass(frozen=True)
class ProgramOptions:
    """Options of the painting program. Names are RAPID identifiers (checked)."""

    name: str | None = None
    speed: str = "v500"
    zone: str = "z10"
    baked: bool = False
    tool_name: str = "tSprayGun"
    wobj_name: str = "wobjPaint"
    max_targets_per_module: int = DEFAULT_MAX_TARGETS_PER_MODULE
    #: What a baked program holds: the path-level reference for this path ("reference", the
    #: yardstick the fit was fitted to) or the fitted p(s) evaluated offline ("fit").
    bake: str = "reference"
    #: Online: where no segment of the model is good enough at a target (axis margin, 95 % of
    #: the reference, a baseline, the joint speed), store the path-level reference's pose
    #: there (``\Seg:=0``); False (``--online-only``): p(s) everywhere, refuse such a target.
    fallback: bool = True
    #: The user's own data, kept as declarations in the program: a tooldata literal (must be
    #: the model's tool), a wobjdata literal (the robtargets are written in its object frame),
    #: and the literals of a named speeddata / zonedata (``speed``/``zone`` name them).
    tooldata: str | None = None
    wobjdata: str | None = None
    speed_literal: str | None = None
    zone_literal: str | None = None

    def checked(self, path_name: str) -> ProgramOptions:
        """Validated options, with the program name made from the path's name if not given."""
        import dataclasses

        speed, zone = self.speed, self.zone
        # RAPID names are case-insensitive: V500 is v500.
        if speed.lower() in PREDEFINED_SPEEDS:
            speed = speed.lower()
        if zone.lower() in PREDEFINED_ZONES:
            zone = zone.lower()
        if (speed not in PREDEFINED_SPEEDS and custom_speed(speed) is None
                and self.speed_literal is None and speeddata_literal(speed) is None):
            raise UserError(f"speed {self.speed!r} is neither a TCP speed in mm/s (0 < v <= "
                            f"{MAX_CUSTOM_SPEED:g}), a speeddata literal [v_tcp,v_ori,v_leax,"
                            f"v_reax], the path module's own speeddata, nor a predefined "
                            f"speeddata: {', '.join(PREDEFINED_SPEEDS)}")
        if zone not in PREDEFINED_ZONES and self.zone_literal is None:
            raise UserError(f"zone {self.zone!r} is neither the path module's own zonedata "
                            f"nor a predefined zonedata: {', '.join(PREDEFINED_ZONES)}")
        if self.speed_literal is not None:
            check_identifier(speed, "speeddata name")
        if self.zone_literal is not None:
            check_identifier(zone, "zonedata name")
        if not (1 <= self.max_targets_per_module <= 100000):
            raise UserError(f"max targets per module {self.max_targets_per_module}: give 1..100000")
        if self.name is not None:
            name = check_identifier(self.name, "program name")
            if len(name) > MAX_PROGRAM_NAME:
                raise UserError(f"program name {name!r} has {len(name)} characters; at most "
                                f"{MAX_PROGRAM_NAME}, so that the names made from it "
                                f"(e.g. {name}_1Check) stay within RAPID's 32")
        else:
            name = sanitise_identifier(path_name, "path name", max_length=MAX_PROGRAM_NAME)
        check_identifier(self.tool_name, "tooldata name")
        check_identifier(self.wobj_name, "wobjdata name")
        if self.bake not in BAKE_SOURCES:
            raise UserError(f"bake {self.bake!r}: one of {', '.join(BAKE_SOURCES)}")
        return dataclasses.replace(self, name=name, speed=speed, zone=zone)


#: Largest share of a path's targets outside every segment's domain that generate programs
#: (those hold the reference's pose); beyond it the model is for another path and is refused.
MAX_SHARE_OUTSIDE_DOMAIN = 0.5

#: Longest program name: leaves room for the suffixes of the names made from it.
MAX_PROGRAM_NAME = 20

#: Fastest TCP speed accepted as a number (mm/s): RobotWare's predefined v7000.
MAX_CUSTOM_SPEED = 7000.0


def custom_speed(text: str) -> float | None:
    """The TCP speed (mm/s) of a ``--speed`` given as a number, or None if it is not one."""
    try:
        v = float(text)
    except ValueError:
        return None
    return v if math.isfinite(v) and 0.0 < v <= MAX_CUSTOM_SPEED else None


def speeddata_literal(text: str) -> list[float] | None:
    """The four numbers of a speeddata literal ``[v_tcp, v_ori, v_leax, v_reax]`` (mm/s,
    deg/s), or None when ``text`` is not one; a literal with bad values is a UserError."""
    t = text.strip()
    if not (t.startswith("[") and t.endswith("]")):
        return None
    try:
        vals = [float(x) for x in t[1:-1].split(",")]
    except ValueError:
        raise UserError(f"speeddata {text!r}: give four numbers [v_tcp,v_ori,v_leax,v_reax]"
                        ) from None
    if len(vals) != 4 or not all(math.isfinite(v) and v > 0 for v in vals):
        raise UserError(f"speeddata {text!r}: give four positive numbers "
                        "[v_tcp,v_ori,v_leax,v_reax] (mm/s, deg/s, mm/s, deg/s)")
    if vals[0] > MAX_CUSTOM_SPEED:
        raise UserError(f"speeddata {text!r}: v_tcp above {MAX_CUSTOM_SPEED:g} mm/s")
    return vals


@dataclass(frozen=True)
class _Segment:
    module: str
    array: str
    check_proc: str
    run_proc: str
    targets: list[str]
    first: bool
    last: bool
    seg_array: str | None = None
    seg_values: list[str] | None = None

    @property
    def count(self) -> int:
        return len(self.targets)


def robtarget_literal(p_mm: FloatArray, q: FloatArray, conf: Sequence[int], what: str) -> str:
    """``[[x,y,z],[q1,q2,q3,q4],[cf1,cf4,cf6,cfx],[9E+09 x 6]]`` (mm)."""
    return (f"[[{','.join(format_num(v, what) for v in p_mm)}],"
            f"[{','.join(format_num(v, what) for v in q)}],"
            f"[{','.join(format_int(int(c), what) for c in conf)}],"
            f"[{','.join([UNUSED_EXTAX] * 6)}]]")


def render_program(model: Model, path: TaskPath, source: str = "<model>",
                   options: ProgramOptions | None = None,
                   names: RedundancyNames | None = None,
                   robot: Robot | None = None) -> list[GeneratedModule]:
    """The painting program for ``path`` (TCP poses in the robot base frame, m).

    Returns the main module first, then the data modules of a long path. Raises
    :class:`UserError` for a target outside the model's domain or out of the robot's reach.
    """
    opts = (options or ProgramOptions()).checked(path.name)
    names = names or RedundancyNames()
    names.check()
    prog = str(opts.name)
    if len(path) < 1:
        raise UserError(f"path {path.name!r} has no targets")
    tool = _parse_tool(model, source)
    wobj = _parse_wobj(model, source)
    if opts.tooldata is not None:
        own = parse_tooldata(opts.tooldata, source=f"tool {opts.tool_name}")
        d, ang = tool_difference(own, tool)
        if d > TOOL_TOL_MM or ang > TOOL_TOL_DEG:
            raise UserError(f"the path's tool {opts.tool_name} is not the tool the model was "
                            f"fitted for (TCP {d:.1f} mm, {ang:.1f} deg apart): fit the model "
                            "for this tool")
        tool = own
    if opts.wobjdata is not None:
        wobj = parse_wobjdata(opts.wobjdata, source=f"work object {opts.wobj_name}")
    robot = robot or load_robot(model.robot_file)
    T_base = path.matrices()
    try:
        T_new, seg_of, cfx_plan = program_poses(
            model, path, opts.baked and opts.bake == "reference", robot,
            fallback=opts.fallback and not opts.baked)
        q_plan, conf = plan_configurations(robot, T_new, tool.tframe, cfx_plan)
        check_linear_moves(robot, T_new, tool.tframe, q_plan)
    except UserError as exc:
        if path.source and path.source != "built-in" and exc.pos.file is None:
            raise UserError(exc.message, SourcePos(path.source)) from None
        raise
    W = wobj.frame() if wobj is not None else np.eye(4)
    W_inv = np.linalg.inv(W)
    from rapidgen.fit.segments import BAKED

    # Online, a target served by p(s) holds the path's own orient (phi is replaced on the
    # controller); one where the reference is baked in holds its final pose (\Seg:=0).
    stored = (seg_of == BAKED) & (not opts.baked)
    own = ~stored[:, None, None] & (not opts.baked)
    T_obj = W_inv @ np.where(own, T_base, T_new)
    quats = quaternion_from_matrix(T_obj[:, :3, :3])
    pos_mm = T_obj[:, :3, 3] * 1000.0
    literals = [robtarget_literal(pos_mm[i], quats[i], conf[i], f"path target {i + 1}")
                for i in range(len(path))]
    chunk = opts.max_targets_per_module
    pieces = [literals[i:i + chunk] for i in range(0, len(literals), chunk)]
    single = len(pieces) == 1
    multi = (bool(model.extra_segments) or bool(np.any(stored))) and not opts.baked
    segments = []
    for k, piece in enumerate(pieces):
        base = prog if single else f"{prog}_{k + 1}"
        segments.append(_Segment(module=prog if single else base, array=f"p{base}",
                                 check_proc=f"{base}Check", run_proc=f"{base}Run",
                                 targets=piece, first=k == 0, last=k == len(pieces) - 1,
                                 seg_array=f"s{base}" if multi else None,
                                 seg_values=[format_int(int(v) + 1) for v in
                                             seg_of[k * chunk:k * chunk + len(piece)]]))
    # A speed given in mm/s becomes the program's own speeddata, with the orientation and
    # external-axis speeds of RobotWare's predefined speeddata (v500 = [500, 500, 5000, 1000]).
    v_custom = None
    speed_decl = None
    speed_name = opts.speed
    literal = speeddata_literal(opts.speed) if opts.speed_literal is None else None
    if opts.speed_literal is not None:
        speed_decl = f"CONST speeddata {speed_name} := {opts.speed_literal};"
    elif literal is not None:
        speed_name = f"v{prog}"
        speed_decl = (f"CONST speeddata {speed_name} := "
                      f"[{','.join(format_num(v, 'speed') for v in literal)}];")
    elif opts.speed not in PREDEFINED_SPEEDS:
        v_custom = custom_speed(opts.speed)
        assert v_custom is not None  # checked() accepted it
        speed_name = f"v{prog}"
        speed_decl = (f"CONST speeddata {speed_name} := [{format_num(v_custom, 'speed')},500,"
                      "5000,1000];")
    if opts.zone_literal is not None:
        zone_decl = f"CONST zonedata {opts.zone} := {opts.zone_literal};"
        speed_decl = zone_decl if speed_decl is None else f"{speed_decl}\n    {zone_decl}"
    all_names = [prog, opts.tool_name, opts.wobj_name, "main"]
    if speed_decl is not None and opts.speed not in PREDEFINED_SPEEDS:
        all_names.append(speed_name)
    if opts.zone_literal is not None:
        all_names.append(opts.zone)
    for seg in segments:
        if not single:
            all_names.append(seg.module)
        all_names += [seg.array, seg.run_proc] + ([] if opts.baked else [seg.check_proc])
        if seg.seg_array:
            all_names.append(seg.seg_array)
    for nm in all_names:
        check_identifier(nm, "generated name")
    check_unique(all_names + names.all(), "program names")
    variant = ((f"baked: {'the path-level reference' if opts.bake == 'reference' else 'p(s)'}"
                "'s orientations computed offline, no function call per target")
               if opts.baked else
               f"online: {names.target} sets phi = -p(s) on the controller before each move")
    src = Path(path.source).name if path.source else "built-in"
    header = [
        f"Painting program for the path {path.name!r} ({src}), {len(path)} targets.",
        f"Variant: {variant}.",
        *_model_header(model, source),
        f"Speed {speed_name}" + (f" ({format_num(v_custom)} mm/s)" if v_custom else "")
        + f", zone {opts.zone}; the first target is reached with MoveJ, the last with fine.",
        "Configuration: confdata of every target computed offline for its rewritten pose",
        "(IK of the robot model, continuity from target to target); ConfL/ConfJ stay \\On so",
        "the controller checks that the arm follows that plan.",
    ]
    notes: list[str] = []
    if not opts.baked:
        header += ["The robtargets hold the path's own orient; phi is replaced when they are",
                   f"used, by {names.target} in module {names.module} (load it too)."]
        n_baked = int(np.sum(stored))
        if n_baked:
            first = int(np.argmax(stored)) + 1
            notes.append(f"{n_baked} of {len(path)} targets (first: target {first}) hold the "
                         "path-level reference's pose (\\Seg:=0): no segment of the model "
                         "serves them within the axis margin, 98 % of the reference's "
                         "manipulability, the baselines, the joint speed and the "
                         "controller's corner accelerations; use "
                         "--online-only to refuse such targets instead")
            header += [f"Except {n_baked} of the {len(path)} targets, marked segment 0: they "
                       "hold the path-level", "reference's pose, computed offline where no "
                       "segment of the model serves them well", "enough (rapidgen.fit."
                       "segments.choose_program)."]
    ctx_common = {
        "baked": opts.baked, "n": names, "tool": opts.tool_name, "wobj": opts.wobj_name,
        "speed": speed_name, "zone": opts.zone, "total": len(path),
    }
    env = make_environment()
    seg_ctx = [_segment_ctx(s, offset=sum(p.count for p in segments[:i]))
               for i, s in enumerate(segments)]
    main_ctx = {
        **ctx_common,
        "module": prog,
        "header": [_ascii(x) for x in header],
        "tooldata": (" ".join(opts.tooldata.split()) if opts.tooldata is not None
                     else tooldata_literal(tool)),
        "wobjdata": (" ".join(opts.wobjdata.split()) if opts.wobjdata is not None
                     else wobjdata_literal(wobj)),
        "speed_decl": speed_decl,
        "segments": seg_ctx,
        "single": single,
    }
    template = "paint_program_baked.mod.j2" if opts.baked else "paint_program.mod.j2"
    modules = [GeneratedModule(prog, env.get_template(template).render(**main_ctx),
                               tuple(notes))]
    if not single:
        for i, seg in enumerate(segments):
            first_no = int(seg_ctx[i]["offset"]) + 1
            ctx = {**ctx_common, "program": prog, "seg": seg_ctx[i],
                   "header": [_ascii(x) for x in [
                       f"Targets {first_no} to {first_no + seg.count - 1} of {len(path)} of the "
                       f"painting program {prog} (path {path.name!r}).",
                       f"Generated by rapidgen {__version__} with module {prog}; "
                       "regenerate, do not edit."]]}
            modules.append(GeneratedModule(seg.module,
                                           env.get_template("paint_segment.mod.j2").render(**ctx)))
    return modules


def _segment_ctx(seg: _Segment, offset: int) -> dict[str, Any]:
    n = seg.count
    movej = seg.first
    final_fine = seg.last and not (seg.first and n == 1)
    loop_from = 2 if movej else 1
    loop_to = n - 1 if final_fine else n
    return {"module": seg.module, "array": seg.array, "decl": f"{seg.array}{{{n}}}",
            "first_no": format_int(offset + 1), "last_no": format_int(offset + n),
            "index_base": f"{format_int(offset)} + " if offset else "",
            "check_proc": seg.check_proc,
            "run_proc": seg.run_proc, "targets": seg.targets, "count": format_int(n),
            "movej": movej, "final_fine": final_fine, "loop": loop_from <= loop_to,
            "loop_from": format_int(loop_from), "loop_to": format_int(loop_to),
            "last_index": format_int(n), "offset": offset, "first": seg.first,
            "last": seg.last, "seg_array": seg.seg_array, "seg_values": seg.seg_values or []}


def generate(model: Model, source: str = "<model>", path: TaskPath | None = None,
             options: ProgramOptions | None = None, names: RedundancyNames | None = None,
             errno: int = DEFAULT_ERRNO, robot: Robot | None = None) -> list[GeneratedModule]:
    """All modules for a model: the redundancy module, and with a path the painting program.

    Every name across the modules is checked for uniqueness (RAPID is case-insensitive).
    """
    names = names or RedundancyNames()
    mods = [render_redundancy(model, source, names, errno)]
    if path is not None:
        prog = render_program(model, path, source, options, names, robot)
        check_unique([m.name for m in mods + prog], "module names")
        mods += prog
    return mods
