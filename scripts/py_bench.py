#!/usr/bin/env python3
"""What a ranking costs from Python on top of the Rust work (issue 14's speed goal: < 5 %).

Times, on the same generated scene and thread count:

- ``nbv bench SCENE --threads T``: the ranking in Rust alone (parsing excluded), its
  best of ``--repeat`` runs;
- ``Scene.rank(threads=T)``: the same ranking called from Python (the scene read once,
  outside the timing, as ``nbv bench`` reads it once);
- ``nbv.rank(...)`` from numpy arrays: reading and checking the arrays and building the
  problem each call, then the ranking;
- ``Scene.rank`` plus reading every column (ids, gain, cost, score, seen,
  posterior_std) into numpy.

in ``--rounds`` interleaved rounds, and prints each side's best time and the Python
overhead over ``nbv bench`` (best against best, and the median over rounds of the
same-round ratio), as JSON lines and a table. Each Python call also gets its overhead
over ``Scene.rank`` in the same process (best against best: what building the problem
from arrays adds, which another process's drift cannot blur) and its page faults per
call (a call that hands memory back to the system and faults it in again shows here
first); the table ends with the load average before and after and the CPU. Run it on a quiet machine, with a release build of both:

    cargo build --release -p nbv-cli
    pip install ./crates/nbv-py            # release build of the extension
    python scripts/py_bench.py             # 10 000 views x 1000 points, 1 and 2 threads

``--views 40 --points 30 --repeat 2 --rounds 2`` checks that the script runs (seconds). The scene is
``nbv generate --shape box --points M --views N --seed 0`` unless ``--scene`` is given.

``--suite [SCENE ...]`` measures ``nbv.suite`` instead (docs/python.md's "scenes per
second per core"): the scenes (default: benchmarks/suites/standard/scenes/*.json) run
serially, then on a Dask ``LocalCluster`` of ``--workers`` single-threaded worker
processes, with ``--k`` and ``--trials``; it prints scenes/s and scenes/s per core, and
checks that both runs gave the same records.
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbv

REPO = Path(__file__).resolve().parents[1]


def default_nbv():
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "nbv"


def min_seconds(f, repeat, faults):
    """The best of `repeat` calls of `f`; adds the calls' minor page faults to `faults[0]`."""
    best = float("inf")
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(repeat):
        start = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - start)
    faults[0] += resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before
    return best


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            info = dict(
                (k.strip(), v.strip()) for k, _, v in (line.partition(":") for line in f) if v
            )
    except OSError:
        return "unknown CPU"
    return f"{info.get('model name', '?')} (family {info.get('cpu family', '?')} model {info.get('model', '?')})"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--nbv", type=Path, default=default_nbv(), help="the nbv binary (default: target/release/nbv)")
    parser.add_argument("--scene", type=Path, help="scene file (default: generate one)")
    parser.add_argument("--views", type=int, default=10_000)
    parser.add_argument("--points", type=int, default=1000)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeat", type=int, default=5, help="timed calls per round (best kept)")
    parser.add_argument("--rounds", type=int, default=9, help="interleaved Rust/Python rounds")
    parser.add_argument("--suite", nargs="*", type=Path, help="time nbv.suite on these scenes instead")
    parser.add_argument("--workers", type=int, default=2, help="--suite: Dask worker processes")
    parser.add_argument("--k", type=int, default=3, help="--suite: views per set")
    parser.add_argument("--trials", type=int, default=1, help="--suite: loop trials per policy")
    args = parser.parse_args()
    if args.suite is not None:
        suite_bench(args)
        return
    if not args.nbv.is_file():
        sys.exit(f"no nbv binary at {args.nbv}: cargo build --release -p nbv-cli, or pass --nbv")

    with tempfile.TemporaryDirectory() as tmp:
        scene_path = args.scene
        if scene_path is None:
            scene_path = Path(tmp) / "scene.json"
            subprocess.run(
                [str(args.nbv), "generate", "--shape", "box", "--points", str(args.points),
                 "--views", str(args.views), "--seed", "0", "-o", str(scene_path)],
                check=True,
            )
        scene = nbv.Scene.from_file(scene_path)
        arrays = dict(
            camera=scene.camera, belief=scene.belief, points=scene.points,
            candidates=scene.candidates, sigma_px=scene.sigma_px, normals=scene.normals,
            ids=scene.ids, lam=scene.lam, current_view=scene.current_view,
            translation_weight=scene.translation_weight, rotation_weight=scene.rotation_weight,
        )
        rows = []
        load_before = os.getloadavg()
        for threads in args.threads:
            # One untimed call each, as `nbv bench` warms nothing either but the first
            # call from Python also builds the thread pool's stacks and pages the code.
            scene.rank(threads=threads)

            def with_columns():
                r = scene.rank(threads=threads)
                return r.ids, r.gain, r.cost, r.score, r.seen, r.posterior_std

            timed = {
                "Scene.rank": lambda: scene.rank(threads=threads),
                "nbv.rank (arrays)": lambda: nbv.rank(**arrays, threads=threads),
                "Scene.rank + columns": with_columns,
            }
            # This machine's speed drifts by tens of per cent over seconds, more than the
            # overhead being measured. So the Rust and Python timings are interleaved in
            # `--rounds` rounds of `--repeat` calls each, and each side keeps its best call
            # per round: the overhead is the median over rounds of best Python / best Rust
            # in the same round, and the best over all rounds of each side.
            rust_best, py_best = [], {name: [] for name in timed}
            faults = {name: [0] for name in timed}
            for _ in range(args.rounds):
                out = subprocess.run(
                    [str(args.nbv), "bench", str(scene_path), "--threads", str(threads),
                     "--repeat", str(args.repeat), "--format", "json"],
                    check=True, capture_output=True, text=True,
                )
                rust_best.append(json.loads(out.stdout)["min_time"])
                for name, f in timed.items():
                    py_best[name].append(min_seconds(f, args.repeat, faults[name]))
            scene_best = min(py_best["Scene.rank"])
            for name in timed:
                ratios = [py / rust for py, rust in zip(py_best[name], rust_best)]
                row = {
                    "call": name,
                    "threads": threads,
                    "views": len(scene),
                    "points": scene.points.shape[0],
                    "rounds": args.rounds,
                    "repeat": args.repeat,
                    "rust_best_s": min(rust_best),
                    "python_best_s": min(py_best[name]),
                    "overhead_best_percent": 100.0 * (min(py_best[name]) / min(rust_best) - 1.0),
                    "overhead_median_round_percent": 100.0 * (statistics.median(ratios) - 1.0),
                    "over_scene_rank_best_percent": 100.0 * (min(py_best[name]) / scene_best - 1.0),
                    "page_faults_per_call": faults[name][0] / (args.rounds * args.repeat),
                    "load_average_1min": os.getloadavg()[0],
                }
                rows.append(row)
                print(json.dumps(row), flush=True)
    print()
    print(f"{'call':<22} {'threads':>7} {'nbv bench/s':>12} {'python/s':>10} {'best/best':>10} "
          f"{'median round':>13} {'vs Scene.rank':>14} {'faults/call':>12}")
    for r in rows:
        print(f"{r['call']:<22} {r['threads']:>7} {r['rust_best_s']:>12.6f} "
              f"{r['python_best_s']:>10.6f} {r['overhead_best_percent']:>9.2f}% "
              f"{r['overhead_median_round_percent']:>12.2f}% "
              f"{r['over_scene_rank_best_percent']:>13.2f}% {r['page_faults_per_call']:>12.0f}")
    load_after = os.getloadavg()
    print(f"load average (1, 5, 15 min) before {', '.join(f'{x:.2f}' for x in load_before)}; "
          f"after {', '.join(f'{x:.2f}' for x in load_after)}; {cpu_model()}, {os.cpu_count()} CPUs")


