"""Tests of the graph regularisation term (Liao et al. 2016, eq. 6)."""

import itertools

import numpy as np
import pytest
import scipy.sparse as sp
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from sklearn_gvgplace.neural_network import graph_regularization
from sklearn_gvgplace.neural_network._graph_loss import _GraphEdges
from sklearn_gvgplace.neural_network._modules import FineTuneLoss
from sklearn_gvgplace.utils import check_graph


def direct_sum(h, S, lam):
    """lambda / n * sum_ij s_ij ||h_i - h_j||^2 by the dense double sum."""
    n = h.shape[0]
    sq = ((h[:, None, :] - h[None, :, :]) ** 2).sum(axis=2)
    return lam / n * float((S * sq).sum())


@st.composite
def problems(draw, symmetric=None):
    n = draw(st.integers(1, 9))
    d = draw(st.integers(1, 4))
    h = draw(arrays(np.float64, (n, d), elements=st.floats(-3, 3, allow_nan=False)))
    dense = draw(arrays(np.float64, (n, n), elements=st.floats(0, 5)))
    mask = draw(arrays(np.bool_, (n, n)))
    S = np.where(mask, dense, 0.0)
    if symmetric is None:
        symmetric = draw(st.booleans())
    if symmetric:
        S = S + S.T
    lam = draw(st.floats(0, 10))
    return h, S, lam


@settings(max_examples=60, deadline=None)
@given(problems())
def test_equals_direct_double_sum(problem):
    h, S, lam = problem
    expected = direct_sum(h, S, lam)
    for graph in (sp.csr_array(S), sp.coo_matrix(S), S):
        got = graph_regularization(h, graph, lam)
        assert got == pytest.approx(expected, rel=1e-9, abs=1e-9)


@settings(max_examples=40, deadline=None)
@given(problems(symmetric=True))
def test_symmetric_equals_laplacian_trace(problem):
    h, S, lam = problem
    L = np.diag(S.sum(axis=1)) - S
    expected = 2 * lam / h.shape[0] * np.trace(h.T @ L @ h)
    got = graph_regularization(h, sp.csr_array(S), lam)
    assert got == pytest.approx(expected, rel=1e-9, abs=1e-8)


@settings(max_examples=40, deadline=None)
@given(problems(), st.randoms(use_true_random=False))
def test_invariant_under_joint_permutation(problem, rnd):
    h, S, lam = problem
    perm = np.arange(h.shape[0])
    rnd.shuffle(perm)
    a = graph_regularization(h, sp.csr_array(S), lam)
    b = graph_regularization(h[perm], sp.csr_array(S[np.ix_(perm, perm)]), lam)
    assert b == pytest.approx(a, rel=1e-9, abs=1e-9)


@settings(max_examples=30, deadline=None)
@given(problems())
def test_zero_for_lambda_zero(problem):
    h, S, _ = problem
    assert graph_regularization(h, sp.csr_array(S), 0.0) == 0.0


@settings(max_examples=30, deadline=None)
@given(problems())
def test_gradient_is_symmetrised_laplacian(problem):
    # d/dh of lambda/n sum s_ij ||h_i - h_j||^2 = 2 lambda / n (D_A - A) h, A = S + S^T.
    h, S, lam = problem
    ht = torch.tensor(h, requires_grad=True)
    graph_regularization(ht, sp.csr_array(S), lam).backward()
    A = S + S.T
    expected = 2 * lam / h.shape[0] * (np.diag(A.sum(axis=1)) - A) @ h
    np.testing.assert_allclose(ht.grad.numpy(), expected, rtol=1e-9, atol=1e-9)


def test_gradcheck_and_batch_gradcheck():
    rng = np.random.RandomState(0)
    S = sp.random_array((7, 7), density=0.5, random_state=rng, format="csr")
    edges = _GraphEdges(check_graph(S, 7), dtype=torch.float64)
    h = torch.tensor(rng.normal(size=(7, 3)), requires_grad=True)
    assert torch.autograd.gradcheck(edges.weighted_sum, (h,))
    index = torch.tensor([5, 0, 2, 3])
    hb = torch.tensor(rng.normal(size=(4, 3)), requires_grad=True)
    assert torch.autograd.gradcheck(lambda x: edges.weighted_sum(x, index), (hb,))


