"""Tests of GraphRegularizedSAEClassifier (Liao et al. 2016, Section IV)."""

import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import scipy.sparse as sp
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from sklearn.base import clone

from sklearn_gvgplace.neural_network import GraphRegularizedSAEClassifier
from sklearn_gvgplace.neural_network._sae import _fixed_layer
from sklearn_gvgplace.utils import unlabeled_mask

# Small and single-threaded: fast, and torch's OpenMP threads only slow tiny
# problems down on a shared 2-core machine.
FAST = dict(
    hidden_layer_sizes=(16, 8),
    pretrain_epochs=2,
    finetune_epochs=5,
    max_range=10.0,
    random_state=0,
    torch_num_threads=1,
)


def make_scans(n=40, m=12, seed=0):
    """Two classes of scan-like rows: short ranges (0) and long ones (1)."""
    rng = np.random.RandomState(seed)
    y = np.arange(n) % 2
    X = np.where(y[:, None] == 0, 2.0, 6.0) + rng.uniform(-1, 1, (n, m))
    return X, y


def chain(n):
    return sp.diags_array([np.ones(n - 1), np.ones(n - 1)], offsets=[1, -1]).tocsr()


# ---------------------------------------------------------------- fixed layer
@settings(max_examples=40, deadline=None)
@given(
    arrays(
        np.float64,
        st.tuples(st.integers(1, 5), st.integers(1, 20)),
        elements=st.floats(0, 40, allow_nan=False),
    ),
    st.integers(-50, 50),
)
def test_fixed_layer_invariant_to_circular_shift(X, shift):
    R = np.minimum(X, 30.0)
    F = _fixed_layer(R, 30.0)
    assert F.shape == (X.shape[0], 2 * X.shape[1])
    assert F.min() >= 0 and F.max() <= 1
    np.testing.assert_array_equal(F, _fixed_layer(np.roll(R, shift, axis=1), 30.0))


def test_fixed_layer_values():
    R = np.array([[1.0, 4.0, 2.0]])
    # circular differences: 4-1=3, 2-4=-2, 1-2=-1
    expected = np.r_[np.array([1, 2, 4]) / 10, (np.array([-2, -1, 3]) + 10) / 20]
    np.testing.assert_allclose(_fixed_layer(R, 10.0)[0], expected)
    unsorted = np.r_[np.array([1, 4, 2]) / 10, (np.array([3, -2, -1]) + 10) / 20]
    np.testing.assert_allclose(_fixed_layer(R, 10.0, sort=False)[0], unsorted)


@pytest.fixture(scope="module")
def fitted():
    X, y = make_scans()
    y = y.copy()
    y[::3] = -1
    return GraphRegularizedSAEClassifier(**FAST).fit(X, y, graph=chain(len(y))), X, y


def test_predictions_invariant_to_circular_shift(fitted):
    clf, X, _ = fitted
    np.testing.assert_array_equal(
        clf.predict_proba(X), clf.predict_proba(np.roll(X, 5, axis=1))
    )


def test_no_return_reads_as_max_range(fitted):
    clf, X, _ = fitted
    X_inf = X.copy()
    X_inf[:, 0] = np.inf
    X_far = X.copy()
    X_far[:, 0] = 1e6
    X_max = X.copy()
    X_max[:, 0] = clf.max_range
    expected = clf.predict_proba(X_max)
    np.testing.assert_array_equal(clf.predict_proba(X_inf), expected)
    np.testing.assert_array_equal(clf.predict_proba(X_far), expected)


@pytest.mark.parametrize(
    "value, match",
    [(np.nan, "contains NaN at row 2, beam 3"), (-0.5, "row 2, beam 3 is -0.5")],
)
def test_bad_ranges(fitted, value, match):
    clf, X, y = fitted
    X_bad = X.copy()
    X_bad[2, 3] = value
    with pytest.raises(ValueError, match=match):
        clone(clf).fit(X_bad, y)
    with pytest.raises(ValueError, match=match):
        clf.predict(X_bad)


