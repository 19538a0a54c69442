"""Parallel loops on joblib's backends, and the thread limits of workers."""

import threading

import pytest
from joblib import parallel_config, register_parallel_backend
from joblib._parallel_backends import ThreadingBackend

from sklearn_gvgplace.utils import dask_worker_config, worker_env
from sklearn_gvgplace.utils._parallel import parallel_starmap


def _where(i, j):
    return i + j, threading.get_ident()


@pytest.mark.parametrize("n_jobs", [None, 1])
def test_parallel_starmap_one_job_runs_here_in_order(n_jobs):
    # Even under a backend asked for explicitly (Dask's and Ray's would
    # otherwise ship the jobs to the cluster).
    with parallel_config(backend="threading", n_jobs=2):
        out = parallel_starmap(_where, [(i, 10) for i in range(5)], n_jobs=n_jobs)
    assert [r for r, _ in out] == [10, 11, 12, 13, 14]
    assert {t for _, t in out} == {threading.get_ident()}


def test_parallel_starmap_in_parallel_keeps_order():
    out = parallel_starmap(
        _where, [(i, 1) for i in range(6)], n_jobs=2, prefer="threads"
    )
    assert [r for r, _ in out] == [1, 2, 3, 4, 5, 6]
    assert threading.get_ident() not in {t for _, t in out}


def test_worker_env():
    env = worker_env(2)
    assert set(env) >= {
        "OMP_NUM_THREADS",
        "MKL_NUM_THREADS",
        "OPENBLAS_NUM_THREADS",
        "NUMBA_NUM_THREADS",
    }
    assert set(env.values()) == {"2"}
    for bad in [0, 1.5, True, "1"]:
        with pytest.raises(ValueError, match="n_threads"):
            worker_env(bad)


def test_dask_worker_config():
    prefix = "distributed.nanny.pre-spawn-environ."
    config = dask_worker_config(3)
    assert all(key.startswith(prefix) for key in config)
    # The thread limits of worker_env, and dask's malloc trim unset.
    assert {k: v for k, v in config.items() if v is not None} == {
        prefix + k: v for k, v in worker_env(3).items()
    }
    assert config[prefix + "MALLOC_TRIM_THRESHOLD_"] is None
    with pytest.raises(ValueError, match="n_threads"):
        dask_worker_config(0)


def test_dask_worker_config_unsets_dask_default():
    dask = pytest.importorskip("dask")
    pytest.importorskip("distributed")  # its defaults: the key to unset
    key = "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"
    assert dask.config.get(key) is not None
    with dask.config.set(dask_worker_config()):
        assert dask.config.get(key) is None
        assert (
            dask.config.get(key.replace("MALLOC_TRIM_THRESHOLD_", "NUMBA_NUM_THREADS"))
            == "1"
        )
    assert dask.config.get(key) is not None


class _NoStreamBackend(ThreadingBackend):
    # Like Ray's joblib backend, which cannot stream its results.
    supports_return_generator = False


@pytest.mark.parametrize("backend", ["threading", "no-stream"])
@pytest.mark.parametrize("n_jobs", [None, 2])
def test_parallel_starmap_generator(backend, n_jobs):
    register_parallel_backend("no-stream", _NoStreamBackend)
    with parallel_config(backend=backend):
        out = parallel_starmap(
            _where, [(i, 0) for i in range(4)], n_jobs=n_jobs, return_as="generator"
        )
        assert not isinstance(out, list)
        assert [r for r, _ in out] == [0, 1, 2, 3]
    with pytest.raises(ValueError, match="return_as"):
        parallel_starmap(_where, [(1, 2)], return_as="tuple")
