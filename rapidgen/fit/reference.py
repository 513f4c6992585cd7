"""The per-point reference phi*(s): the best rotation about the spray axis, by direct search.

For every task point s (m, rad) and one IK branch (confdata cfx), the criterion W = U * L (see
:mod:`rapidgen.fit.task`) is evaluated on a grid of phi in batch, and a local maximum refined by a
batched golden-section search. This is the "maximum achievable" curve of the paper's Fig. 8.

Along a self-motion W(phi) usually has two local maxima of similar height, and which is higher
swaps across the workspace (DESIGN.md, Hazards), so a "global argmax" is not a function one
can fit. :func:`follow_family` therefore follows *one* family of local maxima continuously
along a sequence of task points (a path): from the previous point's maximum it climbs the
current point's W(phi) uphill on the grid, so it stays in the same basin unless the family
vanishes (a fold, where the maximum merges with a minimum), which it reports as a jump.
:func:`choose_family` tries every branch and every local maximum at the path's first point
and keeps the family that runs through the whole path with the largest mean W.

Angles are unwrapped along the family: the returned phi is continuous, not wrapped to
(-pi, pi].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from rapidgen.fit.task import Task

FloatArray = NDArray[np.float64]

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0

#: A climb longer than this (rad) from the previous point's maximum counts as a family jump.
JUMP_LIMIT = math.radians(30.0)


def _wrap(a: FloatArray) -> FloatArray:
    return np.asarray(np.remainder(np.asarray(a) + np.pi, 2 * np.pi) - np.pi, dtype=float)


def phi_grid(n: int) -> FloatArray:
    """n equally spaced phi (rad) on [-pi, pi)."""
    return np.asarray(-np.pi + 2 * np.pi * np.arange(n) / n, dtype=float)


def grid_criterion(task: Task, s: FloatArray, cfx: int, n_grid: int = 360
                   ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(phis[G], W[N, G], U[N, G]) on a phi grid for task points s[N, 5] on branch cfx."""
    phis = phi_grid(n_grid)
    W, U, _ = task.criterion_at(np.asarray(s)[:, None, :], phis[None, :], cfx)
    return phis, W, U


def local_maxima(W: FloatArray, floor: float = 0.0) -> list[NDArray[np.int64]]:
    """Per row of W[N, G] (periodic in G): grid indices of strict local maxima above floor,
    highest first."""
    prev = np.roll(W, 1, axis=-1)
    nxt = np.roll(W, -1, axis=-1)
    is_max = (prev < W) & (nxt <= W) & (floor < W)
    out: list[NDArray[np.int64]] = []
    for i in range(W.shape[0]):
        idx = np.nonzero(is_max[i])[0]
        out.append(idx[np.argsort(-W[i, idx])].astype(np.int64))
    return out


def refine_maximum(task: Task, s: FloatArray, phi0: FloatArray, cfx: int,
                   half_width: float, iterations: int = 30) -> tuple[FloatArray, FloatArray]:
    """Golden-section search for the maximum of W(phi) in [phi0 - hw, phi0 + hw], batched.

    s[N, 5] (m, rad), phi0[N] (rad). Returns (phi[N], W[N]). 30 iterations shrink the bracket
    by 0.618^30 ~ 5e-7 of its width.
    """
    s = np.asarray(s, dtype=float)
    a = np.asarray(phi0, dtype=float) - half_width
    b = np.asarray(phi0, dtype=float) + half_width
    c = b - _GOLDEN * (b - a)
    d = a + _GOLDEN * (b - a)
    fc = task.criterion_at(s, c, cfx)[0]
    fd = task.criterion_at(s, d, cfx)[0]
    for _ in range(iterations):
        left = fc >= fd
        # Keep [a, d] where f(c) >= f(d), else [c, b].
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        new_c = b - _GOLDEN * (b - a)
        new_d = a + _GOLDEN * (b - a)
        c_next = np.where(left, new_c, d)
        d_next = np.where(left, c, new_d)
        f_eval = task.criterion_at(s, np.where(left, new_c, new_d), cfx)[0]
        fc, fd = np.where(left, f_eval, fd), np.where(left, fc, f_eval)
        c, d = c_next, d_next
    phi = (a + b) / 2
    return phi, task.criterion_at(s, phi, cfx)[0]