# ------------------------------------------------------------ fit interface
def test_fitted_attributes(fitted):
    clf, X, y = fitted
    np.testing.assert_array_equal(clf.classes_, [0, 1])
    assert clf.n_features_in_ == X.shape[1]
    # Given labels are kept; unlabelled rows get predictions.
    labelled = y != -1
    np.testing.assert_array_equal(clf.transduction_[labelled], y[labelled])
    np.testing.assert_array_equal(
        clf.transduction_[~labelled], clf.predict(X[~labelled])
    )
    h = clf.transform(X)
    assert h.shape == (len(X), 8) and h.dtype == np.float64
    assert np.all((h > 0) & (h < 1))
    names = clf.get_feature_names_out()
    assert len(names) == 8
    assert names[0] == "graphregularizedsaeclassifier0"
    proba = clf.predict_proba(X)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)


def test_history(fitted):
    clf, *_ = fitted
    hist = clf.history_
    assert [len(v) for v in hist["pretrain_loss"]] == [2, 2]
    for key in ("finetune_loss", "finetune_label_loss", "finetune_graph_loss"):
        assert len(hist[key]) == 5
        assert np.all(np.isfinite(hist[key]))
    for losses in hist["pretrain_loss"]:
        assert losses[-1] < losses[0]
    assert hist["finetune_loss"][-1] < hist["finetune_loss"][0]
    assert max(hist["finetune_graph_loss"]) > 0


@settings(max_examples=6, deadline=None)
@given(
    labels=st.lists(st.sampled_from([0, 3, 7, -1]), min_size=8, max_size=16).filter(
        lambda v: any(u != -1 for u in v)
    ),
    as_str=st.booleans(),
)
def test_predictions_lie_in_classes(labels, as_str):
    y = np.asarray(labels)
    if as_str:
        y = np.array([str(v) for v in labels])  # "-1" marks unlabelled rows
    X = np.random.RandomState(len(y)).uniform(0, 9, (len(y), 6))
    clf = GraphRegularizedSAEClassifier(
        **{**FAST, "pretrain_epochs": 1, "finetune_epochs": 1}
    ).fit(X, y)
    expected = np.unique(y[unlabeled_mask(y) == 0])
    np.testing.assert_array_equal(clf.classes_, expected)
    assert "-1" not in clf.classes_.astype(str)
    assert set(clf.predict(X)) <= set(clf.classes_)
    assert set(clf.transduction_) <= set(clf.classes_)


@pytest.mark.parametrize(
    "y",
    [
        np.array(["room", "corridor", "-1", "room"]),
        np.array(["room", "corridor", -1, "room"], dtype=object),
        np.array(["room", "corridor", "-1", "room"], dtype=object),
    ],
)
def test_string_labels(y):
    X = np.array([[1.0, 1.0, 1.5], [9.0, 1.0, 9.0], [1.0, 1.2, 1.4], [1.5, 1.0, 1]])
    clf = GraphRegularizedSAEClassifier(**FAST).fit(X, y)
    assert list(clf.classes_) == ["corridor", "room"]
    assert clf.predict(X).dtype == clf.classes_.dtype
    assert clf.transduction_[2] in ("corridor", "room")


def testunlabeled_mask():
    np.testing.assert_array_equal(unlabeled_mask(np.array([-1, 0, 2])), [1, 0, 0])
    np.testing.assert_array_equal(unlabeled_mask(np.array([-1.0, 1.0])), [True, False])
    np.testing.assert_array_equal(unlabeled_mask(np.array(["a", "-1"])), [False, True])
    np.testing.assert_array_equal(
        unlabeled_mask(np.array(["a", -1, "-1", None], dtype=object)),
        [False, True, True, False],
    )


def test_errors():
    X, y = make_scans(n=10)
    clf = GraphRegularizedSAEClassifier(**FAST)
    with pytest.raises(ValueError, match="no labelled row"):
        clf.fit(X, np.full(10, -1))
    with pytest.raises(ValueError, match=r"graph has shape \(9, 9\) but X has 10"):
        clf.fit(X, y, graph=chain(9))
    bad = chain(10).tolil()
    bad[3, 4] = -2.0
    with pytest.raises(ValueError, match=r"negative weight -2 at entry \(3, 4\)"):
        clf.fit(X, y, graph=bad)
    with pytest.raises(ValueError, match="hidden_layer_sizes"):
        clone(clf).set_params(hidden_layer_sizes=(4, 0)).fit(X, y)
    with pytest.raises(ValueError, match="device"):
        clone(clf).set_params(device="no-such-device").fit(X, y)


