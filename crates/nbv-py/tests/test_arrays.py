"""The array API: nbv.rank, nbv.view_information, nbv.gain_nats, Camera, PoseGaussian."""

import math

import numpy as np
import pytest

import nbv
from conftest import SCENES


def scene_arrays(scene):
    return dict(
        camera=scene.camera,
        belief=scene.belief,
        points=scene.points,
        candidates=scene.candidates,
        sigma_px=scene.sigma_px,
        normals=scene.normals,
        ids=scene.ids,
        lam=scene.lam,
        current_view=scene.current_view,
        translation_weight=scene.translation_weight,
        rotation_weight=scene.rotation_weight,
    )


def assert_same_ranking(a, b):
    """Same views in the same order, same counts; numbers equal to rounding.

    A scene's poses are quaternions; the array API takes 4x4 matrices, and the
    quaternion the pose crate recovers from a matrix can differ from the file's in the
    last bit, so the gains can differ in the last digits (not the order)."""
    assert a.ids == b.ids
    assert np.array_equal(a.seen, b.seen)
    assert np.array_equal(a.index, b.index)
    for name in ("gain", "cost", "score", "posterior_std", "t_world_camera"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-12, atol=1e-15, err_msg=name)
    assert a.lam == b.lam
    assert a.prior_entropy == pytest.approx(b.prior_entropy, rel=1e-12)


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.name)
def test_array_ranking_equals_the_scene_ranking(path):
    scene = nbv.Scene.from_file(path)
    expected = scene.rank()
    from_arrays = nbv.rank(**scene_arrays(scene))
    assert_same_ranking(from_arrays, expected)
    # Fortran order and strided views read the same numbers, bit for bit.
    args = scene_arrays(scene)
    args["points"] = np.asfortranarray(args["points"])
    args["candidates"] = np.asfortranarray(args["candidates"])
    padded = np.zeros((args["normals"].shape[0], 6))
    padded[:, ::2] = args["normals"]
    args["normals"] = padded[:, ::2]
    assert not args["normals"].flags.c_contiguous
    assert nbv.rank(**args, threads=1).to_json() == from_arrays.to_json()
    # Only the best two: the full ranking's first two, bit for bit.
    for threads in (1, 2):
        best = nbv.rank(**scene_arrays(scene), threads=threads, top=2)
        assert best.to_json() == from_arrays.to_json(top=2)


def pinhole():
    return nbv.Camera(500.0, 500.0, 320.0, 240.0, 640, 480, near=0.1)


def belief_at(z, variance=1e-4):
    t = np.eye(4)
    t[2, 3] = z
    return nbv.PoseGaussian(t, np.eye(6) * variance)


def test_rank_from_arrays_worked_example():
    # One point at the optical centre 2 m away: J has rank 2 with J00 = J11 = 250²,
    # so the gain is ½·2·ln(1 + 1e-4 · 250²) nats (the ranking core's doc example).
    behind = np.eye(4)
    behind[2, 3] = 4.0
    candidates = np.stack([behind, np.eye(4)])
    ranking = nbv.rank(pinhole(), belief_at(2.0), np.zeros((1, 3)), candidates, ids=["behind", "front"])
    assert ranking.ids == ["front", "behind"]
    assert ranking.gain[0] == pytest.approx(math.log(1.0 + 6.25), rel=1e-12)
    assert ranking.gain[1] == 0.0
    assert list(ranking.seen) == [1, 0]
    assert list(ranking.index) == [1, 0]
    assert ranking.prior_std == pytest.approx([0.01] * 6, rel=1e-14)
    # Default ids are the input positions.
    assert nbv.rank(pinhole(), belief_at(2.0), np.zeros((1, 3)), candidates).ids == ["1", "0"]
    assert "best" in repr(ranking)


def test_view_information_and_gain():
    camera = pinhole()
    t_world_object = np.eye(4)
    t_world_object[2, 3] = 2.0
    j = nbv.view_information(camera, t_world_object, np.zeros((1, 3)), np.eye(4), sigma_px=2.0)
    assert j.shape == (6, 6)
    # du/dρx = f / z = 250 px/m, so J[0][0] = 250² / σ².
    assert j[0, 0] == pytest.approx(250.0**2 / 4.0, rel=1e-12)
    assert j[1, 1] == pytest.approx(250.0**2 / 4.0, rel=1e-12)
    assert np.array_equal(j, j.T)
    covariance = np.eye(6) * 1e-4
    gain = nbv.gain_nats(covariance, j)
    expected = 0.5 * np.linalg.slogdet(np.eye(6) + covariance @ j)[1]
    assert gain == pytest.approx(expected, rel=1e-12)
    # The ranking's gain of the same view is the same number.
    ranking = nbv.rank(camera, nbv.PoseGaussian(t_world_object, covariance), np.zeros((1, 3)), np.eye(4)[None], sigma_px=2.0)
    assert ranking.gain[0] == pytest.approx(gain, rel=1e-12)
    # Seen from behind (normal pointing away), nothing is seen.
    j_back = nbv.view_information(camera, t_world_object, np.zeros((1, 3)), np.eye(4), normals=np.array([[0.0, 0.0, 1.0]]))
    assert np.array_equal(j_back, np.zeros((6, 6)))
    assert nbv.gain_nats(covariance, j_back) == 0.0