@dataclass
class Family:
    """One family of local maxima of W(phi) followed along a sequence of task points.

    ``phi`` (rad) is continuous (unwrapped); ``W`` the criterion with the limit factor, ``U``
    plain manipulability; ``q`` the configurations (rad). ``jumps`` lists the point indices
    where the family vanished and the continuation had to jump (empty for a clean family);
    ``lost`` those where no configuration of the branch is feasible at all.
    """

    cfx: int
    s: FloatArray
    phi: FloatArray
    W: FloatArray
    U: FloatArray
    q: FloatArray
    seed_index: int
    seed_phi: float
    seed_rank: int
    seed_count: int
    jumps: list[int] = field(default_factory=list)
    lost: list[int] = field(default_factory=list)

    @property
    def clean(self) -> bool:
        """True when the family runs through every point without a jump or a gap."""
        return not self.jumps and not self.lost

    def describe(self) -> str:
        """One sentence saying which local maximum is followed."""
        rank = ("the only" if self.seed_count == 1 else
                f"the {_ordinal(self.seed_rank + 1)} highest of {self.seed_count}")
        return (f"branch cfx={self.cfx}: the local maximum of U*L(phi) at phi = "
                f"{math.degrees(self.seed_phi):.1f} deg at path point {self.seed_index} "
                f"({rank} local maxima there), followed continuously along the path")


def _ordinal(k: int) -> str:
    return {1: "1st", 2: "2nd", 3: "3rd"}.get(k, f"{k}th")


def follow_family(task: Task, s: FloatArray, cfx: int, seed_index: int, seed_phi: float,
                  n_grid: int = 360, grids: tuple[FloatArray, FloatArray, FloatArray] | None = None,
                  seed_rank: int = 0, seed_count: int = 1, refine: bool = True) -> Family:
    """Follow the local maximum of W(phi) through ``seed_phi`` (rad) at point ``seed_index``
    forwards and backwards along the task points s[N, 5].

    At each next point the search starts at the grid node nearest the previous maximum and
    climbs uphill (periodic grid); a climb longer than ``JUMP_LIMIT`` or a start on an infeasible
    node (W = 0) is recorded as a jump. The grid maxima are then refined by golden section
    within one grid step.
    """
    s = np.asarray(s, dtype=float)
    phis, Wg, _ = grids if grids is not None else grid_criterion(task, s, cfx, n_grid)
    G = phis.size
    step = 2 * np.pi / G
    N = s.shape[0]
    idx = np.zeros(N, dtype=np.int64)
    turns = np.zeros(N, dtype=np.int64)  # whole turns accumulated, for unwrapping
    jumps: list[int] = []
    lost: list[int] = []

    def climb(i: int, start: int) -> tuple[int, int]:
        """(index of the maximum, signed grid steps climbed) from ``start`` on row i."""
        w = Wg[i]
        j = start
        moved = 0
        if w[j] <= 0.0:
            return j, G  # infeasible start: the family is lost here
        for _ in range(G):
            left, right = w[(j - 1) % G], w[(j + 1) % G]
            if right > w[j] and right >= left:
                j, moved = (j + 1) % G, moved + 1
            elif left > w[j]:
                j, moved = (j - 1) % G, moved - 1
            else:
                break
        return j, moved

    j0 = int(np.argmin(np.abs(_wrap(phis - seed_phi))))
    j0, _ = climb(seed_index, j0)
    idx[seed_index] = j0
    for order in (range(seed_index + 1, N), range(seed_index - 1, -1, -1)):
        prev = seed_index
        for i in order:
            j, moved = climb(i, int(idx[prev]))
            if not np.any(Wg[i] > 0):
                lost.append(i)
                j, moved = int(idx[prev]), 0
            elif moved == G or abs(moved) * step > JUMP_LIMIT:
                jumps.append(i)
                if moved == G:  # lost the basin: restart at the nearest feasible maximum
                    maxima = local_maxima(Wg[i:i + 1])[0]
                    d = np.abs(_wrap(phis[maxima] - phis[idx[prev]]))
                    j = int(maxima[np.argmin(d)]) if maxima.size else int(np.argmax(Wg[i]))
                    moved = int(np.round(_wrap(np.asarray(phis[j] - phis[idx[prev]])) / step))
            # Unwrap: the number of turns follows the signed path climbed on the grid.
            raw = phis[idx[prev]] + 2 * np.pi * turns[prev] + moved * step
            turns[i] = int(np.round((raw - phis[j]) / (2 * np.pi)))
            idx[i] = j
            prev = i
    phi = phis[idx] + 2 * np.pi * turns
    if refine:
        phi_r, W = refine_maximum(task, s, phi, cfx, half_width=step)
        # Golden section on a flat-zero bracket (infeasible) stays where it was.
        phi = np.where(W > 0, phi_r, phi)
    W, U, q = task.criterion_at(s, phi, cfx)
    return Family(cfx=cfx, s=s, phi=phi, W=W, U=U, q=q, seed_index=seed_index,
                  seed_phi=float(_wrap(np.asarray(phis[j0]))), seed_rank=seed_rank,
                  seed_count=seed_count, jumps=sorted(jumps), lost=sorted(lost))


