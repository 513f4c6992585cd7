"""Fit phi = -p(s) to a path: the path-level reference, then p(s) fitted to it and verified.

Pipeline (:func:`fit_model`, also used by the demo and the benchmarks):

1. the path's TCP poses give the task points s (a task frame is chosen if the spray axis comes
   near straight up or down, see :func:`rapidgen.fit.task.choose_task_frame`), densified so that
   neighbours are at most ``DENSE_SPACING`` apart;
2. the three baselines (:mod:`rapidgen.fit.baselines`) on their own best branches; the best
   feasible one's peak joint speed norm caps the reference's joint speed;
3. the path-level reference (:func:`rapidgen.fit.reference.path_reference`): on every IK branch
   the best smooth phi along the whole path (a ladder graph, exact on its grid); the best
   branch wins;
4. hit-and-run (:mod:`rapidgen.fit.sampling`) draws samples of the optimal set around the
   reference where it sits on a maximum of W (not at a fold or a range end); samples whose
   phi is more than ``SAMPLE_TOLERANCE`` from the reference at the nearest path point belong
   to another family and are dropped;
5. :func:`rapidgen.fit.fitting.fit_p` fits p to the reference points and those samples;
6. verification along the densified path: every point within the axis ranges with
   ``VERIFY_MARGIN``, U(fit) >= ``MIN_U_RATIO`` U(reference) (geometric mean >=
   ``MIN_GEOMEAN``) and, with a capped reference, the joint speed norm between neighbours
   within the cap or the reference's own; where one p(s) cannot follow, the path is split in
   two and each half fitted on its own, recursively (segments, docs/model-format.md);
7. the program at the targets (:func:`rapidgen.fit.segments.choose_program`): each target's
   segment, or the reference stored where no segment serves it; the report's figures are
   those of that program.

Units: CLI values about poses are mm and deg as everywhere at the RAPID boundary; inside, m and
rad.
"""

from __future__ import annotations

import math
import textwrap
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rapidgen.errors import SourcePos, UserError
from rapidgen.fit import baselines as baselines_mod
from rapidgen.fit import reference, sampling
from rapidgen.fit.fitting import (
    DEFAULT_MAX_TERMS,
    DEFAULT_TARGET_RMS_DEG,
    FitResult,
    fit_p,
)
from rapidgen.fit.modelfile import Model, Segment, StoredReference, reference_fingerprint
from rapidgen.fit.reference import DEFAULT_PROGRAM_SPEED
from rapidgen.fit.segments import BAKED, ProgramChoice, model_margin
from rapidgen.fit.task import (
    DEFAULT_MARGIN,
    Task,
    check_tool_redundancy,
    choose_task_frame,
    limit_scale,
)
from rapidgen.paths.taskpath import TaskPath
from rapidgen.robot.kinematics import within_limits
from rapidgen.robot.rotations import quaternion_from_matrix
from rapidgen.robot.spec import Robot
from rapidgen.robot.tooldata import ToolData

FloatArray = NDArray[np.float64]

#: Task points per path segment used for the reference and as seeds of the chains.
DENSIFY = 4
DEFAULT_SAMPLES = 5000
#: Most Monte Carlo samples per point of the densified path (about every 20 mm) the fit draws;
#: the default (5000) is about 90 per point on the example side panel.
SAMPLES_PER_PATH_POINT = 200
DEFAULT_STEPS = 20
DEFAULT_MU = 0.04
#: Least-squares weightings of ``--weight`` (see rapidgen.fit.fitting).
WEIGHTINGS = ("none", "curvature", "loss")
#: Reweighting rounds of the "loss" weighting.
LOSS_ITERATIONS = 3
#: Highest total degree in x, y, z of the dictionary's polynomials (the Fourier order stays 2).
#: The term count is capped all the same, so a richer dictionary only gives the selection more
#: choice: with cubic terms the held-out RMS at 12 terms fell from 2.6-2.8 to 2.3-2.5 deg on the
#: car door (seeds 1-3), 2.01-2.06 to 1.96-2.03 deg on the side panel and stayed equal on the
#: hood, for about 0.5 s more fitting time (benchmarks/fit_quality.py).
DEFAULT_MAX_DEGREE = 3


#: Largest distance (m) between neighbouring points of the densified path. Not finer: the
#: reference's 2 deg grid must be fine against the joint motion the axis speeds allow between
#: neighbours (at 5 mm and 0.5 m/s one grid step is worth ~100 deg/s of joint speed); between
#: these points the fit is checked on a ``VERIFY_DENSIFY`` times finer path.
DENSE_SPACING = 0.02
#: A target closer than this fraction of DENSE_SPACING to the last kept one is left out of the
#: reference's path (a 5 mm raster keeps every third target).
KEEP_FRACTION = 0.6
#: Points between neighbours of the densified path where the fit's axis ranges are checked.
VERIFY_DENSIFY = 4
#: At most this many points per path segment in the densified path.
MAX_DENSIFY = 4
#: Verification (issue 11 targets): every axis this far (rad) inside its range (the default
#: axis margin, ``margin`` of :func:`fit_model`) ...
VERIFY_MARGIN = DEFAULT_MARGIN
#: ... U(fit) at least this fraction of U(reference) at every point ...
MIN_U_RATIO = 0.95
#: ... and as geometric mean over the segment.
MIN_GEOMEAN = 0.98
#: Hit-and-run samples further than this (rad) from the reference belong to another family.
SAMPLE_TOLERANCE = math.radians(15.0)
#: The shortest segment (densified points) that is split further (fit_p needs 10 points).
MIN_SEGMENT = 10
#: At most this many hit-and-run samples (those inside its box) join a segment's fit.
SEGMENT_SAMPLES = 800
#: At most this many segments in a model.
MAX_SEGMENTS = 64
#: Angle stretches tried by the whole path's term selection, and whether its normalisation is
#: refined afterwards (rapidgen.fit.fitting). The reference points make the data single-valued,
#: so the refinement (4-6 s of a 5000-sample fit) buys little: benchmarks/random_panels.py.
FIT_STRETCHES = (1.0, 2.0)
FIT_REFINE = False
#: Terms of a segment's p(s) after the first split (a short piece needs few).
SEGMENT_MAX_TERMS = 10
#: Training RMS (deg) at which a segment's term selection stops after the first split (the
#: whole path's stops at the fit's target, 2 deg): a piece exists because the whole path's
#: p(s) broke a rule of the program, and it keeps them where it follows the reference closely
#: (panel 4 of benchmarks/random_panels.py: 85 of 137 targets held the stored reference at
#: 2 deg, 30 at 0.3 deg).
SEGMENT_RMS_DEG = 0.3


def _wrap(a: FloatArray) -> FloatArray:
    return np.asarray(np.remainder(a + np.pi, 2 * np.pi) - np.pi, dtype=float)


def dense_parameter(s: FloatArray, spacing: float = DENSE_SPACING) -> FloatArray:
    """tau[M]: the points of the reference's path as fractional target indices (0..N-1).

    Targets closer than ``KEEP_FRACTION * spacing`` (m) to the last kept one are skipped (the
    first and last are always kept), and a longer gap between neighbours gets points in
    between, up to ``MAX_DENSIFY`` per gap, so that neighbours are about ``spacing`` apart.
    """
    n = s.shape[0]
    if n < 2:
        return np.zeros(n)
    d = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    keep = [0.0]
    since = 0.0
    for k in range(n - 1):  # sequential by nature (greedy), over targets only: cheap
        f = int(np.clip(math.ceil(d[k] / spacing), 1, MAX_DENSIFY))
        if f > 1:
            keep += [k + j / f for j in range(1, f)]
            since = d[k] / f
        since += d[k] if f == 1 else 0.0
        if since >= KEEP_FRACTION * spacing or k + 1 == n - 1:
            keep.append(float(k + 1))
            since = 0.0
    return np.asarray(keep, dtype=float)


def at_tau(values: FloatArray, tau: FloatArray) -> FloatArray:
    """Rows of values[N, ...] (per target) linearly interpolated at fractional indices tau."""
    v = np.asarray(values, dtype=float)
    k = np.clip(np.floor(tau).astype(np.int64), 0, max(v.shape[0] - 2, 0))
    u = (tau - k).reshape((-1,) + (1,) * (v.ndim - 1))
    k1 = np.minimum(k + 1, v.shape[0] - 1)
    return np.asarray(v[k] * (1 - u) + v[k1] * u, dtype=float)


def dense_times(path: TaskPath, s_dense: FloatArray, tau: FloatArray, speed: float) -> FloatArray:
    """dt (s) between neighbouring points of the reference's path: the path's own times if it
    has them, else the arc length at the programmed TCP speed ``speed`` (m/s)."""
    ds = np.linalg.norm(np.diff(s_dense[:, :3], axis=0), axis=1)
    if path.t is not None and len(path) >= 2 and np.all(np.diff(path.t) > 0):
        td = at_tau(np.asarray(path.t, dtype=float), tau)
        return np.asarray(np.maximum(np.diff(td), 1e-6), dtype=float)
    return np.asarray(np.maximum(ds / speed, 1e-6), dtype=float)


@dataclass
class TargetReference:
    """The reference at the path's targets: phi (rad, interpolated along the reference's path),
    U (m^3, 0 where infeasible), q (rad), feasible (within the verification margin)."""

    cfx: int
    phi: FloatArray
    U: FloatArray
    q: FloatArray
    feasible: NDArray[np.bool_]