def suite_bench(args):
    import nbv.suite

    scenes = args.suite or sorted((REPO / "benchmarks" / "suites" / "standard" / "scenes").glob("*.json"))
    spec = dict(k=args.k, trials=args.trials, dataframe=False)
    start = time.perf_counter()
    serial = nbv.suite.run(scenes, **spec)
    serial_s = time.perf_counter() - start
    rows = [{"run": "serial", "cores": 1, "scenes": len(scenes), "seconds": serial_s}]
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        print("dask.distributed is not installed: serial only", file=sys.stderr)
    else:
        with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
            with Client(cluster) as client:
                nbv.suite.run(scenes[:1], client=client, **spec)  # start-up, untimed
                start = time.perf_counter()
                parallel = nbv.suite.run(scenes, client=client, **spec)
                dask_s = time.perf_counter() - start
        strip = lambda records: [{k: v for k, v in r.items() if k != "seconds"} for r in records]
        if strip(parallel) != strip(serial):
            sys.exit("the Dask records differ from the serial ones")
        rows.append({"run": f"dask LocalCluster x{args.workers}", "cores": args.workers, "scenes": len(scenes), "seconds": dask_s})
    for r in rows:
        r["scenes_per_s"] = r["scenes"] / r["seconds"]
        r["scenes_per_s_per_core"] = r["scenes_per_s"] / r["cores"]
        print(json.dumps(r), flush=True)


if __name__ == "__main__":
    main()