def choose_family(task: Task, s: FloatArray, n_grid: int = 180,
                  branches: tuple[int, ...] = tuple(range(8)), source: str | None = None
                  ) -> Family:
    """The family to fit: over every branch and every local maximum at the first point the
    branch reaches, the one that reaches the most points, then has the fewest jumps, then the
    largest mean W (ties: lower cfx).

    The search uses a coarse grid (``n_grid``, default 2 deg); the caller refines the chosen
    family on a finer grid with :func:`follow_family`. Raises a UserError (naming ``source``)
    when no point is reachable within the axis ranges on any branch.
    """
    s = np.asarray(s, dtype=float)
    best: Family | None = None
    best_key: tuple[int, int, float] | None = None
    for cfx in branches:
        grids = grid_criterion(task, s, cfx, n_grid)
        reach = np.nonzero(np.any(grids[1] > 0, axis=1))[0]
        if reach.size == 0:
            continue
        first = int(reach[0])
        maxima = local_maxima(grids[1][first:first + 1])[0]
        for rank, j in enumerate(maxima):
            fam = follow_family(task, s, cfx, first, float(grids[0][j]), grids=grids,
                                seed_rank=rank, seed_count=int(maxima.size), refine=False)
            key = (-len(fam.lost), -len(fam.jumps), float(np.mean(fam.W)))
            if best_key is None or key > best_key:
                best, best_key = fam, key
    if best is None:
        from rapidgen.errors import SourcePos, UserError
        raise UserError("no pose of the path is reachable within the axis ranges on any IK "
                        "branch with this tool (path files are in mm)",
                        SourcePos(file=source) if source else None)
    return best


def densify(s: FloatArray, factor: int) -> FloatArray:
    """Linear interpolation of task points s[N, 5] with ``factor - 1`` points between each pair
    (angles are not wrapped: consecutive path points are close). Point k*factor is s[k]."""
    s = np.asarray(s, dtype=float)
    if factor <= 1 or s.shape[0] < 2:
        return s
    t = np.arange((s.shape[0] - 1) * factor + 1) / factor
    k = np.minimum(np.floor(t).astype(int), s.shape[0] - 2)
    f = (t - k)[:, None]
    return np.asarray(s[k] * (1 - f) + s[k + 1] * f, dtype=float)


def track_phi(task: Task, s: FloatArray, phi_start: FloatArray, cfx: int,
              half_width: float = math.radians(20.0)) -> tuple[FloatArray, FloatArray]:
    """The nearby local maximum of W(phi) from a guess phi_start[N] (rad) at each s[N, 5]:
    a coarse scan over +-half_width, then golden section. Returns (phi, W)."""
    s = np.asarray(s, dtype=float)
    offs = np.linspace(-half_width, half_width, 41)
    cand = np.asarray(phi_start, dtype=float)[:, None] + offs[None, :]
    W = task.criterion_at(s[:, None, :], cand, cfx)[0]
    j = np.argmax(W, axis=1)
    phi0 = np.take_along_axis(cand, j[:, None], axis=1)[:, 0]
    return refine_maximum(task, s, phi0, cfx, half_width=offs[1] - offs[0])
