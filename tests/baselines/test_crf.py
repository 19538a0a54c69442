"""Tests of GraphCRFClassifier, its inference, and LabeledOnlyClassifier."""

import itertools
import warnings

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from sklearn.base import clone
from sklearn.exceptions import ConvergenceWarning
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from sklearn_gvgplace.baselines import (
    GraphCRFClassifier,
    LabeledOnlyClassifier,
    LaserScanFeatures,
)
from sklearn_gvgplace.baselines._potts import (
    _chain_decomposition,
    _peel_trees,
    _potts_energy,
    _potts_inference,
)

# --- brute force ---------------------------------------------------------------


def brute_force(theta, u, v, w):
    """Minimum energy and exact marginals by enumerating all labelings."""
    n, K = theta.shape
    labels = np.array(list(itertools.product(range(K), repeat=n)))
    energy = -theta[np.arange(n), labels].sum(axis=1)
    energy = energy + ((labels[:, u] != labels[:, v]) * w).sum(axis=1)
    p = np.exp(-(energy - energy.min()))
    p /= p.sum()
    marginals = np.stack([np.bincount(labels[:, i], p, minlength=K) for i in range(n)])
    return energy.min(), marginals


def random_unary(rng, n, K):
    return np.log(rng.dirichlet(np.ones(K), size=n))


def random_forest_edges(rng, n, keep=0.8):
    child = np.arange(1, n)
    parent = np.array([rng.integers(0, i) for i in range(1, n)], dtype=np.int64)
    mask = rng.random(n - 1) < keep
    perm = rng.permutation(n)  # node ids not in BFS order
    return perm[child[mask]], perm[parent[mask]]


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 7),
    K=st.integers(2, 3),
    scale=st.floats(0.0, 4.0),
)
def test_map_and_marginals_exact_on_forests(seed, n, K, scale):
    rng = np.random.default_rng(seed)
    theta = random_unary(rng, n, K)
    u, v = random_forest_edges(rng, n)
    w = scale * rng.uniform(0.1, 1.0, size=len(u))
    e_min, marginals = brute_force(theta, u, v, w)
    labels = _potts_inference(theta, u, v, w, "max")
    assert _potts_energy(theta, u, v, w, labels) == pytest.approx(e_min, abs=1e-9)
    np.testing.assert_allclose(
        _potts_inference(theta, u, v, w, "sum"), marginals, atol=1e-10
    )


def chain_reference(theta, w):
    """Viterbi and forward-backward on a chain, written as plain loops."""
    n, K = theta.shape
    pair = -w[:, None, None] * (1 - np.eye(K))[None]
    score, back = theta[0].copy(), []
    for i in range(1, n):
        cand = score[:, None] + pair[i - 1]
        back.append(cand.argmax(axis=0))
        score = cand.max(axis=0) + theta[i]
    labels = [int(score.argmax())]
    for b in reversed(back):
        labels.append(int(b[labels[-1]]))
    fwd = [theta[0]]
    for i in range(1, n):
        prev = fwd[-1][:, None] + pair[i - 1]
        fwd.append(np.logaddexp.reduce(prev, axis=0) + theta[i])
    bwd = [np.zeros(K)]
    for i in range(n - 1, 0, -1):
        nxt = pair[i - 1] + (theta[i] + bwd[-1])[None, :]
        bwd.append(np.logaddexp.reduce(nxt, axis=1))
    bwd = bwd[::-1]
    logm = np.array(fwd) + np.array(bwd)
    m = np.exp(logm - logm.max(axis=1, keepdims=True))
    return np.array(labels[::-1]), m / m.sum(axis=1, keepdims=True)


