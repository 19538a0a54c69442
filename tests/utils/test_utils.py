"""The shared utilities: one unlabelled rule, graph checks, symmetric matrices."""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.linear_model import LogisticRegression

from sklearn_gvgplace import ConfidenceTreeFuser, GraphRegularizedSAEClassifier
from sklearn_gvgplace.baselines import LabeledOnlyClassifier
from sklearn_gvgplace.metrics import labeled_accuracy_score, labeled_confusion_matrix
from sklearn_gvgplace.utils import (
    check_graph,
    check_ranges,
    induced_edges,
    labeled_mask,
    symmetric_csr,
    unlabeled_mask,
)


@pytest.mark.parametrize(
    "y, expected",
    [
        (np.array([-1, 0, 2]), [True, False, False]),
        (np.array([-1.0, 1.5]), [True, False]),
        (np.array(["room", "-1"]), [False, True]),
        (np.array([b"-1", b"x"]), [True, False]),
        (np.array(["a", -1, "-1", None, 3], dtype=object), [0, 1, 1, 0, 0]),
        ([], []),
    ],
)
def test_unlabeled_mask_rule(y, expected):
    np.testing.assert_array_equal(unlabeled_mask(y), np.asarray(expected, bool))
    np.testing.assert_array_equal(labeled_mask(y), ~np.asarray(expected, bool))


def test_string_unlabelled_rows_mean_the_same_everywhere():
    """Version 0.1.0 dropped "-1" in the SAE only; now every part drops it."""
    rng = np.random.RandomState(0)
    X = np.vstack([rng.uniform(1, 3, (20, 8)), rng.uniform(6, 9, (20, 8))])
    y = np.repeat(["room", "corridor"], 20).astype(object)
    y[::4] = "-1"
    assert labeled_accuracy_score(y, np.where(y == "-1", "room", y)) == 1.0
    assert labeled_confusion_matrix(y, y).sum() == (y != "-1").sum()
    expected = ["corridor", "room"]
    only = LabeledOnlyClassifier(LogisticRegression()).fit(X, y)
    assert only.classes_.tolist() == expected
    fuser = ConfidenceTreeFuser(LabeledOnlyClassifier(LogisticRegression()))
    assert fuser.fit(X, y).classes_.tolist() == expected
    sae = GraphRegularizedSAEClassifier(
        hidden_layer_sizes=(8, 4),
        pretrain_epochs=1,
        finetune_epochs=2,
        max_range=10.0,
        random_state=0,
    ).fit(X, y)
    assert sae.classes_.tolist() == expected


weights = st.floats(0, 10, allow_nan=False, width=32)


def edge_lists(n):
    node = st.integers(0, n - 1)
    return st.lists(st.tuples(node, node), max_size=12)


@st.composite
def square_matrices(draw, symmetric):
    n = draw(st.integers(1, 6))
    A = np.array(draw(st.lists(weights, min_size=n * n, max_size=n * n))).reshape(n, n)
    return A + A.T if symmetric else A


@settings(max_examples=60, deadline=None)
@given(square_matrices(symmetric=False), st.booleans())
def test_check_graph_keeps_every_off_diagonal_weight(A, as_sparse):
    coo = check_graph(sp.csr_matrix(A) if as_sparse else A, A.shape[0])
    expected = A.copy()
    np.fill_diagonal(expected, 0)
    np.testing.assert_array_equal(coo.toarray(), expected)
    assert coo.dtype == np.float64
    assert (coo.data != 0).all() and (coo.row != coo.col).all()


@settings(max_examples=40, deadline=None)
@given(square_matrices(symmetric=True))
def test_check_graph_symmetric_accepts_symmetric_and_names_an_asymmetric_entry(A):
    check_graph(A, A.shape[0], symmetric=True)
    if A.shape[0] > 1:
        B = A.copy()
        B[0, 1] += 1.0
        with pytest.raises(ValueError, match=r"not symmetric: weight\(\d, \d\)"):
            check_graph(B, B.shape[0], symmetric=True)
        check_graph(B, B.shape[0])  # the graph loss takes directed weights


@pytest.mark.parametrize(
    "graph, match",
    [
        (np.ones((3, 3)), r"shape \(3, 3\) but X has 2 rows"),
        (np.ones(2), "2-dimensional"),
        (np.array([[0, -1.0], [-1.0, 0]]), r"negative weight -1 at entry \(0, 1\)"),
        (np.array([[0, np.inf], [np.inf, 0]]), r"non-finite weight inf at entry"),
        ("abc", "sparse matrix or a 2-d array"),
    ],
)
def test_check_graph_errors_name_the_problem(graph, match):
    with pytest.raises(ValueError, match=match):
        check_graph(graph, 2)


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 8).flatmap(
        lambda n: st.tuples(
            st.just(n),
            st.lists(
                st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=12
            ),
        )
    )
)
def test_symmetric_csr_is_symmetric_and_sums_repeated_edges(case):
    n, edges = case
    u = [a for a, _ in edges]
    v = [b for _, b in edges]
    w = np.arange(1.0, len(edges) + 1)
    A = symmetric_csr(n, u, v, w).toarray()
    np.testing.assert_array_equal(A, A.T)
    assert A.sum() == pytest.approx(2 * w.sum())


@settings(max_examples=60, deadline=None)
@given(
    st.integers(2, 8).flatmap(
        lambda n: st.tuples(
            st.just(n),
            st.lists(
                st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=12
            ),
            st.permutations(range(n)).flatmap(
                lambda p: st.integers(0, n).map(lambda k: list(p[:k]))
            ),
        )
    )
)
def test_induced_edges_are_the_kept_edges_renumbered(case):
    n, edges, index = case
    sub, kept = induced_edges(edges, index, n)
    position = {node: k for k, node in enumerate(index)}
    expected = [
        [position[a], position[b]] for a, b in edges if a in position and b in position
    ]
    assert sub.tolist() == expected
    assert kept.sum() == len(expected)


def test_check_ranges_reads_inf_as_no_return_and_names_bad_beams():
    X = np.array([[1.0, np.inf, 40.0]])
    np.testing.assert_array_equal(check_ranges(X, max_range=30.0), [[1, 30, 30]])
    assert check_ranges(X) is X or np.shares_memory(check_ranges(X), X)
    with pytest.raises(ValueError, match="NaN at scan 0, beam 1"):
        check_ranges(np.array([[1.0, np.nan]]), row_name="scan")
    with pytest.raises(ValueError, match="row 1, beam 0 is -2"):
        check_ranges(np.array([[1.0], [-2.0]]))
