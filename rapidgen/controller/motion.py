"""Motion with limits: corner-blended path geometry and its time-optimal parameterisation.

The controller model (:mod:`rapidgen.controller.model`) hands this module a *chain*: the motions
from one stop point to the next. This module builds the path RobotWare's planner would follow
and the speed along it, sampled at the interpolation period.

Geometry. Each Cartesian segment (``MoveL`` line or ``MoveC`` arc) runs its TCP along the
programmed curve with the orientation slerped, both proportional to the segment's *programmed
time* ``tau_i`` (TCP length / ``v_tcp``, reorientation / ``v_ori``, whichever is longer, or
``\\T``). The chain's path coordinate is the programmed time ``tau`` summed over the segments:
at ``dtau/dt = 1`` every segment runs at exactly its programmed speed. At a zone point the
exact corner is replaced by a blend that starts ``r`` before the corner on the incoming segment
and ends ``r`` after it on the outgoing one, ``r`` the zone's path radius (``pzone_tcp``) cut to
half of the shorter neighbouring segment, as RobotWare cuts zones. Over the blend, with ``w``
going linearly from 0 to 1 in ``tau``::

    P(w) = (1 - w) * P_in(w) + w * P_out(w)

where ``P_in`` runs the rest of the incoming segment and ``P_out`` the start of the outgoing
one: for two lines the quadratic Bezier through entry point, corner and exit point (a parabolic
corner, tangent to both lines and with the speed continuous at both ends). The orientation is
blended the same way (slerp of the two segments' slerps) over the orientation zone
(``pzone_ori``, at least the path radius, cut the same way). A corner whose radius is 0 (a
zero-length neighbour) is a stop point.

Time. With ``x = (dtau/dt)^2`` and ``u = d^2tau/dt^2``, every limit is linear in ``(u, x)``:

- programmed speed: ``dtau/dt <= 1 / rho`` where ``rho = max(|dP/dtau| / v_tcp,
  |dOmega/dtau| / v_ori)`` (1 on the exact segments; in a blend it follows the blended curve);
- axis speeds: ``|q_i'| dtau/dt <= qd_max_i``;
- TCP speed: ``|P'| dtau/dt <= tcp_speed_max``;
- axis accelerations: ``|q_i' u + q_i'' x| <= qdd_max_i``;
- TCP acceleration along the path: ``|(P' . (P' u + P'' x))| / |P'| <= tcp_acc_max``.

:func:`parameterise` solves the time-optimal problem on a grid in ``tau`` by the reachability
method (a backward pass computing the largest ``x`` from which the end is still reachable, then
a greedy forward pass, both with exact per-point bounds), the discretisation TOPP-RA uses
(Pham & Pham, "A new approach to time-optimal path parameterization based on reachability
analysis", IEEE T-RO 2018). ``u`` is constant between grid points, so ``tau(t)`` is piecewise
quadratic and is sampled exactly at the period. The limits are applied at ``margin`` (default
0.98) of their values, so that the finite-difference speeds and accelerations of the 4 ms log
stay inside the full limits despite the grid.

Units: m, rad, s throughout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from rapidgen.robot import kinematics
from rapidgen.robot.rotations import matrix_from_quaternion, quaternion_slerp
from rapidgen.robot.spec import Robot

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = [
    "LIMIT_NAMES",
    "Chain",
    "Limits",
    "PathError",
    "Plan",
    "Segment",
    "limit_name",
    "parameterise",
    "plan_chain",
    "plan_joint_move",
]

#: ``limit`` codes of the joint log: 0 the programmed speed holds, 1..6 axis i (its speed or
#: acceleration), 7 the TCP (the robot's TCP speed or acceleration).
LIMIT_NAMES = ("none", "axis 1", "axis 2", "axis 3", "axis 4", "axis 5", "axis 6", "tcp")
_TWO_PI = 2.0 * math.pi
_BIG = 1e30
# Grid points a blend window gets at least (its curvature must be resolved by the grid).
_WINDOW_POINTS = 12
# Grid intervals a segment gets at least.
_SEGMENT_POINTS = 4
# Halvings of a chain's first and last grid interval (_refine_ends).
_END_LEVELS = 10


def limit_name(code: int) -> str:
    """The name of a ``limit`` code (:data:`LIMIT_NAMES`)."""
    return LIMIT_NAMES[int(code)]


def dominant_limit(codes: NDArray[np.int64]) -> int:
    """The ``limit`` code that holds most of the steps ``codes`` (0, none, when empty)."""
    return int(np.bincount(codes).argmax()) if codes.size else 0


@dataclass(frozen=True)
class Limits:
    """What bounds the motion: ``qd_max`` (rad/s), ``qdd_max`` (rad/s^2) per axis,
    ``tcp_speed_max`` (m/s), ``tcp_acc_max`` (m/s^2), applied at ``margin`` of their value."""

    qd_max: FloatArray
    qdd_max: FloatArray
    tcp_speed_max: float
    tcp_acc_max: float
    margin: float = 0.98

    @classmethod
    def of(cls, robot: Robot, margin: float = 0.98) -> Limits:
        """The robot file's limits."""
        return cls(np.asarray(robot.qd_max, dtype=float), np.asarray(robot.qdd_max, dtype=float),
                   float(robot.tcp_speed_max), float(robot.tcp_acc_max), margin)


