"""The three honest baselines a fitted program is compared with (DESIGN.md, second round).

- ``phi0``: phi = 0, the third ZYZ angle of the TCP frame in the task frame set to zero at every
  target (the paper's choice: the gun's x axis kept in a fixed plane);
- ``own``: the path's own orientations as given (a CSV's quaternions, a module's robtargets);
- ``const``: the best constant phi: one rotation on one branch, feasible at every target, with
  the largest worst-target U (what a careful programmer would pick by hand). Searched on a
  1 deg grid of phi and every IK branch.

Each baseline runs on its own best IK branch, as a real program would: among the branches on
which it is feasible at every target, the one with the largest worst-target U; when it is
feasible on none, the branch reaching the most targets (then it is reported infeasible, with
the first target and axis that stop it).

Units: s (m, rad), phi (rad), q (rad, ABB joint convention), U (m^3, |det J|), joint speeds
rad/s; :func:`joint_targets` returns degrees for the RAPID boundary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rapidgen.fit.task import Task

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

NAMES = ("phi0", "own", "const")
LABELS = {"phi0": "phi = 0", "own": "path's own orientation", "const": "best constant phi"}
AXIS_NAMES = ("axis 1", "axis 2", "axis 3", "axis 4", "axis 5", "axis 6")
#: Grid of the constant-phi search (rad).
CONST_GRID = 360


@dataclass
class Baseline:
    """One baseline along a path's targets.

    ``phi[N]`` (rad, task frame), ``q[N, 6]`` (rad; NaN where the pose is unreachable on the
    branch), ``U[N]`` (0 where infeasible), ``feasible[N]`` (reached with every axis in range),
    ``cfx`` its branch; ``first_bad`` the first infeasible target (-1: none) and ``bad_axis``
    the axis out of range there (None: the branch does not reach the pose at all).
    """

    name: str
    label: str
    cfx: int
    phi: FloatArray
    q: FloatArray
    U: FloatArray
    feasible: BoolArray
    first_bad: int
    bad_axis: int | None

    @property
    def all_feasible(self) -> bool:
        return bool(np.all(self.feasible))

    @property
    def worst(self) -> int:
        """The target with the lowest U (infeasible targets count as U = 0)."""
        return int(np.argmin(np.where(self.feasible, self.U, 0.0)))

    def why_infeasible(self, target_names: list[str] | None = None) -> str:
        """'' when feasible, else a sentence naming the first target and axis."""
        if self.first_bad < 0:
            return ""
        k = self.first_bad
        name = (target_names[k] if target_names and k < len(target_names)
                else f"target {k + 1}")
        what = ("is out of reach" if self.bad_axis is None
                else f"puts {AXIS_NAMES[self.bad_axis]} out of range")
        return (f"infeasible at {int(np.sum(~self.feasible))} of {self.feasible.size} targets; "
                f"first at {name}, where it {what}")


def _evaluate(task: Task, s: FloatArray, phi: FloatArray) -> tuple[FloatArray, FloatArray,
                                                                    BoolArray]:
    """(q[8, N, 6], U[8, N], feasible[8, N]) of phi[N] at s[N, 5] on every branch."""
    q = np.stack([task.ik(s, phi, c) for c in range(8)])
    ok = task.within_limits(q)
    U = np.where(ok, task.manipulability(np.nan_to_num(q)), 0.0)
    return q, U, ok


def _pick(q: FloatArray, U: FloatArray, ok: BoolArray) -> int:
    """The best branch: feasible everywhere with the largest worst U, else the most feasible."""
    every = ok.all(axis=1)
    if np.any(every):
        worst = np.where(every, U.min(axis=1), -np.inf)
        return int(np.argmax(worst))
    count = ok.sum(axis=1)
    return int(np.lexsort((-np.where(ok, U, 0).min(axis=1), -count))[0])


def _baseline(name: str, task: Task, s: FloatArray, phi: FloatArray, q8: FloatArray,
              U8: FloatArray, ok8: BoolArray) -> Baseline:
    b = _pick(q8, U8, ok8)
    q, U, ok = q8[b], U8[b], ok8[b]
    first = int(np.argmin(ok)) if not np.all(ok) else -1
    axis: int | None = None
    if first >= 0 and np.all(np.isfinite(q[first])):
        r = task.robot
        excess = np.maximum(r.q_min - q[first], q[first] - r.q_max)
        axis = int(np.argmax(excess))
    return Baseline(name=name, label=LABELS[name], cfx=b, phi=np.asarray(phi, dtype=float),
                    q=q, U=U, feasible=ok, first_bad=first, bad_axis=axis)


def best_constant_phi(task: Task, s: FloatArray, n_grid: int = CONST_GRID,
                      chunk: int = 512) -> tuple[float, int, float]:
    """(phi, cfx, worst U) of the best constant phi (module docstring) on targets s[N, 5].

    Evaluated on a grid of ``n_grid`` phi; a phi feasible at every target always beats one
    that is not; among infeasible ones the one reaching most targets. worst U is 0 when none is
    feasible everywhere.
    """
    phis = -np.pi + 2 * np.pi * np.arange(n_grid) / n_grid
    worst = np.full((8, n_grid), np.inf)
    count = np.zeros((8, n_grid), dtype=np.int64)
    from rapidgen.fit.reference import _node_joints

    for a in range(0, s.shape[0], chunk):
        q = _node_joints(task, s[a:a + chunk], phis)  # [n, 8, G, 6]
        ok = task.within_limits(q)
        U = np.where(ok, task.manipulability(np.nan_to_num(q)), 0.0)
        worst = np.minimum(worst, U.min(axis=0))
        count += ok.sum(axis=0)
    n = s.shape[0]
    score = np.where(count == n, worst, -1.0 + count / max(n, 1) - 1.0)
    b, j = np.unravel_index(int(np.argmax(score)), score.shape)
    return float(phis[j]), int(b), float(max(worst[b, j], 0.0) if count[b, j] == n else 0.0)


def compute_baselines(task: Task, s: FloatArray, phi_own: FloatArray) -> dict[str, Baseline]:
    """The three baselines at targets s[N, 5] (m, rad) whose own rotation is phi_own[N] (rad)."""
    s = np.asarray(s, dtype=float)
    n = s.shape[0]
    out: dict[str, Baseline] = {}
    zero = np.zeros(n)
    out["phi0"] = _baseline("phi0", task, s, zero, *_evaluate(task, s, zero))
    own = np.asarray(phi_own, dtype=float)
    out["own"] = _baseline("own", task, s, own, *_evaluate(task, s, own))
    c, cfx, _ = best_constant_phi(task, s)
    const = np.full(n, c)
    q8, U8, ok8 = _evaluate(task, s, const)
    bl = _baseline("const", task, s, const, q8, U8, ok8)
    if ok8[cfx].all() and bl.cfx != cfx:
        bl = _baseline("const", task, s, const, q8[[cfx]], U8[[cfx]], ok8[[cfx]])
        bl.cfx = cfx
    out["const"] = bl
    return out


def best_feasible(baselines: dict[str, Baseline]) -> Baseline | None:
    """The feasible baseline with the largest worst-target U (None when none is feasible)."""
    cands = [b for b in baselines.values() if b.all_feasible]
    if not cands:
        return None
    return max(cands, key=lambda b: float(b.U.min()))


def peak_joint_speed(q: FloatArray, dt: FloatArray) -> float:
    """Largest joint speed norm |dq/dt| (rad/s) between neighbours of q[N, 6] (dt[N-1] s);
    nan when a neighbour is infeasible (NaN)."""
    if q.shape[0] < 2:
        return 0.0
    d = np.diff(np.unwrap(q, axis=0), axis=0)
    v = np.linalg.norm(d, axis=1) / np.maximum(np.asarray(dt, dtype=float), 1e-9)
    return float(np.max(v)) if np.all(np.isfinite(v)) else math.nan


@dataclass
class Comparison:
    """A program's U against one baseline at the same targets (dimensionless figures).

    ``ratio_at_worst``: U_program / U_baseline at the baseline's worst target;
    ``below_share``: share of the targets (where both are feasible) at which the program's U
    is below the baseline's by more than ``tol``; ``min_ratio`` the lowest U ratio there.
    """

    name: str
    feasible: bool
    why: str
    ratio_at_worst: float | None
    below_share: float | None
    min_ratio: float | None


def compare(U_prog: FloatArray, feasible_prog: BoolArray, base: Baseline, tol: float = 0.0,
            target_names: list[str] | None = None) -> Comparison:
    """:class:`Comparison` of a program's U[N] (feasible[N]) with a baseline."""
    both = feasible_prog & base.feasible
    ratio_w: float | None = None
    below: float | None = None
    mn: float | None = None
    if np.any(both):
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(both, U_prog / np.where(base.U > 0, base.U, np.nan), np.nan)
        w = int(np.argmin(np.where(both, base.U, np.inf)))
        ratio_w = float(r[w])
        below = float(np.mean(r[both] < 1.0 - tol))
        mn = float(np.nanmin(r))
    return Comparison(name=base.name, feasible=base.all_feasible,
                      why=base.why_infeasible(target_names), ratio_at_worst=ratio_w,
                      below_share=below, min_ratio=mn)
