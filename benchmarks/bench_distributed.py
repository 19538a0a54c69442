"""Benchmark: 1 against 2 dask.distributed workers (or Ray) through joblib.

Times, with 1 worker and then on a LocalCluster of 2 (one thread each,
started with ``dask_worker_config()``: thread pools limited as by
``worker_env()``, and no ``MALLOC_TRIM_THRESHOLD_``, which dask sets by
default and ``--dask-malloc-trim`` keeps, for comparison),
``make_buildings(8, n_jobs=-1)`` and a 4-candidate ``GridSearchCV`` of
``make_gvg_pipeline`` (3 small buildings, 2 layers, few epochs, one fold per
map) under
``joblib.parallel_config(backend="dask")``. Prints the times, the speed-up of
2 workers over 1 (target >= 1.7 on 2 cores), whether the results are
identical, the CPU seconds the worker processes used per wall second (the
cores they actually got: 2 workers on a busy machine may get fewer than 2),
the ceiling (the work 2 busy processes do against 1, before and after), the
workload ceiling (two processes making the same buildings at once, no
cluster, against one: what the hardware allows this work),
and the load average of the machine beside each figure (other users' work
slows the 2-worker run most). The workers are started and warmed up
(imports, numba caches) before the clock starts. joblib runs the tasks of a
1-core cluster in the calling process, so "1 worker" is this process with its
pools at one thread. ``--ray`` adds Ray with 2 CPUs.

Run: ``PYTHONPATH=. python benchmarks/bench_distributed.py [--repeat 2] [--ray]
[--scale 1.0] [--grid layers|equal] [--search-scale 0.3] [--refit]
[--dask-malloc-trim] [--dask-no-profile]``
(the workers import the package from the environment or from PYTHONPATH).
"""

import argparse
import contextlib
import functools
import os
import time

import numpy as np
from joblib import Parallel, delayed, parallel_config
from sklearn.model_selection import GridSearchCV, GroupKFold

from sklearn_gvgplace import NodeTable, labeled_accuracy, make_gvg_pipeline
from sklearn_gvgplace.datasets import make_buildings
from sklearn_gvgplace.utils import dask_worker_config, worker_env
from sklearn_gvgplace.utils._parallel import _thread_counts

# Two grids of 4 candidates. "layers" (the figures of docs/cluster.rst) mixes
# fits of one and two layers, so its 12 fits are of two lengths and one worker
# idles at the end (greedy dispatch caps 2 workers near 1.8x); "equal" varies
# parameters that leave a fit's cost alone, so the cap is 2x.
GRIDS = {
    "layers": {"fuse__estimator__lambda_graph": [0.0, 1.0], "gvg__n_layers": [1, 2]},
    "equal": {
        "fuse__estimator__lambda_graph": [0.5, 1.0],
        "fuse__estimator__weight_decay": [1e-4, 1e-3],
    },
}
GRID = GRIDS["layers"]


def load():
    return "load {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def buildings(n, scale):
    return make_buildings(n, scale=scale, random_state=0, n_jobs=-1)


# The refit on all maps after the search is one fit, serial whatever the
# workers (Amdahl: with 12 fold fits it caps 2 workers at about 1.8x);
# --refit times it too.
REFIT = False


def grid_search(X):
    # One network per layer, as when the figures of docs/cluster.rst were made.
    pipe = make_gvg_pipeline(
        n_layers=2,
        ensemble=False,
        hidden_layer_sizes=(32, 8),
        pretrain_epochs=2,
        finetune_epochs=10,
        random_state=0,
        torch_num_threads=1,
    )
    search = GridSearchCV(
        pipe,
        GRID,
        scoring=labeled_accuracy,
        cv=GroupKFold(n_splits=3),
        n_jobs=-1,
        refit=REFIT,
    )
    return search.fit(X, X.labels, groups=X.map_ids)


def timed(func, repeat, cpu, *args):
    """Best wall time of ``repeat`` runs, the cores the workers got, and
    their CPU seconds per run."""
    best, out = np.inf, None
    cpu_start, wall_start = cpu(), time.perf_counter()
    for _ in range(repeat):
        start = time.perf_counter()
        out = func(*args)
        best = min(best, time.perf_counter() - start)
    cpu_seconds = cpu() - cpu_start
    cores = cpu_seconds / (time.perf_counter() - wall_start)
    return best, out, cores, cpu_seconds / repeat


