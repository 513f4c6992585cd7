"""Shortest paths through a ladder graph: the exact dynamic programme behind the path reference.

A ladder graph has one column of G nodes per path point (a grid of the rotation phi about the
spray axis, optionally periodic) and edges only between neighbouring columns. Here an edge
goes from node j of column i to node j + offsets[k] of column i + 1, for a small set of integer
offsets (a *band*: each step is O(G * K), not O(G^2)). Each node has a cost (``inf`` where the
node is excluded) and each edge is allowed or not, column by column; the cheapest route through
all columns is found exactly by dynamic programming, for a batch of independent ladders at
once (one per IK branch).

The costs are dimensionless. Ties are broken deterministically: the smallest offset index
(``np.argmin``), and between equal totals the lowest node of the last column.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

#: ``edges(i)`` -> bool[B, G, K]: True where the edge into node jn of column i + 1 from node
#: jn - offsets[k] of column i is allowed (the "pull" form: indexed by the node reached); or
#: float[B, G, K]: the cost of that edge, added to its route (``inf``: not allowed).
EdgeFunction = Callable[[int], NDArray[np.generic]]


@dataclass
class LadderResult:
    """The cheapest route of every ladder of a batch.

    ``index[B, N]``: grid node of each column (0..G-1); ``steps[B, N]``: the signed offset
    taken into each column (0 for the first), so that a periodic route can be unwrapped as
    ``cumsum(steps)``; ``total[B]``: the route's cost (``inf`` when no route exists, and then
    ``index`` and ``steps`` of that ladder are meaningless); ``blocked[B]``: the first column
    no route reaches (-1 when a route exists).
    """

    index: IntArray
    steps: IntArray
    total: FloatArray
    blocked: IntArray


def band(half_width: int) -> IntArray:
    """Offsets -half_width..half_width, ordered 0, -1, 1, -2, 2, ... (ties prefer small moves)."""
    out = [0]
    for d in range(1, half_width + 1):
        out += [-d, d]
    return np.asarray(out, dtype=np.int64)


def solve(cost: FloatArray | Iterator[FloatArray], n_columns: int, offsets: IntArray,
          edges: EdgeFunction | None = None, periodic: bool = True,
          edge_cost: FloatArray | None = None, stop_blocked: bool = False) -> LadderResult:
    """Cheapest routes through a batch of ladders (module docstring).

    ``cost``: node costs, either an array [B, N, G] or an iterator yielding one column [B, G]
    at a time (so that a long path never holds all its nodes); ``n_columns`` = N. ``offsets``:
    the K allowed steps between columns (see :func:`band`). ``edges``: which edges are allowed
    (all, if None). ``periodic``: node indices wrap around (phi is an angle); otherwise a step
    off either end of a column is not allowed. ``edge_cost[K]``: a cost added for each step
    of that offset (default 0). ``stop_blocked``: stop at the first column no ladder reaches
    (every total ``inf``, ``blocked`` as without it; the columns after it are not read).
    """
    offsets = np.asarray(offsets, dtype=np.int64)
    cols: Iterator[FloatArray] = (iter(np.moveaxis(np.asarray(cost, dtype=float), 1, 0))
                                  if isinstance(cost, np.ndarray) else cost)
    first = np.asarray(next(cols), dtype=float)
    B, G = first.shape
    K = offsets.size
    jn = np.arange(G)
    src = jn[:, None] - offsets[None, :]  # [G, K] predecessor of node jn by offset k
    valid_src = np.ones((G, K), dtype=bool) if periodic else (src >= 0) & (src < G)
    src = np.mod(src, G)
    ecost = np.zeros(K) if edge_cost is None else np.asarray(edge_cost, dtype=float)
    back = np.zeros((n_columns, B, G), dtype=np.int16 if K < 32000 else np.int64)
    V = first.copy()
    blocked = np.full(B, -1, dtype=np.int64)
    blocked[~np.isfinite(V).any(axis=1)] = 0
    for i in range(1, n_columns):
        c = np.asarray(next(cols), dtype=float)
        cand = V[:, src] + ecost[None, None, :]  # [B, G, K]
        ok = valid_src[None, :, :]
        if edges is not None:
            e = edges(i - 1)
            if e.dtype == np.bool_:
                ok = ok & e
            else:
                cand = cand + e
        cand = np.where(ok, cand, np.inf)
        k = np.argmin(cand, axis=2)
        back[i] = k
        V = np.take_along_axis(cand, k[:, :, None], axis=2)[:, :, 0] + c
        newly = (blocked < 0) & ~np.isfinite(V).any(axis=1)
        blocked[newly] = i
        if stop_blocked and np.all(blocked >= 0):
            z = np.zeros((B, n_columns), dtype=np.int64)
            return LadderResult(index=z, steps=z.copy(), total=np.full(B, np.inf),
                                blocked=blocked)
    total = V.min(axis=1)
    index = np.zeros((B, n_columns), dtype=np.int64)
    steps = np.zeros((B, n_columns), dtype=np.int64)
    j = np.argmin(V, axis=1)
    rows = np.arange(B)
    for i in range(n_columns - 1, -1, -1):
        index[:, i] = j
        if i > 0:
            k = back[i][rows, j].astype(np.int64)
            steps[:, i] = offsets[k]
            j = src[j, k]
    return LadderResult(index=index, steps=steps, total=total, blocked=blocked)


def brute_force(cost: FloatArray, offsets: IntArray, allowed: BoolArray | None = None,
                periodic: bool = True) -> tuple[float, IntArray]:
    """The cheapest route of one small ladder cost[N, G] by enumerating every route (tests).

    ``allowed[N - 1, G, K]`` in the pull form of :func:`solve`. Returns (total, index[N]).
    """
    import itertools

    N, G = cost.shape
    best = (np.inf, np.zeros(N, dtype=np.int64))
    for route in itertools.product(range(G), repeat=N):
        total = 0.0
        for i, j in enumerate(route):
            total += cost[i, j]
            if i == 0:
                continue
            d = j - route[i - 1]
            if periodic:
                ks = [k for k, o in enumerate(offsets) if (route[i - 1] + o) % G == j]
            else:
                ks = [k for k, o in enumerate(offsets) if o == d]
            if allowed is not None:
                ks = [k for k in ks if allowed[i - 1, j, k]]
            if not ks:
                total = np.inf
                break
        if total < best[0]:
            best = (total, np.asarray(route, dtype=np.int64))
    return best