def test_lambda_zero_equals_no_graph():
    X, y = make_scans(n=20)
    y[::2] = -1
    a = GraphRegularizedSAEClassifier(**FAST, lambda_graph=0.0).fit(X, y, chain(20))
    b = GraphRegularizedSAEClassifier(**FAST).fit(X, y)
    np.testing.assert_array_equal(a.predict_proba(X), b.predict_proba(X))
    assert a.history_["finetune_graph_loss"] == [0.0] * 5


def test_adam_minibatches_with_unlabelled_batches():
    # Two labelled rows among 40 and batches of 4: most batches have no
    # labelled row, which must not produce NaN.
    X, y = make_scans(n=40)
    y = np.full(40, -1)
    y[[0, 1]] = [0, 1]
    params = {**FAST, "optimizer": "adam", "batch_size": 4, "finetune_epochs": 3}
    clf = GraphRegularizedSAEClassifier(**params).fit(X, y, graph=chain(40))
    for losses in [*clf.history_["pretrain_loss"], clf.history_["finetune_loss"]]:
        assert np.all(np.isfinite(losses))
    again = GraphRegularizedSAEClassifier(**params).fit(X, y, graph=chain(40))
    np.testing.assert_array_equal(clf.predict_proba(X), again.predict_proba(X))


# ------------------------------------------------- persistence, threads, seeds
def test_pickle_and_clone(fitted):
    clf, X, _ = fitted
    restored = pickle.loads(pickle.dumps(clf))
    np.testing.assert_array_equal(restored.predict_proba(X), clf.predict_proba(X))
    np.testing.assert_array_equal(restored.transform(X), clf.transform(X))
    # the fitted net keeps neither the training graph nor L-BFGS state
    assert restored.net_.criterion_.graph is None
    assert len(restored.net_.optimizer_.state) == 0
    fresh = clone(clf)
    assert fresh.get_params() == clf.get_params()
    assert not hasattr(fresh, "net_")


def test_torch_threads_set_and_restored(monkeypatch, fitted):
    _, X, y = fitted
    calls = []
    real = torch.set_num_threads
    monkeypatch.setattr(torch, "set_num_threads", lambda n: (calls.append(n), real(n)))
    before = torch.get_num_threads()
    params = {**FAST, "torch_num_threads": None}
    clf = GraphRegularizedSAEClassifier(**params).fit(X, y)
    clf.predict(X)
    assert calls == []
    clf.set_params(torch_num_threads=1).fit(X, y)
    clf.predict(X)
    assert calls == [1, before, 1, before]
    assert torch.get_num_threads() == before


def test_default_fit_does_not_depend_on_torch_threads():
    # torch's kernels sum in an order that depends on its thread count, and
    # a fit's local optimum follows; the default pins one thread, so a serial
    # run, a joblib worker (one thread) and a many-core machine agree.
    rng = np.random.RandomState(0)
    X = rng.uniform(0, 10, (800, 90))
    y = np.arange(800) % 3
    params = {k: v for k, v in FAST.items() if k != "torch_num_threads"}
    params["hidden_layer_sizes"] = (32, 16)
    before = torch.get_num_threads()
    probas = []
    try:
        for n_threads in (1, 2):
            torch.set_num_threads(n_threads)
            clf = GraphRegularizedSAEClassifier(**params).fit(X, y)
            probas.append(clf.predict_proba(X))
    finally:
        torch.set_num_threads(before)
    np.testing.assert_array_equal(probas[0], probas[1])


def test_sample_weight_decides_between_conflicting_labels():
    # The same scans labelled 0 in one copy and 1 in the other: the heavier
    # copy's label wins; weights all equal give the unweighted fit exactly.
    X, _ = make_scans(n=30)
    X2 = np.vstack([X, X])
    y2 = np.r_[np.zeros(30, int), np.ones(30, int)]
    params = {**FAST, "finetune_epochs": 20}
    for heavy in (0, 1):
        w = np.where(y2 == heavy, 10.0, 1.0)
        clf = GraphRegularizedSAEClassifier(**params).fit(X2, y2, sample_weight=w)
        assert (clf.predict(X) == heavy).mean() > 0.9
    a = GraphRegularizedSAEClassifier(**params).fit(X2, y2).predict_proba(X)
    b = GraphRegularizedSAEClassifier(**params).fit(
        X2, y2, sample_weight=np.full(60, 0.5)
    )
    np.testing.assert_array_equal(a, b.predict_proba(X))


