"""Which segment of a model's p(s) each target of a path uses.

A model fitted on a path whose reference one p(s) could not follow holds several segments,
each valid on its own domain box; the boxes overlap. For a path given to ``generate`` (the
fitted one or another), the segment of every target is chosen offline by a small ladder graph
(:mod:`rapidgen.fit.ladder`) over the segments: node cost -log W of the segment's phi at the
target (excluded outside the segment's domain or where an axis comes within the verification
margin of its range end), and a cost for every change of segment, so that the program changes
segment only where it must. One-segment models give segment 0 everywhere.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from rapidgen.errors import UserError
from rapidgen.fit import ladder
from rapidgen.fit.modelfile import Model
from rapidgen.fit.task import Task
from rapidgen.robot.kinematics import within_limits

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: Cost of a change of segment between neighbouring targets (in units of -log W).
SWITCH_COST = 2.0
#: The margin (rad) every axis keeps from its range end in a verified program.
VERIFY_MARGIN = math.radians(0.5)


def segment_phi(model: Model, s: FloatArray, seg: IntArray) -> FloatArray:
    """phi = -p(s) (rad) at s[N, 5] with segment seg[N]."""
    return -model.p_segment(s, seg)


def choose_segments(model: Model, task: Task, s: FloatArray, cfx: int,
                    margin: float = VERIFY_MARGIN) -> tuple[IntArray, NDArray[np.bool_]]:
    """(seg[N], usable[N]): the segment of each target s[N, 5] (m, rad) and whether that
    segment's phi keeps every axis within ``margin`` of its range on branch ``cfx``.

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
