"""Fit phi = -p(s) to a path: sample optimal configurations along it and fit p by least squares.

Pipeline (:func:`fit_model`, also used by the demo and the quality benchmark):

1. the path's TCP poses give the task points s (a task frame is chosen if the spray axis comes
   near straight up or down, see :func:`rapidgen.fit.task.choose_task_frame`);
2. :func:`rapidgen.fit.reference.choose_family` picks the IK branch and the family of maxima of
   W(phi) = U * L that runs through the whole path with the largest mean W; the family is
   followed on a densified path for the reference phi*(s) and the seeds;
3. hit-and-run (:mod:`rapidgen.fit.sampling`) draws ``samples`` configurations on that family in
   the task box (the path's s range plus a margin);
4. :func:`rapidgen.fit.fitting.fit_p` fits p with term selection and reports held-out errors;
5. along the path the fit is compared with phi* (same family) and with phi = 0.

Units: CLI values about poses are mm and deg as everywhere at the RAPID boundary; inside, m and
rad.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rapidgen.errors import SourcePos, UserError
from rapidgen.fit import reference, sampling
from rapidgen.fit.fitting import (
    DEFAULT_MAX_TERMS,
    DEFAULT_TARGET_RMS_DEG,
    FitResult,
    curvature_weights,
    fit_p,
)
from rapidgen.fit.modelfile import Model
from rapidgen.fit.task import DEFAULT_LIMIT_MARGIN, Task, check_tool_redundancy, choose_task_frame
from rapidgen.paths.taskpath import TaskPath
from rapidgen.robot.rotations import quaternion_from_matrix
from rapidgen.robot.spec import Robot
from rapidgen.robot.tooldata import ToolData

FloatArray = NDArray[np.float64]

#: Task points per path segment used for the reference and as seeds of the chains.
DENSIFY = 4
DEFAULT_SAMPLES = 5000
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


@dataclass
class PathComparison:
    """Along the path: the fit against the family's maximum phi* and against phi = 0.

    ``u_ratio`` = U(phi_fit) / U(phi*) and ``w_ratio`` = W(phi_fit) / W(phi*) per path point
    (NaN where the fit's pose is infeasible); ``u0_ratio`` = U(phi_fit) / U(0), NaN where
    phi = 0 is infeasible (``phi0_feasible`` False). ``fit_feasible``: every axis in range.
    """

    phi_star: FloatArray
    phi_fit: FloatArray
    U_star: FloatArray
    U_fit: FloatArray
    U_0: FloatArray
    W_star: FloatArray
    W_fit: FloatArray
    fit_feasible: NDArray[np.bool_]
    phi0_feasible: NDArray[np.bool_]

    @property
    def u_ratio(self) -> FloatArray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.asarray(np.where(self.fit_feasible, self.U_fit / self.U_star, np.nan))

    @property
    def w_ratio(self) -> FloatArray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.asarray(np.where(self.fit_feasible, self.W_fit / self.W_star, np.nan))

    def summary(self) -> dict[str, Any]:
        """The figures the fit reports and stores (ratios dimensionless, angles deg)."""
        ur = self.u_ratio
        wr = self.w_ratio
        both = self.fit_feasible & self.phi0_feasible
        out: dict[str, Any] = {
            "points": int(self.phi_fit.size),
            "fit_infeasible_points": int(np.sum(~self.fit_feasible)),
            "u_ratio_mean": _nanstat(np.nanmean, ur),
            "u_ratio_min": _nanstat(np.nanmin, ur),
            "w_ratio_mean": _nanstat(np.nanmean, wr),
            "w_ratio_min": _nanstat(np.nanmin, wr),
            "phi_rms_deg": math.degrees(float(np.sqrt(np.mean(
                _wrap(self.phi_fit - self.phi_star) ** 2)))),
            "phi0_infeasible_points": int(np.sum(~self.phi0_feasible)),
        }
        if np.any(both):
            g = np.where(both, self.U_fit / np.where(self.U_0 > 0, self.U_0, np.nan), np.nan)
            worst = int(np.nanargmin(np.where(both, self.U_0, np.nan)))
            out["u_fit_over_u0_at_worst_phi0_point"] = float(g[worst])
            out["worst_phi0_point"] = worst
            out["u_fit_over_u0_max"] = float(np.nanmax(g))
            # Below 1 where the followed family is lower than phi = 0's configuration: the
            # other family of maxima is the higher one there (DESIGN.md, Hazards).
            out["u_fit_over_u0_min"] = float(np.nanmin(g))
        else:
            out["u_fit_over_u0_at_worst_phi0_point"] = None
            out["worst_phi0_point"] = None
            out["u_fit_over_u0_max"] = None
            out["u_fit_over_u0_min"] = None
        return out


def _nanstat(f: Any, a: FloatArray) -> float | None:
    return float(f(a)) if np.any(np.isfinite(a)) else None


def _wrap(a: FloatArray) -> FloatArray:
    return np.asarray(np.remainder(a + np.pi, 2 * np.pi) - np.pi, dtype=float)


@dataclass
class FitOutcome:
    """Everything :func:`fit_model` produced: the model and what was measured on the way."""

    model: Model
    fit: FitResult
    samples: sampling.SampleSet
    family: reference.Family
    comparison: PathComparison
    task: Task
    timings: dict[str, float] = field(default_factory=dict)


def compare_on_path(task: Task, s: FloatArray, phi_star: FloatArray, phi_fit: FloatArray,
                    cfx: int) -> PathComparison:
    """Evaluate phi*, the fit and phi = 0 at the path's task points s[N, 5] (m, rad)."""
    W_s, U_s, _ = task.criterion_at(s, phi_star, cfx)
    W_f, U_f, q_f = task.criterion_at(s, phi_fit, cfx)
    _, U_0, q_0 = task.criterion_at(s, np.zeros(s.shape[0]), cfx)
    return PathComparison(phi_star=phi_star, phi_fit=phi_fit, U_star=U_s, U_fit=U_f, U_0=U_0,
                          W_star=W_s, W_fit=W_f, fit_feasible=task.within_limits(q_f),
                          phi0_feasible=task.within_limits(q_0))


def _check_reachable(task: Task, path: TaskPath, fam: reference.Family) -> None:
    """A UserError naming the first pose the chosen branch cannot reach, if any."""
    if fam.lost:
        i = fam.lost[0]
        where = (f"robtarget {path.target_names[i]}" if i < len(path.target_names)
                 else f"pose {i + 1}")
        raise UserError(
            f"{where} of the path ({len(fam.lost)} of {len(path)} poses in all) is not "
            f"reachable within the axis ranges on IK branch cfx={fam.cfx}, the branch on which "
            "the rest of the path is best; move the part or the path into the robot's reach",
            SourcePos(file=path.source) if path.source not in (None, "built-in") else None)


def fit_model(path: TaskPath, tool: ToolData, robot: Robot, robot_file: str = "irb140",
              samples: int = DEFAULT_SAMPLES, seed: int | None = 1, terms: int | None = None,
              rms_deg: float | None = None, steps: int = DEFAULT_STEPS, mu: float = DEFAULT_MU,
              limit_margin: float = DEFAULT_LIMIT_MARGIN, progress: bool | None = None,
              max_degree: int = DEFAULT_MAX_DEGREE, fourier_order: int = 2,
              weighting: str = "none"
              ) -> FitOutcome:
    """Run the whole fit (module docstring) and return the model with its measurements."""
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    if not tool.robhold:
        raise UserError("the tooldata has robhold FALSE (a stationary tool); rapidgen fits a "
                        "robot-held spray gun")
    check_tool_redundancy(tool.tframe, "tooldata")
    if len(path) < 2:
        raise UserError("the path needs at least 2 poses to define a domain")
    T = path.matrices()
    task_R = choose_task_frame(T[:, :3, :3])
    task = Task(robot=robot, tool_T=tool.tframe, task_R=task_R, limit_margin=limit_margin)
    s_path, _ = task.task_of_pose(T)
    s_path[:, 3] = np.unwrap(s_path[:, 3])

    source = path.source if path.source not in (None, "built-in") else None
    coarse = reference.choose_family(task, s_path, source=source)
    _check_reachable(task, path, coarse)
    s_dense = reference.densify(s_path, DENSIFY)
    fam = reference.follow_family(task, s_dense, coarse.cfx, coarse.seed_index * DENSIFY,
                                  coarse.seed_phi, n_grid=360, seed_rank=coarse.seed_rank,
                                  seed_count=coarse.seed_count)
    timings["reference_s"] = time.perf_counter() - t0

    lo, hi = sampling.task_box(s_path)
    ok = fam.W > 0
    if not np.any(ok):
        raise UserError("empty domain: no configuration of the chosen branch is inside the "
                        "axis ranges along the path", SourcePos(file=source) if source else None)
    rng = np.random.default_rng(seed)
    t1 = time.perf_counter()
    ss = sampling.hit_and_run(task, fam.q[ok], fam.phi[ok], fam.cfx, lo, hi, n_samples=samples,
                              steps=steps, mu=mu, rng=rng, progress=progress)
    timings["sampling_s"] = time.perf_counter() - t1
    spread = ss.spread()
    if spread["stuck_fraction"] > 0.5:
        raise UserError(
            f"empty domain: {100 * spread['stuck_fraction']:.0f}% of the hit-and-run chains "
            "never left their seed (every move left the axis ranges, the branch or the task "
            "box); the path sits where the optimal set D has no room")

    t2 = time.perf_counter()
    cfx = fam.cfx

    def loss(idx: NDArray[np.int64], phi_: FloatArray) -> FloatArray:
        """1 - W(phi_fit) / W(phi_sample) at samples idx: the criterion lost to the fit."""
        W_fit = task.criterion_at(ss.s[idx], phi_, cfx)[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.asarray(np.clip(1.0 - W_fit / ss.W[idx], 0.0, 1.0), dtype=float)

    if weighting not in WEIGHTINGS:
        raise UserError(f"unknown weighting {weighting!r} (one of {', '.join(WEIGHTINGS)})")
    weights = (curvature_weights(ss.curvature, len(ss)) if weighting == "curvature" else None)
    fr = fit_p(ss.s, ss.phi, lo, hi, weights=weights, terms=terms, rms_deg=rms_deg,
               max_terms=DEFAULT_MAX_TERMS, rng=np.random.default_rng(rng.integers(2**32)),
               max_degree=max_degree, fourier_order=fourier_order,
               loss=loss if weighting == "loss" else None,
               loss_iterations=LOSS_ITERATIONS if weighting == "loss" else 0)
    timings["fit_s"] = time.perf_counter() - t2
    # Held-out samples: what the fit loses in U and W against each sample's own optimum.
    ti = fr.test_index
    held: dict[str, Any] = {}
    if ti.size:
        phi_t = ss.phi[ti] + _wrap(fr.phi(ss.s[ti]) - ss.phi[ti])
        W_t, U_t, q_t = task.criterion_at(ss.s[ti], phi_t, cfx)
        ok_t = task.within_limits(q_t)
        with np.errstate(divide="ignore", invalid="ignore"):
            ur_t = np.where(ok_t, U_t / ss.U[ti], 0.0)
            wr_t = np.where(ok_t, W_t / ss.W[ti], 0.0)
        held = {"u_ratio_mean": float(np.mean(ur_t)), "u_ratio_p05": float(np.percentile(ur_t, 5)),
                "w_ratio_mean": float(np.mean(wr_t)), "w_ratio_p05": float(np.percentile(wr_t, 5)),
                "infeasible": int(np.sum(~ok_t))}

    idx = np.arange(len(path)) * DENSIFY
    phi_star = fam.phi[idx]
    phi_fit = fr.phi(s_path)
    # The fit's phi is an angle: bring it to phi*'s turn for the comparison figures.
    phi_fit_cmp = phi_star + _wrap(phi_fit - phi_star)
    cmp_ = compare_on_path(task, s_path, phi_star, phi_fit_cmp, fam.cfx)
    warnings = list(fr.warnings)
    if spread["stuck_fraction"] > 0.05:
        warnings.append(f"{100 * spread['stuck_fraction']:.1f}% of the hit-and-run chains never "
                        "left their seed")
    if fam.jumps:
        warnings.append(f"the family of maxima vanishes and is re-entered at {len(fam.jumps)} "
                        "points of the densified path (a fold of W(phi)); phi*(s) jumps there")
    csum = cmp_.summary()
    if csum["fit_infeasible_points"]:
        warnings.append(f"the fit's phi puts an axis out of range at "
                        f"{csum['fit_infeasible_points']} path points")
    # Between the path's poses too: the densified path, and how close the axes come to their
    # range ends under the fit.
    q_dense = task.ik(s_dense, fr.phi(s_dense), cfx)
    margin_dense = np.minimum(q_dense - robot.q_min, robot.q_max - q_dense)
    worst = np.nanmin(np.where(np.isfinite(margin_dense), margin_dense, -np.inf), axis=0)
    axis = int(np.argmin(worst))
    csum["min_axis_margin_deg"] = math.degrees(float(worst[axis]))
    csum["min_axis_margin_axis"] = axis + 1
    dense_bad = int(np.sum(~task.within_limits(q_dense)))
    if dense_bad and not csum["fit_infeasible_points"]:
        warnings.append(f"between the path's poses the fit's phi puts an axis out of range at "
                        f"{dense_bad} of {len(s_dense)} interpolated poses")

    conf0 = _conf(task, fam.q[0])
    family_desc = fam.describe()
    model = Model(
        robot_name=robot.name, robot_file=robot_file, tooldata=tool.text,
        task_quaternion=quaternion_from_matrix(task_R),
        branch={"cf1": conf0[0], "cf4": conf0[1], "cf6": conf0[2], "cfx": int(fam.cfx),
                "description": (f"IK branch cfx={fam.cfx} ({_cfx_words(fam.cfx)}); cf1, cf4, "
                                "cf6 are those of the first path pose and change along a path")},
        family={"description": family_desc, "seed_phi": fam.seed_phi,
                "seed_point": fam.seed_index, "seed_rank": fam.seed_rank,
                "maxima_at_seed": fam.seed_count},
        criterion={"name": "manipulability", "definition": "U*L, U = |det J|, L = smooth "
                   "axis-range factor (rapidgen.fit.task)", "limit_margin": float(limit_margin)},
        domain_min=lo, domain_max=hi, normalisation=fr.normalisation,
        terms=fr.terms, coefs=fr.coefs,
        errors={"rms_deg": fr.rms_deg, "max_deg": fr.max_deg, "held_out": fr.held_out,
                "fitted": fr.fitted, "weighted_rms_deg": fr.weighted_rms_deg,
                "train_rms_deg": fr.train_rms_deg, "target_rms_deg":
                rms_deg if rms_deg is not None else DEFAULT_TARGET_RMS_DEG,
                "multivalued_fraction": (fr.multivalued_fraction
                                         if math.isfinite(fr.multivalued_fraction) else None),
                "weighting": weighting,
                "held_out_ratios": held, "path": csum,
                "warnings": warnings},
        samples=len(ss), seed=seed,
        report={"path": {"name": path.name, "source": path.source, "poses": len(path)},
                "spread": spread, "steps": steps, "mu": mu, "timings_s": timings,
                "selection": fr.history, "normalisation": fr.normalisation_search},
    )
    timings["total_s"] = time.perf_counter() - t0
    return FitOutcome(model=model, fit=fr, samples=ss, family=fam, comparison=cmp_, task=task,
                      timings=timings)


def _conf(task: Task, q: FloatArray) -> list[int]:
    from rapidgen.robot.kinematics import confdata
    return [int(v) for v in confdata(task.robot, q)]


def _cfx_words(cfx: int) -> str:
    return ", ".join([
        "wrist centre behind axis 1" if cfx & 4 else "wrist centre in front of axis 1",
        "behind the lower arm" if cfx & 2 else "in front of the lower arm",
        "axis 5 negative" if cfx & 1 else "axis 5 positive"])


def format_report(out: FitOutcome, output: str | None = None) -> str:
    """A short plain-text report of a fit (deg, mm)."""
    m = out.model
    e = m.errors
    c = e["path"]
    sp = m.report["spread"]
    h = e.get("held_out_ratios") or {}
    lo, hi = m.domain_min, m.domain_max
    dom = ", ".join([f"{n} {1000 * a:.0f}..{1000 * b:.0f} mm" for n, a, b in
                     zip("xyz", lo[:3], hi[:3], strict=True)]
                    + [f"{n} {math.degrees(a):.1f}..{math.degrees(b):.1f} deg" for n, a, b in
                       zip(("psi", "theta"), lo[3:], hi[3:], strict=True)])

    def f(v: Any, fmt: str = ".3f") -> str:
        return "n/a" if v is None else format(v, fmt)

    lines = [
        f"rapidgen fit: {m.report['path']['name']} ({m.report['path']['poses']} poses), "
        f"{m.samples} samples, seed {m.seed}",
        f"  family     {m.family['description']}",
        f"  domain     {dom}",
        f"  spread     bins occupied {', '.join(f'{v:.0%}' for v in sp['bins_occupied'])}; "
        f"acceptance {sp['acceptance']:.0%}; chains stuck {sp['stuck_fraction']:.1%}",
        f"  terms      {len(m.terms)}: " + " + ".join(t.label() for t in m.terms[:6])
        + (" + ..." if len(m.terms) > 6 else ""),
        f"  held-out   RMS {e['rms_deg']:.2f} deg, max {e['max_deg']:.2f} deg on "
        f"{e['held_out']} samples (target {e['target_rms_deg']:g} deg)",
        f"  held-out   U(fit)/U(sample) mean {f(h.get('u_ratio_mean'))}, 5th percentile "
        f"{f(h.get('u_ratio_p05'))}",
        f"  path       U(fit)/U(phi*) mean {f(c['u_ratio_mean'])}, min {f(c['u_ratio_min'])}; "
        f"W ratio mean {f(c['w_ratio_mean'])}, min {f(c['w_ratio_min'])}; "
        f"phi error RMS {c['phi_rms_deg']:.2f} deg",
        f"  vs phi=0   phi = 0 infeasible at {c['phi0_infeasible_points']} of {c['points']} "
        f"poses; U(fit)/U(0) at the worst feasible phi=0 pose "
        f"{f(c['u_fit_over_u0_at_worst_phi0_point'], '.2f')}, over the feasible ones "
        f"{f(c.get('u_fit_over_u0_min'), '.2f')}..{f(c.get('u_fit_over_u0_max'), '.2f')}",
        f"  time       {out.timings.get('total_s', float('nan')):.1f} s",
    ]
    if output:
        lines.append(f"  wrote      {output}")
    return "\n".join(lines)