@dataclass
class Segment:
    r"""One Cartesian motion of a chain (world frame, m, rad, s).

    ``kind`` ``"L"`` (line ``p0 -> p1``) or ``"C"`` (arc: ``centre``, unit axes ``eu`` towards
    ``p0`` and ``ev`` along the start direction, ``radius``, ``sweep``). ``quat0``, ``quat1``:
    TCP orientation at the ends (unit, scalar first). ``length`` (m), ``angle`` (rad) and
    ``tau`` (programmed time, s). ``zone`` (m): the blend radius at its end (0 for a stop point),
    ``zone_ori`` (m) the orientation zone. ``tool_inv``: inverse of the tool transform (tool0
    pose = TCP pose @ tool_inv). ``branch``: the IK branch (index into
    :func:`rapidgen.robot.kinematics.ik`) the validated path followed. ``t_min`` (s): a lower
    bound of the time the axes need for it (the grid is made dense enough for that time).
    ``v_ori`` (rad/s): the programmed reorientation speed (0 with ``\T``: then the segment's
    own rate ``angle / tau`` bounds a blend's reorientation).
    """

    kind: str
    p0: FloatArray
    p1: FloatArray
    quat0: FloatArray
    quat1: FloatArray
    length: float
    angle: float
    tau: float
    tool_inv: FloatArray
    branch: int
    zone: float = 0.0
    zone_ori: float = 0.0
    centre: FloatArray = field(default_factory=lambda: np.zeros(3))
    eu: FloatArray = field(default_factory=lambda: np.zeros(3))
    ev: FloatArray = field(default_factory=lambda: np.zeros(3))
    radius: float = 0.0
    sweep: float = 0.0
    t_min: float = 0.0
    v_ori: float = 0.0


