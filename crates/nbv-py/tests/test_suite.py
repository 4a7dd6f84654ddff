"""nbv.suite: serial and on a Dask LocalCluster of 2 worker processes, the same records."""

import json
import subprocess

import pytest

import nbv
import nbv.suite

N_SCENES = 20


@pytest.fixture(scope="module")
def scene_paths(tmp_path_factory, nbv_bin):
    folder = tmp_path_factory.mktemp("suite")
    paths = []
    for i in range(N_SCENES):
        path = folder / f"scene-{i:02}.json"
        shape = ("box", "cylinder", "sphere")[i % 3]
        subprocess.run(
            [str(nbv_bin), "generate", "--shape", shape, "--points", "40", "--views", "10",
             "--seed", str(i), "--layout", "hemisphere", "--lambda", "0.5", "-o", str(path)],
            check=True,
        )
        paths.append(path)
    return paths


SPEC = dict(k=2, policies=["greedy", "lazy", "random", "ring", "oracle"], trials=2, seed=11, stop="std:0.002,0.02+views:4")


def without_time(records):
    return [{key: value for key, value in r.items() if key != "seconds"} for r in records]


def test_one_scene_evaluates(scene_paths):
    out = nbv.suite.evaluate(scene_paths[0], 0, **SPEC)
    records = out["records"]
    assert [r["policy"] for r in records] == SPEC["policies"]
    greedy, lazy, oracle = records[0], records[1], records[4]
    assert greedy["selected"] == lazy["selected"]
    assert len(greedy["selected"]) == 2
    # C(10, 2) = 45 sets: the oracle ran, and nothing beats it or exceeds the bound.
    assert greedy["total_gain"] <= oracle["optimum"] + 1e-12 <= greedy["upper_bound"] + 2e-12
    assert all(r["scene"] == "scene-00.json" and r["trials"] == 2 for r in records)
    # The suite seed and the index decide everything: the same call, the same records.
    again = nbv.suite.evaluate(scene_paths[0], 0, **SPEC)
    assert without_time(again["records"]) == without_time(records)


def test_bad_spec_and_scene_raise_value_error(scene_paths, tmp_path):
    with pytest.raises(ValueError, match="^policies: unknown policy `best`"):
        nbv.suite.evaluate(scene_paths[0], policies=["best"])
    with pytest.raises(ValueError, match="^k: must be at least 1, got 0$"):
        nbv.suite.evaluate(scene_paths[0], k=0)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"version": 3}))
    with pytest.raises(ValueError, match="version"):
        nbv.suite.evaluate(bad)


def test_dask_local_cluster_equals_serial(scene_paths):
    distributed = pytest.importorskip("dask.distributed")
    serial = nbv.suite.run(scene_paths, dataframe=False, **SPEC)
    assert len(serial) == N_SCENES * len(SPEC["policies"])
    assert [r["scene_index"] for r in serial[:: len(SPEC["policies"])]] == list(range(N_SCENES))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            assert len(client.scheduler_info()["workers"]) == 2
            parallel = nbv.suite.run(scene_paths, client=client, dataframe=False, **SPEC)
    # Bit for bit: json floats round-trip exactly, so == compares the f64 values.
    assert without_time(parallel) == without_time(serial)
