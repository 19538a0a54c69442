"""The graph regularisation term of the fine-tuning cost (Liao et al. 2016, eq. 6).

``J_graph = lambda / n * sum_ij s_ij ||h_i - h_j||^2`` is evaluated over the
stored entries of the sparse adjacency ``S``: one gather and one weighted
reduction per stored entry, so time and memory are O(n + E) and no dense
n x n array is ever formed.  For a symmetric ``S`` this equals
``2 * lambda / n * trace(H^T L H)`` with the Laplacian ``L = D - S``; the
edge-list form is used because it is exact for a non-symmetric ``S`` as well
(it *is* the double sum of eq. 6, entry by entry) and, unlike
``trace(H^T D H) - trace(H^T S H)``, it cannot cancel into a slightly negative
value in floating point. The backward pass is the Laplacian product
``2 (D - A) H`` with ``A = S + S^T``, one CSR sparse-dense product, which
keeps fits bitwise reproducible with several torch threads.
"""

import numbers
import warnings

import numpy as np
import torch

from ..utils import check_graph

__all__ = ["graph_regularization"]


def _symmetrised_csr(rows, cols, weights, n):
    """``A = S + S^T`` as a torch CSR tensor, and its row sums."""
    index = torch.stack([torch.cat([rows, cols]), torch.cat([cols, rows])])
    A = torch.sparse_coo_tensor(
        index, torch.cat([weights, weights]), (n, n), check_invariants=False
    ).coalesce()
    with warnings.catch_warnings():
        # torch flags its CSR layout as beta; the product used here is stable.
        warnings.simplefilter("ignore", UserWarning)
        A_csr = A.to_sparse_csr()
    degree = torch.zeros(n, dtype=weights.dtype, device=weights.device)
    degree.index_add_(0, rows, weights)
    degree.index_add_(0, cols, weights)
    return A_csr, degree


class _GraphTerm(torch.autograd.Function):
    """``sum_e w_e ||h_{r_e} - h_{c_e}||^2`` with a deterministic backward.

    The gradient ``2 (D_A - A) h`` (``A = S + S^T``) is one CSR sparse-dense
    product: row-parallel, hence bitwise reproducible with several threads,
    where the backward of the gather ``h[rows]`` (an accumulating scatter)
    is not, and is also an order of magnitude slower on CPU (measured).
    """

    @staticmethod
    def forward(ctx, h, rows, cols, weights, A_csr, degree):
        ctx.save_for_backward(h)
        ctx.A_csr, ctx.degree = A_csr, degree
        diff = h[rows] - h[cols]
        return torch.sum(weights * diff.pow(2).sum(dim=1))

    @staticmethod
    def backward(ctx, grad_output):
        (h,) = ctx.saved_tensors
        grad = None
        if ctx.needs_input_grad[0]:
            laplacian_h = ctx.degree[:, None] * h - ctx.A_csr @ h
            grad = 2.0 * grad_output * laplacian_h
        return grad, None, None, None, None, None