@pytest.mark.parametrize("n", [2, 3, 50, 301])
def test_long_chain_matches_viterbi_and_forward_backward(n):
    rng = np.random.default_rng(n)
    theta = random_unary(rng, n, 3)
    w = rng.uniform(0.2, 2.0, size=n - 1)
    perm = rng.permutation(n)  # scramble the ids of the chain's nodes
    u, v = perm[:-1], perm[1:]
    ref_labels, ref_marg = chain_reference(theta, w)
    labels = _potts_inference(theta[np.argsort(perm)], u, v, w, "max")[perm]
    marg = _potts_inference(theta[np.argsort(perm)], u, v, w, "sum")[perm]
    e = _potts_energy(theta, np.arange(n - 1), np.arange(1, n), w, labels)
    e_ref = _potts_energy(theta, np.arange(n - 1), np.arange(1, n), w, ref_labels)
    assert e == pytest.approx(e_ref, abs=1e-9)
    np.testing.assert_allclose(marg, ref_marg, atol=1e-10)


def run_bp(theta, u, v, w, mode, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ConvergenceWarning)
        out = _potts_inference(theta, u, v, w, mode, **kw)
    converged = not any(issubclass(c.category, ConvergenceWarning) for c in caught)
    return out, converged


def unicyclic_edges(rng, n):
    u, v = random_forest_edges(rng, n, keep=1.0)
    existing = set(zip(np.minimum(u, v), np.maximum(u, v)))
    free = [(a, b) for a in range(n) for b in range(a + 1, n) if (a, b) not in existing]
    a, b = free[rng.integers(len(free))]
    return np.r_[u, a], np.r_[v, b]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 8), K=st.integers(2, 3))
def test_exact_on_single_loop_graphs(seed, n, K):
    # A graph with one cycle: its trees are peeled exactly and the cycle is
    # summed exactly as a ring, so MAP and marginals equal brute force (plain
    # loopy BP gets only the MAP right on one loop, Weiss 2000).
    rng = np.random.default_rng(seed)
    theta = random_unary(rng, n, K)
    u, v = unicyclic_edges(rng, n)
    w = rng.uniform(0.1, 3.0, size=len(u))
    e_min, marginals = brute_force(theta, u, v, w)
    labels, converged = run_bp(theta, u, v, w, "max")
    assert converged
    assert _potts_energy(theta, u, v, w, labels) == pytest.approx(e_min, abs=1e-9)
    marg, _ = run_bp(theta, u, v, w, "sum")
    np.testing.assert_allclose(marg, marginals, atol=1e-10)


def test_exact_on_rings_through_one_node():
    # a figure eight (two rings sharing node 0) plus a tail: no BP at all
    rng = np.random.default_rng(2)
    u = np.array([0, 1, 2, 3, 0, 4, 5, 6, 0, 7])
    v = np.array([1, 2, 3, 0, 4, 5, 6, 0, 7, 8])
    theta = random_unary(rng, 9, 3)
    w = rng.uniform(0.5, 2.5, size=len(u))
    e_min, marginals = brute_force(theta, u, v, w)
    info = {}
    labels = _potts_inference(theta, u, v, w, "max", info=info)
    assert info.get("n_iter", 0) == 0
    assert _potts_energy(theta, u, v, w, labels) == pytest.approx(e_min, abs=1e-9)
    np.testing.assert_allclose(
        _potts_inference(theta, u, v, w, "sum"), marginals, atol=1e-10
    )


