"""Rotation conversions against hand-written matrices and angles."""
import numpy as np
import pytest

from ngc_ros.data.rotations import (
    RotationShapeError,
    euler_to_rotmat,
    expmap_to_euler,
    expmap_to_rotmat,
    quaternion_to_expmap,
    rotmat_to_euler,
    rotmat_to_expmap,
    rotmat_to_quaternion,
)

HALF_PI = np.pi / 2


def rot_x(a: float) -> np.ndarray:
    """Column-vector rotation by ``a`` about x, written out."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def test_quarter_turn_about_z_gives_the_known_matrix_and_euler_angles():
    r = np.array([0.0, 0.0, HALF_PI])
    np.testing.assert_allclose(expmap_to_rotmat(r), [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
                               atol=1e-15)
    # rotmat2euler: e3 = atan2(R01, R00) = atan2(-1, 0).
    np.testing.assert_allclose(expmap_to_euler(r), [0.0, 0.0, -HALF_PI], atol=1e-15)


def test_quarter_turn_about_x_gives_the_known_matrix_and_euler_angles():
    r = np.array([HALF_PI, 0.0, 0.0])
    np.testing.assert_allclose(expmap_to_rotmat(r), [[1, 0, 0], [0, 0, -1], [0, 1, 0]],
                               atol=1e-15)
    # e1 = atan2(R12, R22) = atan2(-1, 0).
    np.testing.assert_allclose(expmap_to_euler(r), [-HALF_PI, 0.0, 0.0], atol=1e-15)


def test_euler_convention_is_rx_ry_rz_of_negated_angles():
    e1, e2, e3 = 0.3, -0.5, 1.1
    matrix = rot_x(-e1) @ rot_y(-e2) @ rot_z(-e3)
    np.testing.assert_allclose(rotmat_to_euler(matrix), [e1, e2, e3], atol=1e-12)
    np.testing.assert_allclose(euler_to_rotmat(np.array([e1, e2, e3])), matrix, atol=1e-12)


def test_gimbal_lock_angles_reproduce_the_matrix():
    # R02 = -1 exactly: e2 = +pi/2, e3 = 0 and e1 carries the remaining rotation.
    matrix = rot_x(-0.4) @ np.array([[0.0, 0, -1], [0, 1, 0], [1, 0, 0]])
    angles = rotmat_to_euler(matrix)
    np.testing.assert_allclose(angles, [0.4, HALF_PI, 0.0], atol=1e-12)
    np.testing.assert_allclose(euler_to_rotmat(angles), matrix, atol=1e-12)
    matrix = rot_x(1.2) @ np.array([[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]])  # R02 = +1
    np.testing.assert_allclose(rotmat_to_euler(matrix), [-1.2, -HALF_PI, 0.0], atol=1e-12)


def test_zero_and_tiny_exp_maps_are_exact():
    np.testing.assert_array_equal(expmap_to_rotmat(np.zeros(3)), np.eye(3))
    tiny = np.array([1e-9, -2e-9, 3e-9])
    expected = np.eye(3) + np.array([[0, -3e-9, -2e-9], [3e-9, 0, -1e-9], [2e-9, 1e-9, 0]])
    np.testing.assert_allclose(expmap_to_rotmat(tiny), expected, rtol=0, atol=1e-17)
    np.testing.assert_allclose(rotmat_to_expmap(expected), tiny, rtol=1e-6, atol=1e-20)


def test_half_turn_is_stable_in_both_directions():
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    matrix = expmap_to_rotmat(np.pi * axis)
    np.testing.assert_allclose(matrix, 2 * np.outer(axis, axis) - np.eye(3), atol=1e-15)
    back = rotmat_to_expmap(matrix)
    # pi * axis and -pi * axis are the same rotation.
    assert np.allclose(back, np.pi * axis, atol=1e-12) or np.allclose(back, -np.pi * axis,
                                                                       atol=1e-12)
    near = (np.pi - 1e-7) * axis
    np.testing.assert_allclose(rotmat_to_expmap(expmap_to_rotmat(near)), near, atol=1e-9)


def test_round_trips_on_a_batch():
    rng = np.random.default_rng(3)
    axes = rng.normal(size=(4, 50, 3))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    expmaps = axes * rng.uniform(0.0, np.pi * 0.999, size=(4, 50, 1))
    matrices = expmap_to_rotmat(expmaps)
    assert matrices.shape == (4, 50, 3, 3)
    np.testing.assert_allclose(matrices @ np.swapaxes(matrices, -1, -2),
                               np.broadcast_to(np.eye(3), matrices.shape), atol=1e-14)
    np.testing.assert_allclose(rotmat_to_expmap(matrices), expmaps, atol=1e-10)
    np.testing.assert_allclose(euler_to_rotmat(rotmat_to_euler(matrices)), matrices,
                               atol=1e-12)
    quaternions = rotmat_to_quaternion(matrices)
    assert (quaternions[..., 0] >= 0).all()
    np.testing.assert_allclose(quaternion_to_expmap(-quaternions), expmaps, atol=1e-10)


def test_quarter_turn_quaternion():
    q = rotmat_to_quaternion(rot_z(HALF_PI))
    np.testing.assert_allclose(q, [np.sqrt(0.5), 0, 0, np.sqrt(0.5)], atol=1e-15)


def test_wrong_shape_is_rejected_with_the_shape_in_the_message():
    with pytest.raises(RotationShapeError, match=r'trailing shape \(3,\).*\(4,\)'):
        expmap_to_rotmat(np.zeros(4))
    with pytest.raises(RotationShapeError, match='rotation matrices'):
        rotmat_to_euler(np.zeros((2, 3)))