@pytest.mark.parametrize(
    ("weights", "message"),
    [
        (np.full(40, np.nan), "NaN"),
        (-np.ones(40), "Negative"),
        (np.ones(7), "shape"),
        (np.where(np.arange(40) % 4 == 0, 1.0, 0.0), "0 on every labelled row"),
    ],
)
def test_bad_sample_weight_is_rejected(weights, message):
    X, y = make_scans(n=40)
    y = y.copy()
    y[::4] = -1  # the only non-zero weights of the last case sit here
    with pytest.raises(ValueError, match=message):
        GraphRegularizedSAEClassifier(**FAST).fit(X, y, sample_weight=weights)


@pytest.mark.parametrize("batch_size", [None, 8])
def test_torch_global_rng_untouched(batch_size):
    # All randomness comes from random_state, none from torch's global RNG.
    X, y = make_scans(n=30)
    state = torch.get_rng_state()
    params = {**FAST, "optimizer": "adam", "batch_size": batch_size}
    a = GraphRegularizedSAEClassifier(**params).fit(X, y)
    assert torch.equal(state, torch.get_rng_state())
    torch.manual_seed(123)  # a different global state changes nothing
    b = GraphRegularizedSAEClassifier(**params).fit(X, y)
    np.testing.assert_array_equal(a.predict_proba(X), b.predict_proba(X))


REPRO_SCRIPT = textwrap.dedent(
    """
    import numpy as np
    import scipy.sparse as sp
    from sklearn_gvgplace.neural_network import GraphRegularizedSAEClassifier
    rng = np.random.RandomState(0)
    X = rng.uniform(0, 9, (60, 10))
    y = np.arange(60) % 3
    y[::4] = -1
    graph = sp.random_array((60, 60), density=0.1, random_state=rng)
    clf = GraphRegularizedSAEClassifier(
        hidden_layer_sizes=(16, 8), pretrain_epochs=2, finetune_epochs=5,
        max_range=10.0, random_state=42, torch_num_threads=2,
    ).fit(X, y, graph=graph)
    print(clf.predict_proba(X).tobytes().hex())
    """
)