def random_loopy_edges(rng, n, p=0.6):
    pairs = [(a, b) for a in range(n) for b in range(a + 1, n) if rng.random() < p]
    if not pairs:
        pairs = [(0, 1)]
    u, v = map(np.array, zip(*pairs))
    return u, v


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(4, 7), K=st.integers(2, 3))
def test_max_product_is_locally_optimal_on_loopy_graphs(seed, n, K):
    # Not exact in general, but a converged fixed point cannot be improved by
    # changing one node or the two ends of one edge (both are tree regions).
    rng = np.random.default_rng(seed)
    theta = random_unary(rng, n, K)
    u, v = random_loopy_edges(rng, n)
    w = rng.uniform(0.1, 3.0, size=len(u))
    labels, converged = run_bp(theta, u, v, w, "max", tol=1e-10, max_iter=2000)
    assume(converged)
    e0 = _potts_energy(theta, u, v, w, labels)
    changes = [(i,) for i in range(n)] + list(zip(u, v))
    for nodes in changes:
        for new in itertools.product(range(K), repeat=len(nodes)):
            other = labels.copy()
            other[list(nodes)] = new
            assert _potts_energy(theta, u, v, w, other) >= e0 - 1e-9


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(4, 7), K=st.integers(2, 3))
def test_weak_coupling_on_loopy_graph_is_exact(seed, n, K):
    # When every node's unary margin exceeds its total edge weight, no change
    # can pay for itself: the MAP is the unary argmax; BP must find it.
    rng = np.random.default_rng(seed)
    theta = random_unary(rng, n, K)
    u, v = random_loopy_edges(rng, n)
    top2 = np.sort(theta, axis=1)[:, -2:]
    margin = (top2[:, 1] - top2[:, 0]).min()
    degree = np.bincount(np.r_[u, v], minlength=n).max()
    w = np.full(len(u), 0.99 * margin / degree)
    labels, _ = run_bp(theta, u, v, w, "max", tol=1e-10, max_iter=2000)
    e_min, _ = brute_force(theta, u, v, w)
    assert _potts_energy(theta, u, v, w, labels) == pytest.approx(e_min, abs=1e-9)
    np.testing.assert_array_equal(labels, theta.argmax(axis=1))


def flooding_bp(theta, u, v, w, mode, damping=0.5, tol=1e-12, max_iter=20_000):
    """Textbook damped flooding BP on the whole graph, (2E, K) messages."""
    n, K = theta.shape
    E = len(u)
    src, dst = np.r_[u, v], np.r_[v, u]
    rev = np.r_[np.arange(E, 2 * E), np.arange(E)]
    pair = -np.r_[w, w][:, None, None] * (1 - np.eye(K))[None]
    msg = np.zeros((2 * E, K))
    for _ in range(max_iter):
        belief = theta.copy()
        np.add.at(belief, dst, msg)
        t = (belief[src] - msg[rev])[:, :, None] + pair
        new = t.max(axis=1) if mode == "max" else np.logaddexp.reduce(t, axis=1)
        new = damping * msg + (1 - damping) * (new - new.max(1, keepdims=True))
        new -= new.max(1, keepdims=True)
        delta = np.abs(new - msg).max()
        msg = new
        if delta < tol:
            break
    belief = theta.copy()
    np.add.at(belief, dst, msg)
    return belief, delta < tol


def ladder_edges(rng):
    """Two rails with a few rungs (corridor loops) and dead-end spurs."""
    L = int(rng.integers(4, 12))
    u = [*range(L - 1), *range(L, 2 * L - 1)]
    v = [*range(1, L), *range(L + 1, 2 * L)]
    rungs = sorted(rng.choice(L, size=int(rng.integers(2, 4)), replace=False))
    u += rungs
    v += [r + L for r in rungs]
    n = 2 * L
    for _ in range(int(rng.integers(0, 8))):
        u.append(int(rng.integers(0, n)))
        v.append(n)
        n += 1
    perm = rng.permutation(n)
    return n, perm[np.array(u)], perm[np.array(v)]


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_same_sum_product_fixed_point_as_flooding_bp(seed):
    # Peeling trees and contracting chains changes the schedule, not the
    # fixed point, unless a cycle passes through one branch node only (then
    # that cycle is summed exactly, which flooding BP does not). Couplings
    # are kept moderate, where the sum-product fixed point is unique; loopy
    # max-product may have several fixed points (seen: flooding BP from
    # random starts reaches two), so its labels are not compared here.
    rng = np.random.default_rng(seed)
    n, u, v = ladder_edges(rng)
    theta = random_unary(rng, n, 3)
    w = rng.uniform(0.1, 1.2, size=len(u))
    _, _, _, core = _peel_trees(n, u, v, w)
    chains = _chain_decomposition(n, u, v, w, core)
    assume(not np.any(chains["s"] == chains["e"]))
    belief, converged = flooding_bp(theta, u, v, w, "sum")
    assume(converged)
    marg, ok = run_bp(theta, u, v, w, "sum", tol=1e-12, max_iter=20_000)
    assert ok
    ref = np.exp(belief - belief.max(1, keepdims=True))
    np.testing.assert_allclose(marg, ref / ref.sum(1, keepdims=True), atol=1e-8)