class _GraphEdges:
    """Stored entries of an adjacency as torch tensors, ready for the loss.

    Parameters
    ----------
    coo : scipy.sparse.coo_array
        Output of :func:`~sklearn_gvgplace.utils.check_graph`.
    dtype : torch.dtype
        Dtype of the weights (that of the hidden features).
    device : str or torch.device
        Where the tensors live.
    """

    def __init__(self, coo, *, dtype=torch.float32, device="cpu"):
        self.n_samples = coo.shape[0]
        self.dtype = dtype
        self.rows = torch.as_tensor(coo.row.astype(np.int64), device=device)
        self.cols = torch.as_tensor(coo.col.astype(np.int64), device=device)
        self.weights = torch.as_tensor(coo.data, dtype=dtype, device=device)
        self.A_csr, self.degree = _symmetrised_csr(
            self.rows, self.cols, self.weights, self.n_samples
        )

    @property
    def n_edges(self):
        return int(self.rows.numel())

    def weighted_sum(self, h, index=None):
        """``sum_ij s_ij ||h_i - h_j||^2`` over all rows, or over a batch.

        Parameters
        ----------
        h : torch.Tensor of shape (n_rows, d)
            Hidden features of all rows (``index is None``) or of the rows
            ``index`` of the full data set, in that order; same dtype as the
            weights.
        index : torch.Tensor of shape (n_rows,) or None
            Row ids of ``h`` in the full data set. Only entries with both ends
            in ``index`` contribute.

        Returns
        -------
        total : torch.Tensor (0-d)
            The weighted sum (differentiable with respect to ``h``).
        """
        if h.dtype != self.dtype:
            raise ValueError(f"h has dtype {h.dtype}, the graph {self.dtype}.")
        if index is None:
            rows, cols, weights = self.rows, self.cols, self.weights
            A_csr, degree = self.A_csr, self.degree
        else:
            # Map full-data row ids to batch positions; -1 = not in the batch.
            pos = torch.full(
                (self.n_samples,), -1, dtype=torch.int64, device=self.rows.device
            )
            pos[index] = torch.arange(index.numel(), device=self.rows.device)
            r, c = pos[self.rows], pos[self.cols]
            inside = torch.nonzero((r >= 0) & (c >= 0)).flatten()
            return self.weighted_sum_of_edges(h, r[inside], c[inside], inside)
        if rows.numel() == 0:
            return h.sum() * 0.0
        return _GraphTerm.apply(h, rows, cols, weights, A_csr, degree)

    def weighted_sum_of_edges(self, h, rows, cols, edges):
        """``sum s_ij ||h_i - h_j||^2`` over some of the edges, between rows of h.

        Parameters
        ----------
        h : torch.Tensor of shape (n_rows, d)
            Hidden features of a batch.
        rows, cols : torch.Tensor of shape (n,)
            The edges' ends, as rows of ``h``.
        edges : torch.Tensor of shape (n,)
            Their ids among the graph's stored entries (for the weights).

        Returns
        -------
        total : torch.Tensor (0-d)
        """
        if rows.numel() == 0:
            return h.sum() * 0.0
        weights = self.weights[edges]
        A_csr, degree = _symmetrised_csr(rows, cols, weights, h.shape[0])
        return _GraphTerm.apply(h, rows, cols, weights, A_csr, degree)


def graph_regularization(h, graph, lambda_graph=1.0):
    """Graph regularisation term of Liao et al. (2016), eq. 6.

    Computes ``lambda_graph / n * sum_i sum_j s_ij * ||h_i - h_j||^2`` over
    the stored entries of the sparse adjacency ``S = graph`` in O(n + E)
    time and memory. For a symmetric ``S`` this equals
    ``2 * lambda_graph / n * trace(H^T L H)`` with ``L = D - S`` the graph
    Laplacian. A non-symmetric ``S`` is used as given: each stored entry
    ``s_ij`` contributes once, which is exactly the double sum of eq. 6 (and
    equal to the same sum over the symmetrised ``(S + S^T) / 2``). Diagonal
    entries contribute nothing.

    Parameters
    ----------
    h : torch.Tensor or array-like of shape (n_samples, n_features)
        Learned features (the last hidden layer).
    graph : {sparse matrix, sparse array, array-like} of shape \
            (n_samples, n_samples)
        Non-negative weights ``s_ij``.
    lambda_graph : float, default=1.0
        Weight ``lambda`` of the term.

    Returns
    -------
    value : torch.Tensor or float
        A differentiable 0-d tensor when ``h`` is a tensor, a float otherwise.

    Raises
    ------
    ValueError
        If ``graph`` is not of shape (n, n), or has negative or non-finite
        weights, or if ``lambda_graph`` is negative.

    Examples
    --------
    >>> import numpy as np
    >>> import scipy.sparse as sp
    >>> from sklearn_gvgplace.neural_network import graph_regularization
    >>> h = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    >>> S = sp.csr_array(([2.0, 2.0], ([0, 1], [1, 0])), shape=(3, 3))
    >>> graph_regularization(h, S, lambda_graph=1.5)  # 1.5 / 3 * (2 + 2)
    2.0
    """
    if not isinstance(lambda_graph, numbers.Real) or not lambda_graph >= 0:
        raise ValueError(
            f"lambda_graph must be a non-negative real number; got {lambda_graph!r}."
        )
    is_tensor = isinstance(h, torch.Tensor)
    if is_tensor:
        h_t = h
    else:
        h_t = torch.as_tensor(np.asarray(h, dtype=np.float64))
    if h_t.ndim != 2:
        raise ValueError(
            f"h must be 2-dimensional of shape (n_samples, n_features); got shape "
            f"{tuple(h_t.shape)}."
        )
    coo = check_graph(graph, h_t.shape[0])
    edges = _GraphEdges(coo, dtype=h_t.dtype, device=h_t.device)
    value = lambda_graph / max(h_t.shape[0], 1) * edges.weighted_sum(h_t)
    return value if is_tensor else float(value)
