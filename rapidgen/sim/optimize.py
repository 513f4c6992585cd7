"""``rapidgen optimize``'s work: the user's program in, the same program out with better
rotations about the spray axis at its painting targets, or the program as it was.

1. read the modules (:func:`rapidgen.paths.rapidmodule.read_program`) and run them on the
   controller model with simulated I/O (:func:`rapidgen.sim.verify.run_sources`). A program
   that fails on its own is refused with its own error and position. A main that loops for
   ever (``WHILE TRUE``) is followed for one cycle;
2. the painting moves come from that run: the motions made with the gun on (or those the
   user names with ``--paint-from``/``--paint-to``, or every robtarget move of a program that
   switches no output). A stroke is a run of consecutive painting motions *with the target
   where it starts*: the target reached with the gun still off, from which the first painting
   move leaves, belongs to the stroke (its rotation must be the stroke's, or the arm turns the
   whole difference within the first painting move);
3. fit phi = -p(s) on the painting targets with the program's own tool and arm configuration
   (or load ``--model``);
4. choose, per target, how much of the new rotation to take (:mod:`rapidgen.sim.blend`): never
   below 0.98 of the programmed pose's U, smooth along each stroke;
5. rewrite the targets in place (:func:`rapidgen.rapid.roundtrip.rewrite_targets`; online:
   ``RedTarget``), run the output on the controller model and hold it against the input's run
   (:func:`_problems`): every painting target reached, no error or warning the input lacks,
   U at each painting target at least 0.98 of the input's and their geometric mean at least
   1, the share of the painting path held below the programmed speed not above the input's,
   the cycle time at most 1.01 times the input's, the gun painting the same motions. Where
   the output falls short, the targets concerned take less of the new rotation and the
   output is made and run again; where nothing improves, the program is written as it was
   ("unchanged");
6. write the modules under their own file names (with ``model.json`` when fitted here and
   ``Redundancy.mod`` for the online variant), all or none.

Input files are never overwritten. A file's encoding, byte order mark and line endings are
kept; an unchanged program is written byte for byte.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rapidgen.controller.model import JointLog
from rapidgen.errors import SourcePos, UserError
from rapidgen.fileio import check_output_dir, same_file, staging_dir
from rapidgen.paths.rapidmodule import Move, Program
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import SAME_TOOL_DEG, SAME_TOOL_MM, ToolData, tool_difference
from rapidgen.sim.painting import resolve_tool
from rapidgen.sim.targets import (
    Use,
    in_place,
    painting_targets,
    run_tool,
    stmt_key,
    target_name,
    uses_path,
)
from rapidgen.sim.verify import (
    DEFAULT_MAX_STEPS,
    DEFAULT_MAX_TIME,
    JOINT_KINDS,
    ProgramRun,
    at_motion_ends,
    run_sources,
    slow_share,
    warning_key,
)

FloatArray = NDArray[np.float64]

#: The output's cycle time may be at most this factor of the input's.
MAX_CYCLE_RATIO = 1.01
#: Two shares of the painting path below 95 % of the speed closer than this count as equal:
#: far below one sample of the controller log (2 mm at 500 mm/s, 0.2 % of a 1 m path), as
#: benchmarks/random_panels.py's SLOW_RESOLUTION (the example side panel with the reference
#: refined where the cap holds it: 0.2613 % against 0.2596 %, 0.018 mm of its 1.09 m).
SLOW_SHARE_RESOLUTION = 1e-4
#: Rounds of "make the output, run it, compare" before optimize gives the program back as it was.
MAX_ROUNDS = 12


@dataclass
class TargetResult:
    """One painting target: its ``name`` (as the move writes it), the ``module``, ``file``
    and ``line`` of the move, U (m^3) where the input's and the output's runs reach it,
    whether it ``kept`` its programmed rotation, the ``share`` of the new rotation it took
    (0..1) and why it did not take all (``reason``), its ``stroke`` (1-based), whether it took
    the ``online`` form (``RedTarget``) and, rewritten in place, the line of the declaration
    edited (``decl_line``)."""

    name: str
    file: str
    line: int
    u_old: float
    u_new: float
    kept: bool
    share: float
    reason: str
    stroke: int
    module: str = ""
    online: bool = False
    decl_line: int | None = None
    xyz: tuple[float, float, float] | None = None


@dataclass
class OptimizeResult:
    """What optimize did for one program (the report's data).

    ``status``: ``"improved"`` or ``"unchanged"``; ``how``: how the painting moves were found;
    ``targets`` one :class:`TargetResult` per painting target (in run order); ``diff`` the
    unified diff of the changed lines; ``input_log``/``output_log`` the joint logs of the two
    runs on the controller model (the output's None when unchanged); the figures of both runs
    (``held_*``: share of the painting path below 95 % of the programmed speed; ``cycle_*``
    s);
    ``written`` the files written; ``notes`` for the user; ``fit`` the fit outcome; ``tool``
    the :class:`~rapidgen.robot.tooldata.ToolData` the painting moves use."""

    files: list[str]
    status: str
    how: str
    tool_how: str
    targets: list[TargetResult]
    diff: str
    input_log: JointLog
    output_log: JointLog | None
    held_in: float
    held_out: float
    cycle_in: float
    cycle_out: float
    rounds: int
    written: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    fit: Any = None
    changes: list[Any] = field(default_factory=list)
    tool: Any = None

    @property
    def u_ratio(self) -> FloatArray:
        """U new / U old at each painting target (1 where kept)."""
        return np.array([t.u_new / t.u_old if t.u_old > 0 else 1.0 for t in self.targets])

    @property
    def geomean(self) -> float:
        """Geometric mean of U new / U old over the painting targets."""
        r = self.u_ratio
        return float(np.exp(np.mean(np.log(r)))) if r.size else 1.0

    @property
    def minimum(self) -> float:
        """Lowest U new / U old over the painting targets."""
        r = self.u_ratio
        return float(np.min(r)) if r.size else 1.0


#: Kept for callers of the first version.
OptimizeReport = OptimizeResult


def _read(files: list[str]) -> tuple[dict[str, str], dict[str, tuple[str, bool]], dict[str, bytes]]:
    from rapidgen.fileio import read_text_file

    texts: dict[str, str] = {}
    enc: dict[str, tuple[str, bool]] = {}
    raw_of: dict[str, bytes] = {}
    for f in files:
        text = read_text_file(f, "RAPID module", latin1_fallback=True)
        try:
            raw = Path(f).read_bytes()
        except OSError as exc:  # read_text_file just read it; a race, reported plainly
            raise UserError(f"cannot read the RAPID module: {exc.strerror}",
                            SourcePos(f)) from None
        bom = raw.startswith(b"\xef\xbb\xbf")
        body = raw[3:] if bom else raw
        try:
            body.decode("utf-8")
            enc[f] = ("utf-8", bom)
        except UnicodeDecodeError:
            enc[f] = ("latin-1", False)
        texts[f] = text
        raw_of[f] = raw
    return texts, enc, raw_of


def optimize_program(files: list[str], out_dir: str, *, model_file: str | None = None,
                     paint_from: list[str] | None = None, paint_to: list[str] | None = None,
                     gun: str | None = None, tool: ToolData | None = None,
                     force_tool: bool = False, robot_name: str = "irb140",
                     samples: int = 5000, seed: int = 1, online: bool = False,
                     entry: str = "main", progress: bool | None = False,
                     tool_source: str = "--tool", max_steps: int = DEFAULT_MAX_STEPS,
                     max_time: float = DEFAULT_MAX_TIME) -> OptimizeResult:
    """Run the round trip (module docstring); raises UserError, writing nothing, on a problem."""
    from rapidgen.fit.modelfile import load_model, save_model
    from rapidgen.rapid import codegen

    if not files:
        raise UserError("give at least one RAPID module")
    check_output_dir(out_dir)
    out = Path(out_dir)
    seen: dict[str, str] = {}
    for f in files:
        name = Path(f).name
        if name.lower() in seen:
            raise UserError(f"two modules share the file name {name} ({seen[name.lower()]} "
                            f"and {f}); they would overwrite each other in {out_dir}")
        seen[name.lower()] = f
        if same_file(f, out / name):
            raise UserError(f"writing into {out_dir} would overwrite the input {f}: give "
                            "another output directory", SourcePos(f))
    robot = load_robot(robot_name)
    texts, enc, raw = _read(files)
    program, run_in, uses, how, cycle = painting_targets(
        texts, entry, paint_from, paint_to, gun, robot_name, max_steps, max_time)
    for u in uses:
        u.online = online or not in_place(u)
    own = run_tool(program, uses)
    the_tool, tool_how = resolve_tool(own, tool, force_tool, tool_source)
    path = uses_path(uses, files[0])
    idx = [u.motion for u in uses]
    q_ref, u_run_in = at_motion_ends(run_in, idx)
    from rapidgen.robot import kinematics

    cfx_run = kinematics.confdata(robot, q_ref)[:, 3]
    fit = None
    if model_file is not None:
        model = load_model(model_file)
        from rapidgen.robot.tooldata import parse_tooldata

        dd, ang = tool_difference(parse_tooldata(model.tooldata,
                                                 source=f"{model_file}: tooldata"), the_tool)
        if dd > SAME_TOOL_MM or ang > SAME_TOOL_DEG:
            raise UserError(f"the model was fitted for another tool than {own[0]} (TCP "
                            f"{dd:.1f} mm, {ang:.1f} deg apart): fit it for this program",
                            SourcePos(model_file))
    else:
        from rapidgen.fit.pathfit import fit_model
        from rapidgen.rapid.usable import unusable_reasons

        # The program's own arm configuration (cfx) when its painting targets agree on one:
        # its air moves lead into the strokes on that branch.
        cfxs = {int(c) for c in cfx_run}
        branches = (cfxs.pop(),) if len(cfxs) == 1 else None
        fit = fit_model(path, the_tool, robot, robot_file=robot_name, samples=samples,
                        seed=seed, progress=progress, branches=branches, program_rules=False)
        problems = unusable_reasons(fit, path, robot)
        if problems:
            raise UserError("the fit on the painting targets is not usable: "
                            + "; ".join(problems) + ". Nothing was written")
        model = fit.model

    # A target outside the model's domain (a model fitted on another path) keeps its rotation;
    # RedTarget would raise RED_ERR_DOMAIN there.
    T_run = path.matrices()
    s_task = codegen.task_coordinates(model, T_run)
    outside = ~np.any([model.in_segment(s_task, i) for i in range(len(model.segments))],
                      axis=0)
    keep = {int(k): "outside the domain the model was fitted on"
            for k in np.flatnonzero(outside)}
    T_new, seg = T_run.copy(), np.zeros(len(uses), dtype=np.int64)
    inside = np.flatnonzero(~outside)
    if inside.size:
        import dataclasses

        sub = dataclasses.replace(path, p=path.p[inside], q=path.q[inside],
                                  target_names=[path.target_names[k] for k in inside])
        # A target no segment serves within the axis margin keeps its programmed rotation
        # (the rest of the program keeps its gain); generate --online-only refuses it.
        T_in, seg_in, _, usable, why = codegen.online_poses(model, sub, robot)
        T_new[inside], seg[inside] = T_in, seg_in
        for j in np.flatnonzero(~usable):
            keep[int(inside[j])] = why[j]
    red: Any = codegen.render_redundancy(model, model_file or "model.json")
    outcome = _choose_and_verify(program, run_in, uses, T_new, seg, the_tool, robot,
                                 robot_name, entry, bool(model.extra_segments),
                                 red, max_steps, max_time, cycle, keep)
    if not outcome.online:
        red = None
    elif red.filename.lower() in seen:
        raise UserError(f"the program already has a module file {red.filename}: the online "
                        "form of its run-time targets needs rapidgen's. Nothing was written")
    result = _result(files, how, tool_how, uses, run_in, u_run_in, outcome, texts, fit)
    result.tool = the_tool
    with staging_dir(out) as tmp:
        if result.status == "unchanged":
            for f in files:
                (tmp / Path(f).name).write_bytes(raw[f])
                result.written.append(out / Path(f).name)
        else:
            for f, text in outcome.texts.items():
                encoding, bom = enc[f]
                body = raw[f][3:] if bom else raw[f]
                if b"\r" in body and b"\n" not in body:
                    text = text.replace("\n", "\r")  # the file's own CR-only line endings
                data = text.encode(encoding)
                (tmp / Path(f).name).write_bytes((b"\xef\xbb\xbf" if bom else b"") + data)
                result.written.append(out / Path(f).name)
            if fit is not None:
                save_model(model, tmp / "model.json")
                result.written.append(out / "model.json")
            if red is not None:
                (tmp / red.filename).write_text(red.text, encoding="utf-8")
                result.written.append(out / red.filename)
    return result


@dataclass
class _Outcome:
    texts: dict[str, str]
    changes: list[Any]
    shares: Any
    run_out: ProgramRun | None
    reasons: list[str]
    rounds: int
    note: str
    online: bool = False


def _conflicts(uses: list[Use], shares: Any, q_obj: FloatArray,
               conf: NDArray[np.int64]) -> tuple[list[int], dict[int, str]]:
    """Uses whose choice one place in the source cannot hold: (in-place uses to move to the
    online form, whose literal is painted at several different choices; online uses to keep
    as programmed -> why, whose statement runs at painting targets that do not all take the
    new rotation: one ``RedTarget`` call serves every run of the statement)."""
    from rapidgen.robot.rotations import quaternion_angle

    by_owner: dict[int, list[int]] = {}
    by_stmt: dict[tuple[str, int, int], list[int]] = {}
    for k, u in enumerate(uses):
        if u.online:
            by_stmt.setdefault(stmt_key(u.move.stmt.pos), []).append(k)
        if u.move.owner is not None:
            by_owner.setdefault(id(u.move.owner.node), []).append(k)
    to_online: list[int] = []
    for ks in by_owner.values():
        baked = [k for k in ks if not uses[k].online]
        if not baked:
            continue
        k0 = baked[0]
        # A literal painted through an expression too (Offs of it, online) would carry the
        # baked rotation into those targets: all its painting uses go online then.
        if len(baked) < len(ks) or any(
                shares.g[k] != shares.g[k0] or not np.array_equal(conf[k], conf[k0])
                or math.degrees(float(quaternion_angle(q_obj[k], q_obj[k0]))) > 0.5
                for k in baked[1:]):
            to_online.extend(baked)
    keep: dict[int, str] = {}
    for ks in by_stmt.values():
        if len({int(shares.state[k]) for k in ks}) > 1:
            for k in ks:
                keep[k] = ("this move runs at several painting targets and not all of them "
                           "can take the new rotation; one RedTarget call serves every run")
    return to_online, keep


@dataclass
class _Follower:
    """An air target next to a stroke that turns with it (``k``: the stroke target beside
    it), so that a stroke turned the long way round (another turn of axes 4 and 6) is entered
    or left by a linear move that does not turn: the turn happens in the joint move before
    or after it. ``move`` None: it is an ``Offs`` of the stroke target's own literal, which
    follows by itself."""

    motion: int
    k: int
    move: Move | None


def _followers(program: Program, run: ProgramRun, uses: list[Use], strokes: list[list[int]],
               motion_owner: list[int | None]) -> tuple[list[_Follower], NDArray[np.bool_]]:
    """The air targets that can follow each stroke, and the strokes that may turn the long
    way round: entered by a joint move or from an air target reached by one (which follows),
    and left the same way (the last move of the program, a joint move, or a linear move to
    an air target that follows and is left by a joint move)."""
    at: dict[tuple[str, int, int], Move] = {}
    for m in program.moves:
        if m.owner is not None or m.dynamic:
            at[stmt_key(m.stmt.pos)] = m
    motions = run.motions

    def joint(i: int) -> bool:
        return 0 <= i < len(motions) and motions[i].kind.upper() in ("MOVEJ", *JOINT_KINDS)

    def follower(i: int, k: int) -> _Follower | None:
        m = at.get(stmt_key(motions[i].pos))
        t = run.targets[i]
        if m is None or m.owner is None or t is None:
            return None
        own = uses[k].move.owner
        if own is not None and m.owner.node is own.node:
            return _Follower(i, k, None)
        probe = Use(i, m, -1, False, t)
        if not in_place(probe) or sum(o == id(m.owner.node) for o in motion_owner) != 1:
            return None
        return _Follower(i, k, m)

    out: list[_Follower] = []
    long_way = np.zeros(len(uses), dtype=bool)
    for ks in strokes:
        first, last = uses[ks[0]], uses[ks[-1]]
        if any(uses[k].online for k in ks):
            continue
        e, x = first.motion, last.motion + 1
        fl: list[_Follower] = []
        if joint(e):
            entry = True
        elif e >= 1 and joint(e - 1):
            f = follower(e - 1, ks[0])
            entry = f is not None
            fl += [f] if f is not None else []
        else:
            entry = False
        if x >= len(motions) or joint(x):
            exit_ = True
        elif x + 1 >= len(motions) or joint(x + 1):
            f = follower(x, ks[-1])
            exit_ = f is not None
            fl += [f] if f is not None else []
        else:
            exit_ = False
        if entry and exit_:
            long_way[ks] = True
            out += fl
    return out, long_way


def _follower_edits(robot: Any, tool: ToolData, followers: list[_Follower], shares: Any,
                    run: ProgramRun) -> list[Any]:
    """In-place edits of the air targets that follow a stroke turned the long way round:
    the same turn about their own spray axis, the confdata of the joints nearest the stroke
    target's (the linear move between them keeps the arm's turn)."""
    from rapidgen.rapid.roundtrip import TargetEdit
    from rapidgen.robot import kinematics
    from rapidgen.robot.rotations import quaternion_from_matrix
    from rapidgen.sim.blend import _rz

    edits = []
    for f in followers:
        if f.move is None or shares.g[f.k] == 0:
            continue
        t = run.targets[f.motion]
        assert t is not None
        T = t.T_base.copy()
        T[:3, :3] = T[:3, :3] @ _rz(np.array(float(shares.turn[f.k])))
        sols = kinematics.ik_tcp(robot, T, tool.tframe, within_limits=True)
        dist = np.max(np.abs(sols - shares.q[f.k]), axis=-1)
        if not np.isfinite(dist).any():
            continue  # the run will tell; the stroke then takes less
        qf = sols[int(np.nanargmin(dist))]
        c = kinematics.confdata(robot, qf)
        q_obj = quaternion_from_matrix(t.W[:3, :3].T @ T[:3, :3])
        edits.append(TargetEdit(f.move, q_obj, (int(c[0]), int(c[1]), int(c[2]), int(c[3]))))
    return edits


def _choose_and_verify(program: Program, run_in: ProgramRun, uses: list[Use],
                       T_new: FloatArray, seg: NDArray[np.int64], tool: ToolData, robot: Any,
                       robot_name: str, entry: str, segments: bool,
                       red: Any, max_steps: int, max_time: float, cycle: bool,
                       keep: dict[int, str] | None = None) -> _Outcome:
    """Choose the shares, make the output, run it, compare; repeat with less where it falls
    short (module docstring, step 5)."""
    from rapidgen.fit.segments import VERIFY_MARGIN
    from rapidgen.rapid.roundtrip import TargetEdit, rewrite_targets
    from rapidgen.robot import kinematics
    from rapidgen.robot.rotations import quaternion_from_matrix
    from rapidgen.sim import blend

    n = len(uses)
    T_old = np.stack([u.target.T_base for u in uses])
    d = blend.turn_about_spray_axis(T_old, T_new)
    idx = [u.motion for u in uses]
    q_ref, _ = at_motion_ends(run_in, idx)
    seg_time = np.array([run_in.motions[i].duration for i in idx])
    strokes: list[list[int]] = []
    for k, u in enumerate(uses):
        if u.stroke >= len(strokes):
            strokes.append([])
        strokes[u.stroke].append(k)
    grid = blend.GRID_BAKED
    top = grid.size - 1
    gmax = np.full(n, top, dtype=np.int64)
    reasons = [""] * n
    for k, why in (keep or {}).items():
        gmax[k], reasons[k] = 0, why
    wobj_R = [u.target.W[:3, :3] for u in uses]
    # Which literal each motion of the run used: an online edit writes the literal's
    # confdata only when no other motion runs with it.
    owner_at: dict[tuple[str, int, int], list[int]] = {}
    for m in program.moves:
        if m.owner is not None:
            owner_at.setdefault(stmt_key(m.stmt.pos), []).append(id(m.owner.node))
    motion_owner = [owner_at.get(stmt_key(r.pos), [None])[-1] for r in run_in.motions]
    followers, long_way = _followers(program, run_in, uses, strokes, motion_owner)
    rounds = 0
    last_note = ""
    stopped: set[int] = set()
    force = np.zeros(n, dtype=bool)
    while rounds < MAX_ROUNDS:
        binary = np.array([u.online for u in uses])
        long_ok = long_way & ~binary
        shares = blend.choose_shares(robot, tool.tframe, T_old, d, q_ref, strokes, seg_time,
                                     gmax, grid, VERIFY_MARGIN, binary, long_ok, force)
        conf = kinematics.confdata(robot, shares.q)
        q_obj = np.stack([quaternion_from_matrix(wobj_R[k].T @ shares.T[k, :3, :3])
                          for k in range(n)])
        to_online, keep = _conflicts(uses, shares, q_obj, conf)
        if to_online or keep:
            for k in to_online:
                uses[k].online = True
            # A statement whose runs disagree: first all of them take the fitted rotation
            # (where each allows it), then, if the strokes cannot, none.
            # Statement by statement: one whose runs cannot all take it does not hold back
            # the others.
            groups: dict[tuple[str, int, int], list[int]] = {}
            for k in keep:
                groups.setdefault(stmt_key(uses[k].move.stmt.pos), []).append(k)
            for ks in groups.values():
                if all(not force[k] and gmax[k] > 0 and shares.ok_full[k] for k in ks):
                    force[ks] = True
                else:
                    for k in ks:
                        gmax[k], force[k] = 0, False
                        reasons[k] = keep[k]
            continue
        dropped = [k for k in range(n) if force[k] and shares.g[k] == 0]
        if dropped:
            for k in dropped:
                force[k], gmax[k] = False, 0
                reasons[k] = ("this move runs at several painting targets and its stroke "
                              "cannot take the new rotation at all of them; one RedTarget "
                              "call serves every run")
            continue
        if not np.any(shares.g > 0):
            return _Outcome(dict(program.sources), [], shares, None, reasons, rounds,
                            last_note, False)
        rounds += 1
        changed = {uses[k].motion for k in range(n) if shares.g[k] > 0}
        edits = []
        for k in range(n):
            if shares.g[k] == 0:
                continue
            u = uses[k]
            c = (int(conf[k, 0]), int(conf[k, 1]), int(conf[k, 2]), int(conf[k, 3]))
            edit_conf = False
            if u.online and u.move.owner is not None:
                oid = id(u.move.owner.node)
                runs = [i for i, o in enumerate(motion_owner) if o == oid]
                edit_conf = all(i in changed for i in runs) and all(
                    tuple(conf[j]) == c for j in range(n) if uses[j].motion in runs)
            edits.append(TargetEdit(u.move, q_obj[k], c, int(seg[k]), online=u.online,
                                    edit_conf=edit_conf))
        edits += _follower_edits(robot, tool, followers, shares, run_in)
        texts, changes = rewrite_targets(program, edits, segments=segments)
        run_texts = dict(texts)
        any_online = any(e.online for e in edits)
        if any_online:
            run_texts[red.filename] = red.text
        run_out = run_sources(run_texts, entry, robot=robot_name, max_steps=max_steps,
                              max_time=max_time, cycle=cycle)
        problems = _problems(run_in, run_out, uses, strokes, shares)
        if not problems:
            return _Outcome(texts, changes, shares, run_out, reasons, rounds, last_note,
                            any_online)
        lowered = False
        for ks, why, whole in problems:
            if whole:
                # The run stopped: the stroke (or strokes) around the failing motion take
                # half their share, and keep their programmed rotation when it fails again.
                ks = [j for s_ in strokes if set(s_) & set(ks) for j in s_]
            for k in ks:
                if shares.g[k] > 0:
                    failed_before = whole and k in stopped
                    gmax[k] = 0 if failed_before else shares.g[k] // 2
                    reasons[k] = why
                    lowered = True
                    if whole:
                        stopped.add(k)
        last_note = problems[0][1]
        if not lowered:
            # The problem is not where a target changed: nothing left to take back but all.
            gmax[:] = 0
            for k in range(n):
                reasons[k] = problems[0][1]
    gmax[:] = 0
    shares = blend.choose_shares(robot, tool.tframe, T_old, d, q_ref, strokes, seg_time,
                                 gmax, grid, VERIFY_MARGIN)
    for k in range(n):
        reasons[k] = reasons[k] or f"no output passed the checks in {MAX_ROUNDS} rounds"
    return _Outcome(dict(program.sources), [], shares, None, reasons, rounds, last_note, False)


def _motion_of_error(run_in: ProgramRun, run_out: ProgramRun) -> int:
    """The index (in the input's motions) of the motion where the output failed."""
    f = len(run_out.motions)
    err = run_out.error
    if err is None or err.pos is None:
        return f
    same = [i for i, m in enumerate(run_in.motions)
            if m.pos.file == err.pos.file and m.pos.line == err.pos.line]
    if not same:
        return min(f, len(run_in.motions) - 1)
    before = [i for i in same if i <= f]
    return max(before) if before else min(same)


def _near(uses: list[Use], strokes: list[list[int]], motion: int) -> list[int]:
    """The painting targets that shape motion ``motion``: its own target and the one it
    leaves from when they paint; for an air move, the ends of the strokes around it."""
    ks = [k for k, u in enumerate(uses) if u.motion in (motion, motion - 1)]
    if ks:
        return ks
    after = [s for s in strokes if uses[s[0]].motion > motion]
    before = [s for s in strokes if uses[s[-1]].motion < motion]
    out = []
    if before:
        out.append(before[-1][-1])
    if after:
        out.append(after[0][0])
    return out


def _problems(run_in: ProgramRun, run_out: ProgramRun, uses: list[Use],
              strokes: list[list[int]], shares: Any) -> list[tuple[list[int], str, bool]]:
    """Where the output's run falls short of the input's: (targets concerned, why, whether
    the run stopped there)."""
    from rapidgen.sim.blend import MIN_RATIO

    found: list[tuple[list[int], str]] = []
    if run_out.error is not None:
        f = _motion_of_error(run_in, run_out)
        where = str(run_out.error.pos) if run_out.error.pos is not None else "the output"
        msg = run_out.error.message.split(":")[0]
        return [(_near(uses, strokes, f), f"the output stopped at {where} ({msg})", True)]
    seq_in = [(m.kind, m.pos.line) for m in run_in.motions]
    seq_out = [(m.kind, m.pos.line) for m in run_out.motions]
    if seq_in != seq_out:
        return [(list(range(len(uses))), "the output ran other motions than the input", True)]
    out = found
    old = {warning_key(p, m) for p, m in run_in.warnings}
    for p, m in run_out.warnings:
        if warning_key(p, m) not in old:
            same = [i for i, r in enumerate(run_in.motions) if r.pos.line == p.line
                    and r.pos.file == p.file]
            ks = sorted({k for i in same for k in _near(uses, strokes, i)})
            out.append((ks or list(range(len(uses))), f"the output warns at {p}: {m}"))
    idx = [u.motion for u in uses]
    _, u_in = at_motion_ends(run_in, idx)
    _, u_out = at_motion_ends(run_out, idx)
    ratio = u_out / u_in
    low = [k for k in range(len(uses)) if not ratio[k] >= MIN_RATIO]
    if low:
        out.append((low, f"U in the output's run below {MIN_RATIO} of the input's"))
    elif np.exp(np.mean(np.log(ratio))) < 1.0:
        out.append(([k for k in range(len(uses)) if ratio[k] < 1.0],
                    "U in the output's run below the input's on the geometric mean"))
    painting = [u.motion for u in uses if not u.start]
    h_in, len_in = slow_share(run_in, painting)
    h_out, len_out = slow_share(run_out, painting)
    if h_out > h_in + SLOW_SHARE_RESOLUTION:
        # The rule is the painting path's (issue 18); the strokes whose slow length grew the
        # most, until they make up the excess, take less: the others keep their gain.
        excess = h_out * len_out - h_in * len_in
        rise = []
        for s in strokes:
            motions = [uses[k].motion for k in s if not uses[k].start]
            a_in, l_in = slow_share(run_in, motions)
            a_out, l_out = slow_share(run_out, motions)
            if a_out * l_out > a_in * l_in + 1e-9:
                rise.append((a_out * l_out - a_in * l_in, s))
        named: list[int] = []
        got = 0.0
        for dl, s in sorted(rise, key=lambda r: -r[0]):
            named += [k for k in s if shares.g[k] > 0]
            got += dl
            if got >= excess:
                break
        out.append((named or [k for k in range(len(uses)) if shares.g[k] > 0],
                    f"the output runs the painting path below 95 % of the programmed speed on "
                    f"{h_out:.2%} of it (input {h_in:.2%})"))
    if run_out.cycle_time > MAX_CYCLE_RATIO * run_in.cycle_time:
        out.append((_slower(run_in, run_out, uses, strokes, shares),
                    f"the output's cycle time {run_out.cycle_time:.3f} s is above "
                    f"{MAX_CYCLE_RATIO} times the input's {run_in.cycle_time:.3f} s"))
    return [(ks, why, False) for ks, why in out]


def _slower(run_in: ProgramRun, run_out: ProgramRun, uses: list[Use],
            strokes: list[list[int]], shares: Any) -> list[int]:
    """The painting targets that cost the output its extra cycle time: the motions that got
    slower, the slowest first, until they make up the time above the rule; for each its
    targets (:func:`_near`: a painting move's own, an air move's neighbouring stroke ends,
    whose turn the air move now makes). Only targets that turned are named, so that the rest
    of the program keeps its gain; none found: every turned target."""
    excess = run_out.cycle_time - MAX_CYCLE_RATIO * run_in.cycle_time
    extra = sorted(((b.duration - a.duration, i) for i, (a, b) in
                    enumerate(zip(run_in.motions, run_out.motions, strict=True))
                    if b.duration > a.duration), reverse=True)
    named: set[int] = set()
    got = 0.0
    for dt, i in extra:
        ks = [k for k in _near(uses, strokes, i) if shares.g[k] > 0]
        if not ks:
            continue
        named.update(ks)
        got += dt
        if got >= excess:
            break
    return sorted(named) or [k for k in range(len(uses)) if shares.g[k] > 0]


def _where(u: Use) -> tuple[float, float, float] | None:
    """The TCP position (m, base frame) at which the input's run reached ``u``."""
    T = getattr(u.target, "T_base", None)
    return None if T is None else (float(T[0, 3]), float(T[1, 3]), float(T[2, 3]))


def _result(files: list[str], how: str, tool_how: str, uses: list[Use], run_in: ProgramRun,
            u_run_in: FloatArray, oc: _Outcome, texts_in: dict[str, str],
            fit: Any) -> OptimizeResult:
    idx = [u.motion for u in uses]
    sh = oc.shares
    changed = oc.run_out is not None
    if changed:
        assert oc.run_out is not None
        _, u_out = at_motion_ends(oc.run_out, idx)
    else:
        u_out = u_run_in
    targets = []
    painting = [u.motion for u in uses if not u.start]
    for k, u in enumerate(uses):
        kept = not changed or int(sh.g[k]) == 0
        share = 0.0 if kept else float(sh.a[k])
        why = oc.reasons[k] or sh.why[k]
        if not changed and not why:
            why = "the program is given back unchanged"
        owner = u.move.owner
        decl = (int(owner.node.pos.line) if owner is not None and not u.online and not kept
                else None)
        targets.append(TargetResult(name=target_name(u.move), file=str(u.move.where.file),
                                    line=int(u.move.where.line or 0),
                                    u_old=float(u_run_in[k]), u_new=float(u_out[k]),
                                    kept=kept, share=share, reason="" if share == 1.0 else why,
                                    stroke=u.stroke + 1, module=u.move.module,
                                    online=u.online and not kept, decl_line=decl,
                                    xyz=_where(u)))
    diff = ""
    if changed:
        parts: list[str] = []
        for f, text in oc.texts.items():
            if text != texts_in[f]:
                parts.extend(difflib.unified_diff(texts_in[f].splitlines(keepends=True),
                                                  text.splitlines(keepends=True),
                                                  fromfile=f, tofile=f"optimized/{Path(f).name}",
                                                  n=0))
        diff = "".join(parts)
    h_in, _ = slow_share(run_in, painting)
    h_out = slow_share(oc.run_out, painting)[0] if oc.run_out is not None else h_in
    notes = []
    if oc.note and changed:
        notes.append(f"first output fell short ({oc.note}); the targets concerned take less of "
                     "the new rotation")
    if oc.online:
        n_on = sum(1 for k, u in enumerate(uses) if u.online and oc.shares.g[k] > 0)
        notes.append(f"{n_on} painting target(s) written as expressions or painted at several "
                     "poses take the online form RedTarget(target, tool\\WObj:=wobj): load "
                     "Redundancy.mod with the program")
    return OptimizeResult(
        files=list(files), status="improved" if changed else "unchanged", how=how,
        tool_how=tool_how, targets=targets, diff=diff, input_log=run_in.log,
        output_log=oc.run_out.log if oc.run_out is not None else None, held_in=h_in,
        held_out=h_out, cycle_in=run_in.cycle_time,
        cycle_out=oc.run_out.cycle_time if oc.run_out is not None else run_in.cycle_time,
        rounds=oc.rounds, notes=notes, fit=fit, changes=oc.changes)


def summary_lines(rep: OptimizeResult) -> list[str]:
    """The result in plain words: what paints, which tool, what changed, what it gained."""
    t = rep.targets
    kept = [x for x in t if x.kept]
    part = [x for x in t if not x.kept and x.share < 1.0]
    lines = [f"painting targets: {len(t)} in {len({x.stroke for x in t})} stroke(s), "
             f"{rep.how}",
             f"tool: {rep.tool_how}"]
    if rep.status == "unchanged":
        lines.append("unchanged: no painting target can take a better rotation that passes "
                     "the checks on the controller model (why below); the program is written "
                     "as it was")
    lines.append(f"targets changed: {len(t) - len(kept)} ({len(part)} with part of the new "
                 f"rotation), kept as programmed: {len(kept)}")
    why: dict[str, int] = {}
    for x in kept + part:
        if x.reason:
            # The same reason with other figures is one line.
            head = x.reason.split(": U ")[0]
            why[head] = why.get(head, 0) + 1
    for w, c in sorted(why.items(), key=lambda kv: -kv[1])[:6]:
        lines.append(f"  {c} target(s): {w}")
    lines.append(f"U new/old at the painting targets (runs on the controller model): "
                 f"geometric mean {rep.geomean:.3f}, min {rep.minimum:.3f}")
    lines.append(f"painting path below 95 % of the programmed speed: "
                 f"{rep.held_out:.2%} (input {rep.held_in:.2%}); cycle time {rep.cycle_out:.3f} s "
                 f"(input {rep.cycle_in:.3f} s)")
    if rep.status != "unchanged":
        lines.append(f"changed: {len(rep.changes)} values in "
                     f"{len({(c.file, c.line) for c in rep.changes})} lines; the output ran on "
                     f"the controller model and passed the checks (round {rep.rounds})")
    lines += rep.notes
    return lines
