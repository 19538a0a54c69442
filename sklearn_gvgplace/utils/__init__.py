"""Utilities shared across the package: labels, graphs, ranges, sensor constants.

One definition of each concept, used by every estimator: which rows are
unlabelled (:func:`unlabeled_mask`), what a valid adjacency is
(:func:`check_graph`), how undirected edges become a matrix
(:func:`symmetric_csr`) and a sub-graph keeps its edges
(:func:`induced_edges`), what a valid laser range is (:func:`check_ranges`),
the sensor's constants, and the warning of an estimator that takes a graph
without requesting it (:class:`GraphNotRequestedWarning`), and the thread
limits of a cluster's workers (:func:`worker_env`).
"""

from ._graphs import check_graph, induced_edges, symmetric_csr
from ._labels import UNLABELED, labeled_mask, unlabeled_mask
from ._parallel import dask_worker_config, worker_env
from ._routing import GraphNotRequestedWarning
from ._sensor import DEFAULT_MAX_RANGE, P_HIT, P_MAX, P_MIN, P_MISS
from ._validation import check_ranges

__all__ = [
    "DEFAULT_MAX_RANGE",
    "GraphNotRequestedWarning",
    "P_HIT",
    "P_MAX",
    "P_MIN",
    "P_MISS",
    "UNLABELED",
    "check_graph",
    "check_ranges",
    "dask_worker_config",
    "induced_edges",
    "labeled_mask",
    "symmetric_csr",
    "unlabeled_mask",
    "worker_env",
]
