"""A real cluster (dask.distributed, Ray if installed) gives the serial results.

The workers are separate processes: they import the package installed in the
environment (or the one on PYTHONPATH), and their thread pools are limited by
:func:`~sklearn_gvgplace.utils.worker_env` the way the docs tell users to.
"""

import os

import numpy as np
import pytest
from joblib import Parallel, delayed, parallel_config
from sklearn.model_selection import GroupKFold, cross_validate

import sklearn_gvgplace
from sklearn_gvgplace import (
    MultiLayerGVGTransformer,
    NodeTable,
    labeled_accuracy,
    make_gvg_pipeline,
)
from sklearn_gvgplace.datasets import make_buildings
from sklearn_gvgplace.experiments import Fold, Protocol, run_protocols
from sklearn_gvgplace.utils import dask_worker_config, worker_env
from sklearn_gvgplace.utils._parallel import _thread_counts

pytestmark = pytest.mark.slow

# The workers import the package under test, wherever it is imported from here.
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(sklearn_gvgplace.__file__)))
ENV = {
    **worker_env(),
    "PYTHONPATH": os.pathsep.join(filter(None, [ROOT, os.environ.get("PYTHONPATH")])),
}


def _package_file():
    """What the workers import; a local function, so pickled by value (the
    workers cannot import this test module)."""

    def package_file():
        import sklearn_gvgplace

        return sklearn_gvgplace.__file__

    return package_file


def _environ_getter(name):
    """A function reading one variable of a worker's environment (local, so
    pickled by value)."""

    def get():
        import os

        return os.environ.get(name)

    return get


# torch's reductions may depend on its thread count: one thread here and on
# the workers.
TINY = dict(
    n_layers=2,
    hidden_layer_sizes=(16, 8),
    pretrain_epochs=1,
    finetune_epochs=2,
    random_state=0,
    torch_num_threads=1,
)


@pytest.fixture(scope="module")
def serial():
    graphs = make_buildings(4, scale=0.3, random_state=0)
    X = NodeTable.from_graphs(graphs[:3])
    layered = MultiLayerGVGTransformer(n_layers=2).fit_transform(X)
    cv = _cross_validate(X, n_jobs=None)
    return graphs, X, layered, cv, _protocols(graphs, n_jobs=None)


def _protocols(graphs, n_jobs):
    """Two folds of a cross-building protocol, one map labelled in each."""
    maps = {g.name: g for g in graphs[:3]}
    a, b, c = maps
    protocol = Protocol("abc", "", [Fold([a], [b], "paper"), Fold([b], [c], "paper")])
    pipe = {"gvg": make_gvg_pipeline(**TINY)}
    results = run_protocols(pipe, [protocol], maps, n_jobs=n_jobs)
    return results["predictions"]


def _cross_validate(X, n_jobs):
    return cross_validate(
        make_gvg_pipeline(**TINY),
        X,
        X.labels,
        groups=X.map_ids,
        cv=GroupKFold(n_splits=2),
        scoring=labeled_accuracy,
        return_estimator=True,
        n_jobs=n_jobs,
    )


def _assert_same(serial, graphs, layered, cv, predictions):
    expected_graphs, _, expected_layered, expected_cv, expected_predictions = serial
    assert predictions == expected_predictions
    assert [g.name for g in graphs] == [g.name for g in expected_graphs]
    for a, b in zip(graphs, expected_graphs):
        np.testing.assert_array_equal(a.positions, b.positions)
        np.testing.assert_array_equal(a.scans, b.scans)
        np.testing.assert_array_equal(a.labels, b.labels)
    for level in range(2):
        np.testing.assert_array_equal(
            layered.features(level), expected_layered.features(level)
        )
    np.testing.assert_array_equal(cv["test_score"], expected_cv["test_score"])
    for a, b in zip(cv["estimator"], expected_cv["estimator"]):
        # The first layer's vote: each of its networks, serial against parallel.
        vote, expected_vote = (e.named_steps["fuse"].estimators_[0] for e in (a, b))
        for sae, expected_sae in zip(vote.estimators_, expected_vote.estimators_):
            np.testing.assert_array_equal(sae.transduction_, expected_sae.transduction_)


def _run_on_backend(backend, X):
    with parallel_config(backend=backend):
        graphs = make_buildings(4, scale=0.3, random_state=0, n_jobs=2)
        layered = MultiLayerGVGTransformer(n_layers=2, n_jobs=2).fit_transform(X)
        cv = _cross_validate(X, n_jobs=-1)
        predictions = _protocols(graphs, n_jobs=-1)
    return graphs, layered, cv, predictions


def test_dask_local_cluster_equals_serial(serial):
    dask = pytest.importorskip("dask")
    distributed = pytest.importorskip("distributed")

    # Set before the worker processes spawn, so numba and torch see them.
    config = {
        **dask_worker_config(),
        "distributed.nanny.pre-spawn-environ.PYTHONPATH": ENV["PYTHONPATH"],
    }
    # The nanny copies its pre-spawn environment into this process's.
    trim_here = os.environ.get("MALLOC_TRIM_THRESHOLD_")
    with dask.config.set(config):
        cluster = distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        )
    with cluster, distributed.Client(cluster) as client:
        files = client.run(_package_file())
        assert set(files.values()) == {sklearn_gvgplace.__file__}
        trims = client.run(_environ_getter("MALLOC_TRIM_THRESHOLD_"))
        assert set(trims.values()) == {trim_here}
        counts = client.run(_thread_counts)
        assert len(counts) == 2
        for found in counts.values():
            assert found == {"numba": 1, "torch": 1, "blas_openmp": [1]}
        _assert_same(serial, *_run_on_backend("dask", serial[1]))


def test_ray_equals_serial(serial):
    ray = pytest.importorskip("ray")
    from ray.util.joblib import register_ray

    ray.init(
        num_cpus=2,
        include_dashboard=False,
        log_to_driver=False,
        runtime_env={"env_vars": ENV},
    )
    try:
        register_ray()
        with parallel_config(backend="ray"):
            files = Parallel(n_jobs=2)(delayed(_package_file())() for _ in range(2))
            counts = Parallel(n_jobs=2)(delayed(_thread_counts)() for _ in range(2))
        assert set(files) == {sklearn_gvgplace.__file__}
        for found in counts:
            assert found == {"numba": 1, "torch": 1, "blas_openmp": [1]}
        _assert_same(serial, *_run_on_backend("ray", serial[1]))
    finally:
        ray.shutdown()
