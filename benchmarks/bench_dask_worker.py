"""Benchmark: is a dask worker slower than this process at the same serial work?

Times ``make_buildings(8)`` run serially (``n_jobs=1``), ``--repeat`` times,
in this process (its numba, torch and BLAS pools at one thread) and then as
one task on a one-worker ``LocalCluster`` started with
``dask_worker_config()``, with dask's statistical profiler on (its default:
it samples the worker's stack every 10 ms) and off. Prints each run's wall
and CPU seconds (the CPU of the whole worker process, its dask threads
included). Equal figures mean that a worker is not slower at the work
itself.

Then, on a cluster of two such workers, the buildings of the same
``make_buildings(8)`` one task each (``client.map``), ``--repeat`` times:
the wall time and the CPU time of the threads that made the buildings
(``time.thread_time`` in each task), against the same tasks made one after
the other in this process. More task CPU on two workers than in one
process is the work slowing down when two run at once, beside the client
and the scheduler (which ``LocalCluster`` keeps in this process). Each
repeat also times the same tasks returning their buildings to the client
(what ``make_buildings`` does) instead of a number.

Run: ``OMP_NUM_THREADS=1 PYTHONPATH=. python benchmarks/bench_dask_worker.py
[--repeat 3] [--n-buildings 8]``
"""

import argparse
import time

import dask
import numpy as np
from distributed import Client, LocalCluster

from sklearn_gvgplace.datasets import make_buildings
from sklearn_gvgplace.datasets._synthetic._buildings import (
    _SEED_MAX,
    _make_one,
    _plan_buildings,
)
from sklearn_gvgplace.utils import dask_worker_config


def serial_buildings(n_buildings):
    """Wall and CPU seconds of one serial ``make_buildings`` here."""
    wall, cpu = time.perf_counter(), time.process_time()
    make_buildings(n_buildings, scale=1.0, random_state=0)
    return time.perf_counter() - wall, time.process_time() - cpu


def building_jobs(n_buildings, random_state=0, variety=None, **ranges):
    """The ``(style, keyword arguments)`` of each building of
    ``make_buildings(n_buildings, variety=variety, random_state=random_state,
    **ranges)``, drawn as it draws them (``ranges``: its ``furniture_range``
    and ``corridor_width_range``)."""
    seeds = np.random.RandomState(random_state).randint(_SEED_MAX, size=n_buildings)
    return _plan_buildings(n_buildings, seeds.tolist(), variety, 1.0, {}, **ranges)


def timed_building(*job):
    """One building; returns the CPU seconds of this thread it took."""
    start = time.thread_time()
    _make_one(*job)
    return time.thread_time() - start


def line(name, runs):
    cells = ", ".join(f"{wall:.2f} s ({cpu:.2f} CPU s)" for wall, cpu in runs)
    best = min(wall for wall, _ in runs)
    print(f"{name:34s} best {best:.2f} s | {cells}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--n-buildings", type=int, default=8)
    args = parser.parse_args()

    import numba
    import threadpoolctl
    import torch

    numba.set_num_threads(1)
    torch.set_num_threads(1)
    with threadpoolctl.threadpool_limits(1):
        serial_buildings(args.n_buildings)  # imports and numba caches
        here = [serial_buildings(args.n_buildings) for _ in range(args.repeat)]
    line("this process", here)
    for profile in (True, False):
        config = dask_worker_config()
        config["distributed.worker.profile.enabled"] = profile
        with dask.config.set(config):
            cluster = LocalCluster(
                n_workers=1,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
            )
        client = Client(cluster)
        try:
            client.submit(serial_buildings, args.n_buildings, pure=False).result()
            there = [
                client.submit(serial_buildings, args.n_buildings, pure=False).result()
                for _ in range(args.repeat)
            ]
        finally:
            client.close()
            cluster.close()
        line(f"1 dask worker, profiler {'on' if profile else 'off'}", there)

    jobs = building_jobs(args.n_buildings)
    with threadpoolctl.threadpool_limits(1):
        serial = [sum(timed_building(*job) for job in jobs) for _ in range(args.repeat)]
    print(
        f"{len(jobs)} buildings one after the other here: task CPU "
        + ", ".join(f"{cpu:.2f} s" for cpu in serial)
    )
    with dask.config.set(dask_worker_config()):
        cluster = LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        )
    client = Client(cluster)
    try:
        client.gather(client.map(timed_building, *zip(*jobs), pure=False))
        for _ in range(args.repeat):
            wall = time.perf_counter()
            cpu = client.gather(client.map(timed_building, *zip(*jobs), pure=False))
            wall = time.perf_counter() - wall
            returned = time.perf_counter()
            client.gather(client.map(_make_one, *zip(*jobs), pure=False))
            returned = time.perf_counter() - returned
            print(
                f"{len(jobs)} tasks on 2 dask workers: {wall:.2f} s, task CPU "
                f"{sum(cpu):.2f} s ({sum(cpu) / min(serial):.2f}x this process's); "
                f"returning the buildings instead: {returned:.2f} s"
            )
    finally:
        client.close()
        cluster.close()


if __name__ == "__main__":
    main()