class Chain:
    """The blended path through a list of segments (module docstring), evaluated in ``tau``.

    ``T[m + 1]``: the programmed time at each segment's start (s). ``corner_r[m - 1]`` and
    ``corner_ro[m - 1]``: the position and orientation blend radii used at each corner (m).
    """

    def __init__(self, segments: list[Segment]) -> None:
        if not segments:
            raise ValueError("a chain needs at least one segment")
        if any(not s.tau > 0.0 for s in segments):
            raise ValueError("every segment of a chain needs a programmed time > 0")
        self.segments = segments
        m = len(segments)
        self.m = m
        self.tau_seg = np.array([s.tau for s in segments])
        self.t_min = np.array([s.t_min for s in segments])
        self.T = np.concatenate([[0.0], np.cumsum(self.tau_seg)])
        self.length = np.array([s.length for s in segments])
        self.circle = np.array([s.kind == "C" for s in segments])
        self.p0 = np.stack([s.p0 for s in segments])
        self.d = np.stack([s.p1 - s.p0 for s in segments])
        self.centre = np.stack([s.centre for s in segments])
        self.eu = np.stack([s.eu for s in segments])
        self.ev = np.stack([s.ev for s in segments])
        self.rad = np.array([s.radius for s in segments])
        self.sweep = np.array([s.sweep for s in segments])
        self.q0 = np.stack([s.quat0 for s in segments])
        q1 = np.stack([s.quat1 for s in segments])
        # The shorter arc, fixed once so that slerp and its extension agree.
        self.q1 = np.where(np.sum(self.q0 * q1, axis=1, keepdims=True) < 0.0, -q1, q1)
        self.tool_inv = np.stack([s.tool_inv for s in segments])
        self.branch = np.array([s.branch for s in segments], dtype=np.int64)
        L = self.length
        r = np.array([s.zone for s in segments[:-1]])
        ro = np.array([max(s.zone_ori, s.zone) for s in segments[:-1]])
        half = 0.5 * np.minimum(L[:-1], L[1:])
        self.corner_r = np.minimum(r, half)
        self.corner_ro = np.where(self.corner_r > 0.0, np.minimum(ro, half), 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            fa = np.where(L[:-1] > 0, self.corner_r / L[:-1], 0.0)
            fb = np.where(L[1:] > 0, self.corner_r / L[1:], 0.0)
            foa = np.where(L[:-1] > 0, self.corner_ro / L[:-1], 0.0)
            fob = np.where(L[1:] > 0, self.corner_ro / L[1:], 0.0)
        # Window of each corner in tau and the segment parameter where it starts/ends.
        self.ua, self.ub = 1.0 - fa, fb
        self.ta = self.T[1:-1] - fa * self.tau_seg[:-1]
        self.tb = self.T[1:-1] + fb * self.tau_seg[1:]
        self.uoa, self.uob = 1.0 - foa, fob
        self.toa = self.T[1:-1] - foa * self.tau_seg[:-1]
        self.tob = self.T[1:-1] + fob * self.tau_seg[1:]
        # Programmed speeds (what tau = 1 means on each segment).
        self.v_tcp = L / self.tau_seg
        ang = np.array([s.angle for s in segments])
        v_ori = np.maximum(ang / self.tau_seg, np.array([s.v_ori for s in segments]))
        # A segment that does not reorient (float32 targets leave 1e-8 rad) sets no bound.
        self.v_ori = np.where(ang > 1e-6, v_ori, np.inf)

    @property
    def duration(self) -> float:
        """The chain's programmed time (s)."""
        return float(self.T[-1])

    def stops(self) -> IntArray:
        """Indices of corners that must be stop points (blend radius 0)."""
        return np.flatnonzero(self.corner_r <= 0.0)

    # ----------------------------------------------------------------- exact segments
    def _pos(self, i: IntArray, u: FloatArray) -> FloatArray:
        line = self.p0[i] + u[:, None] * self.d[i]
        if not self.circle.any():
            return np.asarray(line, dtype=float)
        a = u * self.sweep[i]
        arc = self.centre[i] + self.rad[i][:, None] * (np.cos(a)[:, None] * self.eu[i]
                                                       + np.sin(a)[:, None] * self.ev[i])
        return np.asarray(np.where(self.circle[i][:, None], arc, line), dtype=float)

    def _quat(self, i: IntArray, u: FloatArray) -> FloatArray:
        return quaternion_slerp(self.q0[i], self.q1[i], u)

    def segment_of(self, tau: FloatArray) -> IntArray:
        """The segment each ``tau`` lies in."""
        return np.clip(np.searchsorted(self.T, tau, side="right") - 1, 0, self.m - 1)

    def evaluate(self, tau: FloatArray) -> tuple[FloatArray, FloatArray, IntArray,
                                                  NDArray[np.bool_]]:
        """TCP positions ``[n, 3]`` (m), orientations ``[n, 4]``, the segment index and whether
        the point lies in a blend window (position or orientation), at programmed times
        ``tau[n]`` (s)."""
        tau = np.asarray(tau, dtype=float)
        i = self.segment_of(tau)
        u = np.clip((tau - self.T[i]) / self.tau_seg[i], 0.0, 1.0)
        P = self._pos(i, u)
        Q = self._quat(i, u)
        blend = np.zeros(tau.shape[0], dtype=bool)
        if self.m > 1:
            # Corner a point may be in: the one at the end of its segment or at its start.
            c_end = np.minimum(i, self.m - 2)
            c_start = np.maximum(i - 1, 0)
            for lo, hi, ua, ub, is_pos in ((self.ta, self.tb, self.ua, self.ub, True),
                                           (self.toa, self.tob, self.uoa, self.uob, False)):
                for c in (c_end, c_start):
                    inside = (tau > lo[c]) & (tau < hi[c])
                    if not inside.any():
                        continue
                    k = np.flatnonzero(inside)
                    ck = c[k]
                    w = (tau[k] - lo[ck]) / (hi[ck] - lo[ck])
                    u_in = ua[ck] + w * (1.0 - ua[ck])
                    u_out = w * ub[ck]
                    if is_pos:
                        P[k] = ((1.0 - w)[:, None] * self._pos(ck, u_in)
                                + w[:, None] * self._pos(ck + 1, u_out))
                    else:
                        qa = self._quat(ck, u_in)
                        qb = self._quat(ck + 1, u_out)
                        Q[k] = quaternion_slerp(qa, qb, w)
                    blend[k] = True
        return P, Q, i, blend

    def tool0_poses(self, tau: FloatArray) -> tuple[FloatArray, IntArray, FloatArray,
                                                     NDArray[np.bool_]]:
        """tool0 poses ``[n, 4, 4]`` (m) at ``tau``, the segment index, the TCP positions and
        the blend flags."""
        P, Q, i, blend = self.evaluate(tau)
        T = np.zeros((tau.shape[0], 4, 4))
        T[:, :3, :3] = matrix_from_quaternion(Q)
        T[:, :3, 3] = P
        T[:, 3, 3] = 1.0
        return np.asarray(T @ self.tool_inv[i], dtype=float), i, P, blend

    def window(self, c: int, n: int) -> FloatArray:
        """``n`` programmed times (s) spread over the blend window of corner ``c``."""
        lo = min(float(self.ta[c]), float(self.toa[c]))
        hi = max(float(self.tb[c]), float(self.tob[c]))
        return np.asarray(np.linspace(lo, hi, n), dtype=float)

    def grid(self, step: float) -> FloatArray:
        """The planning grid in ``tau`` (s): about ``step`` apart, at least
        ``_SEGMENT_POINTS`` intervals per segment and ``_WINDOW_POINTS`` per blend window."""
        span = np.maximum(self.tau_seg, self.t_min)
        n = np.maximum(np.ceil(span / step).astype(np.int64), _SEGMENT_POINTS)
        seg = np.repeat(np.arange(self.m), n)
        first = np.concatenate([[0], np.cumsum(n)[:-1]])
        j = np.arange(int(n.sum())) - np.repeat(first, n)
        parts = [self.T[seg] + self.tau_seg[seg] * j / n[seg], self.T[-1:]]
        if self.m > 1:
            has = np.flatnonzero(self.corner_r > 0.0)
            if has.size:
                lo = np.minimum(self.ta[has], self.toa[has])
                hi = np.maximum(self.tb[has], self.tob[has])
                f = np.linspace(0.0, 1.0, _WINDOW_POINTS + 1)
                parts.append((lo[:, None] + (hi - lo)[:, None] * f[None, :]).ravel())
        g = np.unique(np.concatenate(parts))
        # A point much closer to its neighbour than the spacing around it (a window edge next
        # to a segment point) is dropped: the second difference over a tiny interval turns
        # the IK's rounding into a large d2q/dtau2, which would slow the motion for nothing.
        for _ in range(3):
            gap = np.diff(g)
            if gap.size < 3:
                break
            around = np.maximum(np.concatenate([[0.0], gap[:-1]]),
                                np.concatenate([gap[1:], [0.0]]))
            small = np.flatnonzero(gap < 0.1 * around)
            if small.size == 0:
                break
            drop = np.where(small + 1 < g.size - 1, small + 1, small)
            g = np.delete(g, np.unique(drop))
        g[0], g[-1] = 0.0, self.T[-1]
        return _refine_ends(g)

    def rate(self, tau: FloatArray, P: FloatArray, Q: FloatArray, i: IntArray,
             blend: NDArray[np.bool_]) -> FloatArray:
        """``rho`` at grid points (module docstring): 1 on exact segments; in a blend window
        ``max(|dP/dtau| / v_tcp, |dOmega/dtau| / v_ori)`` with the speeds of the window's two
        segments interpolated."""
        rho = np.ones(tau.shape[0])
        if not blend.any():
            return rho
        dP = np.gradient(P, tau, axis=0)
        # Angular rate from consecutive orientations (atan2 of conj(a) b: accurate near 0),
        # averaged to the points.
        a, b = Q[:-1], Q[1:]
        w = np.abs(np.sum(a * b, axis=1))
        vec = (a[:, :1] * b[:, 1:] - b[:, :1] * a[:, 1:]
               - np.cross(a[:, 1:], b[:, 1:]))
        ang = 2.0 * np.arctan2(np.linalg.norm(vec, axis=1), w) / np.diff(tau)
        om = np.concatenate([[ang[0]], 0.5 * (ang[1:] + ang[:-1]), [ang[-1]]])
        k = np.flatnonzero(blend)
        # The corner of a blended point and where in its window it is.
        c = np.where(tau[k] < self.T[i[k]] + 0.5 * self.tau_seg[i[k]],
                     np.maximum(i[k] - 1, 0), np.minimum(i[k], self.m - 2))
        lo = np.minimum(self.ta[c], self.toa[c])
        hi = np.maximum(self.tb[c], self.tob[c])
        w = np.clip((tau[k] - lo) / (hi - lo), 0.0, 1.0)
        vt = (1 - w) * self.v_tcp[c] + w * self.v_tcp[c + 1]
        vo = blend_speed(self.v_ori[c], self.v_ori[c + 1], w)
        sp = np.linalg.norm(dP[k], axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            r1 = np.where(vt > 0, sp / vt, 0.0)
            r2 = np.where(np.isfinite(vo) & (vo > 0), om[k] / vo, 0.0)
        rho[k] = np.maximum(np.maximum(r1, r2), 1e-6)
        return rho


def blend_speed(va: FloatArray, vb: FloatArray, w: FloatArray) -> FloatArray:
    """A speed bound interpolated across a blend window, ``w`` 0 at its start (bound ``va``)
    to 1 at its end (``vb``). inf (a segment that does not reorient) sets no bound of its own:
    the window takes the other segment's. Interpolating against inf gave 0 * inf = NaN at the
    window's ends and dropped the other segment's bound inside it."""
    a = np.where(np.isfinite(va), va, vb)
    b = np.where(np.isfinite(vb), vb, va)
    with np.errstate(invalid="ignore"):
        return np.asarray(np.where(np.isfinite(a), (1 - w) * a + w * b, np.inf), dtype=float)


def _refine_ends(g: FloatArray) -> FloatArray:
    """The grid with its first and last interval halved ``_END_LEVELS`` times: starting from
    and stopping at rest takes a fraction of one grid interval, which a uniform grid would
    round up to a whole interval."""
    if g.size < 3:
        return g
    f = 0.5 ** np.arange(1, _END_LEVELS + 1)
    extra = np.concatenate([g[0] + (g[1] - g[0]) * f, g[-1] - (g[-1] - g[-2]) * f])
    return np.asarray(np.unique(np.concatenate([g, extra])), dtype=float)


# --------------------------------------------------------------------------- solver


@dataclass
class Profile:
    """The solution on the grid: ``tau[K]`` (s), ``x[K]`` = (dtau/dt)^2, ``t[K]`` (s from the
    chain's start), ``u[K - 1]`` (d^2tau/dt^2 on each interval) and ``limit[K - 1]`` codes."""

    tau: FloatArray
    x: FloatArray
    t: FloatArray
    u: FloatArray
    limit: IntArray

    @property
    def duration(self) -> float:
        """Time from the first to the last grid point (s)."""
        return float(self.t[-1])


def _constraints(q: FloatArray, P: FloatArray, tau: FloatArray, rho: FloatArray,
                 lim: Limits) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Per grid point: the acceleration constraints ``|a u + b x| <= c`` (``a, b, c [K, 7]``:
    axes 1..6 and the TCP) and the speed bound on ``x`` (``x_vel[K]``, with the acceleration
    bound of ``x`` included)."""
    dq = np.gradient(q, tau, axis=0, edge_order=2) if tau.size > 2 else np.gradient(q, tau,
                                                                                    axis=0)
    ddq = np.gradient(dq, tau, axis=0)
    dP = np.gradient(P, tau, axis=0)
    ddP = np.gradient(dP, tau, axis=0)
    sp = np.linalg.norm(dP, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        tang = np.where(sp > 1e-12, np.sum(dP * ddP, axis=1) / sp, 0.0)
    a = np.column_stack([dq, sp])
    b = np.column_stack([ddq, tang])
    c = np.broadcast_to(np.concatenate([lim.qdd_max, [lim.tcp_acc_max]]) * lim.margin,
                        a.shape).copy()
    vmax = np.concatenate([lim.qd_max, [lim.tcp_speed_max]]) * lim.margin
    with np.errstate(invalid="ignore", divide="ignore"):
        xv = np.where(np.abs(a) > 1e-12, (vmax[None, :] / np.abs(a)) ** 2, np.inf)
    x_vel = np.minimum(np.min(xv, axis=1), 1.0 / rho ** 2)
    # The acceleration bound of x: constraints with a = 0 bound x directly; each pair (j, l)
    # bounds it where the lower edge of j's u interval would pass the upper edge of l's.
    small = np.abs(a) <= 1e-12
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        x_a0 = np.where(small & (np.abs(b) > 0), c / np.abs(b), np.inf).min(axis=1)
        alpha = np.where(small, np.inf, c / np.abs(a))
        beta = np.where(small, 0.0, b / np.where(small, 1.0, a))
        num = alpha[:, :, None] + alpha[:, None, :]
        den = beta[:, None, :] - beta[:, :, None]
        pair = np.where((den > 0) & np.isfinite(num), num / den, np.inf).min(axis=(1, 2))
    x_vel = np.minimum(x_vel, np.minimum(x_a0, pair))
    return a, b, c, x_vel


def parameterise(tau: FloatArray, q: FloatArray, P: FloatArray, rho: FloatArray, lim: Limits,
                 x_start: float = 0.0, x_end: float = 0.0) -> Profile:
    """The time-optimal ``dtau/dt`` along a sampled path (module docstring).

    ``tau[K]`` (s, increasing), ``q[K, 6]`` (rad), ``P[K, 3]`` (m, TCP), ``rho[K]`` (the
    programmed-speed rate). ``x_start``, ``x_end``: ``(dtau/dt)^2`` at the ends (0: at rest).
    """
    K = tau.shape[0]
    a, b, c, x_vel = _constraints(q, P, tau, rho, lim)
    d = np.diff(tau)
    small = np.abs(a) <= 1e-12
    with np.errstate(invalid="ignore", divide="ignore"):
        alpha = np.where(small, _BIG, c / np.where(small, 1.0, np.abs(a)))
        beta = np.where(small, 0.0, b / np.where(small, 1.0, a))
    # Each constraint j is enforced at both ends of every interval, with u constant on it:
    # x_{k+1} = x_k + 2 d_k u_k. At end k: u_k in [-alpha - beta x_k, alpha - beta x_k]; at
    # end k+1 with e = a'/(2d) + b': x_{k+1} e - a' x_k / (2d) in [-c', c']. Both are lines in
    # x_k: x_{k+1} <= h + g x_k (upper) and x_{k+1} >= -h + g x_k (lower), with
    #   end k:   h = 2 d alpha,  g = 1 - 2 d beta
    #   end k+1: h = c' / |e|,   g = a' / (2 d e)
    h1 = 2.0 * d[:, None] * alpha[:-1]
    g1 = 1.0 - 2.0 * d[:, None] * beta[:-1]
    a2, b2, c2 = a[1:], b[1:], c[1:]
    e = a2 / (2.0 * d[:, None]) + b2
    e = np.where(np.abs(e) < 1e-300, 1e-300, e)
    h2 = c2 / np.abs(e)
    g2 = a2 / (2.0 * d[:, None] * e)
    h = np.minimum(np.column_stack([h1, h2]), _BIG)
    g = np.column_stack([g1, g2])
    # Backward: the largest x_k whose every lower line stays below B_{k+1}: x_k <= (B + h) / g
    # for g > 0 (a line with g <= 0 never binds).
    gb_ok = g > 1e-12
    hb = np.where(gb_ok, h, _BIG)
    gb = np.where(gb_ok, g, 1.0)
    xvn = np.minimum(x_vel, _BIG)
    xv = xvn.tolist()
    # Only lines that can bind are visited: in the backward pass a line whose bound at
    # B_{k+1} = 0 is already above x_vel_k never binds (most points at the programmed speed).
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        cand_b = gb_ok & (hb / gb < xvn[:-1, None])
    kb, jb = np.nonzero(cand_b)
    lo_b = np.searchsorted(kb, np.arange(K - 1), side="left").tolist()
    hi_b = np.searchsorted(kb, np.arange(K - 1), side="right").tolist()
    hbv = hb[kb, jb].tolist()
    gbv = gb[kb, jb].tolist()
    B = [0.0] * K
    B[-1] = min(xv[-1], x_end)
    for k in range(K - 2, -1, -1):
        nxt = B[k + 1]
        best = xv[k]
        for m in range(lo_b[k], hi_b[k]):
            v = (nxt + hbv[m]) / gbv[m]
            if v < best:
                best = v
        B[k] = best if best > 0.0 else 0.0
    # Forward: the greedy largest x_{k+1} under every upper line and B_{k+1}; a line that
    # stays above B_{k+1} for every x_k in [0, B_k] never binds.
    Ba = np.asarray(B)
    with np.errstate(invalid="ignore", over="ignore"):
        cand_f = np.minimum(h, h + g * Ba[:-1, None]) < Ba[1:, None]
    kf, jf = np.nonzero(cand_f)
    lo_f = np.searchsorted(kf, np.arange(K - 1), side="left").tolist()
    hi_f = np.searchsorted(kf, np.arange(K - 1), side="right").tolist()
    hfv = h[kf, jf].tolist()
    gfv = g[kf, jf].tolist()
    x = [0.0] * K
    x[0] = min(x_start, B[0])
    for k in range(K - 1):
        cur = x[k]
        best = B[k + 1]
        for m in range(lo_f[k], hi_f[k]):
            v = hfv[m] + gfv[m] * cur
            if v < best:
                best = v
        x[k + 1] = best if best > 0.0 else 0.0
    xa = np.asarray(x)
    # Interior points at rest would take forever; the bounds never force that on a path
    # without unblended corners, so a zero there is the grid's rounding.
    if K > 2:
        tiny = 1e-12 * max(float(xa.max()), 1e-12)
        xa[1:-1] = np.maximum(xa[1:-1], tiny)
    sd = np.sqrt(xa)
    dt = 2.0 * d / np.maximum(sd[:-1] + sd[1:], 1e-300)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    u = (xa[1:] - xa[:-1]) / (2.0 * d)
    # Which limit holds the speed below the programmed one on each interval.
    prog = 1.0 / rho ** 2
    at_prog = (xa[:-1] >= 0.999 * prog[:-1]) & (xa[1:] >= 0.999 * prog[1:])
    acc_use = np.abs(a[:-1] * u[:, None] + b[:-1] * xa[:-1, None]) / c[:-1]
    vmax = np.concatenate([lim.qd_max, [lim.tcp_speed_max]]) * lim.margin
    vel_use = np.abs(a[:-1]) * np.sqrt(np.maximum(xa[:-1], xa[1:]))[:, None] / vmax[None, :]
    use = np.maximum(acc_use, vel_use)
    code = np.argmax(use, axis=1) + 1
    limit = np.where(at_prog, 0, code).astype(np.int64)
    return Profile(tau=tau, x=xa, t=t, u=u, limit=limit)


# --------------------------------------------------------------------------- plans


class PathError(ValueError):
    """The blended path cannot be followed: ``segment`` (index in the chain) and the TCP
    position ``where`` (m) of the first failing point."""

    def __init__(self, segment: int, where: FloatArray, message: str) -> None:
        super().__init__(message)
        self.segment = segment
        self.where = np.asarray(where, dtype=float)


@dataclass
class Plan:
    """A chain executed: per interpolation period (rows at the end of each period, the last
    one at the chain's end pose): ``q[N, 6]`` (rad), ``tcp_speed[N]`` (m/s), ``limit[N]`` codes,
    ``tau[N]`` (s); ``duration`` (s, the exact time to the end pose); ``t_corner[m + 1]``: when
    each segment's programmed span starts and the last one ends (s from the chain's start).
    ``profile``: the solution on the grid; ``grid_q[K, 6]`` (rad), ``grid_seg[K]`` and
    ``grid_blend[K]``: the joints, segment and blend flag at its points (for checks)."""

    q: FloatArray
    tcp_speed: FloatArray
    limit: IntArray
    tau: FloatArray
    duration: float
    t_corner: FloatArray
    profile: Profile
    grid_q: FloatArray = field(default_factory=lambda: np.zeros((0, 6)))
    grid_seg: IntArray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    grid_blend: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, dtype=bool))


def _steps(seconds: float, period: float) -> int:
    return max(1, math.ceil(seconds / period - 1e-6)) if seconds > 0 else 0


def _sample(prof: Profile, period: float) -> tuple[FloatArray, FloatArray, IntArray, int]:
    """tau, dtau/dt and the interval's limit at the end of every period."""
    n = _steps(prof.duration, period)
    ts = np.minimum(period * np.arange(1, n + 1), prof.duration)
    k = np.clip(np.searchsorted(prof.t, ts, side="right") - 1, 0, prof.t.size - 2)
    dl = ts - prof.t[k]
    sd0 = np.sqrt(prof.x[k])
    tau = prof.tau[k] + sd0 * dl + 0.5 * prof.u[k] * dl * dl
    tau = np.clip(tau, prof.tau[k], prof.tau[k + 1])
    tdot = np.maximum(sd0 + prof.u[k] * dl, 0.0)
    if n:
        tau[-1] = prof.tau[-1]
        tdot[-1] = math.sqrt(prof.x[-1])
    return tau, tdot, prof.limit[k], n


def _wrap(a: FloatArray) -> FloatArray:
    out = np.remainder(a + math.pi, _TWO_PI) - math.pi
    return np.asarray(np.where(out <= -math.pi, out + _TWO_PI, out), dtype=float)


def _branch_joints(robot: Robot, T: FloatArray, branch: IntArray) -> FloatArray:
    q8 = kinematics.ik(robot, T)
    return np.asarray(q8[np.arange(T.shape[0]), branch], dtype=float)


def plan_chain(robot: Robot, chain: Chain, q_start: FloatArray, lim: Limits, period: float,
               *, with_samples: bool = True) -> Plan:
    """Plan a chain from rest to rest starting at joints ``q_start`` (rad).

    The grid is about ``period`` apart in programmed time. With ``with_samples`` False only
    the timing is computed (no joints per period: for a controller that keeps no log).
    Raises ``ValueError`` naming the corner when the blended path leaves the arm's reach."""
    tau = chain.grid(period)
    T, seg, P, blend = chain.tool0_poses(tau)
    qb = _branch_joints(robot, T, chain.branch[seg])
    if np.isnan(qb).any():
        k = int(np.argmax(np.isnan(qb).any(axis=1)))
        raise PathError(int(seg[k]), P[k], "the corner path leaves the arm's reach")
    q = np.empty_like(qb)
    q[0] = q_start + _wrap(qb[0] - q_start)
    q[1:] = q[0] + np.cumsum(_wrap(np.diff(qb, axis=0)), axis=0)
    _, Q, _, _ = chain.evaluate(tau)
    rho = chain.rate(tau, P, Q, seg, blend)
    prof = parameterise(tau, q, P, rho, lim)
    t_corner = np.interp(chain.T, prof.tau, prof.t)
    ts, tdot, limit, n = _sample(prof, period)
    sp_grid = np.linalg.norm(np.gradient(P, tau, axis=0), axis=1)
    speed = np.interp(ts, tau, sp_grid) * tdot
    if with_samples and n:
        T_out, seg_out, _, _ = chain.tool0_poses(ts)
        q_out = _branch_joints(robot, T_out, chain.branch[seg_out])
        q_ref = np.column_stack([np.interp(ts, tau, q[:, j]) for j in range(6)])
        if np.isnan(q_out).any():
            k = int(np.argmax(np.isnan(q_out).any(axis=1)))
            raise PathError(int(seg_out[k]), chain.evaluate(ts[k:k + 1])[0][0],
                            "the corner path leaves the arm's reach")
        q_out = q_ref + _wrap(q_out - q_ref)
    else:
        q_out = np.zeros((0, 6))
    return Plan(q=q_out, tcp_speed=speed, limit=limit, tau=ts, duration=prof.duration,
                t_corner=t_corner, profile=prof, grid_q=q, grid_seg=seg, grid_blend=blend)


def plan_joint_move(robot: Robot, q0: FloatArray, q1: FloatArray, tau: float,
                    tool: FloatArray, lim: Limits, period: float) -> Plan:
    """A joint move from rest to rest: all axes linear in one path coordinate (synchronised),
    ``tau`` (s) the programmed time (0: as fast as the axes allow)."""
    dq = q1 - q0
    if not tau > 0.0:
        # No programmed bound: the path coordinate is the fraction of the move, and the
        # programmed-speed bound is lifted (rho tiny).
        tau = 1.0
        free = True
    else:
        free = False
    t_axes = float(np.max(np.abs(dq) / lim.qd_max))
    span = max(t_axes, 0.0 if free else tau)
    n = max(_SEGMENT_POINTS * 4, math.ceil(span / period))
    grid = _refine_ends(np.linspace(0.0, tau, n + 1))
    q = q0[None, :] + (grid / tau)[:, None] * dq[None, :]
    P = (kinematics.fk(robot, q) @ tool)[:, :3, 3]
    rho = np.full(grid.size, 1e-6 if free else 1.0)
    prof = parameterise(grid, q, P, rho, lim)
    ts, tdot, limit, m = _sample(prof, period)
    qs = q0[None, :] + (ts / tau)[:, None] * dq[None, :]
    if m:
        qs[-1] = q1
    sp_grid = np.linalg.norm(np.gradient(P, grid, axis=0), axis=1)
    speed = np.interp(ts, grid, sp_grid) * tdot
    if free:
        limit = np.where(limit == 0, 0, limit)
    return Plan(q=qs, tcp_speed=speed, limit=limit, tau=ts, duration=prof.duration,
                t_corner=np.array([0.0, prof.duration]), profile=prof)