def run(backend, repeat, n_buildings, X, cpu, scale=1.0):
    print(f"  {backend}: {load()} before")
    with parallel_config(backend=backend):
        t_build, graphs, cores, cpu_s = timed(
            buildings, repeat, cpu, n_buildings, scale
        )
        print(
            f"  make_buildings({n_buildings}): {t_build:.2f} s, "
            f"workers' CPU / wall {cores:.2f}, {cpu_s:.2f} CPU s per run ({load()})"
        )
        t_search, search, cores, cpu_s = timed(grid_search, repeat, cpu, X)
        print(
            f"  GridSearchCV 4 candidates x 3 folds: {t_search:.2f} s, "
            f"workers' CPU / wall {cores:.2f}, {cpu_s:.2f} CPU s per run ({load()})"
        )
    return {"build": (t_build, graphs), "search": (t_search, search)}


def _spin(seconds):
    start, n = time.perf_counter(), 0
    while time.perf_counter() - start < seconds:
        n += 1
    return n


def ceiling(seconds=1.5):
    """Work of 2 busy processes over that of 1: the speed-up 2 workers can get now.

    On an idle 2-core machine about 2; when other users' work is given the
    cores, less (the machine's load average does not show how the cores are
    shared out).
    """
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(2) as pool:
        pool.map(_spin, [0.1, 0.1])
        one = pool.apply(_spin, (seconds,))
        two = sum(pool.map(_spin, [seconds, seconds], chunksize=1))
    return two / one


def _timed_buildings(n_buildings, scale):
    start = time.perf_counter()
    make_buildings(n_buildings, scale=scale, random_state=0)
    return time.perf_counter() - start


def _single_threaded_worker():
    # The pool's processes keep one_thread() on for their whole life.
    global _ONE_THREAD
    _ONE_THREAD = one_thread()
    _ONE_THREAD.__enter__()
    _timed_buildings(2, 0.2)  # imports and numba caches, off the clock


def workload_ceiling(n_buildings, scale, repeat):
    """Two processes making the same buildings at once, against one alone.

    No cluster: each process times its own ``make_buildings``. With the
    spin loop of :func:`ceiling` this separates what the hardware gives this
    workload (two processes sharing caches and memory bandwidth) from what
    the cluster adds (dispatch, transfer, scheduling).
    """
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(
        2, initializer=_single_threaded_worker
    ) as pool:
        one = min(
            pool.apply(_timed_buildings, (n_buildings, scale)) for _ in range(repeat)
        )
        two = min(
            max(pool.starmap(_timed_buildings, [(n_buildings, scale)] * 2, chunksize=1))
            for _ in range(repeat)
        )
    return one, two


def _cpu_seconds():
    return time.process_time()


def _malloc_trim():
    return os.environ.get("MALLOC_TRIM_THRESHOLD_")


def _profiling():
    import dask

    return dask.config.get("distributed.worker.profile.enabled")


def _workers_cpu(client):
    return sum(client.run(_cpu_seconds).values())