@dataclass
class PathReferenceRun:
    """The reference's path (``tau``, ``s_dense``, ``dt``), the baselines at the targets and on
    the reference's path, and the reference (see :func:`reference_and_baselines`)."""

    tau: FloatArray
    s_dense: FloatArray
    dt: FloatArray
    baselines: dict[str, baselines_mod.Baseline]
    baselines_dense: dict[str, baselines_mod.Baseline]
    reference: reference.PathReference
    targets: TargetReference
    timings: dict[str, float]


def _reference_at_targets(task: Task, s_path: FloatArray, ref: reference.PathReference,
                          tau: FloatArray, margin: float = DEFAULT_MARGIN) -> TargetReference:
    n = s_path.shape[0]
    phi = np.interp(np.arange(n, dtype=float), tau, ref.phi)
    q = task.ik(s_path, phi, ref.cfx)
    ok = within_limits(task.robot, q, margin)
    U = np.where(ok, task.manipulability(np.nan_to_num(q)), 0.0)
    return TargetReference(cfx=ref.cfx, phi=phi, U=U, q=q, feasible=ok)


def _moves_in_range(task: Task, s_path: FloatArray, tgt: TargetReference) -> bool:
    """True when the moves between the targets s_path[N, 5] held at the reference's rotations
    (``tgt``; position and rotation interpolated linearly, as a linear move runs, at the
    quarters of each move, :func:`reference._moves_out`) keep every axis within its range."""
    return reference._moves_out(task, s_path, tgt.phi, tgt.cfx, 0.0).size == 0
def program_moves_out(task: Task, s_path: FloatArray, phi: FloatArray, cfx: int
                      ) -> tuple[int, str] | None:
    """The first move of the program holding phi[N] (rad) at the targets s_path[N, 5] (m, rad)
    on branch ``cfx`` that ``generate`` refuses (a target the controller's configurations
    do not reach on that branch, or a linear move that leaves an axis range on the way,
    :func:`rapidgen.robot.configurations.check_linear_moves`): (move index i, target i ->
    i + 1, 0-based; words), or None when the controller model runs every move in range."""
    from rapidgen.robot.configurations import first_move_out, nearest_configurations

    T = task.pose(s_path, phi)
    try:
        q = nearest_configurations(task.robot, T, task.tool_T, cfx, "refuse").q
    except UserError as exc:
        return -1, exc.message
    return first_move_out(task.robot, T, task.tool_T, q)


def _move_checked(task: Task, path: TaskPath, s_path: FloatArray, pr: PathReferenceRun,
                  speed: float, branches: tuple[int, ...] | None, margin: float
                  ) -> PathReferenceRun | None:
    """``pr`` with its reference replaced by the route of :func:`rapidgen.fit.moveroute.
    move_route` over the targets (every linear move followed as the controller runs it, the
    smallest factor of the axis speeds with which such a route exists), for a path on which
    the reference's own route has a move leaving the ranges; None when no such route exists,
    or when the program holding it would still be refused (:func:`program_moves_out`)."""
    import dataclasses

    from rapidgen.fit import moveroute

    n = s_path.shape[0]
    idx = np.arange(n, dtype=float)
    dt_t = dense_times(path, s_path, idx, speed)
    got = moveroute.move_route(task, s_path, dt_t, margin, branches or tuple(range(8)))
    if got is None or program_moves_out(task, s_path, got.phi, got.cfx) is not None:
        return None
    old = pr.reference
    phi = np.interp(pr.tau, idx, got.phi)
    W, U, q = task.criterion_at(pr.s_dense, phi, got.cfx)
    qd = np.asarray(task.robot.qd_max, dtype=float)
    limited = got.factor == 1.0
    note = ("" if limited else reference._speed_words(
        reference._axes_over(q, qd[None, :] * pr.dt[:, None]), got.factor))
    # The report's branch lines: the winner is the move-checked route's branch now.
    outcomes = [dataclasses.replace(
        b, reason=("the route with every linear move inside the ranges" if b.cfx == got.cfx
                   else "the reference's best route, but it has a linear move leaving the "
                   "ranges" if b.cfx == old.cfx else b.reason)) for b in old.branches]
    ref = dataclasses.replace(old, cfx=got.cfx, phi=phi, grid_phi=phi, W=W, U=U, q=q,
                              branches=outcomes, speed_limited=limited, speed_note=note,
                              fast_steps=None, speed_factor=None if limited else got.factor)
    return dataclasses.replace(pr, reference=ref,
                               targets=_reference_at_targets(task, s_path, ref, pr.tau, margin))


#: Step (deg) of the axis margins tried when no route's moves keep the asked one.
MARGIN_STEP_DEG = 0.1


def _no_route_error(task: Task, path: TaskPath, s_path: FloatArray, phi_own: FloatArray,
                    speed: float, branches: tuple[int, ...] | None, margin: float,
                    scale_given: bool, bad: tuple[int, str]) -> UserError:
    """The refusal of a path on which the reference's route (the program fit would deliver,
    and ``generate --baked``) has a linear move ``bad`` (:func:`program_moves_out`) leaving
    the axis ranges and :func:`_move_checked` finds no route either, with the largest margin
    (tenths of a degree below ``margin``, rad) with which one of the two keeps every move in
    range and how to ask for it. Each margin tried computes them again, with the limit
    factor's scale of that margin unless the user gave one (``scale_given``): exactly what
    ``fit --margin`` does. Found by bisection (a smaller margin only adds rotations to choose
    from), after margin 0 alone."""
    import dataclasses

    from rapidgen.fit import moveroute

    i, words = bad
    asked = math.degrees(margin)

    def works(k: int) -> bool:
        m = math.radians(k * MARGIN_STEP_DEG)
        t = task if scale_given else dataclasses.replace(task, limit_margin=limit_scale(m))
        try:
            pr = reference_and_baselines(t, path, s_path, phi_own, speed, branches, m)
        except UserError:
            return False
        return (program_moves_out(t, s_path, pr.targets.phi, pr.targets.cfx) is None
                or _move_checked(t, path, s_path, pr, speed, branches, m) is not None)

    # Margin 0 first: where it has no route, no margin has (the common case, one reference).
    found: int | None = 0 if works(0) else None
    lo_k, hi_k = 1, (math.ceil(asked / MARGIN_STEP_DEG - 1e-9) - 1 if found == 0 else 0)
    while lo_k <= hi_k:
        mid = (lo_k + hi_k) // 2
        if works(mid):
            found, lo_k = mid, mid + 1
        else:
            hi_k = mid - 1
    if i < 0:
        head = words
    elif s_path.shape[0] > moveroute.MAX_TARGETS:
        head = (f"path target {i + 1} -> {i + 2}: on the reference's route this linear move "
                f"(MoveL, as the controller runs it) leaves the axis ranges ({words}); the "
                f"search for a route whose every move stays inside runs on paths of at most "
                f"{moveroute.MAX_TARGETS} targets (this one has {s_path.shape[0]}): fit the "
                "part of the path around this move on its own")
    else:
        head = (f"path target {i + 1} -> {i + 2}: no route keeps every linear move (MoveL, "
                f"as the controller runs it) inside the axis ranges with every target "
                f"{asked:g} deg inside, at any axis speed: on the reference's route this move "
                f"leaves the range ({words}), and a search over every rotation per target "
                f"({360 / moveroute.GRID:g} deg apart, every move followed as the controller "
                "runs it) finds no route either")
    if found is None and s_path.shape[0] > moveroute.MAX_TARGETS:
        return UserError(f"{head}. No smaller axis margin gives the reference a route that "
                         "keeps them (tried down to 0 deg); no model is written", None)
    if found is None:
        return UserError(f"{head}. No axis margin gives such a route (tried down to 0 deg): "
                         "the controller would stop on that move (50050 position outside "
                         "reach), so the path has to change there (its spray axis or its "
                         "targets); no model is written", None)
    deg = found * MARGIN_STEP_DEG
    return UserError(f"{head}. The largest axis margin whose route keeps every move inside "
                     f"is {deg:g} deg (asked: {asked:g} deg): fit with --margin {deg:g} to "
                     "paint it that close to the range ends; no model is written", None)


def _fast_words(ref: reference.PathReference) -> str:
    """The report's words on the reference's motion rule (:func:`reference.motion_allowance`)."""
    if ref.fast_steps is None:
        return ""
    rule = (f"every axis within what the controller allows at "
            f"{reference.EASE_SPEED_FACTOR:g}x the programmed speed, or the best baseline's "
            "motion")
    if ref.fast_steps < 0:
        return (f"; no route keeps {rule} within {reference.FAST_U_COST:.0%} of U: "
                "not held")
    if ref.fast_steps:
        return f"; {rule}, except at {ref.fast_steps} of {ref.steps} steps"
    return f"; {rule}, at every step"