def test_backward_is_deterministic_with_threads():
    rng = np.random.RandomState(0)
    S = sp.random_array((2000, 2000), density=0.003, random_state=rng, format="csr")
    edges = _GraphEdges(check_graph(S, 2000))
    h0 = torch.rand(2000, 24, generator=torch.Generator().manual_seed(0))
    grads = []
    for _ in range(5):
        h = h0.clone().requires_grad_()
        edges.weighted_sum(h).backward()
        grads.append(h.grad)
    assert all(torch.equal(grads[0], g) for g in grads)


def test_tensor_in_tensor_out_and_duplicates_summed():
    h = torch.tensor([[0.0], [2.0]], dtype=torch.float64)
    # Two stored entries for (0, 1) are summed, as scipy does.
    S = sp.coo_array(([1.0, 2.0, 5.0], ([0, 0, 1], [1, 1, 1])), shape=(2, 2))
    value = graph_regularization(h, S, 1.0)
    assert isinstance(value, torch.Tensor)
    assert value.item() == pytest.approx(1.0 / 2 * 3.0 * 4.0)


def test_non_symmetric_graph_used_as_given():
    h = np.array([[0.0], [1.0], [3.0]])
    S = sp.csr_array(([1.0, 4.0], ([0, 2], [1, 1])), shape=(3, 3))
    # entries (0,1): 1 * 1, (2,1): 4 * 4 -> (1 + 16) / 3
    assert graph_regularization(h, S, 1.0) == pytest.approx(17.0 / 3)


@pytest.mark.parametrize(
    "graph, match",
    [
        (sp.csr_array((3, 4)), r"graph has shape \(3, 4\) but X has 3 rows"),
        (sp.csr_array((4, 4)), r"graph has shape \(4, 4\) but X has 3 rows"),
        (np.zeros(3), "2-dimensional"),
        (
            sp.csr_array(([-1.0], ([0], [2])), shape=(3, 3)),
            r"negative weight -1 at entry \(0, 2\)",
        ),
        (
            sp.csr_array(([np.nan], ([1], [0])), shape=(3, 3)),
            r"non-finite weight nan at entry \(1, 0\)",
        ),
    ],
)
def test_bad_graphs(graph, match):
    with pytest.raises(ValueError, match=match):
        graph_regularization(np.zeros((3, 2)), graph, 1.0)


def test_bad_lambda_and_h():
    S = sp.csr_array((3, 3))
    with pytest.raises(ValueError, match="lambda_graph must be a non-negative"):
        graph_regularization(np.zeros((3, 2)), S, -1.0)
    with pytest.raises(ValueError, match="h must be 2-dimensional"):
        graph_regularization(np.zeros(3), S, 1.0)


def test_check_graph_drops_diagonal_and_zeros():
    S = sp.coo_array(([1.0, 0.0, 2.0], ([0, 1, 2], [0, 2, 1])), shape=(3, 3))
    coo = check_graph(S, 3)
    assert coo.nnz == 1
    assert (int(coo.row[0]), int(coo.col[0]), float(coo.data[0])) == (2, 1, 2.0)


def test_batch_sum_is_induced_subgraph():
    rng = np.random.RandomState(0)
    S = sp.random_array((8, 8), density=0.4, random_state=rng, format="csr")
    h = torch.tensor(rng.normal(size=(8, 3)))
    edges = _GraphEdges(check_graph(S, 8), dtype=torch.float64)
    index = torch.tensor([6, 1, 3, 4])
    got = edges.weighted_sum(h[index], index).item()
    sub = S.toarray()[np.ix_(index.numpy(), index.numpy())]
    np.fill_diagonal(sub, 0)
    assert got == pytest.approx(direct_sum(h[index].numpy(), sub, 4.0), rel=1e-12)


