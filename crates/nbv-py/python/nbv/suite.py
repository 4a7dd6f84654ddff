"""Benchmark suites: every policy of nbv-eval on many scene files, serially or on Dask.

Each scene is one task: ``nbv-eval``'s ``evaluate_scene`` (the runner ``nbv eval`` uses)
on the scene file at its path, with its seeds derived from the suite seed and the
scene's index only, so a scene's records are the same whichever worker or process
runs it, and the same serially or on a cluster (bit for bit, except the timing field
``seconds``). Workers read the scenes from their paths: nothing but the path, the index
and the spec goes through the scheduler, so on a multi-machine cluster the files must
be at the same paths on every worker (a shared file system).

    import nbv.suite
    records = nbv.suite.run(paths, k=3)                     # serially, in this process
    from dask.distributed import Client
    with Client("tcp://scheduler:8786") as client:           # or Client(LocalCluster(...))
        records = nbv.suite.run(paths, k=3, client=client)

The result is one row per scene and policy (a list of dicts, or a pandas DataFrame when
pandas is installed and ``dataframe`` is not False), scene-major in the given order,
policies in the spec's order: ``scene``, ``scene_index``, ``policy``, ``k``,
``selected``, ``total_gain`` (nats), ``total_cost``, ``total_score``, ``upper_bound``,
``views_to_stop``, ``final_translation_error`` (m), ``final_rotation_error`` (rad),
``mean_nees``, ``seconds`` and the rest of ``nbv eval --format json``'s records.
"""

import os
from pathlib import Path

from ._nbv import evaluate_scene as _evaluate_scene

POLICIES = ("greedy", "lazy", "distorted", "random", "ring", "oracle")


def evaluate(path, scene_index=0, *, k=3, policies=None, trials=1, seed=0, stop=None, label=None):
    """One scene: ``{"records": [...], "not_computed": [...]}`` (one record per policy
    run; a policy that was not run, such as the oracle on too many sets, says why).

    ``policies``: names from ``POLICIES`` (default: all); ``trials``: simulated loops per
    policy; ``seed``: the suite seed; ``stop``: the loop's rule in ``nbv simulate
    --stop`` syntax (default ``nbv eval``'s). Raises ``ValueError`` for a bad scene or
    spec, ``RuntimeError`` for a numerical failure. Releases the GIL.
    """
    path = os.fspath(path)
    if label is None:
        label = Path(path).name
    return _evaluate_scene(path, label, scene_index, k, policies, trials, seed, stop)


def _task(path, label, scene_index, k, policies, trials, seed, stop):
    return _evaluate_scene(path, label, scene_index, k, policies, trials, seed, stop)


def run(scenes, *, k=3, policies=None, trials=1, seed=0, stop=None, labels=None, client=None, dataframe=None):
    """Every scene of ``scenes`` (paths), serially or as one Dask task each on
    ``client`` (a ``dask.distributed.Client``); the records in the given order.

    ``labels`` name the scenes in the records (default: the file names). Returns a
    pandas DataFrame when pandas is installed (``dataframe=None``) or asked for
    (``dataframe=True``), else a list of dicts. Same arguments as :func:`evaluate`.
    """
    paths = [os.fspath(p) for p in scenes]
    if labels is None:
        labels = [Path(p).name for p in paths]
    if len(labels) != len(paths):
        raise ValueError(f"labels: expected {len(paths)} labels (one per scene), got {len(labels)}")
    policies = list(policies) if policies is not None else None
    args = [(p, label, i, k, policies, trials, seed, stop) for i, (p, label) in enumerate(zip(paths, labels))]
    if client is None:
        outputs = [_task(*a) for a in args]
    else:
        # One task per scene; pure=False: a task's key does not depend on a hash of its
        # arguments, so two equal scenes at two indices are still two tasks.
        futures = [client.submit(_task, *a, pure=False) for a in args]
        outputs = client.gather(futures)
    records = [r for out in outputs for r in out["records"]]
    return _table(records, dataframe)


def _table(records, dataframe):
    if dataframe is False:
        return records
    try:
        import pandas
    except ImportError:
        if dataframe:
            raise
        return records
    return pandas.DataFrame.from_records(records)


__all__ = ["POLICIES", "evaluate", "run"]