def reference_and_baselines(task: Task, path: TaskPath, s_path: FloatArray, phi_own: FloatArray,
                            speed: float = reference.DEFAULT_PROGRAM_SPEED,
                            branches: tuple[int, ...] | None = None,
                            margin: float = DEFAULT_MARGIN) -> PathReferenceRun:
    """The baselines at the targets s_path[N, 5] (m, rad; own rotations phi_own[N], rad) and on
    the reference's path (every ``DENSE_SPACING``), and the path reference with the joint
    speed norm capped at the best feasible baseline's peak there (so the reference never
    turns the arm faster than the careful programmer's program does; uncapped when no baseline
    is feasible). A target where the reference interpolated between its points leaves the
    verification margin becomes a point of the reference's path, and the reference is
    computed again (at most 3 times). ``branches``: the IK branches (cfx) the reference may use
    (default all eight); ``margin`` (rad): the axis margin every node keeps."""
    t0 = time.perf_counter()
    tau = dense_parameter(s_path)
    bl = baselines_mod.compute_baselines(task, s_path, phi_own)
    timings = {"baselines_s": 0.0, "reference_s": 0.0}
    for _ in range(3):
        t1 = time.perf_counter()
        s_dense = at_tau(s_path, tau)
        dt = dense_times(path, s_dense, tau, speed)
        bl_dense = {k: baselines_mod.evaluate_at(task, s_dense, at_tau(b.phi, tau), b)
                    for k, b in bl.items()}
        best = baselines_mod.best_feasible(bl)
        cap = None
        base_q = None
        if best is not None and bl_dense[best.name].all_feasible:
            peak = baselines_mod.peak_joint_speed(bl_dense[best.name].q, dt)
            cap = peak if math.isfinite(peak) and peak > 0 else None
            base_q = bl_dense[best.name].q
        t2 = time.perf_counter()
        timings["baselines_s"] += t2 - t1 + (t1 - t0 if timings["baselines_s"] == 0 else 0)
        try:
            ref = reference.path_reference(task, s_dense, dt, margin=margin, qdot_cap=cap,
                                           branches=branches or tuple(range(8)), base_q=base_q)
        except UserError as exc:
            raise UserError(_name_point(exc.message, path, tau)) from None
        tgt = _reference_at_targets(task, s_path, ref, tau, margin)
        if reference.DEFAULT_REFINE_STEP is not None and not _moves_in_range(task, s_path, tgt):
            # The controller moves linearly between the targets, not through the reference's
            # own points between them: where the refined reference's poses would take an axis
            # out of range on the way, the reference of the 2-deg grid alone (as before the
            # refinement; it hugs the margin less).
            ref = reference.path_reference(task, s_dense, dt, margin=margin, qdot_cap=cap,
                                           branches=branches or tuple(range(8)),
                                           refine_step=None, base_q=base_q)
            tgt = _reference_at_targets(task, s_path, ref, tau, margin)
        timings["reference_s"] += time.perf_counter() - t2
        missing = np.setdiff1d(np.flatnonzero(~tgt.feasible).astype(float), tau)
        if missing.size == 0:
            break
        tau = np.union1d(tau, missing)
    return PathReferenceRun(tau=tau, s_dense=s_dense, dt=dt, baselines=bl,
                            baselines_dense=bl_dense, reference=ref, targets=tgt,
                            timings=timings)


@dataclass
class Verification:
    """The fit (all segments) against the reference along the densified path."""

    phi_fit: FloatArray
    U_fit: FloatArray
    q_fit: FloatArray
    feasible: NDArray[np.bool_]
    segment: NDArray[np.int64]

    def ratio(self, U_ref: FloatArray) -> FloatArray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.asarray(np.where(self.feasible, self.U_fit / U_ref, 0.0), dtype=float)


@dataclass
class FitOutcome:
    """Everything :func:`fit_model` produced: the model and what was measured on the way."""

    model: Model
    fit: FitResult
    samples: sampling.SampleSet | None
    reference: reference.PathReference
    baselines: dict[str, baselines_mod.Baseline]
    baselines_dense: dict[str, baselines_mod.Baseline]
    verification: Verification
    task: Task
    path: TaskPath
    s_path: FloatArray
    s_dense: FloatArray
    tau: FloatArray
    dt_dense: FloatArray
    reference_targets: TargetReference
    verification_targets: Verification
    timings: dict[str, float] = field(default_factory=dict)
    #: How a program serves each target (segments, or the reference baked in).
    choice: ProgramChoice | None = None
    #: The programmed TCP speed (m/s) the joint speeds are reported at.
    speed: float = DEFAULT_PROGRAM_SPEED


def _geomean(r: FloatArray) -> float:
    r = np.asarray(r, dtype=float)
    if r.size == 0 or np.any(r <= 0):
        return 0.0
    return float(np.exp(np.mean(np.log(r))))


