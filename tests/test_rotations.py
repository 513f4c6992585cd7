"""Rotations against scipy's independent implementation and against hand-derived cases."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from rapidgen.robot import rotations as ro

RNG = np.random.default_rng(20261214)


def scipy_quat(R: np.ndarray) -> np.ndarray:
    """Scalar-first quaternion of R by scipy (which returns scalar last)."""
    x, y, z, w = Rotation.from_matrix(R).as_quat().T
    return np.stack([w, x, y, z], axis=-1)


def random_quats(n: int) -> np.ndarray:
    q = RNG.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def test_matrix_from_quaternion_matches_scipy() -> None:
    q = random_quats(500)
    R = ro.matrix_from_quaternion(q)
    ref = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()
    np.testing.assert_allclose(R, ref, atol=1e-14)


def test_matrix_from_quaternion_normalises() -> None:
    q = random_quats(20)
    np.testing.assert_allclose(
        ro.matrix_from_quaternion(3.7 * q), ro.matrix_from_quaternion(q), atol=1e-14
    )


def test_q_and_minus_q_same_rotation_and_canonical_sign() -> None:
    q = random_quats(500)
    np.testing.assert_allclose(
        ro.matrix_from_quaternion(q), ro.matrix_from_quaternion(-q), atol=1e-15
    )
    assert np.all(ro.quaternion_angle(q, -q) < 1e-7)
    back = ro.quaternion_from_matrix(ro.matrix_from_quaternion(q))
    # Same rotation as the input, and w >= 0 (canonical sign), whatever sign q had.
    assert np.all(ro.quaternion_angle(back, q) < 1e-7)
    assert np.all(back[:, 0] >= 0.0)
    np.testing.assert_allclose(np.abs(np.sum(back * q, axis=-1)), 1.0, atol=1e-14)


def test_quaternion_from_matrix_matches_scipy_including_half_turns() -> None:
    # 180 deg turns about random axes: w = 0, where the trace-based formula alone fails.
    axes = RNG.normal(size=(200, 3))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    R = np.concatenate(
        [
            Rotation.from_rotvec(np.pi * axes).as_matrix(),
            ro.matrix_from_quaternion(random_quats(300)),
        ]
    )
    q = ro.quaternion_from_matrix(R)
    ref = scipy_quat(R)
    assert np.all(ro.quaternion_angle(q, ref) < 1e-7)
    np.testing.assert_allclose(ro.matrix_from_quaternion(q), R, atol=1e-14)


def test_canonical_sign_at_w_zero() -> None:
    # 180 deg about -x: q = [0, -1, 0, 0] or [0, 1, 0, 0]; canonical picks x > 0.
    R = np.diag([1.0, -1.0, -1.0])
    np.testing.assert_allclose(ro.quaternion_from_matrix(R), [0.0, 1.0, 0.0, 0.0], atol=1e-15)
    R2 = ro.matrix_from_quaternion([0.0, 0.0, -0.6, 0.8])
    np.testing.assert_allclose(ro.quaternion_from_matrix(R2), [0.0, 0.0, 0.6, -0.8], atol=1e-15)


def test_zyz_matrix_matches_scipy_intrinsic_zyz() -> None:
    e = np.column_stack(
        [
            RNG.uniform(-np.pi, np.pi, 400),
            RNG.uniform(0, np.pi, 400),
            RNG.uniform(-np.pi, np.pi, 400),
        ]
    )
    # scipy's upper-case "ZYZ" is intrinsic: Rz(a) Ry(b) Rz(c).
    ref = Rotation.from_euler("ZYZ", e).as_matrix()
    np.testing.assert_allclose(ro.matrix_from_zyz(e), ref, atol=1e-14)


def test_zyz_round_trip_regular() -> None:
    e = np.column_stack(
        [
            RNG.uniform(-np.pi, np.pi, 2000),
            RNG.uniform(1e-6, np.pi - 1e-6, 2000),
            RNG.uniform(-np.pi, np.pi, 2000),
        ]
    )
    back = ro.zyz_from_matrix(ro.matrix_from_zyz(e))
    # Where sin(theta) >= ~1e-6 the angles come back individually (conditioning eps / sin).
    np.testing.assert_allclose(back[:, 1], e[:, 1], atol=1e-12)
    d = np.angle(np.exp(1j * (back - e)))
    assert np.max(np.abs(d[:, [0, 2]])) < 1e-9
    assert np.all((back[:, 1] >= 0) & (back[:, 1] <= np.pi))
    assert np.all((back[:, [0, 2]] > -np.pi) & (back[:, [0, 2]] <= np.pi))


@pytest.mark.parametrize("theta", [0.0, 1e-12, 1e-10, np.pi, np.pi - 1e-12, np.pi - 1e-10])
def test_zyz_singular_convention(theta: float) -> None:
    psi, phi = 0.7, -2.1
    R = ro.matrix_from_zyz([psi, theta, phi])
    e = ro.zyz_from_matrix(R)
    # Documented convention: phi = 0, psi carries the whole rotation about z.
    assert e[2] == 0.0
    near_zero = theta < 1.0
    assert e[1] == (0.0 if near_zero else np.pi)
    expected_psi = psi + phi if near_zero else psi - phi
    assert abs(np.angle(np.exp(1j * (e[0] - expected_psi)))) < 1e-9
    # ... and the angles still reproduce the rotation.
    assert ro.rotation_angle(ro.matrix_from_zyz(e), R) < 1e-9


@pytest.mark.parametrize("theta", [1e-7, 1e-4, np.pi - 1e-7, np.pi - 1e-4])
def test_zyz_near_singular_reproduces_rotation(theta: float) -> None:
    e0 = np.column_stack([RNG.uniform(-3, 3, 200), np.full(200, theta), RNG.uniform(-3, 3, 200)])
    R = ro.matrix_from_zyz(e0)
    e = ro.zyz_from_matrix(R)
    assert np.max(ro.rotation_angle(ro.matrix_from_zyz(e), R)) < 1e-12
    # The well-conditioned combination (psi + phi near 0, psi - phi near pi) is preserved.
    comb = (lambda x: x[:, 0] + x[:, 2]) if theta < 1 else (lambda x: x[:, 0] - x[:, 2])
    assert np.max(np.abs(np.angle(np.exp(1j * (comb(e) - comb(e0)))))) < 1e-8


def test_quaternion_zyz_consistency() -> None:
    e = np.column_stack(
        [
            RNG.uniform(-np.pi, np.pi, 500),
            RNG.uniform(0, np.pi, 500),
            RNG.uniform(-np.pi, np.pi, 500),
        ]
    )
    q = ro.quaternion_from_zyz(e)
    assert np.all(ro.quaternion_angle(q, scipy_quat(ro.matrix_from_zyz(e))) < 1e-7)
    e2 = ro.zyz_from_quaternion(q)
    assert np.max(ro.rotation_angle(ro.matrix_from_zyz(e2), ro.matrix_from_zyz(e))) < 1e-9


def test_rotation_angle_and_quaternion_angle() -> None:
    axes = RNG.normal(size=(300, 3))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    ang = RNG.uniform(0, np.pi, 300)
    ang[:5] = [0.0, 1e-10, 1e-6, np.pi, np.pi - 1e-9]
    R0 = ro.matrix_from_quaternion(random_quats(300))
    R1 = R0 @ Rotation.from_rotvec(axes * ang[:, None]).as_matrix()
    np.testing.assert_allclose(ro.rotation_angle(R0, R1), ang, atol=1e-9, rtol=1e-7)
    q0, q1 = ro.quaternion_from_matrix(R0), ro.quaternion_from_matrix(R1)
    np.testing.assert_allclose(ro.quaternion_angle(q0, q1), ang, atol=1e-9, rtol=1e-7)
    np.testing.assert_allclose(ro.quaternion_angle(q0, -q1), ang, atol=1e-9, rtol=1e-7)


def test_transform_and_inverse() -> None:
    R = ro.matrix_from_quaternion(random_quats(50))
    p = RNG.normal(size=(50, 3))
    T = ro.transform(R, p)
    np.testing.assert_allclose(
        ro.invert_transform(T) @ T, np.broadcast_to(np.eye(4), T.shape), atol=1e-14
    )
    np.testing.assert_allclose(ro.invert_transform(T), np.linalg.inv(T), atol=1e-13)


def test_batch_shapes() -> None:
    q = random_quats(24).reshape(2, 3, 4, 4)
    assert ro.matrix_from_quaternion(q).shape == (2, 3, 4, 3, 3)
    assert ro.zyz_from_quaternion(q).shape == (2, 3, 4, 3)
    assert ro.quaternion_from_zyz(ro.zyz_from_quaternion(q)).shape == (2, 3, 4, 4)
    assert ro.quaternion_from_matrix(np.eye(3)).shape == (4,)


unit = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.tuples(unit, unit, unit, unit).filter(lambda t: sum(x * x for x in t) > 1e-6))
def test_property_quaternion_matrix_round_trip(t: tuple[float, float, float, float]) -> None:
    q = np.array(t) / np.linalg.norm(t)
    back = ro.quaternion_from_matrix(ro.matrix_from_quaternion(q))
    assert ro.quaternion_angle(back, q) < 1e-7
    assert abs(abs(float(back @ q)) - 1.0) < 1e-12


@settings(max_examples=200, deadline=None)
@given(st.floats(-np.pi, np.pi), st.floats(0.0, np.pi), st.floats(-np.pi, np.pi))
def test_property_zyz_reproduces_rotation(psi: float, theta: float, phi: float) -> None:
    R = ro.matrix_from_zyz([psi, theta, phi])
    e = ro.zyz_from_matrix(R)
    assert 0.0 <= e[1] <= np.pi
    assert ro.rotation_angle(ro.matrix_from_zyz(e), R) < 1e-8
