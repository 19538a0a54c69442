"""Independent tasks on the active joblib backend, and worker thread limits.

The package never schedules work itself: its ``n_jobs`` loops go through
:class:`joblib.Parallel`, so ``joblib.parallel_config(backend="dask")`` (a
``dask.distributed`` cluster) or Ray's joblib backend run them unchanged.
"""

from numbers import Integral

from joblib.parallel import get_active_backend
from sklearn.utils.parallel import Parallel, delayed

__all__ = ["dask_worker_config", "parallel_starmap", "worker_env"]

# The variables joblib's loky backend sets in its own workers (numba's among
# them); Dask's nanny sets only OMP, MKL and OpenBLAS, Ray only OMP.
_THREAD_VARIABLES = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "BLIS_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMBA_NUM_THREADS",
    "NUMEXPR_NUM_THREADS",
)


def parallel_starmap(func, jobs, *, n_jobs=None, return_as="list", **parallel_params):
    """``[func(*args) for args in jobs]``, in parallel when ``n_jobs`` asks.

    ``n_jobs=None`` or ``1`` runs the jobs here, in order. joblib's Dask and
    Ray backends ignore ``n_jobs=1`` and would ship the jobs to the cluster,
    also from inside a task that already runs on a worker.

    Parameters
    ----------
    func : callable
        Picklable (module-level) when the backend uses processes.
    jobs : iterable of tuple
        Positional arguments of each call, consumed as the calls are made.
    n_jobs : int, default=None
        Passed to :class:`joblib.Parallel`; None means 1.
    return_as : {"list", "generator"}, default="list"
        A generator gives each result, in order, as soon as it is there (on
        backends that can stream them, all at the end on the others).
    **parallel_params : dict
        Other :class:`joblib.Parallel` parameters (``prefer``, ...).

    Returns
    -------
    results : list or generator
        One result per job, in the order of ``jobs``.
    """
    if return_as not in ("list", "generator"):
        raise ValueError(f"return_as must be 'list' or 'generator'; got {return_as!r}.")
    if n_jobs is None or n_jobs == 1:
        results = (func(*args) for args in jobs)
        return list(results) if return_as == "list" else results
    stream = return_as == "generator" and getattr(
        get_active_backend()[0], "supports_return_generator", False
    )
    # Ray's backend cannot stream its results: they come all at once.
    results = Parallel(
        n_jobs=n_jobs, return_as="generator" if stream else "list", **parallel_params
    )(delayed(func)(*args) for args in jobs)
    return iter(results) if return_as == "generator" else results


def worker_env(n_threads=1):
    """Environment variables that limit a worker process's thread pools.

    Give them to the worker processes of a cluster when they start: numba
    reads ``NUMBA_NUM_THREADS`` and torch ``OMP_NUM_THREADS`` when first
    imported, the BLAS libraries when loaded. With ``n_threads`` equal to the
    threads per worker, numba's parallel kernels, torch and BLAS use one core
    per task and nothing oversubscribes. ``ray.init(runtime_env={"env_vars":
    worker_env()})`` or ``export`` lines in a batch script; for Dask,
    :func:`dask_worker_config` gives them as the nanny's pre-spawn
    environment (``LocalCluster(env=...)`` sets them after numba has read
    its own). See the "Running on a cluster" page of the docs.

    Parameters
    ----------
    n_threads : int, default=1
        Threads per pool; the threads per worker.

    Returns
    -------
    env : dict of str to str

    Examples
    --------
    >>> from sklearn_gvgplace.utils import worker_env
    >>> env = worker_env()
    >>> env["NUMBA_NUM_THREADS"], env["OMP_NUM_THREADS"]
    ('1', '1')
    """
    if (
        not isinstance(n_threads, Integral)
        or isinstance(n_threads, bool)
        or n_threads < 1
    ):
        raise ValueError(f"n_threads must be an integer >= 1; got {n_threads!r}.")
    return dict.fromkeys(_THREAD_VARIABLES, str(int(n_threads)))


def dask_worker_config(n_threads=1):
    """Dask configuration that starts a cluster's workers ready for this package.

    Pass it to ``dask.config.set`` around the ``LocalCluster`` (or put it in
    the workers' dask configuration). Two settings of the nanny's
    ``pre-spawn-environ``, the environment a worker process starts with:

    - the thread limits of :func:`worker_env`, so that numba, torch and BLAS
      use ``n_threads`` threads each;
    - no ``MALLOC_TRIM_THRESHOLD_``. Dask sets it to 64 KiB by default, so
      that a worker hands freed memory back to the system at once. That also
      turns off glibc's adaptive ``mmap`` threshold: every large numpy array
      is then mapped and unmapped anew, and its pages faulted in again. The
      package's per-map work allocates many such arrays; measured on 2
      workers (``benchmarks/bench_distributed.py``), dask's setting made
      ``make_buildings`` tasks cost 1.35 times their CPU time in one
      process, this one 1.1 times. A worker then keeps the memory it
      freed for its next task instead of returning it.

    A variable already set in the environment of the process that starts
    the cluster still reaches the workers: a process that has started a
    cluster with dask's default carries ``MALLOC_TRIM_THRESHOLD_`` from then
    on (the nanny sets it in its own environment before spawning).

    Parameters
    ----------
    n_threads : int, default=1
        Threads per pool; the threads per worker.

    Returns
    -------
    config : dict
        Dotted ``distributed.nanny.pre-spawn-environ.*`` keys; ``None``
        unsets a variable dask would set.

    See Also
    --------
    worker_env : the same thread limits as environment variables (Ray,
        batch scripts).

    Examples
    --------
    >>> from sklearn_gvgplace.utils import dask_worker_config
    >>> config = dask_worker_config()
    >>> config["distributed.nanny.pre-spawn-environ.NUMBA_NUM_THREADS"]
    '1'
    >>> config["distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"] is None
    True

    Then, with ``dask.distributed`` installed::

        import dask
        from dask.distributed import Client, LocalCluster

        with dask.config.set(dask_worker_config()):
            cluster = LocalCluster(n_workers=2, threads_per_worker=1)
        client = Client(cluster)
    """
    prefix = "distributed.nanny.pre-spawn-environ."
    config = {prefix + k: v for k, v in worker_env(n_threads).items()}
    config[prefix + "MALLOC_TRIM_THRESHOLD_"] = None
    return config


def _thread_counts():
    """Threads of numba, torch and the BLAS / OpenMP pools in this process.

    Run on the workers (``client.run(_thread_counts)``) to check their limits.
    """
    import numba
    import threadpoolctl
    import torch

    pools = sorted({p["num_threads"] for p in threadpoolctl.threadpool_info()})
    return {
        "numba": numba.get_num_threads(),
        "torch": torch.get_num_threads(),
        "blas_openmp": pools,
    }
