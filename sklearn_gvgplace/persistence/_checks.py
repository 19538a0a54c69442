"""Semantic checks of loaded state that compiled code would otherwise trust."""

from numbers import Integral

import numpy as np
import scipy.sparse as sp
import torch

from ._grammar import _fail, _tree_class


def _libsvm_class():
    from sklearn.svm._base import BaseLibSVM

    return BaseLibSVM


def _reference_node_dtype():
    Tree = _tree_class()
    return Tree(1, np.ones(1, dtype=np.intp), 1).__getstate__()["nodes"].dtype


def _check_tree_state(state, n_features, n_classes, n_outputs):
    if set(state) != {"max_depth", "node_count", "nodes", "values"}:
        _fail(f"tree state has keys {sorted(state)}")
    nodes, values, count = state["nodes"], state["values"], state["node_count"]
    if not (
        isinstance(nodes, np.ndarray)
        and nodes.dtype == _reference_node_dtype()
        and type(count) is int
        and nodes.shape == (count,)
        and type(state["max_depth"]) is int
        and 0 <= state["max_depth"] <= count
    ):
        _fail("tree nodes do not match this version of scikit-learn's tree layout")
    if not (
        isinstance(values, np.ndarray)
        and values.dtype == np.float64
        and values.shape == (count, n_outputs, int(n_classes.max()))
    ):
        _fail("tree values have the wrong shape or dtype")
    left, right, feature = nodes["left_child"], nodes["right_child"], nodes["feature"]
    index = np.arange(count)
    leaf = left == -1
    if not (
        np.all(leaf == (right == -1))
        and np.all((left > index) | leaf)
        and np.all((right > index) | leaf)
        and np.all(left < count)
        and np.all(right < count)
        and np.all((feature >= 0) & (feature < n_features) | leaf)
    ):
        _fail("tree node links or features out of range")


def _check_loaded(obj):
    """Consistency checks of arrays that compiled code indexes without checks."""
    if isinstance(obj, torch.nn.Linear):
        w, b = obj._parameters.get("weight"), obj._parameters.get("bias")
        if not (
            isinstance(obj.__dict__.get("in_features"), Integral)
            and isinstance(obj.__dict__.get("out_features"), Integral)
            and w is not None
            and tuple(w.shape) == (obj.out_features, obj.in_features)
            and (b is None or tuple(b.shape) == (obj.out_features,))
        ):
            _fail("torch Linear layer whose weights do not match its sizes")
    if isinstance(obj, _libsvm_class()) and "support_vectors_" in obj.__dict__:
        _check_libsvm(obj)


def _check_libsvm(svm):
    d = svm.__dict__
    try:
        sv, n_support, support = d["support_vectors_"], d["_n_support"], d["support_"]
        dual, intercept = d["_dual_coef_"], d["_intercept_"]
        prob_a, prob_b = d["_probA"], d["_probB"]
    except KeyError as exc:
        _fail(f"fitted SVM without {exc}")
    arrays = (n_support, support, dual, intercept, prob_a, prob_b)
    if not all(isinstance(a, np.ndarray) for a in arrays):
        _fail("fitted SVM with non-array attributes")
    n_sv = sv.shape[0] if sv.ndim == 2 else -1
    n_class = n_support.shape[0] if n_support.ndim == 1 else 0
    ok = (
        n_sv >= 0
        and n_support.dtype.kind == "i"
        and int(n_support.sum()) == n_sv
        and support.shape == (n_sv,)
        and np.all((support >= 0) | (n_sv == 0))
    )
    if ok and svm._impl in ("c_svc", "nu_svc"):
        n_pairs = n_class * (n_class - 1) // 2
        ok = (
            n_class >= 2
            and dual.shape == (n_class - 1, n_sv)
            and intercept.shape == (n_pairs,)
            and prob_a.shape in ((0,), (n_pairs,))
            and prob_b.shape == prob_a.shape
        )
    elif ok:
        ok = dual.shape == (1, n_sv) and intercept.shape == (1,)
    if ok and not sp.issparse(sv) and svm.kernel != "precomputed":
        ok = sv.dtype == np.float64 and sv.shape[1] == d.get("n_features_in_")
    if not ok:
        _fail("fitted SVM whose support vectors and coefficients are inconsistent")