def dask_cluster(n_workers, dask_malloc_trim=False, profile=True):
    import dask
    from distributed import Client, LocalCluster

    config = dask_worker_config()
    if dask_malloc_trim:
        # Leave dask's own default in place, for comparison.
        del config["distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"]
    if not profile:
        config["distributed.worker.profile.enabled"] = False
    with dask.config.set(config):
        cluster = LocalCluster(
            n_workers=n_workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
    client = Client(cluster)
    threads = {str(c) for c in client.run(_thread_counts).values()}
    trim = set(client.run(_malloc_trim).values())
    profiling = set(client.run(_profiling).values())
    print(
        f"{n_workers} worker(s), threads per worker: {threads}, "
        f"MALLOC_TRIM_THRESHOLD_: {trim}, statistical profiler on: {profiling}"
    )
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


@contextlib.contextmanager
def one_thread():
    """This process's numba, torch and BLAS / OpenMP pools at one thread."""
    import numba
    import threadpoolctl
    import torch

    numba_threads, torch_threads = numba.get_num_threads(), torch.get_num_threads()
    numba.set_num_threads(1)
    torch.set_num_threads(1)
    try:
        with threadpoolctl.threadpool_limits(1):
            yield
    finally:
        numba.set_num_threads(numba_threads)
        torch.set_num_threads(torch_threads)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1, help="best of N runs")
    parser.add_argument("--n-buildings", type=int, default=8)
    parser.add_argument("--scale", type=float, default=1.0, help="building size")
    parser.add_argument("--ray", action="store_true", help="also Ray, 2 CPUs")
    parser.add_argument(
        "--refit", action="store_true", help="time the search's final refit too"
    )
    parser.add_argument("--grid", choices=sorted(GRIDS), default="layers")
    parser.add_argument(
        "--dask-malloc-trim",
        action="store_true",
        help="start the workers with dask's MALLOC_TRIM_THRESHOLD_=65536 "
        "instead of dask_worker_config()'s none",
    )
    parser.add_argument(
        "--dask-no-profile",
        action="store_true",
        help="start the workers without dask's statistical profiler "
        "(distributed.worker.profile.enabled: False), which samples the "
        "worker's stack every 10 ms",
    )
    parser.add_argument(
        "--search-scale",
        type=float,
        default=0.3,
        help="size of the grid search's 3 buildings (longer fits: less dispatch)",
    )
    args = parser.parse_args()
    global REFIT, GRID
    REFIT = args.refit
    GRID = GRIDS[args.grid]

    X = NodeTable.from_graphs(
        make_buildings(3, scale=args.search_scale, random_state=0)
    )
    print(
        f"{os.cpu_count()} cores, {len(X)} places in the grid search "
        f"(grid {args.grid!r}: {GRID}); {load()}"
    )
    print(f"ceiling: 2 busy processes do {ceiling():.2f}x the work of 1 ({load()})")
    one, two = workload_ceiling(args.n_buildings, args.scale, max(args.repeat, 2))
    print(
        f"workload ceiling: make_buildings({args.n_buildings}) alone {one:.2f} s, "
        f"in two processes at once {two:.2f} s each: {2 * one / two:.2f}x the work "
        f"of 1, no cluster ({load()})"
    )
    # 1 worker: joblib runs the tasks of a 1-core cluster in the calling
    # process (n_jobs resolves to 1), so the reference runs here, one thread
    # per pool like a worker.
    print("1 worker (this process)")
    with one_thread():
        warm_up()
        cpu = time.process_time
        one = run("sequential", args.repeat, args.n_buildings, X, cpu, args.scale)

    cluster, client = dask_cluster(
        2, args.dask_malloc_trim, profile=not args.dask_no_profile
    )
    try:
        client.run(warm_up)
        # CPU seconds of the worker processes: how many cores they got.
        cpu = functools.partial(_workers_cpu, client)
        two = run("dask", args.repeat, args.n_buildings, X, cpu, args.scale)
    finally:
        client.close()
        cluster.close()
    report("dask", one, two)
    print(f"ceiling after: {ceiling():.2f}x ({load()})")

    if args.ray:
        import ray
        from ray.util.joblib import register_ray

        env = {**worker_env(), "PYTHONPATH": os.environ.get("PYTHONPATH", "")}
        ray.init(
            num_cpus=2,
            include_dashboard=False,
            log_to_driver=False,
            runtime_env={"env_vars": env},
        )
        register_ray()
        try:
            print("Ray, 2 CPUs (workers' CPU not measured)")
            with parallel_config(backend="ray"):
                Parallel(n_jobs=2)(delayed(warm_up)() for _ in range(2))
            two = run(
                "ray", args.repeat, args.n_buildings, X, lambda: np.nan, args.scale
            )
        finally:
            ray.shutdown()
        report("ray", one, two)


def report(backend, one, two):
    graphs, search = same_results(one, two)
    print(f"{backend}: 2 workers against 1 (target >= 1.7x)")
    for key, name in [("build", "make_buildings"), ("search", "GridSearchCV")]:
        t1, t2 = one[key][0], two[key][0]
        print(f"  {name}: {t1:.2f} s -> {t2:.2f} s, speed-up {t1 / t2:.2f}x")
    print(f"  identical results: buildings {graphs}, grid search scores {search}")


if __name__ == "__main__":
    main()
