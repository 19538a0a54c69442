"""Benchmark: 1 against 2 dask.distributed workers (or Ray) through joblib.

Times, on a LocalCluster of 1 worker and then of 2 (one thread each, thread
pools limited by ``worker_env()``), ``make_buildings(8, n_jobs=-1)`` and a
4-candidate ``GridSearchCV`` of ``make_gvg_pipeline`` (3 small buildings,
2 layers, few epochs, one fold per map) under
``joblib.parallel_config(backend="dask")``. Prints the times, the speed-up of
2 workers over 1 (target >= 1.7 on 2 cores), whether the results are
identical, and the load average of the machine beside each figure (other
users' work slows the 2-worker run most). The workers are started and warmed
up (imports, numba caches) before the clock starts.

Run: ``PYTHONPATH=. python benchmarks/bench_distributed.py [--repeat 2] [--ray]``
(the workers import the package from the environment or from PYTHONPATH).
"""

import argparse
import os
import time

import numpy as np
from joblib import Parallel, delayed, parallel_config
from sklearn.model_selection import GridSearchCV, GroupKFold

from sklearn_gvgplace import NodeTable, labeled_accuracy, make_gvg_pipeline
from sklearn_gvgplace.datasets import make_buildings
from sklearn_gvgplace.utils import worker_env
from sklearn_gvgplace.utils._parallel import _thread_counts

GRID = {"fuse__estimator__lambda_graph": [0.0, 1.0], "gvg__n_layers": [1, 2]}


def load():
    return "load {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def buildings(n):
    return make_buildings(n, random_state=0, n_jobs=-1)


def grid_search(X):
    pipe = make_gvg_pipeline(
        n_layers=2,
        hidden_layer_sizes=(32, 8),
        pretrain_epochs=2,
        finetune_epochs=10,
        random_state=0,
        torch_num_threads=1,
    )
    search = GridSearchCV(
        pipe, GRID, scoring=labeled_accuracy, cv=GroupKFold(n_splits=3), n_jobs=-1
    )
    return search.fit(X, X.labels, groups=X.map_ids)


def timed(func, repeat, *args):
    best, out = np.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        out = func(*args)
        best = min(best, time.perf_counter() - start)
    return best, out


def run(backend, repeat, n_buildings, X):
    print(f"  {backend}: {load()} before")
    with parallel_config(backend=backend):
        t_build, graphs = timed(buildings, repeat, n_buildings)
        print(f"  make_buildings({n_buildings}): {t_build:.2f} s ({load()})")
        t_search, search = timed(grid_search, repeat, X)
        print(f"  GridSearchCV 4 candidates x 3 folds: {t_search:.2f} s ({load()})")
    return {"build": (t_build, graphs), "search": (t_search, search)}


def dask_cluster(n_workers):
    import dask
    from distributed import Client, LocalCluster

    limits = {
        f"distributed.nanny.pre-spawn-environ.{k}": v for k, v in worker_env().items()
    }
    with dask.config.set(limits):
        cluster = LocalCluster(
            n_workers=n_workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
    client = Client(cluster)
    threads = {str(c) for c in client.run(_thread_counts).values()}
    print(f"{n_workers} worker(s), threads per worker: {threads}")
    return cluster, client


def warm_up():
    """Imports and numba caches, run on every worker off the clock."""
    graphs = make_buildings(2, scale=0.2, random_state=1)
    X = NodeTable.from_graphs(graphs)
    make_gvg_pipeline(
        n_layers=2, hidden_layer_sizes=(8,), pretrain_epochs=1, finetune_epochs=1
    ).fit(X, X.labels)


def same_results(a, b):
    ga, gb = a["build"][1], b["build"][1]
    graphs = len(ga) == len(gb) and all(
        x.name == y.name
        and np.array_equal(x.positions, y.positions)
        and np.array_equal(x.scans, y.scans)
        and np.array_equal(x.labels, y.labels)
        for x, y in zip(ga, gb)
    )
    ra, rb = a["search"][1].cv_results_, b["search"][1].cv_results_
    keys = [k for k in ra if k.startswith("split") or k == "mean_test_score"]
    search = all(np.array_equal(ra[k], rb[k]) for k in keys)
    return graphs, search


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1, help="best of N runs")
    parser.add_argument("--n-buildings", type=int, default=8)
    parser.add_argument("--ray", action="store_true", help="also Ray, 1 and 2 CPUs")
    args = parser.parse_args()

    X = NodeTable.from_graphs(make_buildings(3, scale=0.3, random_state=0))
    print(f"{os.cpu_count()} cores, {len(X)} places in the grid search; {load()}")
    results = {}
    for n_workers in (1, 2):
        cluster, client = dask_cluster(n_workers)
        try:
            client.run(warm_up)
            results[n_workers] = run("dask", args.repeat, args.n_buildings, X)
        finally:
            client.close()
            cluster.close()
    report("dask", results)

    if args.ray:
        import ray
        from ray.util.joblib import register_ray

        results = {}
        for n_cpus in (1, 2):
            env = {**worker_env(), "PYTHONPATH": os.environ.get("PYTHONPATH", "")}
            ray.init(
                num_cpus=n_cpus,
                include_dashboard=False,
                log_to_driver=False,
                runtime_env={"env_vars": env},
            )
            register_ray()
            try:
                print(f"Ray, {n_cpus} CPU(s)")
                with parallel_config(backend="ray"):
                    Parallel(n_jobs=n_cpus)(delayed(warm_up)() for _ in range(n_cpus))
                results[n_cpus] = run("ray", args.repeat, args.n_buildings, X)
            finally:
                ray.shutdown()
        report("ray", results)


def report(backend, results):
    graphs, search = same_results(results[1], results[2])
    print(f"{backend}: 2 workers against 1 (target >= 1.7x)")
    for key, name in [("build", "make_buildings"), ("search", "GridSearchCV")]:
        one, two = results[1][key][0], results[2][key][0]
        print(f"  {name}: {one:.2f} s -> {two:.2f} s, speed-up {one / two:.2f}x")
    print(f"  identical results: buildings {graphs}, grid search scores {search}")


if __name__ == "__main__":
    main()