def _segment_ok(task: Task, s: FloatArray, phi: FloatArray, ref: reference.PathReference,
                idx: NDArray[np.int64], dt: FloatArray | None = None,
                margin: float = DEFAULT_MARGIN
                ) -> tuple[bool, FloatArray, FloatArray, FloatArray]:
    """Verify phi[idx] at s[idx]: (ok, U ratio, U, q). With ``dt`` (s, between the points of
    the densified path) and a capped reference, the joint speed norm between neighbours must
    also stay within the cap, or within the reference's own where that is higher: the rule
    the program's targets are held to (rapidgen.fit.segments.choose_program)."""
    q = task.ik(s[idx], phi, ref.cfx)
    ok = within_limits(task.robot, q, margin)
    U = np.where(ok, task.manipulability(np.nan_to_num(q)), 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(ok, U / ref.U[idx], 0.0)
    good = bool(np.all(ok) and np.all(r >= MIN_U_RATIO) and _geomean(r) >= MIN_GEOMEAN)
    if good and dt is not None and ref.qdot_cap is not None and idx.size > 1:
        from rapidgen.fit.segments import path_step_rate

        d = dt[idx[:-1]]
        rate = path_step_rate(q, d)           # rad per second here (d is a time)
        rate_ref = path_step_rate(ref.q[idx], d)
        good = bool(np.all(rate <= np.maximum(ref.qdot_cap, rate_ref) * (1 + 1e-9)))
    return good, r, U, q


def fit_model(path: TaskPath, tool: ToolData, robot: Robot, robot_file: str = "irb140",
              samples: int = DEFAULT_SAMPLES, seed: int | None = 1, terms: int | None = None,
              rms_deg: float | None = None, steps: int = DEFAULT_STEPS, mu: float = DEFAULT_MU,
              limit_margin: float | None = None, progress: bool | None = None,
              max_degree: int = DEFAULT_MAX_DEGREE, fourier_order: int = 2,
              weighting: str = "none", speed: float = reference.DEFAULT_PROGRAM_SPEED,
              segments: bool = True, branches: tuple[int, ...] | None = None,
              margin: float = DEFAULT_MARGIN, program_rules: bool = True) -> FitOutcome:
    """Run the whole fit (module docstring) and return the model with its measurements.

    ``speed`` (m/s): the programmed TCP speed at which the reference's transitions are checked
    when the path has no times. ``segments``: allow splitting (False: one p(s), verified and
    reported, never split). ``branches``: the IK branches (cfx) the reference may use (default
    all eight); the round trip passes the program's own, so the rewritten targets keep its arm
    configuration. ``margin`` (rad): the axis margin every stage keeps (reference, samples,
    verification, the program's targets; stored in the model for ``generate``);
    ``limit_margin`` (rad): the scale of the limit factor (default
    :func:`rapidgen.fit.task.limit_scale` of ``margin``). ``program_rules``: fit each piece
    of p(s) to the rules of generate's program at the path's targets (:class:`_ProgramRules`;
    False: the plain least-squares pieces, for ``optimize``, which runs p(s) at every target
    of the user's own program under its own checks on the controller model).
    """
    timings: dict[str, float] = {}
    if not (math.isfinite(margin) and margin >= 0):
        raise UserError(f"axis margin {math.degrees(margin):g} deg must be 0 or more")
    limit_given = limit_margin is not None
    if limit_margin is None:
        limit_margin = limit_scale(margin)
    t0 = time.perf_counter()
    if not tool.robhold:
        raise UserError("the tooldata has robhold FALSE (a stationary tool); rapidgen fits a "
                        "robot-held spray gun")
    check_tool_redundancy(tool.tframe, "tooldata")
    if len(path) < 2:
        raise UserError("the path needs at least 2 poses to define a domain")
    from rapidgen.paths.scale import metres_error

    in_metres = metres_error(path)
    if in_metres is not None:
        raise UserError(in_metres, SourcePos(file=path.source)
                        if path.source not in (None, "built-in") else None)
    if weighting not in WEIGHTINGS:
        raise UserError(f"unknown weighting {weighting!r} (one of {', '.join(WEIGHTINGS)})")
    if not (speed > 0 and math.isfinite(speed)):
        raise UserError(f"programmed speed {speed} m/s must be positive")
    source = path.source if path.source not in (None, "built-in") else None
    T = path.matrices()
    task_R = choose_task_frame(T[:, :3, :3])
    task = Task(robot=robot, tool_T=tool.tframe, task_R=task_R, limit_margin=limit_margin)
    s_path, phi_own = task.task_of_pose(T)
    s_path[:, 3] = np.unwrap(s_path[:, 3])
    phi_own = np.unwrap(phi_own)
    try:
        pr = reference_and_baselines(task, path, s_path, phi_own, speed, branches, margin)
    except UserError as exc:
        raise UserError(exc.message, SourcePos(file=source) if source else None) from None
    # The program with the reference at every target (generate --baked, and what the online
    # program falls back to) must run on the controller: every target reached on the branch
    # and every linear move between them in range, the check generate refuses a program by.
    # Where the reference's moves fail it, the route is computed again over the targets with
    # the controller's moves (rapidgen.fit.moveroute), and where none exists fit refuses
    # here, not generate later.
    bad = program_moves_out(task, s_path, pr.targets.phi, pr.targets.cfx)
    route_note = ""
    if bad is not None:
        t_route = time.perf_counter()
        checked = _move_checked(task, path, s_path, pr, speed, branches, margin)
        if checked is None:
            refusal = _no_route_error(task, path, s_path, phi_own, speed, branches, margin,
                                      limit_given, bad)
            raise UserError(refusal.message, SourcePos(file=source) if source else None)
        pr = checked
        pr.timings["reference_s"] += time.perf_counter() - t_route
        route_note = (f"the reference's route had a linear move leaving the axis ranges "
                      f"(path target {bad[0] + 1} -> {bad[0] + 2}: {bad[1]}); the route was "
                      "computed again over the targets with every move followed as the "
                      "controller runs it (rapidgen.fit.moveroute, 4-deg grid, not smoothed)")
    tau, s_dense, dt, ref = pr.tau, pr.s_dense, pr.dt, pr.reference
    bl, bl_dense = pr.baselines, pr.baselines_dense
    timings.update(pr.timings)

    # Hit-and-run around the reference where it sits on a maximum of W.
    rng = np.random.default_rng(seed)
    t2 = time.perf_counter()
    h = math.radians(1.0)
    W_lo = task.criterion_at(s_dense, ref.phi - h, ref.cfx)[0]
    W_hi = task.criterion_at(s_dense, ref.phi + h, ref.cfx)[0]
    on_max = (W_lo <= ref.W) & (W_hi <= ref.W) & (ref.W > 0)
    lo, hi = sampling.task_box(s_path)
    ss: sampling.SampleSet | None = None
    samp_s = np.zeros((0, 5))
    samp_phi = np.zeros(0)
    warnings: list[str] = [route_note] if route_note else []
    # More samples than this per point of the densified path add nothing a fit of at most
    # 4 x 12 terms can use, and cost minutes and gigabytes (--samples 1000000 on 15 targets).
    cap = max(DEFAULT_SAMPLES, SAMPLES_PER_PATH_POINT * s_dense.shape[0])
    if samples > cap:
        warnings.append(f"--samples {samples} capped to {cap} ({SAMPLES_PER_PATH_POINT} per "
                        f"point of the {s_dense.shape[0]}-point densified path): more would "
                        "not change the fit")
        samples = cap
    if samples > 0 and np.any(on_max):
        ss = sampling.hit_and_run(task, ref.q[on_max], ref.phi[on_max], ref.cfx, lo, hi,
                                  n_samples=samples, steps=steps, mu=mu, rng=rng,
                                  progress=progress, margin=margin)
        keep = _near_reference(ss.s, ss.phi, s_dense, ref.phi, lo, hi)
        samp_s, samp_phi = ss.s[keep], ss.phi[keep]
        if np.mean(keep) < 0.5:
            warnings.append(f"{100 * (1 - np.mean(keep)):.0f}% of the hit-and-run samples "
                            "belong to another family of maxima than the reference and were "
                            "dropped")
    timings["sampling_s"] = time.perf_counter() - t2

    t3 = time.perf_counter()
    fit_kw: dict[str, Any] = {"terms": terms, "rms_deg": rms_deg, "max_degree": max_degree,
                              "fourier_order": fourier_order}
    pieces = _fit_segments(task, s_dense, ref, samp_s, samp_phi, lo, hi, rng, fit_kw,
                           weighting, split=segments, dt=dt,
                           program=(_ProgramRules(task, s_path, tau, pr, bl, margin)
                                    if program_rules else None),
                           margin=margin)
    timings["fit_s"] = time.perf_counter() - t3

    # Verification of the assembled model.
    seg_of = np.zeros(s_dense.shape[0], dtype=np.int64)
    phi_fit = np.zeros(s_dense.shape[0])
    for k, pc in enumerate(pieces):
        seg_of[pc.a:pc.b + 1] = k
    for k, pc in enumerate(pieces):
        m = seg_of == k
        phi_fit[m] = pc.fr.phi(s_dense[m])
    phi_fit = ref.phi + _wrap(phi_fit - ref.phi)
    q_fit = task.ik(s_dense, phi_fit, ref.cfx)
    feas = within_limits(robot, q_fit, margin)
    U_fit = np.where(feas, task.manipulability(np.nan_to_num(q_fit)), 0.0)
    ver = Verification(phi_fit=phi_fit, U_fit=U_fit, q_fit=q_fit, feasible=feas, segment=seg_of)
    s_fine = reference.densify(s_dense, VERIFY_DENSIFY)
    fine_bad = 0
    if pieces and s_fine.shape[0] > s_dense.shape[0]:
        seg_f = np.repeat(seg_of, VERIFY_DENSIFY)[:s_fine.shape[0]]
        phi_f = np.zeros(s_fine.shape[0])
        for k, pc in enumerate(pieces):
            m = seg_f == k
            phi_f[m] = pc.fr.phi(s_fine[m])
        fine_bad = int(np.sum(~within_limits(robot, task.ik(s_fine, phi_f, ref.cfx), 0.0)))
    if fine_bad:
        warnings.append(f"between the checked points the fitted p(s) puts an axis out of range "
                        f"at {fine_bad} of {s_fine.shape[0]} interpolated poses")
    if not np.all(feas):
        k = int(np.argmin(feas))
        warnings.append(f"the fitted p(s) puts an axis within {math.degrees(margin):g} "
                        f"deg of its range end at {int(np.sum(~feas))} of {feas.size} points "
                        f"of the densified path (first near target {int(tau[k]) + 1}); "
                        "`rapidgen generate --baked` bakes the reference instead")
    if not ref.speed_limited or ref.speed_note:
        warnings.append(ref.speed_note)
    model = _build_model(path, tool, robot, robot_file, task_R, ref, pieces, limit_margin,
                         samples, seed, ss, steps, mu, weighting, rms_deg, warnings, timings,
                         s_path, tau, margin)
    model.reference_targets = StoredReference(
        pr.targets.cfx, pr.targets.phi, reference_fingerprint(path, speed, robot, branches))
    # The program at the targets themselves, each with its segment or the reference baked in
    # (as generate chooses it).
    from rapidgen.fit.segments import choose_program

    choice = choose_program(model, task, s_path, ref.cfx, pr.targets.phi, bl, margin)
    # choose_program bakes the reference at both ends of every move that leaves the range
    # (and the reference's moves passed above), so what is left of generate's check is that
    # the controller's configurations reach every target on the branch (a second move check
    # would cost 2.5 s CPU on a 10,000-target path).
    from rapidgen.robot.configurations import nearest_configurations

    try:
        nearest_configurations(robot, task.pose(s_path, choice.phi), task.tool_T, choice.cfx,
                               "refuse")
    except UserError as exc:
        raise UserError(exc.message, SourcePos(file=source) if source else None) from None
    ok_t = within_limits(robot, choice.q, margin)
    ver_t = Verification(phi_fit=choice.phi, U_fit=np.where(ok_t, choice.U, 0.0),
                         q_fit=choice.q, feasible=ok_t, segment=choice.seg)
    out = FitOutcome(model=model, fit=pieces[0].fr, samples=ss, reference=ref, baselines=bl,
                     baselines_dense=bl_dense, verification=ver, task=task, path=path,
                     s_path=s_path, s_dense=s_dense, tau=tau, dt_dense=dt, timings=timings,
                     reference_targets=pr.targets, verification_targets=ver_t,
                     choice=choice, speed=speed)
    model.errors["path"] = path_figures(out)
    timings["total_s"] = time.perf_counter() - t0
    return out


def _name_point(message: str, path: TaskPath, tau: FloatArray) -> str:
    """Replace 'at point N' of the reference's path in a message by the path's target (or
    'between' two targets for a point between them)."""
    import re

    def name(k: int) -> str:
        return (f"robtarget {path.target_names[k]}" if k < len(path.target_names)
                else f"target {k + 1}")

    def sub(m: re.Match[str]) -> str:
        i = int(m.group(1))
        x = float(tau[i]) if i < tau.size else float(i)
        k = math.floor(x)
        if x == k:
            return f"at {name(k)}"
        return f"between {name(k)} and {name(k + 1)}"
    return re.sub(r"at (?:path )?point (\d+)", sub, message)


def _near_reference(s: FloatArray, phi: FloatArray, s_ref: FloatArray, phi_ref: FloatArray,
                    lo: FloatArray, hi: FloatArray) -> NDArray[np.bool_]:
    """True for samples whose phi is within SAMPLE_TOLERANCE of the reference at the nearest
    reference point (distance in s normalised by the task box)."""
    from scipy.spatial import cKDTree

    scale = np.maximum(hi - lo, 1e-9)
    tree = cKDTree(s_ref / scale)
    _, j = tree.query(s / scale)
    return np.asarray(np.abs(_wrap(phi - phi_ref[j])) <= SAMPLE_TOLERANCE, dtype=bool)


@dataclass
class _Piece:
    a: int
    b: int
    fr: FitResult
    lo: FloatArray
    hi: FloatArray
    ok: bool
    ratio_min: float
    geomean: float
    splittable: bool = True


#: The rule refit (:class:`_ProgramRules`) aims at this share of each corner's and axis range's
#: limit, so that the joints' curvature its linear model leaves out stays within the rule.
RULE_AIM = 0.97
#: Rounds of the rule refit (each linearises the joints at the current p(s) anew).
RULE_ROUNDS = 8
#: Rounds of pinning the corners the refit could not keep (:meth:`_ProgramRules.refit`).
RULE_PIN_ROUNDS = 4
#: Terms a pinned p(s) keeps free beyond its pins; a piece too short to split whose pins need
#: more terms is fitted again with that many more terms than pins, up to RULE_MAX_TERMS.
RULE_SPARE_TERMS = 2
RULE_MAX_TERMS = 20
#: Weight of a broken rule against the fit's mean squared error (rad^2) in the refit: far
#: above any error the fit could save by breaking it.
RULE_WEIGHT = 1.0e4
#: The rule refit may raise the fit's training RMS error by at most this (rad) over the plain
#: least-squares fit's: a p(s) bent further to keep the rules along the path no longer follows
#: the samples around it (the piece is split instead).
RULE_RMS_GROWTH = math.radians(1.0)
#: Weight of the change of phi at the targets (rad^2, mean) per refit round: keeps each round
#: within the range its linear model of the joints holds in.
RULE_DAMPING = 0.3


class _ProgramRules:
    """The rules of :func:`rapidgen.fit.segments.choose_program` at the path's targets
    s_path[N, 5] (m, rad), for the pieces of the fit (densified points a..b, ``tau`` their
    fractional target indices): a piece serves targets ka..kb (:meth:`targets_of`), which
    reach one target past its last densified point, so that neighbouring pieces share two
    targets. There both pass through the reference exactly (the *pins*; at the path's ends
    the first and the last two targets): a program changes between them, or to the stored
    reference, with no kink the corner rule could catch, and its first and last steps are
    the reference's (the ramp rule).

    :meth:`refit` re-solves a piece's coefficients (its terms and normalisation kept) for
    the least-squares error on its training rows subject to the pins, every inner target's
    corner within :func:`rapidgen.fit.segments.corner_limits` and every axis within the
    margin at the targets and the piece's densified points (the joints linearised at the
    current p(s), :data:`RULE_ROUNDS` rounds, broken rules as squared-hinge penalties of
    :data:`RULE_WEIGHT`); :meth:`ok` checks all of choose_program's rules on the result."""

    def __init__(self, task: Task, s_path: FloatArray, tau: FloatArray, pr: PathReferenceRun,
                 bl: dict[str, baselines_mod.Baseline], margin: float = DEFAULT_MARGIN
                 ) -> None:
        from rapidgen.fit.segments import corner_limits, target_rules

        self.task = task
        self.s = s_path
        self.tau = tau
        self.margin = margin
        self.phi_ref = pr.targets.phi
        self.cfx = pr.targets.cfx
        self.n = s_path.shape[0]
        self.rules = target_rules(task, s_path, self.cfx, self.phi_ref, bl, margin)
        self.corner_lim = corner_limits(task, s_path, self.rules.q_ref)
        self.n_dense = tau.size

    def targets_of(self, a: int, b: int) -> tuple[int, int]:
        """(ka, kb): the targets a piece over densified points a..b serves."""
        last = self.n - 1
        ka = 0 if a == 0 else min(math.floor(self.tau[a] + 1e-9), last - 1)
        kb = last if b >= self.n_dense - 1 else min(math.floor(self.tau[b] + 1e-9) + 1, last)
        return ka, max(kb, ka)

    def end_pins(self, ka: int, kb: int) -> NDArray[np.int64]:
        """The targets where a piece over targets ka..kb passes through the reference from
        the start: its first two and last two (at the path's ends the ramp rule wants the
        reference's first and last step; elsewhere the neighbouring piece shares them)."""
        return np.unique(np.clip(np.array([ka, ka + 1, kb - 1, kb], dtype=np.int64), ka, kb))

    def corner_loads(self, q: FloatArray, ks: NDArray[np.int64]) -> FloatArray:
        """The corner load (:func:`rapidgen.fit.segments.corner_load`) at the inner targets
        ks[1:-1] (consecutive) of joints q[len(ks), 6] (rad)."""
        from rapidgen.fit.segments import run_corner_loads

        return run_corner_loads(self.task, self.s[ks], q)

    def phi(self, fr: FitResult, ks: NDArray[np.int64]) -> FloatArray:
        return np.asarray(self.phi_ref[ks] + _wrap(fr.phi(self.s[ks]) - self.phi_ref[ks]),
                          dtype=float)

    def ok(self, ka: int, kb: int, fr: FitResult) -> bool:
        """Whether the piece's phi keeps every rule of choose_program at targets ka..kb: the
        axis margin, 95 % of the reference's U, the baselines (where the reference does), the
        joint speed per metre of path, each inner target's corner and, at the path's ends,
        the first and last step's ramp."""
        from rapidgen.fit.segments import MAX_SINGLE_ERROR, _ramp_ok, serve_checks

        ks = np.arange(ka, kb + 1)
        if ks.size == 0:
            return True
        if float(np.max(_single_error(fr, self.s[ks]))) > MAX_SINGLE_ERROR:
            return False   # RAPID's single precision would not evaluate it closely
        q = self.task.ik(self.s[ks], self.phi(fr, ks), self.cfx)
        if not np.all(serve_checks(self.rules, q, ks)[2]):
            return False
        if ks.size < 2:
            return True
        if not np.all(self.rules.steps_ok(q[:-1], q[1:], ks[:-1])):
            return False
        if ka == 0 and not bool(_ramp_ok(q[0], q[1], self.rules, 0)):
            return False
        if kb == self.n - 1 and not bool(_ramp_ok(q[-2], q[-1], self.rules, self.n - 2)):
            return False
        return bool(np.all(self.corner_loads(q, ks) <= self.corner_lim[ks[1:-1]]))

    def refit(self, fr: FitResult, S: FloatArray, P: FloatArray, ka: int, kb: int,
              s_dense: FloatArray) -> tuple[FitResult, int]:
        """``fr`` (fitted to rows S[M, 5], P[M] rad) with its coefficients re-solved under
        the rules (class docstring) at targets ka..kb and the densified points s_dense.

        A corner the refit cannot bring within its limit is pinned: p(s) passes through the
        reference at it and its two neighbours, so the corner is the reference's own (always
        within the rule), while the terms leave room; up to :data:`RULE_PIN_ROUNDS` rounds.
        The coefficients that break fewest rules are kept; the second value is the number of
        pins the rules asked for where the terms could not hold them all (0: none)."""
        from rapidgen.fit.basis import design_matrix
        from rapidgen.fit.fitting import unwrap_phi
        from rapidgen.fit.reference import CONTROLLER_LIMIT_SHARE, ZONE_RADIUS, _joint_diff
        from rapidgen.fit.segments import (
            CORNER_SPEED,
            MAX_SINGLE_ERROR,
            SERVE_U_RATIO,
            serve_checks,
        )

        task, robot = self.task, self.task.robot
        ks = np.arange(ka, kb + 1)
        if ks.size < 2:
            return fr, 0
        train = np.setdiff1d(np.arange(S.shape[0]), fr.test_index)
        norm = fr.normalisation
        A = design_matrix(fr.terms, norm.apply(S[train]))
        y = -unwrap_phi(np.asarray(P, dtype=float))[train]
        H = A.T @ A / max(train.size, 1)
        g = A.T @ y / max(train.size, 1)
        y2 = float(y @ y) / max(train.size, 1)
        c0 = np.asarray(fr.coefs, dtype=float)
        mse_cap = (math.sqrt(max(float(c0 @ H @ c0 - 2 * g @ c0) + y2, 0.0))
                   + RULE_RMS_GROWTH) ** 2 - y2
        st = self.s[ks]
        B = design_matrix(fr.terms, norm.apply(st))
        Bd = design_matrix(fr.terms, norm.apply(s_dense))
        # The reference in the fit's own turn (p(s) is continuous; the reference is unwrapped).
        turn = np.round((-(B @ c0) - self.phi_ref[ks]) / (2 * np.pi))
        ref_t = self.phi_ref[ks] + 2 * np.pi * turn
        ds = np.maximum(np.linalg.norm(np.diff(st[:, :3], axis=0), axis=1), 1e-6)
        r = np.minimum(ZONE_RADIUS, 0.5 * np.minimum(ds[:-1], ds[1:]))
        gain = CORNER_SPEED / np.maximum(2 * r / CORNER_SPEED, 1e-6)          # 1/s^2 per rad/m
        lim = (self.corner_lim[ks[1:-1], None] * RULE_AIM
               * np.asarray(robot.qdd_max, dtype=float)[None, :] * CONTROLLER_LIMIT_SHARE)
        lo_q = robot.q_min + self.margin + 1e-4
        hi_q = robot.q_max - self.margin - 1e-4
        half = 0.5 * (hi_q - lo_q)
        mid = 0.5 * (hi_q + lo_q)
        deg = math.radians(1.0)   # the unit of an axis's excess beyond the margin
        h = 1e-6
        Bx_all = np.concatenate([B, Bd])
        u_floor = SERVE_U_RATIO * self.rules.U_ref[ks] * (1.0 + (1.0 - RULE_AIM) / 5)
        u_unit = 0.01 * self.rules.U_ref[ks]
        u_big = 100.0 * self.rules.U_ref[ks]
        sx_all = np.concatenate([st, s_dense])

        absB = np.abs(Bx_all)

        def float_safe(c: FloatArray) -> bool:
            """Whether RAPID's single precision evaluates the sum closely (a first check; the
            inputs' rounding is judged on the result, segments.MAX_SINGLE_ERROR)."""
            return bool(np.max(absB @ np.abs(c)) * 2.0 ** -24 <= MAX_SINGLE_ERROR)

        def solve(pins: NDArray[np.int64]) -> FloatArray | None:
            """The coefficients under the rules with p(s) through the reference at the
            targets ``pins`` (None: the terms cannot pass through them all)."""
            pin = np.searchsorted(ks, pins)
            E, f = B[pin], -ref_t[pin]
            # c = c_p + N z: the pins hold exactly; N spans what they leave free. Pins the
            # terms tell apart only barely would need huge coefficients: refused.
            if pin.size:
                _, sv, Vt = np.linalg.svd(E)
                rank = int(np.sum(sv > 1e-6 * sv[0]))
                if rank < pin.size or rank >= c0.size:
                    return None
                c_p = np.linalg.lstsq(E, f, rcond=None)[0]
                N = Vt[rank:].T
            else:
                c_p, N = np.zeros_like(c0), np.eye(c0.size)
            m = N.shape[1]
            HN, gN = N.T @ H @ N, N.T @ (g - H @ c_p)
            BN = B @ N
            # Levenberg damping: the change of p(s) on the rows and at the targets.
            D0 = HN + (BN.T @ BN) / ks.size

            def linear(z: FloatArray) -> tuple[float, FloatArray, FloatArray, FloatArray] | None:
                """(merit, v, dv/dz, bound): the fit's error plus RULE_WEIGHT times the squared
                excess of the rules' values v over their bounds (|v| <= bound keeps them:
                corners in units of their limit, axes in degrees), linearised at z."""
                c = c_p + N @ z
                phi0 = -(Bx_all @ c)
                q_all = task.ik(sx_all, phi0, self.cfx)
                g_all = _wrap(task.ik(sx_all, phi0 + h, self.cfx) - q_all) / h
                if not (np.all(np.isfinite(q_all)) and np.all(np.isfinite(g_all))):
                    return None
                J_all = -(g_all[:, :, None] * (Bx_all @ N)[:, None, :])         # dq/dz [k, 6, m]
                # Axis ranges at the targets and the densified points (degrees past them).
                rows = [(J_all / deg).reshape(-1, m)]
                vals = [((q_all - mid) / deg).reshape(-1)]
                bnds = [np.broadcast_to(half / deg, q_all.shape).reshape(-1)]
                # Corners at the inner targets, in units of their limits.
                q0, Jz = q_all[:ks.size], J_all[:ks.size]
                dq = _joint_diff(np.diff(q0, axis=0))
                acc = gain[:, None] * (dq[1:] / ds[1:, None] - dq[:-1] / ds[:-1, None])
                dJ = np.diff(Jz, axis=0)
                dacc = gain[:, None, None] * (dJ[1:] / ds[1:, None, None]
                                              - dJ[:-1] / ds[:-1, None, None])
                rows.append((dacc / lim[:, :, None]).reshape(-1, m))
                vals.append((acc / lim).reshape(-1))
                bnds.append(np.ones(acc.size))
                # U at the targets at least SERVE_U_RATIO of the reference's (in percent of
                # it; one-sided: |U - (floor + big)| <= big).
                U, dU = task.manipulability_gradient(q0)
                rows.append(np.einsum("ka,kam->km", dU, Jz) / u_unit[:, None])
                vals.append((U - u_floor - u_big) / u_unit)
                bnds.append(u_big / u_unit)
                v = np.concatenate(vals)
                bnd = np.concatenate(bnds)
                merit = (float(c @ H @ c - 2 * g @ c) + RULE_WEIGHT
                         * float(np.sum(np.clip(np.abs(v) - bnd, 0.0, None) ** 2)))
                return merit, v, np.concatenate(rows), bnd

            def step(z: FloatArray, v0: FloatArray, G: FloatArray, bnd: FloatArray,
                     lam: float) -> FloatArray:
                """The damped step of the linearised problem (squared hinge on |v| <= bound,
                solved on its active set)."""
                M0 = HN + lam * D0
                z_new = z
                act = np.abs(v0) > bnd
                for _ in range(12):
                    Ga = G[act]
                    tgt = np.sign(v0[act] + Ga @ (z_new - z)) * bnd[act]
                    M = M0 + RULE_WEIGHT * Ga.T @ Ga
                    rhs = gN + lam * D0 @ z + RULE_WEIGHT * Ga.T @ (tgt - v0[act] + Ga @ z)
                    try:
                        z_new = np.linalg.solve(M + 1e-12 * np.eye(m), rhs)
                    except np.linalg.LinAlgError:
                        # An exactly singular system (a rule row that no coefficient moves,
                        # seeded panel 5021's targets 50-85): its least-squares step.
                        z_new = np.linalg.lstsq(M, rhs, rcond=None)[0]
                    new_act = np.abs(v0 + G @ (z_new - z)) > bnd
                    if np.array_equal(new_act, act):
                        break
                    act = new_act
                return np.asarray(z_new, dtype=float)

            # The start: the least-squares fit that keeps the pins (None where that alone
            # costs more than RULE_RMS_GROWTH of the fit's error: the piece is split instead).
            z = np.asarray(np.linalg.lstsq(HN, gN, rcond=None)[0], dtype=float)
            c_s = c_p + N @ z
            if float(c_s @ H @ c_s - 2 * g @ c_s) > mse_cap or not float_safe(c_s):
                return None
            cur = linear(z)
            if cur is None:
                return None
            lam = RULE_DAMPING
            for _ in range(RULE_ROUNDS):
                if not np.any(np.abs(cur[1]) > cur[3]):
                    break
                z_try = step(z, cur[1], cur[2], cur[3], lam)
                new = linear(z_try)
                c_try = c_p + N @ z_try
                if (new is not None and new[0] < cur[0] and float_safe(c_try)
                        and float(c_try @ H @ c_try - 2 * g @ c_try) <= mse_cap):
                    z, cur = z_try, new
                    lam = max(lam / 3.0, 1e-4)
                else:
                    lam *= 5.0
            return np.asarray(c_p + N @ z, dtype=float)

        pins = self.end_pins(ka, kb)
        best: tuple[int, FloatArray] | None = None
        wanted = 0
        for _ in range(RULE_PIN_ROUNDS):
            c = solve(pins)
            if c is None:
                wanted = pins.size
                break
            q = task.ik(st, self.phi_ref[ks] + _wrap(-(B @ c) - self.phi_ref[ks]), self.cfx)
            over = ks[1:-1][~(self.corner_loads(q, ks) <= self.corner_lim[ks[1:-1]])]
            broken = over.size + int(np.sum(~serve_checks(self.rules, q, ks)[2]))
            if best is None or broken < best[0]:
                best = (broken, c)
            if broken == 0:
                break
            more = np.intersect1d(np.unique(np.concatenate([pins, over - 1, over, over + 1])), ks)
            if more.size == pins.size:
                break
            if more.size > c0.size - RULE_SPARE_TERMS:
                wanted = more.size
                break
            pins = more
        return (fr if best is None else _with_coefs(fr, best[1], S, P)), wanted


def _single_error(fr: FitResult, s: FloatArray) -> FloatArray:
    """:func:`rapidgen.fit.segments.single_error` of fr's p(s) at s[N, 5] (m, rad)."""
    from rapidgen.fit.segments import single_error

    return single_error(fr.terms, fr.normalisation, fr.coefs, np.asarray(s, dtype=float))


def _with_coefs(fr: FitResult, c: FloatArray, S: FloatArray, P: FloatArray) -> FitResult:
    """``fr`` with coefficients c and its error figures (deg) measured anew on its rows."""
    import dataclasses

    from rapidgen.fit.basis import design_matrix
    from rapidgen.fit.fitting import unwrap_phi

    y = -unwrap_phi(np.asarray(P, dtype=float))
    err = design_matrix(fr.terms, fr.normalisation.apply(S)) @ c - y
    test = fr.test_index
    train = np.setdiff1d(np.arange(S.shape[0]), test)
    rms = math.degrees(float(np.sqrt(np.mean(err[test] ** 2)))) if test.size else float("nan")
    mx = math.degrees(float(np.max(np.abs(err[test])))) if test.size else float("nan")
    tr = math.degrees(float(np.sqrt(np.mean(err[train] ** 2)))) if train.size else float("nan")
    return dataclasses.replace(fr, coefs=np.asarray(c, dtype=float), rms_deg=rms, max_deg=mx,
                               weighted_rms_deg=rms, train_rms_deg=tr)


def _fit_segments(task: Task, s: FloatArray, ref: reference.PathReference, samp_s: FloatArray,
                  samp_phi: FloatArray, lo: FloatArray, hi: FloatArray,
                  rng: np.random.Generator, fit_kw: dict[str, Any], weighting: str,
                  split: bool, dt: FloatArray | None = None,
                  program: _ProgramRules | None = None,
                  margin: float = DEFAULT_MARGIN) -> list[_Piece]:
    """p(s) pieces covering the densified path, split in halves where one cannot follow.

    ``program``: the program's rules at the path's own targets; each piece is refitted to
    them (:meth:`_ProgramRules.refit`) and holds only where it keeps them at its targets
    (:meth:`_ProgramRules.ok`), as the program will hold it to them."""
    n = s.shape[0]

    def fit_range(a: int, b: int, first: bool, ref_only: bool = False) -> _Piece:
        idx = np.arange(a, b + 1)
        if first:
            blo, bhi = lo, hi
        else:
            blo, bhi = sampling.task_box(s[idx])
        ka, kb = program.targets_of(a, b) if program is not None else (0, -1)
        if program is not None and kb >= ka:
            # The domain holds the targets the piece serves (one past its last point).
            blo = np.minimum(blo, program.s[ka:kb + 1].min(axis=0))
            bhi = np.maximum(bhi, program.s[ka:kb + 1].max(axis=0))
        inside = np.all((samp_s >= blo) & (samp_s <= bhi), axis=1) & (not ref_only)
        if not first and np.sum(inside) > SEGMENT_SAMPLES:
            # Evenly thinned (deterministic): a short piece needs few samples beside its points.
            keep = np.flatnonzero(inside)
            inside = np.zeros_like(inside)
            inside[keep[np.linspace(0, keep.size - 1, SEGMENT_SAMPLES).astype(int)]] = True
        S = np.concatenate([s[idx], samp_s[inside]])
        P = np.concatenate([ref.phi[idx], ref.phi[idx][0] + _wrap(samp_phi[inside]
                                                                   - ref.phi[idx][0])])
        P[idx.size:] = _align(P[idx.size:], S[idx.size:], s[idx], ref.phi[idx])
        kw = dict(fit_kw)
        if not first:
            kw["max_degree"] = min(int(kw.get("max_degree") or 2), 2)
            if kw.get("terms") is None and program is not None:
                # A piece follows the reference closely: where the program changes from it
                # to a neighbour or the stored reference, they must agree.
                kw["rms_deg"] = SEGMENT_RMS_DEG
        # A short piece with few samples gets at most a third as many terms as points.
        fr = fit_p(S, P, blo, bhi, max_terms=(DEFAULT_MAX_TERMS if first
                                              else max(2, min(SEGMENT_MAX_TERMS,
                                                              S.shape[0] // 3))),
                   rng=np.random.default_rng(rng.integers(2**32)),
                   angle_stretches=((1.0,) if not first else FIT_STRETCHES),
                   refine=first and FIT_REFINE, **kw)

        def judge(fr: FitResult) -> tuple[bool, FloatArray]:
            phi = ref.phi[idx] + _wrap(fr.phi(s[idx]) - ref.phi[idx])
            good, r, _, _ = _segment_ok(task, s, phi, ref, idx, dt, margin)
            if good and program is not None:
                good = program.ok(ka, kb, fr)
            return good, r

        plain = judge(fr) if program is not None else (False, np.zeros(0))
        if program is not None and plain[0]:
            good, r = plain     # the plain fit keeps every rule: it stays as fitted
        elif program is not None:
            fr_rules, wanted = program.refit(fr, S, P, ka, kb, s[idx])
            good, r = judge(fr_rules)
            more = min(wanted + RULE_SPARE_TERMS, RULE_MAX_TERMS, S.shape[0] // 2)
            if not good and b - a < 2 * MIN_SEGMENT and more > len(fr.terms):
                # A piece too short to split whose pins need more terms than its selection
                # took: fitted again with as many (the rows are its points and samples).
                kw_more = {**kw, "terms": more, "rms_deg": None}
                fr_more = fit_p(S, P, blo, bhi, rng=np.random.default_rng(rng.integers(2**32)),
                                angle_stretches=(1.0,), refine=False, **kw_more)
                fr_more, _ = program.refit(fr_more, S, P, ka, kb, s[idx])
                good_more, r_more = judge(fr_more)
                if good_more:
                    fr_rules, good, r = fr_more, good_more, r_more
            fr = fr_rules       # its pins let a program change piece without a kink
        else:
            good, r = judge(fr)
        return _Piece(a, b, fr, blo, bhi, good, float(np.min(r)), _geomean(r))

    pieces = [fit_range(0, n - 1, True)]
    if not split:
        return pieces
    while True:
        bad = [k for k, pc in enumerate(pieces)
               if not pc.ok and pc.splittable and pc.b - pc.a >= 2 * MIN_SEGMENT]
        if not bad or len(pieces) + len(bad) > MAX_SEGMENTS:
            break
        new: list[_Piece] = []
        for k, pc in enumerate(pieces):
            if k in bad:
                m = (pc.a + pc.b) // 2
                try:
                    new += [fit_range(pc.a, m, False), fit_range(m, pc.b, False)]
                except ValueError:  # too little data for a fit: keep the piece unsplit
                    pc.splittable = False
                    new.append(pc)
            else:
                new.append(pc)
        pieces = new
    # A piece that still fails and cannot be split is fitted to the reference's points alone
    # (samples off the path can pull a short piece's p(s) away from the reference there).
    for k, pc in enumerate(pieces):
        if not pc.ok and pc.b - pc.a + 1 >= 10:
            alt = fit_range(pc.a, pc.b, k == 0 and len(pieces) == 1, ref_only=True)
            if alt.ok or alt.ratio_min > pc.ratio_min:
                alt.splittable = False
                pieces[k] = alt
    return pieces


def _align(phi: FloatArray, s: FloatArray, s_ref: FloatArray, phi_ref: FloatArray) -> FloatArray:
    """Sample phi moved by whole turns to the turn of the nearest reference point."""
    if phi.size == 0:
        return phi
    from scipy.spatial import cKDTree

    scale = np.maximum(s_ref.max(axis=0) - s_ref.min(axis=0), 1e-6)
    _, j = cKDTree(s_ref / scale).query(s / scale)
    return np.asarray(phi_ref[j] + _wrap(phi - phi_ref[j]), dtype=float)


def _build_model(path: TaskPath, tool: ToolData, robot: Robot, robot_file: str,
                 task_R: FloatArray, ref: reference.PathReference, pieces: list[_Piece],
                 limit_margin: float, samples: int, seed: int | None,
                 ss: sampling.SampleSet | None, steps: int, mu: float, weighting: str,
                 rms_deg: float | None, warnings: list[str], timings: dict[str, float],
                 s_path: FloatArray, tau: FloatArray, margin: float = DEFAULT_MARGIN
                 ) -> Model:
    first = pieces[0]
    fr = first.fr
    conf0 = _conf(robot, ref.q[0])
    infos: list[dict[str, Any]] = [
        {"targets": [math.floor(tau[pc.a]) + 1, math.ceil(tau[pc.b]) + 1],
         "u_ratio_min": pc.ratio_min, "u_ratio_geomean": pc.geomean, "verified": pc.ok}
        for pc in pieces]
    extra = [Segment(domain_min=pc.lo, domain_max=pc.hi, normalisation=pc.fr.normalisation,
                     terms=pc.fr.terms, coefs=pc.fr.coefs, info=infos[k])
             for k, pc in enumerate(pieces)][1:] if len(pieces) > 1 else []
    spread = ss.spread() if ss is not None else {}
    w = int(ref.worst)
    family = {"description": (f"path-level reference on IK branch cfx={ref.cfx}: the best smooth "
                              "phi along the whole path (ladder graph over a 2 deg grid, every "
                              "branch)"),
              "reference_worst_u": float(ref.U[w]),
              "reference_worst_target": round(float(tau[w])) + 1,
              "branches": [{"cfx": b.cfx, "total": b.total if math.isfinite(b.total) else None,
                            "reason": b.reason} for b in ref.branches],
              "segment_info": infos[0] if len(pieces) > 1 else {}}
    lo, hi = (first.lo, first.hi)
    return Model(
        robot_name=robot.name, robot_file=robot_file, tooldata=tool.text,
        task_quaternion=quaternion_from_matrix(task_R),
        branch={"cf1": conf0[0], "cf4": conf0[1], "cf6": conf0[2], "cfx": int(ref.cfx),
                "description": (f"IK branch cfx={ref.cfx} ({_cfx_words(ref.cfx)}); cf1, cf4, "
                                "cf6 are those of the first path pose and change along a path")},
        family=family,
        criterion={"name": "manipulability",
                   "definition": ("U = |det J| maximised with every axis at least `margin` "
                                  "(rad) inside its range; W = U*L with L = prod "
                                  "tanh^2(d_i / limit_margin), 1 beyond about 1.5 margins "
                                  "(rapidgen.fit.task)"),
                   "limit_margin": float(limit_margin), "margin": float(margin),
                   "fit_margin": float(margin), "hard_margin": float(margin),
                   "verify_margin": float(margin)},
        domain_min=lo, domain_max=hi, normalisation=fr.normalisation,
        terms=fr.terms, coefs=fr.coefs,
        errors={"rms_deg": fr.rms_deg, "max_deg": fr.max_deg, "held_out": fr.held_out,
                "fitted": fr.fitted, "weighted_rms_deg": fr.weighted_rms_deg,
                "train_rms_deg": fr.train_rms_deg, "target_rms_deg":
                rms_deg if rms_deg is not None else DEFAULT_TARGET_RMS_DEG,
                "multivalued_fraction": (fr.multivalued_fraction
                                         if math.isfinite(fr.multivalued_fraction) else None),
                "weighting": weighting, "segments": len(pieces),
                "warnings": list(fr.warnings) + warnings},
        samples=len(ss) if ss is not None else 0, seed=seed,
        report={"path": {"name": path.name, "source": path.source, "poses": len(path)},
                "spread": spread, "steps": steps, "mu": mu, "timings_s": timings,
                "selection": fr.history, "normalisation": fr.normalisation_search},
        extra_segments=extra,
    )


def path_figures(out: FitOutcome) -> dict[str, Any]:
    """The figures the fit stores and reports, at the path's targets (dimensionless ratios;
    the fit at every target with the segment generate chooses, against the reference there)."""
    ref = out.reference
    rt = out.reference_targets
    vt = out.verification_targets
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(vt.feasible & (rt.U > 0), vt.U_fit / rt.U, 0.0)
    feas = vt.feasible
    w = int(np.argmin(np.where(rt.feasible, rt.U, np.inf)))
    dense_r = out.verification.ratio(ref.U)
    fig: dict[str, Any] = {
        "points": int(r.size),
        "fit_infeasible_points": int(np.sum(~feas)),
        "u_ratio_geomean": _geomean(r) if np.all(feas) else 0.0,
        "u_ratio_min": float(np.min(r)),
        "u_ratio_min_dense": float(np.min(dense_r)),
        "reference_cfx": ref.cfx,
        "reference_worst_u": float(rt.U[w]),
        "reference_worst_target": w + 1,
        "reference_speed_limited": ref.speed_limited,
        "baked_targets": int(np.sum(vt.segment == BAKED)),
        "baked_why": dict(out.choice.baked_why) if out.choice is not None else {},
        "peak_qdot_program_deg_s": _peak_at_targets(out, vt.q_fit),
        "peak_qdot_reference_targets_deg_s": _peak_at_targets(out, rt.q),
        "peak_qdot_cap_deg_s": (math.degrees(out.choice.qdot_cap * out.speed)
                                if out.choice is not None and out.choice.qdot_cap is not None
                                else None),
        "peak_qdot_fit_deg_s": math.degrees(baselines_mod.peak_joint_speed(
            out.verification.q_fit, out.dt_dense)),
        "peak_qdot_reference_deg_s": math.degrees(baselines_mod.peak_joint_speed(
            ref.q, out.dt_dense)),
        "baselines": {},
    }
    for name, b in out.baselines.items():
        c = baselines_mod.compare(vt.U_fit, feas, b, tol=0.0)
        cr = baselines_mod.compare(rt.U, rt.feasible, b, tol=0.0)
        bd = out.baselines_dense[name]
        fig["baselines"][name] = {
            "label": b.label, "cfx": b.cfx, "feasible": b.all_feasible, "why": c.why,
            "worst_u": float(np.min(np.where(b.feasible, b.U, 0.0))),
            "fit_over_baseline_at_its_worst": c.ratio_at_worst,
            "fit_below_share": c.below_share, "fit_over_baseline_min": c.min_ratio,
            "reference_below_share": cr.below_share,
            "peak_qdot_deg_s": (_peak_at_targets(out, b.q) if b.all_feasible else None),
            "peak_qdot_dense_deg_s": (math.degrees(baselines_mod.peak_joint_speed(
                bd.q, out.dt_dense)) if bd.all_feasible else None),
        }
    return fig


def _peak_at_targets(out: FitOutcome, q: FloatArray) -> float:
    """Peak joint speed norm (deg/s) between the targets at the programmed TCP speed."""
    from rapidgen.fit.segments import path_step_rate

    if q.shape[0] < 2:
        return 0.0
    ds = np.linalg.norm(np.diff(out.s_path[:, :3], axis=0), axis=1)
    return math.degrees(float(np.max(path_step_rate(q, ds))) * out.speed)


def _conf(robot: Robot, q: FloatArray) -> list[int]:
    from rapidgen.robot.kinematics import confdata
    return [int(v) for v in confdata(robot, q)]


def _cfx_words(cfx: int) -> str:
    return ", ".join([
        "wrist centre behind axis 1" if cfx & 4 else "wrist centre in front of axis 1",
        "behind the lower arm" if cfx & 2 else "in front of the lower arm",
        "axis 5 negative" if cfx & 1 else "axis 5 positive"])




def _pct(v: float | None) -> str:
    return "n/a" if v is None else f"{100 * v:.0f}%"


def _x(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.2f}"


def format_report(out: FitOutcome, output: str | None = None) -> str:
    """The fit's report: first in plain words, then the figures (deg, mm, deg/s)."""
    m = out.model
    e = m.errors
    c = e["path"]
    ref = out.reference
    bls = c["baselines"]
    name = m.report["path"]["name"]
    lines = [f"rapidgen fit: {name} ({m.report['path']['poses']} poses), "
             f"{m.samples} samples, seed {m.seed}", ""]
    # Plain words first.
    own = bls.get("own", {})
    words = ("The rotation of the spray gun about its axis is chosen to keep the arm as far "
             "from its singularities as it can be (the paper's manipulability U, the best "
             "along the whole path) while every axis stays at least "
             f"{math.degrees(model_margin(m)):g} deg inside its range (the axis margin, "
             "--margin), turning the arm no faster between targets than the best baseline "
             "does.")
    if own.get("feasible") and own.get("fit_over_baseline_at_its_worst"):
        gain = own["fit_over_baseline_at_its_worst"]
        words += (" At the target where the path's own rotation leaves the arm worst "
                  f"conditioned, the fitted program is {gain:.1f}x better conditioned.")
    elif own and not own.get("feasible"):
        words += f" The path's own rotation cannot be run as given: {own.get('why')}."
    z = bls.get("phi0", {})
    if z and not z.get("feasible"):
        words += f" phi = 0 is {z.get('why')}."
    if c["fit_infeasible_points"] == 0:
        words += (f" The fitted p(s) keeps every axis at least "
                  f"{math.degrees(model_margin(m)):g} deg inside its range at every target and "
                  f"reaches {c['u_ratio_geomean']:.1%} of the best smooth choice (geometric "
                  f"mean; {c['u_ratio_min']:.1%} at its worst target).")
    else:
        words += (" The fitted p(s) cannot follow the best choice at "
                  f"{c['fit_infeasible_points']} targets; use `rapidgen generate --baked`, "
                  "which bakes the best choice.")
    lines += [*textwrap.wrap(words, 96), ""]
    lines.append(f"  reference  IK branch cfx={ref.cfx} ({_cfx_words(ref.cfx)}); worst U "
                 f"{c['reference_worst_u']:.4f} m^3 at target {c['reference_worst_target']}; "
                 f"{'within the axis speeds' if ref.speed_limited else 'EXCEEDS axis speeds'}"
                 + (f" (within {ref.speed_factor:g}x them)" if ref.speed_factor else "")
                 + (f", joint speed norm capped at {math.degrees(ref.qdot_cap):.0f} deg/s"
                    if ref.qdot_cap else "")
                 + _fast_words(ref))
    for b in ref.branches:
        if b.cfx != ref.cfx:
            lines.append(f"             cfx={b.cfx} lost: "
                         f"{_name_point(b.reason, out.path, out.tau)}")
    rms = e.get("rms_deg")
    rms_words = (f"held-out RMS {rms:.2f} deg (samples and reference points)"
                 if isinstance(rms, float) and math.isfinite(rms) else
                 "no held-out RMS (the first segment is too short to hold points out)")
    lines.append(f"  fit        {len(m.segments)} segment(s), {len(m.terms)} terms in the first; "
                 f"{rms_words}")
    nb = int(c.get("baked_targets") or 0)
    if nb:
        why = ", ".join(f"{v} {k}" for k, v in (c.get("baked_why") or {}).items() if v)
        lines.append(f"  baked      {nb} of {c['points']} targets hold the reference's pose "
                     f"(\\Seg:=0): no segment serves them ({why or 'joint speed or corners'})")
    lines.append(f"  vs ref     U(fit)/U(reference) geometric mean {c['u_ratio_geomean']:.3f}, "
                 f"min {c['u_ratio_min']:.3f} at the targets ({c['u_ratio_min_dense']:.3f} "
                 "between them)")
    cap = c.get("peak_qdot_cap_deg_s")
    lines.append(f"  joint spd  peak |dq/dt| between targets at {out.speed * 1000:.0f} mm/s: "
                 f"program {c['peak_qdot_program_deg_s']:.0f} deg/s, reference "
                 f"{c['peak_qdot_reference_targets_deg_s']:.0f}"
                 + (f" (the program is kept within {cap:.0f}, the best baseline's, except "
                    "where the reference itself is faster)" if cap else ""))
    lines.append(f"             on the densified path at the path's own times (if given): fit "
                 f"{c['peak_qdot_fit_deg_s']:.0f}, reference "
                 f"{c['peak_qdot_reference_deg_s']:.0f} deg/s")
    for key, b in bls.items():
        if b["feasible"]:
            lines.append(f"  vs {key:<7} ({b['label']}, cfx={b['cfx']}) U(fit)/U at its worst "
                         f"target {_x(b['fit_over_baseline_at_its_worst'])}; fit below it at "
                         f"{_pct(b['fit_below_share'])} of targets (reference: "
                         f"{_pct(b['reference_below_share'])}); peak |dq/dt| "
                         f"{_x(b['peak_qdot_deg_s'])} deg/s between targets")
        else:
            lines.append(f"  vs {key:<7} ({b['label']}) {b['why']}")
    lines.append(f"  time       {out.timings.get('total_s', float('nan')):.1f} s (reference "
                 f"{out.timings.get('reference_s', float('nan')):.1f} s)")
    if output:
        lines.append(f"  wrote      {output}")
    return "\n".join(lines)