@pytest.mark.slow
def test_reproducible_across_processes():
    out = subprocess.run(
        [sys.executable, "-c", REPRO_SCRIPT],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    ns = {}
    exec(REPRO_SCRIPT.replace("print(", "result = ("), ns)
    assert out == ns["result"]
    # and a different seed gives a different model
    ns2 = {}
    other = REPRO_SCRIPT.replace("random_state=42", "random_state=7")
    exec(other.replace("print(", "result = ("), ns2)
    assert ns2["result"] != ns["result"]


# ------------------------------------------------------------------ learning
def make_graph_problem(seed, n_per=30, m=16):
    """Labelled rows alone point the wrong way; the graph points the right way.

    Each scan has m/2 beams at level ``a`` and m/2 at ``10 + b`` (so sorting
    keeps the two apart). Labelled clusters A1 = (2, 4) -> 0, B1 = (6, 4) -> 1
    differ in ``a`` only, so from them ``a`` decides; the unlabelled clusters
    A2 = (4.6, 2) -> 0 and B2 = (3.4, 6) -> 1 lie on the wrong side of that
    boundary. The graph links every A2 row to an A1 row and every B2 row to
    a B1 row; with it the classes are separable (a + b < 8 or > 8).
    """
    rng = np.random.RandomState(seed)
    clusters = [(2.0, 4.0, 0, True), (6.0, 4.0, 1, True)]
    clusters += [(4.6, 2.0, 0, False), (3.4, 6.0, 1, False)]
    X, y, labelled = [], [], []
    for a, b, cls, lab in clusters:
        for _ in range(n_per):
            la, lb = a + rng.normal(0, 0.2), b + rng.normal(0, 0.2)
            r = np.r_[np.full(m // 2, la), np.full(m - m // 2, 10 + lb)]
            r += rng.normal(0, 0.05, m)
            X.append(np.roll(r, rng.randint(m)))
            y.append(cls)
            labelled.append(lab)
    X, y, labelled = np.asarray(X), np.asarray(y), np.asarray(labelled)
    block = np.arange(n_per)
    rows = np.r_[2 * n_per + block, 3 * n_per + block]
    cols = np.r_[rng.choice(block, n_per), n_per + rng.choice(block, n_per)]
    S = sp.coo_array((np.ones(len(rows)), (rows, cols)), shape=(len(y),) * 2)
    return X, y, labelled, (S + S.T).tocsr()


@pytest.mark.parametrize("seed", [0, 1])
def test_graph_term_helps_when_labels_are_ambiguous(seed):
    X, y, labelled, S = make_graph_problem(seed)
    y_train = np.where(labelled, y, -1)
    acc = {}
    for lam in (0.0, 1.0):
        clf = GraphRegularizedSAEClassifier(
            hidden_layer_sizes=(32, 8),
            lambda_graph=lam,
            max_range=20.0,
            pretrain_epochs=3,
            finetune_epochs=10,
            random_state=seed,
            torch_num_threads=1,
        ).fit(X, y_train, graph=S)
        acc[lam] = np.mean(clf.transduction_[~labelled] == y[~labelled])
        # the labelled rows are learnt either way
        assert np.mean(clf.predict(X[labelled]) == y[labelled]) == 1.0
    assert acc[1.0] >= 0.9
    assert acc[1.0] - acc[0.0] >= 0.5


def test_class_weight_balanced_raises_the_recall_of_a_rare_class():
    from sklearn_gvgplace import GraphRegularizedSAEClassifier

    rng = np.random.RandomState(0)
    # Class 1 is rare and overlaps class 0: unweighted training favours 0.
    X = np.vstack([rng.uniform(2, 6, (300, 4)), rng.uniform(3, 7, (20, 4))])
    y = np.r_[np.zeros(300, int), np.ones(20, int)]
    params = dict(
        hidden_layer_sizes=(8, 4),
        pretrain_epochs=2,
        finetune_epochs=3,
        max_range=10.0,
        random_state=0,
        sort_beams=False,
    )
    # Recall on fresh draws of the rare class (the training rows are learnt).
    rare = rng.uniform(3, 7, (300, 4))
    recall = {}
    for cw in (None, "balanced", "balanced_sqrt", {1: 10.0}):
        clf = GraphRegularizedSAEClassifier(class_weight=cw, **params).fit(X, y)
        recall[str(cw)] = np.mean(clf.predict(rare) == 1)
    assert recall["balanced"] > recall["None"]
    assert recall["balanced"] >= recall["balanced_sqrt"] > recall["None"]
    assert recall["{1: 10.0}"] > recall["None"]


@pytest.mark.parametrize("mode, power", [("balanced", 1.0), ("balanced_sqrt", 0.5)])
def test_balanced_class_weights_follow_the_class_counts(mode, power):
    from sklearn_gvgplace import GraphRegularizedSAEClassifier

    clf = GraphRegularizedSAEClassifier(class_weight=mode)
    clf.classes_ = np.array([3, 5, 7])
    targets = np.r_[np.zeros(60, int), np.ones(30, int), np.full(10, 2)]
    # n / (k n_c) = 100 / (3 * [60, 30, 10])
    expected = (100 / (3 * np.array([60.0, 30.0, 10.0]))) ** power
    np.testing.assert_allclose(clf._class_weights(targets), expected)


def test_class_weight_is_validated():
    from sklearn_gvgplace import GraphRegularizedSAEClassifier

    X, y = np.ones((4, 3)), np.array([0, 1, 0, 1])
    with pytest.raises(ValueError, match="class_weight"):
        GraphRegularizedSAEClassifier(class_weight="inverse").fit(X, y)


# ------------------------------------------------------ neighbourhood batches
def _iterator(n, edges, batch_size, seed=0, patch_size=32):
    from sklearn_gvgplace.neural_network._graph_loss import _GraphEdges
    from sklearn_gvgplace.neural_network._modules import (
        NeighborhoodBatchIterator,
        RowDataset,
    )
    from sklearn_gvgplace.utils import check_graph, symmetric_csr

    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    S = symmetric_csr(n, edges[:, 0], edges[:, 1], np.arange(1.0, len(edges) + 1))
    graph = _GraphEdges(check_graph(S, n))
    data = RowDataset(torch.arange(n, dtype=torch.float32)[:, None], torch.zeros(n))
    return NeighborhoodBatchIterator(
        data, batch_size, graph, torch.Generator().manual_seed(seed), patch_size
    ), S


@settings(max_examples=40, deadline=None)
@given(
    st.integers(1, 40).flatmap(
        lambda n: st.tuples(
            st.just(n),
            st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1))),
            st.integers(1, 12),
            st.integers(1, 8),
        )
    )
)
def test_neighborhood_batches_cover_every_row_once_with_the_epoch_scale(case):
    n, edges, batch_size, patch_size = case
    edges = [(a, b) for a, b in edges if a != b]
    it, S = _iterator(n, edges, batch_size, patch_size=patch_size)
    for _ in range(2):  # two epochs, two orders
        batches = list(it)
        assert len(batches) == len(it)
        rows = np.concatenate([idx.numpy() for _, (_, idx, *_) in batches])
        assert sorted(rows.tolist()) == list(range(n))
        assert all(len(idx) <= batch_size for _, (_, idx, *_) in batches)
        batch_of = np.empty(n, dtype=int)
        for k, (_, (_, idx, *_)) in enumerate(batches):
            batch_of[idx.numpy()] = k
        upper = sp.triu(S, k=1).tocoo()
        within = upper.data[batch_of[upper.row] == batch_of[upper.col]].sum()
        ratio = upper.data.sum() / within if within > 0 else 0.0
        ends = it._rows, it._cols  # the graph's stored entries
        for X, (_, idx, scale, (r, c, own)) in batches:
            np.testing.assert_array_equal(X[:, 0].numpy(), idx.numpy())
            # A batch of b of the n rows estimates the whole graph's term.
            assert float(scale) == pytest.approx(ratio * n / len(idx))
            # The batch's own edges: every entry with both ends in it, in
            # the graph's order, their ends as positions in the batch.
            here = np.isin(ends[0], idx.numpy()) & np.isin(ends[1], idx.numpy())
            np.testing.assert_array_equal(own.numpy(), np.flatnonzero(here))
            np.testing.assert_array_equal(idx.numpy()[r.numpy()], ends[0][here])
            np.testing.assert_array_equal(idx.numpy()[c.numpy()], ends[1][here])