def test_loopy_marginals_are_distributions():
    rng = np.random.default_rng(0)
    theta = random_unary(rng, 30, 3)
    u, v = random_loopy_edges(rng, 30, p=0.15)
    marg, converged = run_bp(theta, u, v, np.ones(len(u)), "sum")
    assert converged
    assert np.all((marg >= 0) & (marg <= 1))
    np.testing.assert_allclose(marg.sum(axis=1), 1.0)


def test_mixed_graph_trees_stay_exact():
    # a loopy component next to a tree component: the tree part is exact
    rng = np.random.default_rng(1)
    theta = random_unary(rng, 12, 3)
    tu, tv = random_forest_edges(rng, 6, keep=1.0)  # nodes 0..5: a tree
    lu, lv = random_loopy_edges(rng, 6, p=0.8)  # nodes 6..11: loopy
    u, v = np.r_[tu, lu + 6], np.r_[tv, lv + 6]
    w = rng.uniform(0.5, 2.0, size=len(u))
    marg, _ = run_bp(theta, u, v, w, "sum")
    wt = w[: len(tu)]
    _, exact = brute_force(theta[:6], tu, tv, wt)
    np.testing.assert_allclose(marg[:6], exact, atol=1e-10)


def test_bp_stops_at_max_iter_with_warning():
    rng = np.random.default_rng(0)
    theta = random_unary(rng, 20, 3)
    u, v = random_loopy_edges(rng, 20, p=0.3)
    w = np.full(len(u), 2.0)
    for mode in ("max", "sum"):
        with pytest.warns(ConvergenceWarning, match="max_iter=2"):
            out = _potts_inference(theta, u, v, w, mode, max_iter=2)
        assert np.all(np.isfinite(out))
    # the same graph converges with the default budget
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConvergenceWarning)
        _potts_inference(theta, u, v, w, "sum")


# --- the estimator ---------------------------------------------------------------