def test_minibatch_graph_term_is_unbiased():
    # Averaged over all batches of b rows, the reweighted in-batch term is the
    # full-batch term exactly.
    rng = np.random.RandomState(1)
    n, b, lam = 6, 3, 2.0
    S = sp.random_array((n, n), density=0.5, random_state=rng, format="csr")
    h = torch.tensor(rng.normal(size=(n, 2)))
    loss = FineTuneLoss(lambda_graph=lam)
    loss.set_graph(_GraphEdges(check_graph(S, n), dtype=torch.float64))
    logits = torch.zeros(n, 2, dtype=torch.float64)
    no_label = torch.full((n,), -1)
    values = []
    for batch in itertools.combinations(range(n), b):
        idx = torch.tensor(batch)
        values.append(loss((logits[idx], h[idx]), (no_label[idx], idx)).item())
    full = loss((logits, h), (no_label, torch.arange(n))).item()
    assert full == pytest.approx(graph_regularization(h, S, lam).item(), rel=1e-12)
    assert np.mean(values) == pytest.approx(full, rel=1e-10)


def test_label_term_guarded_without_labelled_rows():
    loss = FineTuneLoss(lambda_graph=0.0)
    logits = torch.randn(4, 3, requires_grad=True)
    h = torch.rand(4, 2)
    value = loss((logits, h), (torch.full((4,), -1), torch.arange(4)))
    assert torch.isfinite(value) and value.item() == 0.0
    value.backward()  # still differentiable: the graph is connected
    assert torch.all(logits.grad == 0)


@st.composite
def weighted_label_problems(draw):
    n = draw(st.integers(1, 8))
    k = draw(st.integers(2, 4))
    logits = draw(arrays(np.float64, (n, k), elements=st.floats(-4, 4)))
    target = draw(arrays(np.int64, n, elements=st.integers(-1, k - 1)))
    weight = draw(arrays(np.float64, n, elements=st.floats(0, 5)))
    class_weight = draw(
        st.none() | arrays(np.float64, k, elements=st.floats(0.1, 3)).map(list)
    )
    return logits, target, weight, class_weight


@settings(max_examples=60, deadline=None)
@given(weighted_label_problems())
def test_weighted_label_term_is_the_weighted_mean(problem):
    # J_label = sum_i w_i c_{y_i} CE_i / sum_i w_i c_{y_i} over labelled rows
    # (0 when that sum is 0), by the explicit formula.
    logits, target, weight, class_weight = problem
    loss = FineTuneLoss(class_weight=class_weight)
    loss.set_sample_weight(torch.tensor(weight))
    n = len(target)
    value = loss(
        (torch.tensor(logits), torch.zeros(n, 1)),
        (torch.tensor(target), torch.arange(n)),
    )
    labelled = target >= 0
    log_p = logits - np.log(np.exp(logits).sum(axis=1, keepdims=True))
    c = np.ones(logits.shape[1]) if class_weight is None else np.asarray(class_weight)
    w = weight[labelled] * c[target[labelled]]
    ce = -log_p[labelled, target[labelled]]
    expected = (w * ce).sum() / w.sum() if w.sum() > 0 else 0.0
    assert value.item() == pytest.approx(expected, rel=1e-9, abs=1e-12)


def test_weighted_label_term_with_equal_weights_is_the_mean():
    rng = np.random.RandomState(0)
    logits = torch.tensor(rng.normal(size=(7, 3)))
    target = torch.tensor([0, 2, -1, 1, 1, -1, 0])
    idx = torch.arange(7)
    plain = FineTuneLoss(class_weight=[1.0, 2.0, 0.5])
    weighted = FineTuneLoss(class_weight=[1.0, 2.0, 0.5])
    weighted.set_sample_weight(torch.full((7,), 3.0, dtype=torch.float64))
    h = torch.zeros(7, 1)
    a = plain((logits, h), (target, idx)).item()
    b = weighted((logits, h), (target, idx)).item()
    assert b == pytest.approx(a, rel=1e-12)
    # A batch of rows 3 and 6 picks their weights out of the full vector.
    weighted.set_sample_weight(
        torch.tensor([1.0, 1, 1, 4, 1, 1, 0], dtype=torch.float64)
    )
    rows = torch.tensor([3, 6])
    batch = weighted((logits[rows], h[rows]), (target[rows], rows)).item()
    log_p = torch.log_softmax(logits[3], dim=0)[1].item()
    assert batch == pytest.approx(-log_p, rel=1e-12)
