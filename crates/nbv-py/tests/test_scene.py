"""Scenes: rankings and selections equal the `nbv` command's JSON exactly."""

import json
import os
import signal
import time

import numpy as np
import pytest

import nbv
from conftest import SCENES


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.name)
def test_ranking_text_equals_the_cli(path, cli):
    ranking = nbv.Scene.from_file(path).rank()
    assert ranking.to_json() == cli("rank", path, "--format", "json")
    assert ranking.to_json(top=3) == cli("rank", path, "--format", "json", "--top", "3")
    # Ranking only the best three gives the same document.
    best = nbv.Scene.from_file(path).rank(top=3)
    assert len(best) == min(3, len(ranking))
    assert best.to_json() == cli("rank", path, "--format", "json", "--top", "3")


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.name)
def test_ranking_columns_equal_the_cli_numbers(path, cli):
    doc = json.loads(cli("rank", path, "--format", "json"))
    ranking = nbv.Scene.from_file(path).rank()
    views = doc["views"]
    assert len(ranking) == len(views)
    assert ranking.ids == [v["id"] for v in views]
    # json reads back the shortest round-trip text, so equality is bit for bit.
    assert np.array_equal(ranking.gain, [v["gain"] for v in views])
    assert np.array_equal(ranking.cost, [v["cost"] for v in views])
    assert np.array_equal(ranking.score, [v["score"] for v in views])
    assert np.array_equal(ranking.seen, [v["seen"] for v in views])
    assert np.array_equal(ranking.hidden, [v["hidden"] for v in views])
    assert np.array_equal(ranking.posterior_std, [v["posterior_std"] for v in views])
    assert ranking.posterior_std.shape == (len(views), 6)
    assert ranking.prior_entropy == doc["prior_entropy"]
    assert np.array_equal(ranking.prior_std, doc["prior_std"])
    assert ranking.std_axes == doc["std_axes"] == ["rho_x", "rho_y", "rho_z", "phi_x", "phi_y", "phi_z"]
    assert ranking.lam == doc["lambda"]
    translations = ranking.t_world_camera[:, :3, 3]
    assert np.array_equal(translations, [v["pose"]["translation"] for v in views])
    # Rank order: score descending, ties to the smaller id.
    assert np.all(np.diff(ranking.score) <= 0)


def test_hypothesis_bounds_equal_the_cli(cli):
    path = SCENES[0].parent / "hypotheses" / "box-two-poses.json"
    doc = json.loads(cli("rank", path, "--format", "json"))
    ranking = nbv.Scene.from_file(path).rank()
    bounds = ranking.hypothesis_mi
    assert bounds.shape == (len(doc["views"]), 2)
    assert np.array_equal(bounds[:, 0], [v["hypothesis_mi"]["lower"] for v in doc["views"]])
    assert np.array_equal(bounds[:, 1], [v["hypothesis_mi"]["upper"] for v in doc["views"]])
    assert np.all(bounds[:, 0] <= bounds[:, 1])
    # One Gaussian: no bounds.
    assert nbv.Scene.from_file(SCENES[0]).rank().hypothesis_mi is None
    # The step-by-step loop keeps one Gaussian and refuses hypotheses by name.
    with pytest.raises(ValueError, match="nbv.ActiveLoop .* needs a single Gaussian belief"):
        nbv.ActiveLoop(nbv.Scene.from_file(path))


def test_threads_do_not_change_the_ranking(demo_path):
    scene = nbv.Scene.from_file(demo_path)
    serial = scene.rank(threads=1)
    assert serial.to_json() == scene.rank(threads=2).to_json() == scene.rank().to_json()


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_a_forked_child_ranks_on_two_threads(demo_path):
    # The parent now keeps a two-thread pool (nbv::parallel keeps one per size). A fork
    # copies the pool but not its threads: the child must build its own, not wait on
    # threads that are not there.
    scene = nbv.Scene.from_file(demo_path)
    expected = scene.rank(threads=2).to_json()
    pid = os.fork()
    if pid == 0:
        ok = False
        try:
            ok = nbv.Scene.from_file(demo_path).rank(threads=2).to_json() == expected
        finally:
            os._exit(0 if ok else 1)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            assert os.waitstatus_to_exitcode(status) == 0, "the child's ranking differed"
            return
        time.sleep(0.05)
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)
    pytest.fail("a forked child hung ranking on two threads")


