"""Generated RAPID, run in the interpreter (float32 num), against numpy references.

Batched: a small RAPID test bench module (written here, loaded with the generated modules)
loops over input arrays set from Python, so 10,000 evaluations cost one call.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rapid_values import WOBJ0
from rapid_values import tool_value as _tool_value
from rapid_values import wobj_value as _wobj_value
from rapidinterp.api import RapidProgram, load_sources
from rapidinterp.controller import RecordingController
from rapidinterp.errors import RapidError

from rapidgen.fit.basis import Normalisation, candidate_terms
from rapidgen.fit.modelfile import Model, load_model, model_from_dict, wrap_psi
from rapidgen.fit.segments import BAKED
from rapidgen.paths.load import load_path
from rapidgen.paths.taskpath import TaskPath
from rapidgen.rapid import codegen
from rapidgen.robot.rotations import (
    matrix_from_quaternion,
    matrix_from_zyz,
    quaternion_angle,
    quaternion_from_matrix,
    quaternion_from_zyz,
    rotation_angle,
    zyz_from_matrix,
)
from rapidgen.robot.tooldata import parse_tooldata, parse_wobjdata

GOLDEN = Path(__file__).parent / "golden"
N = 10_000
M = 2_000
F32 = np.float32

# Measured figures are printed with -s; the assertions hold the limits of the issue.
MEASURED: dict[str, float] = {}

BENCH = f"""MODULE RgBench
    ! Test bench for the generated redundancy module: loops over arrays set from Python.
    VAR num sIn{{{N},5}};
    VAR num pOut{{{N}}};
    VAR orient qIn{{{N}}};
    VAR num eOut{{{N},3}};
    VAR num eIn{{{N},3}};
    VAR orient qOut{{{N}}};
    VAR robtarget tIn{{{M}}};
    VAR robtarget tOut{{{M}}};
    VAR num caught := 0;

    PROC EvalP()
        FOR i FROM 1 TO {N} DO
            pOut{{i}} := RedP(sIn{{i,1}}, sIn{{i,2}}, sIn{{i,3}}, sIn{{i,4}}, sIn{{i,5}});
        ENDFOR
    ENDPROC

    PROC EvalZYZ()
        VAR redzyz e;

        FOR i FROM 1 TO {N} DO
            e := RedZYZFromQuat(qIn{{i}});
            eOut{{i,1}} := e.psi;
            eOut{{i,2}} := e.theta;
            eOut{{i,3}} := e.phi;
        ENDFOR
    ENDPROC

    PROC EvalQuat()
        FOR i FROM 1 TO {N} DO
            qOut{{i}} := RedZYZToQuat(eIn{{i,1}}, eIn{{i,2}}, eIn{{i,3}});
        ENDFOR
    ENDPROC

    PROC Rewrite(tooldata tl, wobjdata wo)
        FOR i FROM 1 TO {M} DO
            tOut{{i}} := RedTarget(tIn{{i}}, tl \\WObj:=wo);
        ENDFOR
    ENDPROC

    PROC TryTarget(robtarget t, tooldata tl, wobjdata wo)
        VAR robtarget r;

        caught := 0;
        r := RedTarget(t, tl \\WObj:=wo);
    ERROR
        caught := ERRNO;
        RETURN;
    ENDPROC