def test_camera_and_belief_accessors():
    camera = nbv.Camera(600, 610, 320, 240, 640, 480, distortion=(-0.1, 0.01, 0.0, 0.0, 0.0))
    assert (camera.fx, camera.fy, camera.cx, camera.cy) == (600.0, 610.0, 320.0, 240.0)
    assert (camera.width, camera.height, camera.near) == (640, 480, 0.05)
    assert camera.distortion == (-0.1, 0.01, 0.0, 0.0, 0.0)
    assert "Camera(" in repr(camera)
    covariance = np.diag([1e-4, 4e-4, 9e-4, 1e-2, 4e-2, 9e-2])
    t = nbv.se3.exp(np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6]))
    belief = nbv.PoseGaussian(t, covariance)
    assert np.array_equal(belief.t_world_object, t) or np.allclose(belief.t_world_object, t, atol=1e-15)
    assert np.array_equal(belief.covariance, covariance)
    assert belief.std == pytest.approx([0.01, 0.02, 0.03, 0.1, 0.2, 0.3], rel=1e-15)
    expected_entropy = 0.5 * math.log((2 * math.pi * math.e) ** 6 * np.prod(np.diag(covariance)))
    assert belief.entropy_nats == pytest.approx(expected_entropy, rel=1e-12)
    # A right-perturbation covariance is unchanged by a change of frame.
    moved = belief.in_frame(nbv.se3.exp(np.array([1.0, 0, 0, 0, 0, 0.3])))
    assert np.array_equal(moved.covariance, covariance)
    inverse = belief.inverse()
    assert np.allclose(inverse.t_world_object, np.linalg.inv(t), atol=1e-14)
    assert np.allclose(inverse.covariance, nbv.covariance.right_of_inverse(t, covariance), rtol=0, atol=1e-18)
    assert "PoseGaussian(" in repr(belief)


POINTS = np.zeros((2, 3))
CANDIDATES = np.eye(4)[None]


@pytest.mark.parametrize(
    "points, candidates, message",
    [
        (POINTS.astype(np.float32), CANDIDATES, r"^points: expected a float64 numpy array of shape \(N, 3\), got an array of dtype float32 and shape \(2, 3\)$"),
        (POINTS.astype(np.int64), CANDIDATES, r"^points: expected a float64 numpy array of shape \(N, 3\), got an array of dtype int64"),
        ([[0.0, 0.0, 0.0]], CANDIDATES, r"^points: expected a float64 numpy array of shape \(N, 3\), got list$"),
        (np.zeros((2, 2)), CANDIDATES, r"^points: expected shape \(N, 3\), got \(2, 2\)$"),
        (np.zeros(3), CANDIDATES, r"^points: expected shape \(N, 3\), got \(3,\)$"),
        (np.array([[0.0, np.nan, 0.0]]), CANDIDATES, r"^points: entry \(0, 1\) is NaN; every entry must be finite$"),
        (POINTS, np.eye(4), r"^candidates: expected shape \(K, 4, 4\), got \(4, 4\)$"),
        (POINTS, np.zeros((1, 4, 3)), r"^candidates: expected shape \(K, 4, 4\), got \(1, 4, 3\)$"),
        (POINTS, np.full((1, 4, 4), np.inf), r"^candidates: entry \(0, 0, 0\) is inf"),
    ],
)
def test_wrong_shapes_dtypes_and_values_raise_value_error(points, candidates, message):
    with pytest.raises(ValueError, match=message):
        nbv.rank(pinhole(), belief_at(2.0), points, candidates)


