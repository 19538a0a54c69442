"""How a meta-estimator hands a graph to the estimators that request it.

The graph of a layer is made inside the package (by the fuser), not passed by
the user, so it reaches the wrapped estimator through scikit-learn's metadata
routing whether or not the user enabled routing: what counts is whether the
estimator, or a step of a pipeline, requests ``graph`` for the method called.
The package's graph estimators request it by default (class attribute
``__metadata_request__fit = {"graph": True}``); ``set_fit_request(graph=...)``
changes that as for any metadata.
"""

import warnings
from contextlib import nullcontext

from sklearn import config_context
from sklearn.utils.metadata_routing import (
    MetadataRouter,
    _routing_enabled,
    get_routing_for_object,
)

__all__ = ["GraphNotRequestedWarning", "call_with_graph", "requests_graph"]


class GraphNotRequestedWarning(UserWarning):
    """An estimator takes ``graph=`` but did not request it, so it gets none."""


def _unset_graph_requests(serialized, method, path=()):
    """Paths of consumers whose ``method`` takes ``graph`` with no request set."""
    found = []
    if not isinstance(serialized, dict):
        return found
    params = serialized.get(method)
    if isinstance(params, dict) and "graph" in params and params["graph"] is None:
        found.append(".".join(path) or "estimator")
    for key, child in serialized.items():
        if isinstance(child, dict) and "router" in child:
            found += _unset_graph_requests(child["router"], method, (*path, key))
        elif key == "$self_request":
            found += _unset_graph_requests(child, method, path)
    return found


def requests_graph(estimator, method, *, owner):
    """Whether ``estimator`` (or a step inside it) requests ``graph`` for ``method``.

    Warns (:class:`GraphNotRequestedWarning`) when a part of ``estimator``
    takes ``graph`` in ``method`` with no request set, since it would train
    or predict without the graph silently. An explicit
    ``set_{method}_request(graph=False)`` is respected without a warning.
    """
    routing = get_routing_for_object(estimator)
    if routing.consumes(method, ["graph"]):
        return True
    unset = _unset_graph_requests(routing._serialize(), method)
    if unset:
        warnings.warn(
            f"{owner}: {', '.join(unset)} of {type(estimator).__name__} takes "
            f"graph= in {method} but does not request it, so it gets no graph. "
            f"Request it with set_{method}_request(graph=True) (metadata routing "
            "enabled) or the class attribute "
            f"__metadata_request__{method} = {{'graph': True}}; "
            f"set_{method}_request(graph=False) silences this.",
            GraphNotRequestedWarning,
            stacklevel=3,
        )
    return False


def call_with_graph(estimator, method, *args, **kwargs):
    """Call ``estimator.method(*args, **kwargs)``, routing ``graph`` if present.

    A router (a Pipeline, a meta-estimator) only forwards metadata with
    routing enabled, so it is enabled for the call when the package hands it
    a graph; a plain consumer takes ``graph=`` as a keyword either way.
    """
    routes = "graph" in kwargs and isinstance(
        get_routing_for_object(estimator), MetadataRouter
    )
    context = (
        config_context(enable_metadata_routing=True)
        if routes and not _routing_enabled()
        else nullcontext()
    )
    with context:
        return getattr(estimator, method)(*args, **kwargs)