ENDMODULE
"""


def load(modules: list[codegen.GeneratedModule], bench: bool = True,
         controller: Any = None) -> RapidProgram:
    sources = {m.filename: m.text for m in modules}
    if bench:
        sources["RgBench.mod"] = BENCH
    return load_sources(sources, controller=controller, step_budget=10**9)


def wrap_deg(a: np.ndarray) -> np.ndarray:
    return (np.asarray(a) + 180.0) % 360.0 - 180.0


@pytest.fixture(scope="module")
def model() -> Model:
    return load_model(GOLDEN / "model.json")


@pytest.fixture(scope="module")
def model_doc() -> dict[str, Any]:
    return dict(json.loads((GOLDEN / "model.json").read_text()))


@pytest.fixture(scope="module")
def path() -> TaskPath:
    p = load_path(GOLDEN / "path.csv")
    p.name = "GoldenStroke"
    return p


@pytest.fixture(scope="module")
def red_prog(model: Model) -> RapidProgram:
    return load([codegen.render_redundancy(model, "model.json")])


def rich_model(base: Model) -> Model:
    """40 random terms of the fit's dictionary over a domain whose psi range crosses 180 deg
    (psi from 100 to 250 deg), so the generated WrapPsi is exercised too."""
    rng = np.random.default_rng(7)
    pool = candidate_terms(max_degree=3, fourier_order=3)
    idx = rng.choice(len(pool), 40, replace=False)
    lo = np.array([0.40, -0.30, 0.40, math.radians(100), math.radians(30)])
    hi = np.array([0.70, 0.30, 0.90, math.radians(250), math.radians(150)])
    m = copy.copy(base)
    m.terms = [pool[i] for i in idx]
    m.coefs = rng.normal(0.0, 0.5, 40)
    m.domain_min, m.domain_max = lo, hi
    m.normalisation = Normalisation.from_box(lo, hi)
    return m


# ----------------------------------------------------------------------------- loading


def test_every_generated_module_loads_and_checks(model: Model, path: TaskPath) -> None:
    online = codegen.generate(model, "model.json", path, codegen.ProgramOptions(fallback=False))
    baked = codegen.generate(model, "model.json", path,
                             codegen.ProgramOptions(name="Baked", baked=True))
    split = codegen.generate(model, "model.json", path,
                             codegen.ProgramOptions(name="Split", max_targets_per_module=2,
                                                    fallback=False))
    for mods in (online, baked, split, [online[0]]):
        prog = load(mods, bench=False)
        assert prog.routine("RedTarget").is_func
    # Each module parses on its own (the others are needed only to resolve names), and the
    # redundancy module is complete by itself.
    from rapidinterp.parser import parse

    for m in online + baked + split:
        assert [mod.name for mod in parse(m.text, m.filename)] == [m.name]
    load_sources({online[0].filename: online[0].text})


# ----------------------------------------------------------------------------- p(s)


def narrow_model(base: Model) -> Model:
    """A flat panel seen at theta = 64 deg, psi = 170 deg: theta and psi span 0.2 deg (the
    fit's scale floor is 0.1 deg), strong Fourier terms. Rounding a centre to one float32
    would cost 4e-5 in u here and more than 0.01 deg in p."""
    from rapidgen.fit.basis import Term

    lo = np.array([0.50, -0.10, 0.60, math.radians(169.8713), math.radians(63.9137)])
    hi = lo + np.array([0.1, 0.2, 0.1, math.radians(0.2), math.radians(0.2)])
    m = copy.copy(base)
    m.terms = [Term((0, 0, 0)),
               Term((0, 0, 0), ("sin", 1.5 * math.pi), ("cos", 2 * math.pi)),
               Term((1, 0, 0), ("cos", math.pi)),
               Term((0, 0, 1), ("one", 0.0), ("sin", 0.5 * math.pi))]
    m.coefs = np.array([2.0, 3.0, -2.5, 4.0])
    m.domain_min, m.domain_max = lo, hi
    m.normalisation = Normalisation.from_box(lo, hi)
    return m


@pytest.mark.parametrize("which", ["fixture", "rich", "narrow"])
def test_p_equals_python_on_10000_inputs(model: Model, which: str) -> None:
    m = {"fixture": model, "rich": rich_model(model), "narrow": narrow_model(model)}[which]
    prog = load([codegen.render_redundancy(m, "model.json")])
    rng = np.random.default_rng(11)
    s = rng.uniform(m.domain_min, m.domain_max, size=(N, 5))
    s_rapid = codegen.si_to_rapid(s).astype(F32)      # what the controller holds
    # The ZYZ decomposition hands RedP psi in (-180, 180]; the fit's psi may be unwrapped.
    s_rapid[:, 3] = wrap_deg(s_rapid[:, 3].astype(float)).astype(F32)
    prog.set("sIn", s_rapid)
    prog.call("EvalP")
    p_rapid = prog.get("pOut")
    s_back = s_rapid.astype(float) / np.array([1000, 1000, 1000, 180 / np.pi, 180 / np.pi])
    s_back[:, 3] = wrap_psi(s_back[:, 3], 0.5 * (m.domain_min[3] + m.domain_max[3]))
    p_py = np.degrees(m.p(s_back))
    err = float(np.max(np.abs(p_rapid - p_py)))
    MEASURED[f"p max error {which} (deg)"] = err
    assert err < 0.01, err      # the limit for float32 num
    assert err < 2e-4, err      # regression guard: the generated code measures <= 7.3e-5
    assert np.ptp(p_py) > 1.0   # the test is not comparing constants


@st.composite
def random_models(draw: st.DrawFn) -> Model:
    """Models of 1 to 12 random terms over random boxes (psi ranges across +-180 included)."""
    from rapidgen.fit.basis import Term

    n = draw(st.integers(1, 12))
    factor = st.one_of(st.just(("one", 0.0)),
                       st.tuples(st.sampled_from(["cos", "sin"]),
                                 st.floats(0.25, 4.0).map(lambda k: k * math.pi)))
    power = st.integers(0, 4)
    terms = [Term((draw(power), draw(power), draw(power)), draw(factor), draw(factor))
             for _ in range(n)]
    coefs = np.array([draw(st.floats(-1, 1)) * 10 ** draw(st.floats(-3, 1)) for _ in range(n)])
    lo = np.array([draw(st.floats(0.1, 0.6)), draw(st.floats(-0.5, 0.2)), draw(st.floats(0.2, 0.7)),
                   math.radians(draw(st.floats(-250, 150))), math.radians(draw(st.floats(1, 90)))])
    width = np.array([draw(st.floats(0.001, 0.3)), draw(st.floats(0.001, 0.5)),
                      draw(st.floats(0.001, 0.4)), math.radians(draw(st.floats(0.2, 300))),
                      math.radians(draw(st.floats(0.2, 88)))])
    hi = lo + width
    base = load_model(GOLDEN / "model.json")
    m = copy.copy(base)
    m.terms, m.coefs = terms, coefs
    m.domain_min, m.domain_max = lo, hi
    m.normalisation = Normalisation.from_box(lo, hi)
    return m


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_models(), st.integers(0, 2**31))
def test_any_model_generates_rapid_that_loads_and_matches_python(m: Model, seed: int) -> None:
    mod = codegen.render_redundancy(m, "random.json")
    prog = load_sources({mod.filename: mod.text})
    rng = np.random.default_rng(seed)
    s = rng.uniform(m.domain_min, m.domain_max, size=(40, 5))
    s32 = codegen.si_to_rapid(s).astype(F32)
    s32[:, 3] = wrap_deg(s32[:, 3].astype(float)).astype(F32)
    s_back = s32.astype(float) / np.array([1000, 1000, 1000, 180 / np.pi, 180 / np.pi])
    s_back[:, 3] = wrap_psi(s_back[:, 3], 0.5 * (m.domain_min[3] + m.domain_max[3]))
    p_py = np.degrees(m.p(s_back))
    p_rapid = np.array([prog.call("RedP", *row) for row in s32])
    assert np.max(np.abs(p_rapid - p_py)) < 0.01
    inside = np.array([prog.call("RedInDomain", *row) for row in s32])
    assert inside.all()


# ----------------------------------------------------------------------------- ZYZ


def random_rotations(rng: np.random.Generator, n: int) -> np.ndarray:
    """Quaternions: half uniform, a quarter with theta near 0, a quarter near pi (exactly
    0 and pi included), a random half of all negated (q and -q)."""
    n_u, n_s = n // 2, n // 4
    q = rng.normal(size=(n_u, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    small = np.concatenate([[0.0, 1e-12, 1e-9, 1e-7, 1e-6],
                            10 ** rng.uniform(-9, -1, n_s - 5)])
    e0 = np.column_stack([rng.uniform(-np.pi, np.pi, n_s), small, rng.uniform(-np.pi, np.pi, n_s)])
    epi = e0.copy()
    epi[:, 1] = np.pi - small
    q = np.vstack([q, quaternion_from_zyz(e0), quaternion_from_zyz(epi)])
    q = np.vstack([q, rng.normal(size=(n - len(q), 4))])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    flip = rng.random(n) < 0.5
    q[flip] *= -1
    return q


def test_zyz_from_quaternion_equals_numpy_on_10000_rotations(red_prog: RapidProgram) -> None:
    rng = np.random.default_rng(3)
    q = random_rotations(rng, N)
    q32 = q.astype(F32)
    red_prog.set("qIn", q32)
    red_prog.call("EvalZYZ")
    e = red_prog.get("eOut")
    R_in = matrix_from_quaternion(q32.astype(float))
    R_out = matrix_from_zyz(np.radians(e))
    err = np.degrees(rotation_angle(R_in, R_out))
    MEASURED["ZYZ from quaternion, rotation error max (deg)"] = float(err.max())
    assert err.max() < 0.005
    assert np.all((e[:, 1] >= 0) & (e[:, 1] <= 180))
    assert np.all((e[:, 0] > -180) & (e[:, 0] <= 180) & (e[:, 2] > -180) & (e[:, 2] <= 180))
    ref = np.degrees(zyz_from_matrix(R_in))
    assert np.max(np.abs(e[:, 1] - ref[:, 1])) < 0.005
    regular = np.sin(np.radians(ref[:, 1])) > 0.05
    assert np.max(np.abs(wrap_deg(e[regular, 0] - ref[regular, 0]))) < 0.005
    assert np.max(np.abs(wrap_deg(e[regular, 2] - ref[regular, 2]))) < 0.005
    singular = (e[:, 1] == 0) | (e[:, 1] == 180)
    assert singular.sum() >= 10 and np.all(e[singular, 2] == 0)   # phi := 0 there
    # q and -q give the same angles.
    red_prog.set("qIn", -q32)
    red_prog.call("EvalZYZ")
    e_neg = red_prog.get("eOut")
    assert np.max(np.abs(wrap_deg(e_neg - e)[regular])) < 1e-3
    assert np.max(np.degrees(rotation_angle(matrix_from_zyz(np.radians(e_neg)), R_in))) < 0.005


def test_zyz_to_quaternion_equals_numpy_on_10000_rotations(red_prog: RapidProgram) -> None:
    rng = np.random.default_rng(4)
    e = np.column_stack([rng.uniform(-180, 180, N), rng.uniform(0, 180, N),
                         rng.uniform(-180, 180, N)])
    e[: N // 4, 1] = 10 ** rng.uniform(-8, 0, N // 4)
    e[N // 4: N // 2, 1] = 180 - 10 ** rng.uniform(-8, 0, N // 4)
    e[:5, 1] = 0.0
    e[5:10, 1] = 180.0
    e32 = e.astype(F32)
    red_prog.set("eIn", e32)
    red_prog.call("EvalQuat")
    q = red_prog.get("qOut")
    ref = quaternion_from_zyz(np.radians(e32.astype(float)))
    err = np.degrees(quaternion_angle(q, ref))
    MEASURED["ZYZ to quaternion, rotation error max (deg)"] = float(err.max())
    assert err.max() < 0.005
    assert np.max(np.abs(np.linalg.norm(q, axis=1) - 1)) < 1e-6
    assert np.all(q[:, 0] >= 0)


# ----------------------------------------------------------------------------- RedTarget


def rotated_task_model(model_doc: dict[str, Any]) -> Model:
    """The fixture with a task frame turned 30 deg about the base y axis (as for a hood): the
    domain stays in task coordinates."""
    doc = copy.deepcopy(model_doc)
    doc["task_frame"]["quaternion"] = [math.cos(math.radians(15)), 0.0,
                                       math.sin(math.radians(15)), 0.0]
    return model_from_dict(doc)


WOBJ = ('[FALSE,TRUE,"",[[400,-50,300],[0.9238795,0,0,0.3826834]],'
        '[[10,20,-30],[0.9659258,0.2588190,0,0]]]')


def targets_in_domain(m: Model, wobj_T: np.ndarray, rng: np.random.Generator, n: int
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Robtarget poses (object frame, float32 mm / quaternion) of random in-domain TCP poses
    with random phi, and the same poses in the base frame (m) as RAPID will see them."""
    s = rng.uniform(m.domain_min, m.domain_max, size=(n, 5))
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = m.task_rotation @ matrix_from_zyz(
        np.column_stack([s[:, 3:], rng.uniform(-np.pi, np.pi, n)]))
    T[:, :3, 3] = s[:, :3]
    T_obj = np.linalg.inv(wobj_T) @ T
    trans = (T_obj[:, :3, 3] * 1000).astype(F32)
    rot = quaternion_from_matrix(T_obj[:, :3, :3]).astype(F32)
    T32 = np.tile(np.eye(4), (n, 1, 1))
    T32[:, :3, :3] = matrix_from_quaternion(rot.astype(float))
    T32[:, :3, 3] = trans.astype(float) / 1000
    return np.column_stack([trans, rot]), wobj_T @ T32


def test_redtarget_keeps_position_spray_axis_conf_and_sets_phi(model_doc: dict[str, Any]
                                                               ) -> None:
    m = rotated_task_model(model_doc)
    tool = parse_tooldata(m.tooldata)
    W = parse_wobjdata(WOBJ).frame()
    prog = load([codegen.render_redundancy(m, "model.json")])
    rng = np.random.default_rng(5)
    poses, T_base = targets_in_domain(m, W, rng, M)
    conf = rng.integers(-2, 2, size=(M, 4))
    conf[:, 3] = rng.integers(0, 8, M)
    extax = np.full((M, 6), 9e9)
    extax[:, 0] = rng.uniform(-500, 500, M)
    prog.set("tIn", [[p[:3], p[3:], c, x] for p, c, x in zip(poses, conf, extax, strict=True)])
    prog.call("Rewrite", _tool_value(tool), _wobj_value(WOBJ))
    out = prog.get("tOut")
    trans = np.array([t.trans for t in out])
    rot = np.array([t.rot for t in out])
    assert np.max(np.abs(trans - poses[:, :3].astype(float))) <= 1e-3
    assert np.array_equal(np.array([t.robconf for t in out]), conf)
    assert np.allclose(np.array([t.extax for t in out]), extax.astype(F32), rtol=0, atol=0)
    assert np.max(np.abs(np.linalg.norm(rot, axis=1) - 1)) < 1e-6
    assert np.all(rot[:, 0] >= 0)
    R_in = matrix_from_quaternion(poses[:, 3:].astype(float))
    R_out = matrix_from_quaternion(rot)
    axis_err = np.degrees(np.arccos(np.clip(np.sum(R_in[:, :, 2] * R_out[:, :, 2], axis=1),
                                            -1, 1)))
    MEASURED["RedTarget spray axis change max (deg)"] = float(axis_err.max())
    assert axis_err.max() < 0.001
    T_new, _ = codegen.rewrite_poses(m, T_base)
    R_ref = np.linalg.inv(W)[:3, :3] @ T_new[:, :3, :3]
    rot_err = np.degrees(rotation_angle(R_out, R_ref))
    MEASURED["RedTarget orientation vs Python max (deg)"] = float(rot_err.max())
    assert rot_err.max() < 0.01


def _one_target(model: Model) -> list[Any]:
    """An in-domain target (wobj0), as a robtarget value."""
    T = np.eye(4)
    T[:3, :3] = matrix_from_zyz([0.05, 1.55, 0.3])
    q = quaternion_from_matrix(T[:3, :3])
    return [[550.0, 0.0, 650.0], q, [0, 0, 0, 0], [9e9] * 6]


def test_in_domain_target_is_accepted(red_prog: RapidProgram, model: Model) -> None:
    red_prog.call("TryTarget", _one_target(model), _tool_value(parse_tooldata(model.tooldata)),
                  _wobj_value(WOBJ0))
    assert red_prog.get("caught") == 0


@pytest.mark.parametrize(("change", "errno", "header"), [
    ("x", 71, "Redundancy: target outside fit"),
    ("theta", 71, "Redundancy: target outside fit"),
    ("tool_trans", 72, "Redundancy: not the model's tool"),
    ("tool_rot", 72, "Redundancy: not the model's tool"),
    ("tool_stationary", 72, "Redundancy: stationary tool"),
    ("wobj_robhold", 72, "Redundancy: work object not fixed"),
    ("wobj_moving", 72, "Redundancy: work object not fixed"),
    ("zero_orient", 72, "Redundancy: zero orient"),
])
def test_unsuitable_targets_raise_the_documented_error(red_prog: RapidProgram, model: Model,
                                                       change: str, errno: int, header: str
                                                       ) -> None:
    target = _one_target(model)
    tool = _tool_value(parse_tooldata(model.tooldata))
    wobj = _wobj_value(WOBJ0)
    if change == "x":
        target[0] = [700.0, 0.0, 650.0]
    elif change == "theta":
        target[1] = quaternion_from_matrix(matrix_from_zyz([0.05, 0.3, 0.3]))
    elif change == "tool_trans":
        tool[1][0] = tool[1][0] + np.array([0.0, 5.0, 0.0])
    elif change == "tool_rot":
        tool[1][1] = quaternion_from_matrix(matrix_from_quaternion(tool[1][1])
                                            @ matrix_from_zyz([0.0, math.radians(1.0), 0.0]))
    elif change == "tool_stationary":
        tool[0] = False
    elif change == "wobj_robhold":
        wobj[0] = True
    elif change == "wobj_moving":
        wobj[1] = False
    elif change == "zero_orient":
        target[1] = [0.0, 0.0, 0.0, 0.0]
    n_events = len(red_prog.runtime.events)
    red_prog.call("TryTarget", target, tool, wobj)
    assert red_prog.get("caught") == errno
    new = red_prog.runtime.events[n_events:]
    assert len(new) == 1 and new[0][1] == header


def test_tool_within_tolerance_is_accepted(red_prog: RapidProgram, model: Model) -> None:
    tool = _tool_value(parse_tooldata(model.tooldata))
    tool[1][0] = tool[1][0] + np.array([0.5, 0.0, 0.0])   # a recalibrated TCP, 0.5 mm off
    red_prog.call("TryTarget", _one_target(model), tool, _wobj_value(WOBJ0))
    assert red_prog.get("caught") == 0


def test_unhandled_domain_error_stops_with_its_number(red_prog: RapidProgram,
                                                      model: Model) -> None:
    target = _one_target(model)
    target[0] = [550.0, 400.0, 650.0]
    with pytest.raises(RapidError) as exc:
        red_prog.call("RedTarget", target, _tool_value(parse_tooldata(model.tooldata)))
    assert "71" in exc.value.format()


# ----------------------------------------------------------------------------- the programs


def _moves(ctrl: RecordingController) -> list[tuple[str, Any]]:
    return [(n, a) for n, a in ctrl.calls if n in ("MoveJ", "MoveL")]


def test_online_program_moves_through_the_rewritten_targets(model: Model, path: TaskPath
                                                           ) -> None:
    ctrl = RecordingController()
    prog = load(codegen.generate(model, "model.json", path, codegen.ProgramOptions(fallback=False)),
                bench=False, controller=ctrl)
    res = prog.run("main")
    assert res.how == "end" and res.lines == []
    assert ctrl.names()[:2] == ["ConfJ", "ConfL"] and ctrl.conf_l_on and ctrl.conf_j_on
    moves = _moves(ctrl)
    assert [n for n, _ in moves] == ["MoveJ"] + ["MoveL"] * 5
    T_new, _ = codegen.rewrite_poses(model, path.matrices())
    robot = codegen.load_robot()
    _, conf = codegen.plan_configurations(robot, T_new, parse_tooldata(model.tooldata).tframe, 0)
    trans = np.array([a["to_point"].trans for _, a in moves])
    rot = np.array([a["to_point"].rot for _, a in moves])
    assert np.max(np.abs(trans - path.p * 1000)) < 1e-3
    err = np.degrees(quaternion_angle(rot, quaternion_from_matrix(T_new[:, :3, :3])))
    MEASURED["program target orientation vs Python max (deg)"] = float(err.max())
    assert err.max() < 0.01
    assert np.array_equal(np.array([a["to_point"].robconf for _, a in moves]), conf)
    zones = [a["zone"] for _, a in moves]
    assert zones[0].finep and zones[-1].finep and not any(z.finep for z in zones[1:-1])
    assert all(z.pzone_tcp == 10 for z in zones[1:-1])
    assert all(a["speed"].v_tcp == 500 for _, a in moves)
    assert all(a["tool"].tframe.trans == pytest.approx((173.205, 0, 200)) for _, a in moves)


def test_baked_and_split_programs_move_like_the_online_one(model: Model, path: TaskPath) -> None:
    def run(opts: codegen.ProgramOptions) -> list[tuple[str, Any]]:
        ctrl = RecordingController()
        load(codegen.generate(model, "model.json", path, opts), bench=False,
             controller=ctrl).run("main")
        return _moves(ctrl)

    ref = run(codegen.ProgramOptions(name="Online", fallback=False))
    for opts in (codegen.ProgramOptions(name="Baked", baked=True, bake="fit"),
                 codegen.ProgramOptions(name="Split", max_targets_per_module=2, fallback=False),
                 codegen.ProgramOptions(name="BakedSplit", baked=True, max_targets_per_module=5,
                                        bake="fit"),
                 codegen.ProgramOptions(name="Slow", speed="257.5", fallback=False)):
        got = run(opts)
        v = 257.5 if opts.speed == "257.5" else 500.0
        assert all(a["speed"].v_tcp == v and a["speed"].v_ori == 500 for _, a in got)
        assert [n for n, _ in got] == [n for n, _ in ref]
        for (_, a), (_, b) in zip(got, ref, strict=True):
            assert a["to_point"].trans == b["to_point"].trans
            assert a["to_point"].robconf == b["to_point"].robconf
            assert np.degrees(quaternion_angle(np.array(a["to_point"].rot),
                                               np.array(b["to_point"].rot))) < 1e-3
            assert a["zone"] == b["zone"]


def test_check_stops_before_any_move_when_a_target_is_outside_the_loaded_model(
        model: Model, model_doc: dict[str, Any], path: TaskPath) -> None:
    # The program was generated for this model; the controller has a newer, narrower one.
    doc = copy.deepcopy(model_doc)
    doc["domain"]["max"][1] = 0.02   # y <= 20 mm: targets 4 to 6 are outside
    narrow = model_from_dict(doc)
    program = codegen.render_program(model, path, "model.json",
                                     codegen.ProgramOptions(fallback=False))
    ctrl = RecordingController()
    prog = load([codegen.render_redundancy(narrow, "narrow.json"), *program], bench=False,
                controller=ctrl)
    with pytest.raises(RapidError) as exc:
        prog.run("main")
    assert "71" in exc.value.format()
    assert prog.lines == ["GoldenStroke: target 4 refused, see event log"]
    assert _moves(ctrl) == []


@pytest.mark.parametrize("opts", [
    codegen.ProgramOptions(name="Online", fallback=False),
    codegen.ProgramOptions(name="Baked", baked=True, bake="fit"),
    codegen.ProgramOptions(name="Split", max_targets_per_module=4, fallback=False),
], ids=["online", "baked", "split"])
def test_program_reaches_every_target_on_the_irb140_controller_model(
        model: Model, path: TaskPath, opts: codegen.ProgramOptions) -> None:
    controller = pytest.importorskip("rapidgen.controller.model")
    ctrl = controller.RobotController()
    # fine at every target: this checks the poses reached; with zones the controller blends
    # the corners and passes beside the targets (tests/test_motion.py checks the blends).
    opts = dataclasses.replace(opts, zone="fine")
    prog = load(codegen.generate(model, "model.json", path, opts), bench=False, controller=ctrl)
    assert prog.run("main").how == "end"   # ConfL \On: every target's confdata was right
    assert [m.kind for m in ctrl.motions] == ["MoveJ"] + ["MoveL"] * (len(path) - 1)
    log = ctrl.joint_log()
    ends = np.cumsum([m.steps for m in ctrl.motions]) - 1
    T_new, _ = codegen.rewrite_poses(model, path.matrices())
    pos_err = np.max(np.abs(log.xyz[ends] - path.p * 1000))
    ori_err = np.degrees(quaternion_angle(log.quat[ends], quaternion_from_matrix(T_new[:, :3, :3])))
    MEASURED[f"IRB 140 model: target position error max, {opts.name} (mm)"] = float(pos_err)
    MEASURED[f"IRB 140 model: target orientation error max, {opts.name} (deg)"] = \
        float(ori_err.max())
    assert pos_err < 0.01 and ori_err.max() < 0.01
    robot = codegen.load_robot()
    q_plan, _ = codegen.plan_configurations(robot, T_new, parse_tooldata(model.tooldata).tframe,
                                            0)
    assert np.max(np.abs(log.joints[ends] - np.degrees(q_plan))) < 0.01  # the offline plan


def test_end_to_end_fit_generate_run_on_the_car_door(door_model: Path, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    """rapidgen fit -> rapidgen generate -> the program on the IRB 140 model, with a real fit
    (``door_model``: ``rapidgen fit --samples 300 --seed 3``, tests/conftest.py, shared with
    test_cmd_fit.py)."""
    controller = pytest.importorskip("rapidgen.controller.model")
    from rapidgen.cli.main import main
    from rapidgen.paths.cardoor import car_door_path

    model_file = door_model
    out = tmp_path / "rapid"
    for variant in ([], ["--baked"]):
        # fine at every target: the targets are reached exactly (zones blend past them).
        assert main(["generate", str(model_file), "--car-door", "--zone", "fine", *variant,
                     "-o", str(out)]) == 0
        capsys.readouterr()
        ctrl = controller.RobotController()
        from rapidinterp.api import load_files

        prog = load_files([out / "Redundancy.mod", out / "CarDoor.mod"], controller=ctrl)
        assert prog.run("main").how == "end"
        path = car_door_path()
        assert len(ctrl.motions) == len(path)
        m = load_model(model_file)
        # Online: phi = -p(s) where a segment serves the target, else the reference stored
        # (\Seg:=0; the program's choice); --baked: the path-level reference for this path.
        T_new, seg, _ = codegen.program_poses(m, path, bool(variant), ctrl.robot)
        if not variant:
            served = seg != BAKED
            assert served.any()
            # p(s) of the segment the program passes at each served target (the fit may
            # split the door into pieces: rewrite_poses knows the first one only).
            from rapidgen.fit.strategies import task_for_model

            s = codegen.task_coordinates(m, path.matrices())
            k = np.flatnonzero(served)
            T_fit = task_for_model(m, ctrl.robot).pose(s[k], -m.p_segment(s[k], seg[k]))
            np.testing.assert_allclose(T_new[k], T_fit, atol=1e-9)
        ends = np.cumsum([mo.steps for mo in ctrl.motions]) - 1
        log = ctrl.joint_log()
        assert np.max(np.abs(log.xyz[ends] - path.p * 1000)) < 0.01
        err = np.degrees(quaternion_angle(log.quat[ends],
                                          quaternion_from_matrix(T_new[:, :3, :3])))
        label = "baked" if variant else "online"
        MEASURED[f"car door, fitted model, {label}: orientation max (deg)"] = float(err.max())
        assert err.max() < 0.01
    # The fitted p(s) in RAPID against Python on 10,000 inputs over its domain.
    m = load_model(model_file)
    red = load([codegen.render_redundancy(m, str(model_file))])
    rng = np.random.default_rng(12)
    s = rng.uniform(m.domain_min, m.domain_max, size=(N, 5))
    s32 = codegen.si_to_rapid(s).astype(F32)
    red.set("sIn", s32)
    red.call("EvalP")
    s_back = s32.astype(float) / np.array([1000, 1000, 1000, 180 / np.pi, 180 / np.pi])
    p_err = float(np.max(np.abs(red.get("pOut") - np.degrees(m.p(s_back)))))
    MEASURED["p max error, fitted car-door model (deg)"] = p_err
    assert p_err < 0.01


def test_report_measured_figures(capsys: pytest.CaptureFixture[str]) -> None:
    # Runs last in this file: prints what the tests above measured (pytest -s shows it).
    with capsys.disabled():
        for k, v in MEASURED.items():
            print(f"\n  measured: {k}: {v:.3g}", end="")
    assert all(math.isfinite(v) for v in MEASURED.values())