def test_bad_values_raise_value_error_with_the_rust_message():
    skew = np.eye(4)[None].copy()
    skew[0, 0, 1] = 0.5
    with pytest.raises(ValueError, match=r"^candidates\[0\]: matrix is not a rotation"):
        nbv.rank(pinhole(), belief_at(2.0), POINTS, skew)
    not_homogeneous = np.eye(4)
    not_homogeneous[3, 0] = 0.1
    with pytest.raises(ValueError, match=r"^t_world_object: matrix is not homogeneous: entry \(3, 0\) is 0.1"):
        nbv.PoseGaussian(not_homogeneous, np.eye(6))
    not_spd = np.eye(6)
    not_spd[5, 5] = -1.0
    with pytest.raises(ValueError, match=r"^covariance: .*not positive definite: its diagonal entry 5"):
        nbv.PoseGaussian(np.eye(4), not_spd)
    asymmetric = np.eye(6)
    asymmetric[0, 1] = 0.5
    with pytest.raises(ValueError, match=r"^covariance: .*not symmetric"):
        nbv.PoseGaussian(np.eye(4), asymmetric)
    with pytest.raises(ValueError, match=r"^covariance: expected shape \(6, 6\), got \(5, 5\)$"):
        nbv.PoseGaussian(np.eye(4), np.eye(5))
    with pytest.raises(ValueError, match="^sigma_px: "):
        nbv.rank(pinhole(), belief_at(2.0), POINTS, CANDIDATES, sigma_px=-1.0)
    with pytest.raises(ValueError, match=r"^ids: expected 1 ids \(one per candidate\), got 2$"):
        nbv.rank(pinhole(), belief_at(2.0), POINTS, CANDIDATES, ids=["a", "b"])
    with pytest.raises(ValueError, match="used twice"):
        nbv.rank(pinhole(), belief_at(2.0), POINTS, np.stack([np.eye(4)] * 2), ids=["a", "a"])
    with pytest.raises(ValueError, match="empty"):
        nbv.rank(pinhole(), belief_at(2.0), POINTS, np.zeros((0, 4, 4)))
    with pytest.raises(ValueError, match=r"^normals: expected one per point"):
        nbv.rank(pinhole(), belief_at(2.0), POINTS, CANDIDATES, normals=np.ones((1, 3)))
    with pytest.raises(ValueError, match="^normals: "):
        nbv.rank(pinhole(), belief_at(2.0), POINTS, CANDIDATES, normals=np.ones((2, 3)))
    with pytest.raises(ValueError, match="^lambda must be finite and non-negative"):
        nbv.rank(pinhole(), belief_at(2.0), POINTS, CANDIDATES, lam=float("nan"))
    with pytest.raises(ValueError, match="^cost weight"):
        nbv.rank(pinhole(), belief_at(2.0), POINTS, CANDIDATES, translation_weight=-1.0)
    with pytest.raises(ValueError, match="^threads: "):
        nbv.rank(pinhole(), belief_at(2.0), POINTS, CANDIDATES, threads=1000)
    with pytest.raises(ValueError, match="^Camera: "):
        nbv.Camera(-1.0, 500.0, 320.0, 240.0, 640, 480)
    with pytest.raises(ValueError, match="^near: "):
        nbv.Camera(500.0, 500.0, 320.0, 240.0, 640, 480, near=0.0)
    with pytest.raises(ValueError, match=r"^distortion: expected OpenCV's 5 coefficients \(k1, k2, p1, p2, k3\), got 4$"):
        nbv.Camera(500.0, 500.0, 320.0, 240.0, 640, 480, distortion=[0.0] * 4)
    with pytest.raises(ValueError, match="^information: "):
        nbv.gain_nats(np.eye(6), -np.eye(6))
    with pytest.raises(ValueError, match="^covariance: "):
        nbv.gain_nats(np.zeros((6, 6)), np.eye(6))


def test_a_numerical_failure_is_a_runtime_error():
    # A pixel noise of 1e-300 makes the information overflow: not the input's shape or
    # range, a computation beyond f64.
    with pytest.raises(RuntimeError, match="not finite|overflow|cannot be computed|rejected"):
        nbv.rank(pinhole(), belief_at(2.0), np.array([[0.1, 0.0, 0.0], [0.0, 0.1, 0.0]]), CANDIDATES, sigma_px=1e-300)


def test_foundationpose_pose_and_camera_pose():
    # ob_in_cam as FoundationPose returns it: float32, a turn about z, 0.6 m ahead.
    angle = 0.3
    ob_in_cam = np.eye(4, dtype=np.float32)
    ob_in_cam[:2, :2] = [[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]]
    ob_in_cam[:3, 3] = [0.02, -0.01, 0.6]
    t_world_camera = nbv.se3.exp(np.array([0.1, 0.2, 1.0, 0.0, 0.4, 0.0]))
    belief = nbv.PoseGaussian.from_foundationpose(
        ob_in_cam.astype(np.float64), translation_std=0.01, rotation_std=0.05, t_world_camera=t_world_camera
    )
    assert np.allclose(belief.t_world_object, t_world_camera @ ob_in_cam.astype(np.float64), atol=1e-6)
    assert belief.std == pytest.approx([0.01] * 3 + [0.05] * 3, rel=1e-12)
    # The top three rows suffice; the camera pose defaults to the identity.
    top = nbv.PoseGaussian.from_foundationpose(ob_in_cam[:3].astype(np.float64), 0.01, 0.05)
    assert np.allclose(top.t_world_object, ob_in_cam, atol=1e-6)
    with pytest.raises(ValueError, match=r"^ob_in_cam: expected a float64"):
        nbv.PoseGaussian.from_foundationpose(ob_in_cam, 0.01, 0.05)
    with pytest.raises(ValueError, match=r"^ob_in_cam: expected shape \(4, 4\) or \(3, 4\), got \(2, 4\)$"):
        nbv.PoseGaussian.from_foundationpose(np.zeros((2, 4)), 0.01, 0.05)
    bad_row = np.eye(4)
    bad_row[3, 3] = 2.0
    with pytest.raises(ValueError, match="^ob_in_cam: last row must be 0 0 0 1"):
        nbv.PoseGaussian.from_foundationpose(bad_row, 0.01, 0.05)
    with pytest.raises(ValueError, match="^rotation_std: must be positive"):
        nbv.PoseGaussian.from_foundationpose(np.eye(4), 0.01, -0.05)