def grid_problem(side=12, noise=1.0, seed=0, frac_unlabelled=0.6):
    """Three regions on a 4-connected grid; noisy one-hot features."""
    rng = np.random.RandomState(seed)
    r, c = np.divmod(np.arange(side * side), side)
    y = np.where(c < side // 3, 0, np.where(r < side // 2, 1, 2))
    X = np.eye(3)[y] + rng.normal(scale=noise, size=(side * side, 3))
    idx = np.arange(side * side).reshape(side, side)
    u = np.r_[idx[:, :-1].ravel(), idx[:-1, :].ravel()]
    v = np.r_[idx[:, 1:].ravel(), idx[1:, :].ravel()]
    G = sp.coo_matrix((np.ones(len(u)), (u, v)), shape=(side * side,) * 2)
    G = (G + G.T).tocsr()
    y_train = y.copy()
    hidden = rng.rand(len(y)) < frac_unlabelled
    y_train[hidden] = -1
    return X, y, y_train, G, hidden


def test_weight_zero_and_no_graph_equal_base_estimator():
    X, _, y_train, G, _ = grid_problem()
    base = LogisticRegression().fit(X[y_train != -1], y_train[y_train != -1])
    crf0 = GraphCRFClassifier(LogisticRegression(), pairwise_weight=0.0)
    crf0.fit(X, y_train, graph=G)
    crf = GraphCRFClassifier(LogisticRegression(), pairwise_weight=2.0)
    crf.fit(X, y_train, graph=G)
    for est, graph in [(crf0, G), (crf, None)]:
        np.testing.assert_array_equal(est.predict(X, graph=graph), base.predict(X))
        np.testing.assert_array_equal(
            est.predict_proba(X, graph=graph), base.predict_proba(X)
        )
    # and a positive weight does change the labels
    assert np.any(crf.predict(X, graph=G) != base.predict(X))


def test_learnt_weight_smooths_and_improves_accuracy():
    X, y, y_train, G, hidden = grid_problem(side=20, noise=1.0)
    crf = GraphCRFClassifier(LogisticRegression()).fit(X, y_train, graph=G)
    assert crf.pairwise_weight_ > 0.5
    base_acc = np.mean(crf.estimator_.predict(X)[hidden] == y[hidden])
    crf_acc = np.mean(crf.predict(X, graph=G)[hidden] == y[hidden])
    marg_acc = np.mean(
        crf.classes_[crf.predict_proba(X, graph=G).argmax(1)][hidden] == y[hidden]
    )
    assert crf_acc > base_acc + 0.1 and marg_acc > base_acc + 0.1


def test_learnt_weight_is_small_when_labels_ignore_the_graph():
    X, y, y_train, G, _ = grid_problem(side=20, noise=0.3)
    smooth = GraphCRFClassifier(LogisticRegression()).fit(X, y_train, graph=G)
    rng = np.random.RandomState(1)
    perm = rng.permutation(len(y))  # labels (and features) scattered over the grid
    rough = GraphCRFClassifier(LogisticRegression())
    rough.fit(X[perm], y_train[perm], graph=G)
    assert rough.pairwise_weight_ < 0.25 * smooth.pairwise_weight_


def test_auto_weight_without_labelled_edges_is_zero():
    X, _, y_train, G, _ = grid_problem()
    assert (
        GraphCRFClassifier(LogisticRegression()).fit(X, y_train).pairwise_weight_ == 0
    )
    lonely = sp.csr_matrix(G.shape)
    crf = GraphCRFClassifier(LogisticRegression()).fit(X, y_train, graph=lonely)
    assert crf.pairwise_weight_ == 0


def test_classes_come_from_labelled_rows():
    X, _, y_train, G, _ = grid_problem()
    labels = np.array(["room", "lab", "corridor"], dtype=object)
    y_str = np.where(y_train == -1, -1, labels[np.clip(y_train, 0, 2)]).astype(object)
    for est in (
        GraphCRFClassifier(LogisticRegression(), pairwise_weight=1.0),
        LabeledOnlyClassifier(LogisticRegression()),
    ):
        est.fit(X, y_train, **({"graph": G} if "CRF" in type(est).__name__ else {}))
        np.testing.assert_array_equal(est.classes_, [0, 1, 2])
        est.fit(X, y_str)
        assert set(est.classes_) == {"room", "lab", "corridor"}


def test_all_unlabelled_is_an_error():
    X = np.random.RandomState(0).normal(size=(5, 2))
    for est in (
        GraphCRFClassifier(LogisticRegression()),
        LabeledOnlyClassifier(LogisticRegression()),
    ):
        with pytest.raises(ValueError, match="no labelled rows"):
            est.fit(X, -np.ones(5, dtype=int))


def test_diagonal_of_the_graph_is_ignored():
    X, _, y_train, G, _ = grid_problem()
    crf = GraphCRFClassifier(LogisticRegression(), pairwise_weight=1.0).fit(X, y_train)
    loops = G + sp.identity(G.shape[0]) * 5.0
    np.testing.assert_array_equal(crf.predict(X, graph=G), crf.predict(X, graph=loops))
    np.testing.assert_allclose(
        crf.predict_proba(X, graph=G), crf.predict_proba(X, graph=loops)
    )


def test_dense_and_sparse_graphs_agree():
    X, _, y_train, G, _ = grid_problem()
    crf = GraphCRFClassifier(LogisticRegression()).fit(X, y_train, graph=G.toarray())
    crf2 = GraphCRFClassifier(LogisticRegression()).fit(X, y_train, graph=G)
    assert crf.pairwise_weight_ == pytest.approx(crf2.pairwise_weight_)
    np.testing.assert_allclose(
        crf.predict_proba(X, graph=G.toarray()), crf2.predict_proba(X, graph=G)
    )


@pytest.mark.parametrize(
    "make_graph, match",
    [
        (lambda G: -G, "negative weight"),
        (lambda G: G[:-1, :-1], r"has shape \(143, 143\) but X has 144 rows"),
        (lambda G: sp.triu(G).tocsr(), "not symmetric"),
        (lambda G: G.toarray()[0], "must be 2-D"),
        (lambda G: G * np.nan, "non-finite weight"),
    ],
)
def test_bad_graphs(make_graph, match):
    X, _, y_train, G, _ = grid_problem()
    bad = make_graph(G)
    crf = GraphCRFClassifier(LogisticRegression(), pairwise_weight=1.0)
    with pytest.raises(ValueError, match=match):
        crf.fit(X, y_train, graph=bad)
    crf.fit(X, y_train)
    with pytest.raises(ValueError, match=match):
        crf.predict(X, graph=bad)
    with pytest.raises(ValueError, match=match):
        crf.predict_proba(X, graph=bad)


def test_crf_over_a_laser_feature_pipeline():
    rng = np.random.RandomState(0)
    n = 60
    y = np.repeat([0, 1], n // 2)
    radius = np.where(y == 0, 2.0, 4.0)[:, None]
    scans = radius * (1 + 0.3 * rng.rand(n, 90))
    path = sp.diags([np.ones(n - 1), np.ones(n - 1)], [-1, 1]).tocsr()
    y_train = y.copy()
    y_train[::2] = -1
    base = make_pipeline(LaserScanFeatures(), StandardScaler(), LogisticRegression())
    crf = GraphCRFClassifier(base).fit(scans, y_train, graph=path)
    assert crf.predict(scans, graph=path).shape == (n,)
    assert crf.predict_proba(scans, graph=path).shape == (n, 2)
    assert np.mean(crf.predict(scans, graph=path) == y) > 0.9


def test_labelled_only_equals_fit_on_labelled_rows():
    X, _, y_train, _, _ = grid_problem()
    lab = y_train != -1
    ref = LogisticRegression().fit(X[lab], y_train[lab])
    est = LabeledOnlyClassifier(LogisticRegression()).fit(X, y_train)
    np.testing.assert_array_equal(est.predict(X), ref.predict(X))
    np.testing.assert_allclose(est.predict_proba(X), ref.predict_proba(X))
    np.testing.assert_allclose(est.decision_function(X), ref.decision_function(X))
    assert est.score(X[lab], y_train[lab]) == ref.score(X[lab], y_train[lab])
    cloned = clone(est)
    assert not hasattr(cloned, "estimator_")


def test_baseline_pipelines_are_one_layer_compositions():
    from sklearn_gvgplace.baselines import (
        make_adaboost_pipeline,
        make_spcogvg_pipeline,
        make_svm_pipeline,
    )

    spco = make_spcogvg_pipeline(pairwise_weight=2.0, C=3.0)
    svm = make_svm_pipeline(C=3.0)
    boost = make_adaboost_pipeline(n_estimators=10, random_state=0)
    for pipe in (spco, svm, boost):
        assert pipe.get_params()["gvg__n_layers"] == 1
        clone(pipe)
    assert isinstance(spco.get_params()["fuse__estimator"], GraphCRFClassifier)
    assert spco.get_params()["fuse__estimator__pairwise_weight"] == 2.0
    assert spco.get_params()["fuse__estimator__estimator__svm__estimator__C"] == 3.0
    assert not spco.get_params()["fuse__estimator__estimator__svm__ensemble"]
    assert isinstance(svm.get_params()["fuse__estimator"], LabeledOnlyClassifier)
    assert svm.get_params()["fuse__estimator__estimator__svm__estimator__C"] == 3.0
    assert (
        boost.get_params()["fuse__estimator__estimator__adaboost__n_estimators"] == 10
    )
