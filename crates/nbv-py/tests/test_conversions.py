"""nbv.se3 and nbv.covariance, checked with the numbers and tolerances of pose-belief's
own tests (crates/pose-belief/tests/it/conversions.rs)."""

import math

import numpy as np
import pytest

import nbv
from nbv import covariance, se3


def mean():
    """The Rust test's mean: far from the origin and rotated, so lever arms matter."""
    return se3.exp(np.array([1.5, -2.0, 0.7, 0.4, -0.9, 1.3]))


def cov():
    """The Rust test's full covariance, std 4e-3 to 1e-2: A·Aᵀ with A[r][c] below."""
    a = np.empty((6, 6))
    for r in range(6):
        for c in range(6):
            x = float((r * 5 + c * 3) % 7) - 3.0
            a[r, c] = (4.0 + r if r == c else 0.6 * x) * 1e-3
    return a @ a.T


def poses():
    return [
        np.eye(4),
        mean(),
        se3.exp(np.array([-3.0, 0.1, 10.0, 0.0, math.pi - 1e-6, 0.0])),
        se3.exp(np.array([0.0, 5.0, 0.0, 0.0, 0.0, 0.0])),
    ]


def assert_close(got, want, tol):
    """As the Rust tests' assert_close: |got − want| ≤ tol · max(1, max |want|) per entry."""
    scale = max(1.0, float(np.abs(want).max()))
    assert np.all(np.abs(got - want) <= tol * scale), np.abs(got - want).max()


def test_round_trips_are_exact_to_the_rust_tolerances():
    c = cov()
    for t in poses():
        assert_close(covariance.right_from_left(t, covariance.left_from_right(t, c)), c, 1e-12)
        back = covariance.right_from_ros_parent_frame(t, covariance.ros_parent_frame_from_right(t, c))
        assert_close(back, c, 1e-14)
        inv = covariance.right_of_inverse(t, c)
        assert_close(covariance.right_of_inverse(np.linalg.inv(t), inv), c, 1e-12)
        t_ow = se3.exp(np.array([0.3, 0.2, -0.1, 0.5, 0.1, -0.2]))
        left = covariance.left_from_right(t, c)
        back = covariance.left_in_frame(np.linalg.inv(t_ow), covariance.left_in_frame(t_ow, left))
        assert_close(back, left, 1e-12)
        assert np.array_equal(covariance.right_in_frame(t_ow, c), c)
    # Permutations and identities are bit-exact.
    assert np.array_equal(covariance.right_from_gtsam(covariance.gtsam_from_right(c)), c)
    assert np.array_equal(covariance.right_from_ros_child_frame(covariance.ros_child_frame_from_right(c)), c)
    assert np.array_equal(covariance.ros_child_frame_from_right(c), c)
    flat = covariance.to_row_major(c)
    assert flat.shape == (36,)
    assert np.array_equal(flat, c.reshape(36))
    assert np.array_equal(covariance.from_row_major(flat), c)


def test_gtsam_block_layout():
    c = cov()
    g = covariance.gtsam_from_right(c)
    assert np.array_equal(g[:3, :3], c[3:, 3:])
    assert np.array_equal(g[3:, 3:], c[:3, :3])
    assert np.array_equal(g[:3, 3:], c[3:, :3])


def test_left_from_right_is_the_adjoint_sandwich():
    c, t = cov(), mean()
    ad = se3.adjoint(t)
    assert_close(covariance.left_from_right(t, c), ad @ c @ ad.T, 1e-15)
    # The lever arm makes the left covariance genuinely different.
    assert np.abs(covariance.left_from_right(t, c) - c).max() > np.abs(c).max()


def test_se3_exp_log_adjoint():
    xi = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    t = se3.exp(xi)
    assert t.shape == (4, 4)
    assert np.array_equal(t[3], [0.0, 0.0, 0.0, 1.0])
    assert np.allclose(t[:3, :3] @ t[:3, :3].T, np.eye(3), atol=1e-15)
    assert_close(se3.log(t), xi, 1e-14)
    # Ad(T) xi' = vee(T hat(xi') T^-1): check through exp.
    other = np.array([0.05, -0.02, 0.01, 0.03, 0.0, -0.04])
    lhs = t @ se3.exp(other) @ np.linalg.inv(t)
    assert_close(lhs, se3.exp(se3.adjoint(t) @ other), 1e-12)
    # Pure translation: Exp([ρ; 0]) = (I, ρ).
    assert np.array_equal(se3.exp(np.array([1.0, 2.0, 3.0, 0, 0, 0]))[:3, 3], [1.0, 2.0, 3.0])
    assert np.array_equal(se3.log(np.eye(4)), np.zeros(6))


def test_conversion_arguments_are_checked():
    with pytest.raises(ValueError, match=r"^xi: expected shape \(6,\), got \(3,\)$"):
        se3.exp(np.zeros(3))
    with pytest.raises(ValueError, match=r"^t: matrix is not homogeneous"):
        se3.log(np.ones((4, 4)))
    with pytest.raises(ValueError, match=r"^cov: expected shape \(6, 6\), got \(36,\)$"):
        covariance.gtsam_from_right(np.zeros(36))
    with pytest.raises(ValueError, match=r"^flat: expected shape \(36,\), got \(6, 6\)$"):
        covariance.from_row_major(np.zeros((6, 6)))
    with pytest.raises(ValueError, match=r"^t_other_world: expected a float64"):
        covariance.left_in_frame(np.eye(4, dtype=np.float32), cov())
    with pytest.raises(ValueError, match=r"^cov: entry \(2, 3\) is NaN"):
        bad = cov()
        bad[2, 3] = np.nan
        covariance.left_from_right(np.eye(4), bad)


def test_package_layout():
    assert nbv.se3.exp is se3.exp
    assert set(covariance.__all__) <= set(dir(covariance))
    assert nbv.__version__ == "0.1.0"
    for name in nbv.__all__:
        assert getattr(nbv, name).__doc__, name