def test_neighborhood_batches_keep_most_edges_of_a_corridor():
    n, patch = 1000, 32
    it, _ = _iterator(n, [(i, i + 1) for i in range(n - 1)], 64, patch_size=patch)
    batches = list(it)
    # Edge (i, i + 1) weighs i + 1 (_iterator's weights).
    kept = [
        idx.numpy()[np.isin(idx.numpy() + 1, idx.numpy())] + 1.0
        for _, (_, idx, *_) in batches
    ]
    inside = sum(k.size for k in kept)
    # A breadth-first visit of a chain runs down both sides of its root, so
    # a patch is at most two stretches of the chain; cutting the visit into
    # 32 patches cuts at most two edges per patch. A random batch of 64 of
    # 1000 nodes would hold about 4 of the 999 edges.
    assert inside >= 999 - 2 * 32
    ratio = float(batches[0][1][2]) * len(batches[0][1][1]) / n
    total = 999 * 1000 / 2
    assert ratio == pytest.approx(total / sum(k.sum() for k in kept))


def test_neighborhood_batches_mix_the_buildings():
    # 20 "buildings" (chains of 50 nodes): a batch cut straight from the
    # visiting order would hold 2 or 3 of them; patches of 10 nodes, shuffled,
    # fill a batch of 100 from up to 10.
    edges = [(b * 50 + i, b * 50 + i + 1) for b in range(20) for i in range(49)]
    it, _ = _iterator(1000, edges, 100, patch_size=10)
    per_batch = [len(np.unique(idx.numpy() // 50)) for _, (_, idx, *_) in it]
    assert np.mean(per_batch) >= 6
    straight, _ = _iterator(1000, edges, 100, patch_size=1000)
    assert max(len(np.unique(idx.numpy() // 50)) for _, (_, idx, *_) in straight) <= 3


def test_adam_neighborhood_batches_train_with_the_graph_and_save(tmp_path):
    from sklearn_gvgplace.persistence import load_model, save_model

    X, y = make_scans(n=60)
    y = y.copy()
    y[::3] = -1
    params = {**FAST, "optimizer": "adam", "batch_size": 8, "finetune_epochs": 3}
    a = GraphRegularizedSAEClassifier(**params).fit(X, y, graph=chain(len(y)))
    b = GraphRegularizedSAEClassifier(**params).fit(X, y, graph=chain(len(y)))
    assert min(a.history_["finetune_graph_loss"]) > 0
    np.testing.assert_array_equal(a.predict_proba(X), b.predict_proba(X))
    rand = GraphRegularizedSAEClassifier(**params, batch_sampling="random")
    rand.fit(X, y, graph=chain(len(y)))
    assert not np.array_equal(rand.predict_proba(X), a.predict_proba(X))
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        path = save_model(a, Path(tmp) / "sae.safetensors")
        np.testing.assert_array_equal(
            load_model(path).predict_proba(X), a.predict_proba(X)
        )


def test_prediction_in_chunks_equals_one_pass(fitted, monkeypatch):
    from sklearn_gvgplace.neural_network import _sae

    clf, X, _ = fitted
    whole = clf.predict_proba(X), clf.transform(X)
    monkeypatch.setattr(_sae, "_PREDICT_CHUNK", 7)  # 40 rows: 6 chunks
    np.testing.assert_allclose(clf.predict_proba(X), whole[0], rtol=1e-12)
    np.testing.assert_allclose(clf.transform(X), whole[1], rtol=1e-12)


@pytest.mark.parametrize("hand_features", [False, True])
def test_fit_in_chunks_equals_one_pass_and_float32_input_equals_float64(
    monkeypatch, hand_features
):
    """The training input is built chunk by chunk (memory of one chunk in
    float64): the same network as from one pass, bit for bit, and float32
    ranges give the network their float64 values give."""
    from sklearn_gvgplace.neural_network import _sae

    X, y = make_scans(n=50, m=36)
    X = X.astype(np.float32)
    X[::7, :3] = np.inf
    y = y.copy()
    y[::3] = -1
    params = dict(FAST, hand_features=hand_features)

    def fit(X):
        return GraphRegularizedSAEClassifier(**params).fit(X, y, graph=chain(len(y)))

    whole = fit(X)
    monkeypatch.setattr(_sae, "_PREDICT_CHUNK", 7)  # 50 rows: 8 chunks
    chunked = fit(X)
    as_float64 = fit(X.astype(np.float64))
    for other in (chunked, as_float64):
        for (name, a), b in zip(
            whole.net_.module_.state_dict().items(),
            other.net_.module_.state_dict().values(),
        ):
            assert torch.equal(a, b), name
        np.testing.assert_array_equal(other.predict_proba(X), whole.predict_proba(X))
        np.testing.assert_array_equal(other.transduction_, whole.transduction_)
    if hand_features:
        rows = np.minimum(X, whole.max_range, dtype=np.float64)
        np.testing.assert_array_equal(
            chunked.hand_features_.transform(rows),
            whole.hand_features_.transform(rows),
        )


# ------------------------------------------------------------- hand features
def test_hand_features_join_the_input_and_survive_a_model_file(tmp_path):
    from sklearn_gvgplace.baselines import LaserScanFeatures
    from sklearn_gvgplace.persistence import load_model, save_model

    X, y = make_scans(n=60, m=360)
    y = y.copy()
    y[::4] = -1
    clf = GraphRegularizedSAEClassifier(**FAST, hand_features=True)
    clf.fit(X, y, graph=chain(len(y)))
    n_hand = LaserScanFeatures().fit(X).get_feature_names_out().size
    assert clf.net_.module_.encoders[0].in_features == 2 * 360 + n_hand
    # Quantiles fitted on every row, unlabelled ones included: in [0, 1].
    hand = clf.hand_features_.transform(np.minimum(X, clf.max_range))
    assert hand.min() >= 0 and hand.max() <= 1
    assert clf.score(X[y != -1], y[y != -1]) > 0.9
    # Without a return (inf) reads as max_range in the hand features too.
    X_inf = X.copy()
    X_inf[:, :10] = np.inf
    X_max = X.copy()
    X_max[:, :10] = clf.max_range
    np.testing.assert_array_equal(clf.predict_proba(X_inf), clf.predict_proba(X_max))
    path = save_model(clf, tmp_path / "hand.gvgmodel")
    np.testing.assert_array_equal(
        load_model(path).predict_proba(X), clf.predict_proba(X)
    )
    assert GraphRegularizedSAEClassifier(**FAST).fit(X, y).hand_features_ is None
