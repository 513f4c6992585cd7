"""Rotations: matrices, quaternions and ZYZ Euler angles, batched over any leading shape.

Conventions (stated once, used throughout rapidgen):

- Angles in radians. Rotation matrices act on column vectors, ``v_base = R @ v_local``; the
  columns of ``R`` are the local axes expressed in the base frame.
- Quaternions are scalar first, ``q = [w, x, y, z]``, as RAPID ``orient`` (q1..q4). ``q`` and
  ``-q`` are the same rotation. :func:`quaternion_from_matrix` returns the canonical sign:
  ``w >= 0``, and where ``w == 0`` the first non-zero of ``x, y, z`` positive. Compare rotations
  with :func:`quaternion_angle` or :func:`rotation_angle`, never component by component.
- ZYZ Euler angles ``e = (psi, theta, phi)``: ``R = Rz(psi) @ Ry(theta) @ Rz(phi)``, with
  ``theta`` in ``[0, pi]`` and ``psi, phi`` in ``(-pi, pi]``.

The ZYZ singularity. At ``theta = 0`` the matrix is ``Rz(psi + phi)`` and at ``theta = pi`` it is
``Rz(psi - phi) @ Ry(pi)``: only the sum (resp. difference) of psi and phi is defined. Where
``sin(theta) < 1e-9`` (that is, the third column of R is within about 1e-9 rad of +z or -z),
:func:`zyz_from_matrix` sets ``phi = 0`` and lets ``psi`` carry the whole rotation about z,
computed from the first column of R. The result still reproduces R to rounding. Near, but not
at, the singularity psi and phi are each well defined but ill-conditioned (an error of eps in R
moves them by about eps / sin(theta)); their sum (theta ~ 0) or difference (theta ~ pi) stays
well conditioned. Code that follows a path through theta ~ 0 or pi must not rely on psi and phi
separately there (DESIGN.md, Hazards).

Functions here take float arrays and return float64 arrays; no Python loop per element.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

#: Below this value of sin(theta), psi and phi are treated as not separable.
ZYZ_SINGULAR_SIN = 1e-9


def _wrap(angle: FloatArray) -> FloatArray:
    """Wrap angles (rad) into (-pi, pi]."""
    out = np.remainder(angle + np.pi, 2.0 * np.pi) - np.pi
    # remainder maps +pi to -pi; RAPID and this module use (-pi, pi].
    return np.where(out <= -np.pi, out + 2.0 * np.pi, out)


def matrix_from_quaternion(q: ArrayLike) -> FloatArray:
    """Rotation matrix ``R[..., 3, 3]`` from quaternions ``q[..., 4] = [w, x, y, z]``.

    The quaternion is normalised first, so any non-zero scale is accepted.
    """
    qa = np.asarray(q, dtype=np.float64)
    n = np.sqrt(np.sum(qa * qa, axis=-1, keepdims=True))
    qa = qa / n
    w, x, y, z = qa[..., 0], qa[..., 1], qa[..., 2], qa[..., 3]
    R = np.empty((*qa.shape[:-1], 3, 3))
    R[..., 0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[..., 0, 1] = 2.0 * (x * y - w * z)
    R[..., 0, 2] = 2.0 * (x * z + w * y)
    R[..., 1, 0] = 2.0 * (x * y + w * z)
    R[..., 1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[..., 1, 2] = 2.0 * (y * z - w * x)
    R[..., 2, 0] = 2.0 * (x * z - w * y)
    R[..., 2, 1] = 2.0 * (y * z + w * x)
    R[..., 2, 2] = 1.0 - 2.0 * (x * x + y * y)
    return R


def canonical_quaternion(q: ArrayLike) -> FloatArray:
    """Normalise ``q[..., 4]`` and choose the canonical sign (w >= 0, then first non-zero > 0)."""
    qa = np.asarray(q, dtype=np.float64)
    qa = qa / np.sqrt(np.sum(qa * qa, axis=-1, keepdims=True))
    # The first component whose magnitude is not negligible decides the sign; a component
    # exactly zero after rounding has no sign to trust, so use a tiny threshold.
    nz = np.abs(qa) > 1e-15
    first = np.argmax(nz, axis=-1)
    lead = np.take_along_axis(qa, first[..., None], axis=-1)
    sign = np.where(lead < 0.0, -1.0, 1.0)
    return qa * sign


def quaternion_from_matrix(R: ArrayLike) -> FloatArray:
    """Quaternion ``q[..., 4] = [w, x, y, z]`` (canonical sign) from rotation matrices.

    Uses the branch on the largest of w, x, y, z (Shepperd's method), so it is accurate for
    every rotation including 180 deg ones.
    """
    Rm = np.asarray(R, dtype=np.float64)
    m00, m11, m22 = Rm[..., 0, 0], Rm[..., 1, 1], Rm[..., 2, 2]
    tr = m00 + m11 + m22
    # Four candidate (unnormalised) quaternions; each is accurate where its lead term is large.
    c = np.stack([tr, m00, m11, m22], axis=-1)
    k = np.argmax(c, axis=-1)
    q = np.empty((*Rm.shape[:-2], 4))
    r10, r01 = Rm[..., 1, 0], Rm[..., 0, 1]
    r20, r02 = Rm[..., 2, 0], Rm[..., 0, 2]
    r21, r12 = Rm[..., 2, 1], Rm[..., 1, 2]
    cand = np.stack(
        [
            np.stack([1.0 + tr, r21 - r12, r02 - r20, r10 - r01], axis=-1),
            np.stack([r21 - r12, 1.0 + m00 - m11 - m22, r01 + r10, r02 + r20], axis=-1),
            np.stack([r02 - r20, r01 + r10, 1.0 - m00 + m11 - m22, r12 + r21], axis=-1),
            np.stack([r10 - r01, r02 + r20, r12 + r21, 1.0 - m00 - m11 + m22], axis=-1),
        ],
        axis=-2,
    )
    q = np.take_along_axis(cand, k[..., None, None], axis=-2)[..., 0, :]
    return canonical_quaternion(q)


def matrix_from_zyz(e: ArrayLike) -> FloatArray:
    """``R = Rz(psi) Ry(theta) Rz(phi)`` from ``e[..., 3] = (psi, theta, phi)`` (rad)."""
    ea = np.asarray(e, dtype=np.float64)
    cps, sps = np.cos(ea[..., 0]), np.sin(ea[..., 0])
    cth, sth = np.cos(ea[..., 1]), np.sin(ea[..., 1])
    cph, sph = np.cos(ea[..., 2]), np.sin(ea[..., 2])
    R = np.empty((*ea.shape[:-1], 3, 3))
    R[..., 0, 0] = cps * cth * cph - sps * sph
    R[..., 0, 1] = -cps * cth * sph - sps * cph
    R[..., 0, 2] = cps * sth
    R[..., 1, 0] = sps * cth * cph + cps * sph
    R[..., 1, 1] = -sps * cth * sph + cps * cph
    R[..., 1, 2] = sps * sth
    R[..., 2, 0] = -sth * cph
    R[..., 2, 1] = sth * sph
    R[..., 2, 2] = cth
    return R


def zyz_from_matrix(R: ArrayLike) -> FloatArray:
    """ZYZ angles ``e[..., 3] = (psi, theta, phi)`` (rad) of rotation matrices.

    ``theta`` in [0, pi], ``psi`` and ``phi`` in (-pi, pi]. Where ``sin(theta) < 1e-9`` psi and
    phi are not separable: phi = 0 and psi carries the whole rotation about z (module docstring).
    """
    Rm = np.asarray(R, dtype=np.float64)
    r02, r12, r22 = Rm[..., 0, 2], Rm[..., 1, 2], Rm[..., 2, 2]
    r20, r21 = Rm[..., 2, 0], Rm[..., 2, 1]
    sth = np.hypot(r02, r12)
    theta = np.arctan2(sth, r22)
    regular = sth >= ZYZ_SINGULAR_SIN
    psi_r = np.arctan2(r12, r02)
    phi_r = np.arctan2(r21, -r20)
    # Singular: R = Rz(psi) Ry(theta) with theta = 0 or pi; its first column is
    # (cos psi cos theta, sin psi cos theta, .), so divide out the sign of cos theta.
    sgn = np.where(r22 >= 0.0, 1.0, -1.0)
    psi_s = np.arctan2(sgn * Rm[..., 1, 0], sgn * Rm[..., 0, 0])
    psi = np.where(regular, psi_r, psi_s)
    phi = np.where(regular, phi_r, 0.0)
    theta = np.where(regular, theta, np.where(r22 >= 0.0, 0.0, np.pi))
    return np.stack([_wrap(psi), theta, _wrap(phi)], axis=-1)


def quaternion_from_zyz(e: ArrayLike) -> FloatArray:
    """Quaternion ``[w, x, y, z]`` (canonical sign) of ZYZ angles ``e[..., 3]`` (rad)."""
    ea = np.asarray(e, dtype=np.float64)
    psi, theta, phi = ea[..., 0], ea[..., 1], ea[..., 2]
    # Closed form of qz(psi) * qy(theta) * qz(phi).
    ch, sh = np.cos(theta / 2.0), np.sin(theta / 2.0)
    sp, dp = (psi + phi) / 2.0, (psi - phi) / 2.0
    q = np.stack([ch * np.cos(sp), -sh * np.sin(dp), sh * np.cos(dp), ch * np.sin(sp)], axis=-1)
    return canonical_quaternion(q)


def zyz_from_quaternion(q: ArrayLike) -> FloatArray:
    """ZYZ angles ``(psi, theta, phi)`` (rad) of quaternions ``[w, x, y, z]``."""
    return zyz_from_matrix(matrix_from_quaternion(q))


def rotation_angle(R1: ArrayLike, R2: ArrayLike) -> FloatArray:
    """Geodesic angle (rad, in [0, pi]) between rotation matrices ``R1`` and ``R2``.

    Computed from the quaternion of ``R1^T R2`` (atan2 of its vector and scalar parts), which is
    accurate near 0 where ``acos((trace - 1) / 2)`` loses half the digits.
    """
    A = np.asarray(R1, dtype=np.float64)
    B = np.asarray(R2, dtype=np.float64)
    Rr = np.swapaxes(A, -1, -2) @ B
    q = quaternion_from_matrix(Rr)
    return 2.0 * np.arctan2(np.linalg.norm(q[..., 1:], axis=-1), np.abs(q[..., 0]))


def quaternion_angle(q1: ArrayLike, q2: ArrayLike) -> FloatArray:
    """Geodesic angle (rad, in [0, pi]) between the rotations of quaternions (q and -q give 0)."""
    a = np.asarray(q1, dtype=np.float64)
    b = np.asarray(q2, dtype=np.float64)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    # Relative quaternion conj(a) * b; its scalar part is the dot product.
    w = np.sum(a * b, axis=-1)
    aw, av = a[..., 0:1], a[..., 1:]
    bw, bv = b[..., 0:1], b[..., 1:]
    v = aw * bv - bw * av - np.cross(av, bv)
    return 2.0 * np.arctan2(np.linalg.norm(v, axis=-1), np.abs(w))


def transform(R: ArrayLike, p: ArrayLike) -> FloatArray:
    """Homogeneous transform ``T[..., 4, 4]`` of rotation ``R[..., 3, 3]``, position ``p[..., 3]``.

    Units of ``p`` are kept (metres inside rapidgen).
    """
    Rm = np.asarray(R, dtype=np.float64)
    pv = np.asarray(p, dtype=np.float64)
    shape = np.broadcast_shapes(Rm.shape[:-2], pv.shape[:-1])
    T = np.zeros((*shape, 4, 4))
    T[..., :3, :3] = Rm
    T[..., :3, 3] = pv
    T[..., 3, 3] = 1.0
    return T


def invert_transform(T: ArrayLike) -> FloatArray:
    """Inverse of rigid transforms ``T[..., 4, 4]`` (uses ``R^T``, not a general inverse)."""
    Tm = np.asarray(T, dtype=np.float64)
    Rt = np.swapaxes(Tm[..., :3, :3], -1, -2)
    p = Tm[..., :3, 3]
    return transform(Rt, -np.einsum("...ij,...j->...i", Rt, p))


def quaternion_slerp(q0: ArrayLike, q1: ArrayLike, u: ArrayLike) -> FloatArray:
    """Spherical interpolation of unit quaternions q0[..., 4] -> q1[..., 4] at u[...] in [0, 1]
    (broadcast against each other): the constant-rate rotation from q0 to q1, as a controller
    interpolates orientation. The shorter arc is taken (q and -q are the same rotation); for
    rotations closer than 1e-9 rad the interpolation is linear, then normalised."""
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    u = np.asarray(u, dtype=float)[..., None]
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(dot < 0, -q1, q1)
    dot = np.abs(dot)
    omega = np.arccos(np.clip(dot, -1.0, 1.0))
    so = np.sin(omega)
    small = so < 1e-9
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(small, 1.0 - u, np.sin((1.0 - u) * omega) / np.where(small, 1.0, so))
        b = np.where(small, u, np.sin(u * omega) / np.where(small, 1.0, so))
    out = a * q0 + b * q1
    return np.asarray(out / np.linalg.norm(out, axis=-1, keepdims=True), dtype=float)