def test_lambda_override_equals_the_cli_flag(demo_path, cli):
    ranking = nbv.Scene.from_file(demo_path).rank(lam=0.5)
    assert ranking.lam == 0.5
    assert ranking.to_json() == cli("rank", demo_path, "--format", "json", "--lambda", "0.5")


@pytest.mark.parametrize(
    "method, path, extra",
    [("greedy", False, []), ("greedy", True, ["--path"]), ("distorted", False, [])],
)
def test_selection_equals_the_cli(method, path, extra, demo_path, cli):
    selection = nbv.Scene.from_file(demo_path).select(3, method=method, path=path)
    text = cli("select", demo_path, "-k", "3", "--method", method, "--format", "json", *extra)
    assert selection.to_json() == text
    doc = json.loads(text)
    assert selection.ids == [p["id"] for p in doc["selected"]]
    assert np.array_equal(selection.marginal_gain, [p["marginal_gain"] for p in doc["selected"]])
    assert np.array_equal(selection.cost, [p["cost"] for p in doc["selected"]])
    assert np.array_equal(selection.score, [p["score"] for p in doc["selected"]])
    assert selection.total_gain == doc["total_gain"]
    assert selection.total_cost == doc["total_cost"]
    assert selection.total_score == doc["total_score"]
    assert selection.upper_bound == doc["upper_bound"]
    assert np.array_equal(selection.posterior_std, doc["posterior_std"])
    assert selection.visit_order == [v["id"] for v in doc["visits"]]
    assert selection.method == method
    assert selection.lam == doc["lambda"]
    assert len(selection) == 3
    # Diminishing returns: each pick is worth at most the bound.
    assert selection.total_gain <= selection.upper_bound


def test_select_rejects_bad_options(demo_path):
    scene = nbv.Scene.from_file(demo_path)
    with pytest.raises(ValueError, match=r'^method: expected "greedy" or "distorted", got "lazy"'):
        scene.select(2, method="lazy")
    with pytest.raises(ValueError, match="^path: selection along a path needs greedy"):
        scene.select(2, method="distorted", path=True)
    with pytest.raises(ValueError, match="^threads: must be 1 to 256"):
        scene.rank(threads=0)
    with pytest.raises(ValueError, match="^lam: lambda must be finite and non-negative, got -1"):
        scene.rank(lam=-1.0)


def test_scene_round_trips_through_json(demo_path):
    scene = nbv.Scene.from_file(demo_path)
    again = nbv.Scene.from_json(scene.to_json())
    assert again.to_json() == scene.to_json()
    assert again.rank().to_json() == scene.rank().to_json()
    scene.check()


def test_scene_exposes_its_data(demo_path):
    scene = nbv.Scene.from_file(demo_path)
    doc = json.loads(demo_path.read_text())
    assert len(scene) == len(doc["candidates"]) == 32
    assert scene.ids == [c["id"] for c in doc["candidates"]]
    assert scene.points.shape == (200, 3)
    assert np.array_equal(scene.points, doc["object"]["points"])
    assert np.array_equal(scene.normals, doc["object"]["normals"])
    assert scene.candidates.shape == (32, 4, 4)
    assert np.array_equal(scene.candidates[0][:3, 3], doc["candidates"][0]["pose"]["translation"])
    assert np.array_equal(scene.current_view[:3, 3], doc["current_view"]["translation"])
    assert np.array_equal(scene.belief.covariance, doc["object"]["covariance"])
    assert (scene.camera.fx, scene.camera.width, scene.camera.near) == (600.0, 640, 0.05)
    assert scene.camera.distortion is None
    assert (scene.sigma_px, scene.lam) == (1.0, 2.0)
    assert (scene.translation_weight, scene.rotation_weight) == (1.0, 0.0)
    assert "32 candidates" in repr(scene)
