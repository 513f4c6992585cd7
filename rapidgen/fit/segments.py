"""Which segment of a model's p(s) each target of a path uses.

A model fitted on a path whose reference one p(s) could not follow holds several segments,
each valid on its own domain box; the boxes overlap. For a path given to ``generate`` (the
fitted one or another), the segment of every target is chosen offline by a small ladder graph
(:mod:`rapidgen.fit.ladder`) over the segments: node cost -log W of the segment's phi at the
target (excluded outside the segment's domain or where an axis comes within the verification
margin of its range end), and a cost for every change of segment, so that the program changes
segment only where it must. One-segment models give segment 0 everywhere. A program's
targets (:func:`choose_program`) are chosen by a dynamic programme over pairs of neighbouring
options instead, since its corner rule (the controller's blend accelerations) spans three
targets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rapidgen.errors import UserError
from rapidgen.fit import ladder
from rapidgen.fit.modelfile import Model
from rapidgen.fit.reference import (
    CONTROLLER_LIMIT_SHARE,
    DEFAULT_PROGRAM_SPEED,
    EASE_SPEED_FACTOR,
    ZONE_RADIUS,
    _joint_diff,
    motion_allowance,
)
from rapidgen.fit.task import DEFAULT_MARGIN, Task
from rapidgen.robot.kinematics import within_limits

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: Cost of a change of segment between neighbouring targets (in units of -log W).
SWITCH_COST = 2.0
#: Scale (rad) of the distance from the reference in the node cost (2 deg).
REF_SCALE = math.radians(2.0)
#: The margin (rad) every axis keeps from its range end in a verified program, unless the
#: model says otherwise (:func:`model_margin`): the one axis margin of the whole pipeline.
VERIFY_MARGIN = DEFAULT_MARGIN


def model_margin(model: Model) -> float:
    """The axis margin (rad) a model's programs keep: ``generate --margin`` where given (it
    sets ``criterion["margin"]``), else the one the model was fitted with; a model written
    before the margin was stored gives its ``verify_margin`` or :data:`DEFAULT_MARGIN`
    (0.5 deg, the rule generate applied to every model then)."""
    c = model.criterion
    for key in ("margin", "verify_margin"):
        v = c.get(key)
        if isinstance(v, (int, float)) and math.isfinite(v) and v >= 0:
            return float(v)
    return DEFAULT_MARGIN


def reference_margin_matches(model: Model) -> bool:
    """Whether the reference a model stores was computed with the margin its programs keep
    now (False once ``generate --margin`` asked for another one)."""
    fitted = model.criterion.get("fit_margin")
    if not isinstance(fitted, (int, float)):
        return model_margin(model) == DEFAULT_MARGIN
    return abs(float(fitted) - model_margin(model)) < 1e-12


def choose_segments(model: Model, task: Task, s: FloatArray, cfx: int,
                    margin: float = VERIFY_MARGIN, phi_ref: FloatArray | None = None
                    ) -> tuple[IntArray, NDArray[np.bool_]]:
    """(seg[N], usable[N]): the segment of each target s[N, 5] (m, rad) and whether that
    segment's phi keeps every axis within ``margin`` of its range on branch ``cfx``.

    With ``phi_ref[N]`` (rad, the path-level reference at the targets) the node cost is the
    squared distance (in units of REF_SCALE) of the segment's phi from it instead of -log W:
    each target then takes the segment that follows the reference there, and a change of
    segment happens where both agree (no jump of the gun between two targets).

    Where no segment is usable at a target, the one whose domain contains it (or the first)
    is returned with usable False; the caller reports it.
    """
    s = np.asarray(s, dtype=float)
    n = s.shape[0]
    K = len(model.segments)
    if K == 1:
        phi = model.phi(s)
        q = task.ik(s, phi, cfx)
        return np.zeros(n, dtype=np.int64), within_limits(task.robot, q, margin)
    cost = np.full((1, n, K), np.inf)
    usable = np.zeros((n, K), dtype=bool)
    for k in range(K):
        phi = -model.p_segment(s, k)
        q = task.ik(s, phi, cfx)
        ok = within_limits(task.robot, q, margin) & model.in_segment(s, k, tol=1e-6)
        U = task.manipulability(np.nan_to_num(q))
        L = task.limit_factor(np.nan_to_num(q))[0]
        W = U * L
        ok &= W > 0
        usable[:, k] = ok
        if phi_ref is not None:
            d = np.remainder(phi - np.asarray(phi_ref) + np.pi, 2 * np.pi) - np.pi
            cost[0, :, k] = np.where(ok, (d / REF_SCALE) ** 2, np.inf)
            continue
        with np.errstate(divide="ignore"):
            cost[0, :, k] = np.where(ok, -np.log(np.where(ok, W, 1.0)), np.inf)
    # Targets no segment can serve get a finite cost everywhere (so the route goes through
    # them); they are reported unusable.
    none = ~usable.any(axis=1)
    cost[0, none, :] = 0.0
    offs = np.arange(-(K - 1), K, dtype=np.int64)
    ecost = SWITCH_COST * (offs != 0)
    res = ladder.solve(cost, n, offs, periodic=False, edge_cost=ecost)
    if not math.isfinite(float(res.total[0])):
        raise UserError("no assignment of the model's segments covers the path")
    seg = res.index[0]
    return seg, usable[np.arange(n), seg]


#: The segment value of a target whose pose is the path-level reference baked in offline
#: (``\Seg:=0`` in the generated RAPID).
BAKED = -1
#: U of a program target at least this fraction of the reference's there (issue 11).
MIN_U_RATIO = 0.95
#: A program target more than this fraction below a baseline's U there is "below" it; allowed
#: only where the reference itself is below it by as much (issue 11's 2 % tolerance).
BELOW_TOL = 0.02
#: Node cost of a baked target: above any route through usable segments, so that the program
#: bakes as few targets as it can (in units of -log W, like SWITCH_COST).
BAKED_COST = 1.0e3


@dataclass
class ProgramChoice:
    """How a program serves each of a path's N targets (see :func:`choose_program`).

    ``seg[N]``: the model segment (0-based) whose p(s) sets phi on the controller, or
    :data:`BAKED` where the path-level reference's pose is stored in the program instead;
    ``phi[N]`` (rad) the resulting rotation; ``q[N, 6]`` (rad) the joints on branch ``cfx``;
    ``U[N]`` (m^3); ``baked_why`` counts, per rule, the targets no segment could serve (a
    target can break several rules); ``qdot_cap`` the joint speed norm per metre of path (rad/m;
    times the TCP speed in m/s gives rad/s) the program keeps to between neighbours, where the
    reference itself does not exceed it (None: no limit).
    """

    seg: IntArray
    phi: FloatArray
    q: FloatArray
    U: FloatArray
    cfx: int
    baked_why: dict[str, int]
    qdot_cap: float | None

    @property
    def baked(self) -> NDArray[np.bool_]:
        return np.asarray(self.seg == BAKED, dtype=bool)


def _step_norm(qa: FloatArray, qb: FloatArray) -> FloatArray:
    """|qb - qa| (rad) over the six axes, axis 6 by the shorter way round (its range is
    +-400 deg: the controller continues it by whole turns). Axis 4 is taken as it is, as the
    path reference takes it (rapidgen.fit.reference._joint_diff): its range leaves only 20 deg
    past +-180, which a program crossing it repeatedly could exceed unseen."""
    return np.asarray(np.linalg.norm(_joint_diff(np.asarray(qb - qa, dtype=float)), axis=-1),
                      dtype=float)


def path_step_rate(q: FloatArray, ds: FloatArray) -> FloatArray:
    """|dq| / ds (rad per m of path) between neighbouring targets of q[N, 6] (rad), ds[N - 1]
    (m; at least 1 um, a repeated target counts as 1 um apart)."""
    return _step_norm(q[:-1], q[1:]) / np.maximum(ds, 1e-6)


@dataclass
class TargetRules:
    """The rules a program's targets are held to, against the path-level reference at the
    same N targets (see :func:`target_rules`).

    ``U_ref[N]`` (m^3) the reference's manipulability; ``floors``: per baseline, its U[N] and
    feasible[N]; ``ds[N - 1]`` (m) the path between neighbours; ``lim[N - 1]`` (rad/m) the
    largest joint motion per metre allowed between them: the best feasible baseline's peak
    ``cap``, or the reference's own step where that is larger; ``axis_lim[N - 1, 6]`` (rad)
    the largest motion of each axis between them: what the controller allows at
    EASE_SPEED_FACTOR times the programmed speed (and, on the steps of the start and stop
    ramps, at the TCP's own acceleration), or the best feasible baseline's or the reference's
    own motion there where larger (:func:`rapidgen.fit.reference.motion_allowance`), so that a
    program is slowed only where the baseline or the reference is (inf when no baseline is
    feasible).
    """

    task: Task
    margin: float
    q_ref: FloatArray
    U_ref: FloatArray
    floors: list[tuple[FloatArray, NDArray[np.bool_]]]
    ds: FloatArray
    cap: float | None
    lim: FloatArray
    axis_lim: FloatArray

    def checks(self, q: FloatArray, ks: IntArray | None = None
               ) -> tuple[NDArray[np.bool_], NDArray[np.bool_], NDArray[np.bool_]]:
        """(in range, U ratio, baselines) at targets ``ks`` (all) for joints q[len(ks), 6]
        (rad); each later one implies the earlier ones."""
        k = slice(None) if ks is None else ks
        in_range = within_limits(self.task.robot, q, self.margin)
        U = np.where(in_range, self.task.manipulability(np.nan_to_num(q)), 0.0)
        ratio_ok = in_range & (MIN_U_RATIO * self.U_ref[k] <= U)
        base_ok = ratio_ok.copy()
        for Ub, fb in self.floors:
            floor = (1.0 - BELOW_TOL) * Ub[k]
            base_ok &= ~fb[k] | (floor <= U) | (self.U_ref[k] < floor)
        return in_range, ratio_ok, base_ok

    def steps_ok(self, qa: FloatArray, qb: FloatArray, i: IntArray | int) -> NDArray[np.bool_]:
        """Whether the step from joints qa at target i to qb at target i + 1 keeps ``lim`` and
        ``axis_lim``."""
        rate = _step_norm(qa, qb) / np.maximum(self.ds[i], 1e-6)
        ok = np.nan_to_num(rate, nan=np.inf) <= self.lim[i]
        d = np.nan_to_num(np.abs(_joint_diff(np.asarray(qb - qa, dtype=float))), nan=np.inf)
        ok &= np.all(d <= np.asarray(self.axis_lim[i]), axis=-1)
        return np.asarray(ok, dtype=bool)


def target_rules(task: Task, s: FloatArray, cfx: int, phi_ref: FloatArray,
                 baselines: dict[str, Any] | None = None, margin: float = VERIFY_MARGIN
                 ) -> TargetRules:
    """The :class:`TargetRules` at targets s[N, 5] (m, rad) of a path on IK branch ``cfx``
    with the reference ``phi_ref[N]`` (rad) and ``baselines`` (name ->
    :class:`rapidgen.fit.baselines.Baseline` at the same targets). Raises
    :class:`UserError` when the reference itself puts an axis within ``margin`` (rad) of its
    range end at a target."""
    from rapidgen.fit.baselines import best_feasible

    s = np.asarray(s, dtype=float)
    n = s.shape[0]
    q_ref = task.ik(s, np.asarray(phi_ref, dtype=float), cfx)
    ref_ok = within_limits(task.robot, q_ref, margin)
    if not np.all(ref_ok):
        k = int(np.argmin(ref_ok))
        raise UserError(f"path target {k + 1}: even the path-level reference puts an axis "
                        f"within {math.degrees(margin):g} deg of its range end on branch "
                        f"cfx={cfx}; the path is not paintable on the model's branch")
    ds = np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1)
    best = best_feasible(baselines) if baselines else None
    rate_ref = path_step_rate(q_ref, ds) if n > 1 else np.zeros(0)
    cap: float | None
    if best is not None and np.all(np.isfinite(best.q)) and n > 1:
        cap = float(np.max(path_step_rate(best.q, ds)))
    else:
        cap = float(np.max(rate_ref)) if n > 1 else None
    lim = (np.maximum(cap, rate_ref) if cap is not None else np.full(max(n - 1, 0), np.inf))
    base_q = best.q if best is not None and np.all(np.isfinite(best.q)) else None
    # No feasible baseline, no speed to hold against: the rule is off (as in the reference).
    axis_lim = np.full((max(n - 1, 0), 6), np.inf)
    if n > 1 and base_q is not None:
        axis_lim = np.maximum(
            motion_allowance(task, s, ds / DEFAULT_PROGRAM_SPEED, base_q),
            np.abs(_joint_diff(np.diff(q_ref, axis=0))))
    # Relative slack for rounding only: the reference's own step is always allowed.
    return TargetRules(task=task, margin=margin, q_ref=q_ref, U_ref=task.manipulability(q_ref),
                       floors=[(b.U, b.feasible) for b in (baselines or {}).values()], ds=ds,
                       cap=cap, lim=lim * (1 + 1e-9), axis_lim=axis_lim * (1 + 1e-9) + 1e-12)


#: U of a target p(s) serves in a program at least this fraction of the reference's there
#: (above the fit's MIN_U_RATIO): the reference is within 1-2 % of the brute-force optimum at
#: its worst targets (2-deg grid, corner easing), so 5 % less there cost issue 20's worst
#: target figure (>= 0.97 of the optimum), e.g. panel 1009: reference 0.987, program 0.955.
SERVE_U_RATIO = 0.98


def serve_checks(rules: TargetRules, q: FloatArray, ks: IntArray | None = None
                 ) -> tuple[NDArray[np.bool_], NDArray[np.bool_], NDArray[np.bool_]]:
    """:meth:`TargetRules.checks` of joints q[len(ks), 6] (rad) at targets ``ks`` (all) with
    the U ratio held to :data:`SERVE_U_RATIO` of the reference: (in range, U ratio,
    baselines), each later one implying the earlier ones."""
    in_range, ratio_ok, base_ok = rules.checks(q, ks)
    k = slice(None) if ks is None else ks
    U = np.where(in_range, rules.task.manipulability(np.nan_to_num(q)), 0.0)
    ratio_ok = ratio_ok & (SERVE_U_RATIO * rules.U_ref[k] <= U)
    return in_range, ratio_ok, base_ok & ratio_ok


#: Largest error (rad) of a segment's p(s) at a target it serves when RAPID evaluates it in
#: single precision (num): the rounding of the sum (6e-8 of its sum of |coefficient x term|)
#: and of the inputs (each task variable 2^-23 of its magnitude, moved through p(s)). A piece
#: fitted to a few nearly collinear points can have huge cancelling coefficients (random panel
#: 25: 34,000 in a 4-term piece, the executed joints 1.6 deg off the checked ones).
MAX_SINGLE_ERROR = 1.0e-4


def single_error(terms: list[Any], norm: Any, coefs: FloatArray, s: FloatArray) -> FloatArray:
    """Per point of s[N, 5] (m, rad): a bound (rad) of how far p(s) = sum coefs * terms
    (normalisation ``norm``) in RAPID's single precision lies from its double-precision value
    (:data:`MAX_SINGLE_ERROR`)."""
    from rapidgen.fit.basis import design_matrix

    c = np.asarray(coefs, dtype=float)
    a = design_matrix(terms, norm.apply(s))
    p0 = a @ c
    err = (np.abs(a) @ np.abs(c)) * 2.0 ** -24
    mag = np.maximum(np.abs(s), np.abs(norm.center)[None, :])
    for j in range(5):
        sj = s.copy()
        sj[:, j] += mag[:, j] * 2.0 ** -23
        err += np.abs(design_matrix(terms, norm.apply(sj)) @ c - p0)
    return np.asarray(err, dtype=float)


def single_precision_error(model: Model, s: FloatArray, k: int) -> FloatArray:
    """:func:`single_error` of segment k of ``model`` at s[N, 5] (m, rad)."""
    sg = model.segments[k]
    return single_error(sg.terms, sg.normalisation, sg.coefs,
                        model._in_turn(np.asarray(s, dtype=float)))


def single_precision_safe(model: Model, s: FloatArray, k: int) -> NDArray[np.bool_]:
    """Per target of s[N, 5]: whether segment k's p(s) is within :data:`MAX_SINGLE_ERROR`
    of itself when RAPID evaluates it in single precision."""
    return np.asarray(single_precision_error(model, s, k) <= MAX_SINGLE_ERROR, dtype=bool)


def choose_program(model: Model, task: Task, s: FloatArray, cfx: int, phi_ref: FloatArray,
                   baselines: dict[str, Any] | None = None, margin: float = VERIFY_MARGIN
                   ) -> ProgramChoice:
    """How a program serves the targets s[N, 5] (m, rad) of a path on IK branch ``cfx``:
    with one of the model's segments where it is good enough, else with the path-level
    reference ``phi_ref[N]`` (rad, on the same branch) baked in.

    A segment serves a target only when its phi there keeps every axis ``margin`` (rad)
    inside its range, lies in the segment's domain, reaches at least :data:`SERVE_U_RATIO`
    of the reference's U, and is not more than :data:`BELOW_TOL` below any baseline of
    ``baselines`` (name -> :class:`rapidgen.fit.baselines.Baseline` at the same targets)
    where the reference is not. Between neighbouring targets the joint motion per metre of
    path stays within the best feasible baseline's peak (or the reference's own peak when no
    baseline is feasible), except where the reference's own step is larger (there up to it)
    (:func:`target_rules`). At every inner target the corner, as the controller blends it
    (z10 at :data:`CORNER_SPEED`, the speed the reference's corners are eased for), keeps
    every axis within the acceleration the controller plans with, or within the reference's
    own corner there (:func:`corner_limits`): a change of segment or to the baked reference
    is a kink in joint space, and those kinks were where fitted programs slowed down (issue
    20). Of the assignments that keep all this, a dynamic programme over pairs of
    neighbouring options picks the one that bakes fewest targets, then changes segment
    least, then stays closest to the reference; the reference everywhere always keeps it,
    so a choice always exists. Raises
    :class:`UserError` when the reference itself puts an axis within ``margin`` of its range
    end at a target.
    """
    s = np.asarray(s, dtype=float)
    n = s.shape[0]
    phi_ref = np.asarray(phi_ref, dtype=float)
    rules = target_rules(task, s, cfx, phi_ref, baselines, margin)
    K = len(model.segments)
    G = K + 1  # the options: K segments, then the reference baked in
    phi_opt = np.zeros((G, n))
    q_opt = np.zeros((G, n, 6))
    ok = np.zeros((G, n), dtype=bool)
    bad_margin = np.ones(n, dtype=bool)
    bad_ratio = np.ones(n, dtype=bool)
    bad_base = np.ones(n, dtype=bool)
    for k in range(K):
        phi = phi_ref + _wrap(-model.p_segment(s, k) - phi_ref)
        q = task.ik(s, phi, cfx)
        in_range, ratio_ok, base_ok = serve_checks(rules, q)
        in_range &= model.in_segment(s, k, tol=1e-6) & single_precision_safe(model, s, k)
        ok[k] = in_range & ratio_ok & base_ok
        bad_margin &= ~in_range
        bad_ratio &= ~(in_range & ratio_ok)
        bad_base &= ~ok[k]
        phi_opt[k], q_opt[k] = phi, q
    phi_opt[K], q_opt[K], ok[K] = phi_ref, rules.q_ref, True
    served = ok[:K].any(axis=0)
    why = {"axis margin, domain or single precision": int(np.sum(~served & bad_margin)),
           f"below {SERVE_U_RATIO:.0%} of the reference": int(np.sum(~served & ~bad_margin
                                                                      & bad_ratio)),
           "below a baseline": int(np.sum(~served & ~bad_ratio & bad_base))}

    dist = np.abs(_wrap(phi_opt - phi_ref[None, :])) / REF_SCALE
    cost = np.where(ok, dist ** 2, np.inf)
    cost[K] = BAKED_COST
    pick = _choose_route(cost, q_opt, rules, s, corner_limits(task, s, rules.q_ref))
    rows = np.arange(n)
    pick = _moves_baked(task, s, cfx, phi_opt, pick, K)
    seg = np.where(pick == K, BAKED, pick).astype(np.int64)
    q_pick = q_opt[pick, rows]
    return ProgramChoice(seg=seg, phi=phi_opt[pick, rows], q=q_pick,
                         U=task.manipulability(q_pick), cfx=int(cfx), baked_why=why,
                         qdot_cap=rules.cap)


def _moves_baked(task: Task, s: FloatArray, cfx: int, phi_opt: FloatArray,
                 pick: NDArray[np.int64], baked: int) -> NDArray[np.int64]:
    """``pick[N]`` (options of ``phi_opt[G, N]``, rad; ``baked`` the reference's) with the
    reference baked in at both ends of every linear move that leaves the axis ranges on the way
    as the controller runs it (:func:`rapidgen.robot.configurations.moves_leaving_range`), until
    none does: the check ``generate`` refuses a program by. With the reference everywhere the
    moves are the reference's own, which ``rapidgen fit`` has checked."""
    from rapidgen.robot.configurations import moves_leaving_range, nearest_configurations

    pick = np.asarray(pick, dtype=np.int64).copy()
    rows = np.arange(s.shape[0])
    for _ in range(s.shape[0]):
        T = task.pose(s, phi_opt[pick, rows])
        try:
            q = nearest_configurations(task.robot, T, task.tool_T, cfx, "refuse").q
        except UserError:
            return pick   # generate names that target; fit refuses the path
        bad = np.flatnonzero(moves_leaving_range(task.robot, T, task.tool_T, q))
        bad = bad[(pick[bad] != baked) | (pick[bad + 1] != baked)]
        if bad.size == 0:
            return pick
        pick[bad] = baked
        pick[bad + 1] = baked
    return pick


#: The TCP speed (m/s) at which a program's corners are held to the controller's
#: accelerations: the one the reference's corners are eased for (twice the programmed speed,
#: rapidgen.fit.reference.ease_corners), so that the program keeps the reference's corners.
CORNER_SPEED = DEFAULT_PROGRAM_SPEED * EASE_SPEED_FACTOR


def corner_load(task: Task, s: FloatArray, qa: FloatArray, qb: FloatArray, qc: FloatArray,
                i: int, speed: float = CORNER_SPEED) -> FloatArray:
    """The corner at target i of targets s[N, 5] (m, rad) passed with joints qa at i - 1, qb at
    i and qc at i + 1 (rad, [..., 6], broadcast): the largest axis acceleration of the
    controller's z10 blend there (:func:`rapidgen.fit.reference.corner_accelerations`, at
    ``speed`` m/s) over that axis's limit (above 1: the controller slows down)."""
    ds = np.maximum(np.linalg.norm(s[i + 1, :3] - s[i, :3]), 1e-6)
    ds0 = np.maximum(np.linalg.norm(s[i, :3] - s[i - 1, :3]), 1e-6)
    v0 = _joint_diff(qb - qa) * (speed / ds0)
    v1 = _joint_diff(qc - qb) * (speed / ds)
    r = min(ZONE_RADIUS, 0.5 * min(float(ds0), float(ds)))
    window = max(2.0 * r / speed, 1e-6)
    acc_max = np.asarray(task.robot.qdd_max, dtype=float) * CONTROLLER_LIMIT_SHARE
    load = np.max(np.abs(v1 - v0) / (window * acc_max), axis=-1)
    return np.asarray(np.nan_to_num(load, nan=np.inf), dtype=float)


def run_corner_loads(task: Task, s: FloatArray, q: FloatArray, speed: float = CORNER_SPEED
                     ) -> FloatArray:
    """:func:`corner_load` at every inner target of a run of consecutive targets s[K, 5]
    (m, rad) passed with joints q[K, 6] (rad): [K - 2], the same arithmetic target by
    target."""
    if s.shape[0] < 3:
        return np.zeros(0)
    d = np.maximum(np.linalg.norm(np.diff(s[:, :3], axis=0), axis=1), 1e-6)
    ds0, ds = d[:-1], d[1:]
    dq = _joint_diff(np.diff(q, axis=0))
    v0 = dq[:-1] * (speed / ds0)[:, None]
    v1 = dq[1:] * (speed / ds)[:, None]
    r = np.minimum(ZONE_RADIUS, 0.5 * np.minimum(ds0, ds))
    window = np.maximum(2.0 * r / speed, 1e-6)
    acc_max = np.asarray(task.robot.qdd_max, dtype=float) * CONTROLLER_LIMIT_SHARE
    load = np.max(np.abs(v1 - v0) / (window[:, None] * acc_max), axis=-1)
    return np.asarray(np.nan_to_num(load, nan=np.inf), dtype=float)


def corner_limits(task: Task, s: FloatArray, q_ref: FloatArray) -> FloatArray:
    """Per target of s[N, 5]: the corner load (:func:`corner_load`) a program may have there,
    the controller's limit (1) or the reference's own corner where that is harder (the
    reference's easing could not soften it); inf at the first and last target."""
    n = s.shape[0]
    lim = np.full(n, np.inf)
    lim[1:-1] = np.maximum(1.0, run_corner_loads(task, s, q_ref))
    return lim * (1 + 1e-9)


def _ramp_ok(qa: FloatArray, qb: FloatArray, rules: TargetRules, i: int) -> NDArray[np.bool_]:
    """Whether the first or last step (i = 0 or N - 2) from joints qa to qb (rad, [..., 6])
    moves no axis further than the reference's step there: the controller accelerates from
    standstill and stops there along that step, each axis at |dq/ds| times the TCP's
    acceleration, so a larger step makes a longer ramp below the programmed speed."""
    ref = np.abs(_joint_diff(rules.q_ref[i + 1] - rules.q_ref[i]))
    d = np.abs(_joint_diff(qb - qa))
    return np.asarray(np.all(np.nan_to_num(d, nan=np.inf) <= ref * (1 + 1e-9) + 1e-12,
                             axis=-1), dtype=bool)


def _choose_route(cost: FloatArray, q_opt: FloatArray, rules: TargetRules, s: FloatArray,
                  corner_lim: FloatArray) -> IntArray:
    """The option per target (rows of cost[G, N]: segments, then the reference baked in) of
    least total cost plus SWITCH_COST per change, under the step rule between neighbours and
    the corner rule (:func:`corner_load` within ``corner_lim``) at every inner target and
    the ramp rule (:func:`_ramp_ok`) on the first and last step: a
    dynamic programme over pairs of neighbouring options (the corner needs three targets).
    The reference everywhere keeps both rules, so a route always exists."""
    n = cost.shape[1]
    opts = [np.flatnonzero(np.isfinite(cost[:, i])) for i in range(n)]
    task = rules.task
    if n == 1:
        return np.array([int(opts[0][np.argmin(cost[opts[0], 0])])], dtype=np.int64)
    # V[a, b]: best cost of a route ending with option opts[i-1][a] at i - 1, opts[i][b] at i.
    a0, b0 = opts[0], opts[1]
    step = rules.steps_ok(q_opt[a0, 0][:, None, :], q_opt[b0, 1][None, :, :], 0)
    step &= _ramp_ok(q_opt[a0, 0][:, None, :], q_opt[b0, 1][None, :, :], rules, 0)
    V = np.where(step, cost[a0, 0][:, None] + cost[b0, 1][None, :]
                 + SWITCH_COST * (a0[:, None] != b0[None, :]), np.inf)
    backs: list[IntArray] = []
    for i in range(1, n - 1):
        A, B, C = opts[i - 1], opts[i], opts[i + 1]
        step = rules.steps_ok(q_opt[B, i][:, None, :], q_opt[C, i + 1][None, :, :], i)  # [B, C]
        if i + 1 == n - 1:
            step &= _ramp_ok(q_opt[B, i][:, None, :], q_opt[C, i + 1][None, :, :], rules, i)
        load = corner_load(task, s, q_opt[A, i - 1][:, None, None, :],
                           q_opt[B, i][None, :, None, :], q_opt[C, i + 1][None, None, :, :], i)
        allow = step[None, :, :] & (load <= corner_lim[i])                          # [A, B, C]
        cand = np.where(allow, V[:, :, None], np.inf)
        k = np.argmin(cand, axis=0)                                                  # [B, C]
        best = np.take_along_axis(cand, k[None], axis=0)[0]
        V = best + cost[C, i + 1][None, :] + SWITCH_COST * (B[:, None] != C[None, :])
        backs.append(k)
    flat = int(np.argmin(V))
    b, c = divmod(flat, V.shape[1])
    assert math.isfinite(float(V[b, c])), "the reference everywhere is always a route"
    idx = np.zeros(n, dtype=np.int64)
    idx[n - 1], idx[n - 2] = c, b
    for i in range(n - 2, 0, -1):
        a = int(backs[i - 1][idx[i], idx[i + 1]])
        idx[i - 1] = a
    return np.array([int(opts[i][idx[i]]) for i in range(n)], dtype=np.int64)


def _wrap(a: FloatArray) -> FloatArray:
    return np.asarray(np.remainder(a + np.pi, 2 * np.pi) - np.pi, dtype=float)
