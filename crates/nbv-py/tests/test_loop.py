"""nbv.ActiveLoop fed with measurements made outside nbv (here: a pinhole projection in
numpy of the true pose, standing in for a pipeline's detector)."""

import numpy as np
import pytest

import nbv


def project(scene, t_world_object, t_world_camera, rng, sigma_px):
    """Pixels of the model points seen by an ideal pinhole (the test's own oracle)."""
    cam = scene.camera
    points = scene.points
    p_world = points @ t_world_object[:3, :3].T + t_world_object[:3, 3]
    t_camera_world = np.linalg.inv(t_world_camera)
    p_camera = p_world @ t_camera_world[:3, :3].T + t_camera_world[:3, 3]
    z = p_camera[:, 2]
    u = cam.fx * p_camera[:, 0] / z + cam.cx
    v = cam.fy * p_camera[:, 1] / z + cam.cy
    normals_camera = scene.normals @ (t_camera_world[:3, :3] @ t_world_object[:3, :3]).T
    facing = np.einsum("ij,ij->i", normals_camera, p_camera) < 0
    # Integer pixels are centres (OpenCV): the image is [-1/2, w - 1/2) x [-1/2, h - 1/2).
    in_image = (u >= -0.5) & (u < cam.width - 0.5) & (v >= -0.5) & (v < cam.height - 0.5)
    seen = (z > cam.near) & in_image & facing
    index = np.flatnonzero(seen)
    uv = np.stack([u[index], v[index]], axis=1) + rng.normal(0.0, sigma_px, (index.size, 2))
    return index, uv


def test_loop_step_by_step(demo_path):
    scene = nbv.Scene.from_file(demo_path)
    rng = np.random.default_rng(7)
    prior = scene.belief
    # The truth: the belief's mean moved by a few millimetres and milliradians.
    truth = prior.t_world_object @ nbv.se3.exp(np.array([0.004, -0.003, 0.002, 0.01, -0.02, 0.015]))
    active = nbv.ActiveLoop(scene, stop="std:0.002,0.02+views:4")
    assert active.stop_reason() is None
    # Before any view, the loop's ranking is the scene's.
    assert active.rank().to_json() == scene.rank().to_json()
    entropies = [prior.entropy_nats]
    while active.stop_reason() is None:
        view = active.next_view()
        assert view is not None and view not in active.taken
        t_world_camera = scene.candidates[scene.ids.index(view)]
        index, uv = project(scene, truth, t_world_camera, rng, scene.sigma_px)
        report = active.update(view, index.tolist(), uv)
        assert report["view_id"] == view
        assert report["measurements"] == index.size > 0
        assert report["outcome"] in ("converged", "no_descent", "iteration_cap")
        assert report["entropy_after"] < report["entropy_before"] == entropies[-1]
        entropies.append(report["entropy_after"])
        assert np.array_equal(active.current_view, t_world_camera)
    reason = active.stop_reason()
    assert reason["kind"] in ("direction_std_reached", "view_budget")
    assert 1 <= active.views_taken <= 4
    assert active.views_taken == len(active.taken)
    assert active.total_cost > 0.0
    # The posterior is tighter than the prior, and closer to the truth than its std says
    # it could be off by (5 sigma per axis, translation and rotation).
    assert np.all(active.belief.std < prior.std)
    error = nbv.se3.log(np.linalg.inv(truth) @ active.belief.t_world_object)
    assert np.all(np.abs(error) < 5 * active.belief.std)
    assert "views taken" in repr(active)


def test_a_view_without_measurements_keeps_the_belief(demo_path):
    scene = nbv.Scene.from_file(demo_path)
    active = nbv.ActiveLoop(scene, stop="views:1")
    view = scene.ids[0]
    report = active.update(view, [], np.zeros((0, 2)))
    assert report["measurements"] == 0 and report["outcome"] is None
    assert np.array_equal(active.belief.covariance, scene.belief.covariance)
    assert active.stop_reason() == {"kind": "view_budget", "views_taken": 1}
    # Costs are charged from the scene's current view; the ranking's cost says how much.
    assert active.total_cost == scene.rank().cost[scene.rank().ids.index(view)]


def test_loop_rejects_bad_input(demo_path):
    scene = nbv.Scene.from_file(demo_path)
    with pytest.raises(ValueError, match="^stop: `views:x` needs a whole number$"):
        nbv.ActiveLoop(scene, stop="views:x")
    with pytest.raises(ValueError, match="^huber_px: must be positive"):
        nbv.ActiveLoop(scene, huber_px=-1.0)
    active = nbv.ActiveLoop(scene, huber_px=3.0)
    with pytest.raises(ValueError, match=r'^view_id: unknown view id "nope" \(32 candidates\)$'):
        active.update("nope", [0], np.zeros((1, 2)))
    with pytest.raises(ValueError, match=r"^uv: expected one pixel per point index"):
        active.update(scene.ids[0], [0, 1], np.zeros((1, 2)))
    with pytest.raises(ValueError, match=r"^uv: expected shape \(N, 2\)"):
        active.update(scene.ids[0], [0], np.zeros((1, 3)))
    with pytest.raises(ValueError, match="^measurement 0 names point 10000, but the object has 200 points$"):
        active.update(scene.ids[0], [10_000], np.full((1, 2), 300.0))
    active.update(scene.ids[0], [], np.zeros((0, 2)))
    with pytest.raises(ValueError, match="taken already"):
        active.update(scene.ids[0], [], np.zeros((0, 2)))
