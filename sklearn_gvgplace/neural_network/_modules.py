"""Private torch modules and skorch plumbing of GraphRegularizedSAEClassifier."""

import numpy as np
import scipy.sparse as sp
import torch
from scipy.sparse.csgraph import breadth_first_order, connected_components
from skorch import NeuralNet
from skorch.callbacks import PassthroughScoring
from skorch.utils import to_tensor
from torch import nn
from torch.nn.utils import skip_init

# Inner iterations of one L-BFGS "epoch" (torch's default ``max_iter``).
LBFGS_ITER_PER_EPOCH = 20
LBFGS_HISTORY_SIZE = 20


def glorot_init_(linear, rng, *, gain=1.0):
    """Glorot-uniform weights drawn from a numpy RNG, zero bias, in place.

    Drawing from ``rng`` (not torch's global generator) makes a fit depend on
    ``random_state`` only, whatever else the process did with torch.
    """
    fan_out, fan_in = linear.weight.shape
    limit = gain * np.sqrt(6.0 / (fan_in + fan_out))
    w = rng.uniform(-limit, limit, size=(fan_out, fan_in))
    with torch.no_grad():
        linear.weight.copy_(torch.as_tensor(w, dtype=linear.weight.dtype))
        linear.bias.zero_()


class SAEModule(nn.Module):
    """Stacked sigmoid encoders and a softmax layer (logits out).

    ``forward`` returns ``(logits, h)``: skorch treats the first element as
    the prediction, the second is the last hidden layer used by the graph
    term and by ``transform``.
    """

    def __init__(self, n_inputs, hidden_layer_sizes, n_classes):
        super().__init__()
        sizes = [n_inputs, *hidden_layer_sizes]
        # skip_init: the weights are set by glorot_init_ from random_state;
        # torch's default init would only advance its global generator.
        self.encoders = nn.ModuleList(
            skip_init(nn.Linear, a, b) for a, b in zip(sizes[:-1], sizes[1:])
        )
        self.output = skip_init(nn.Linear, sizes[-1], n_classes)

    def encode(self, x, n_layers=None):
        for enc in self.encoders[:n_layers]:
            x = torch.sigmoid(enc(x))
        return x

    def forward(self, x):
        h = self.encode(x)
        return self.output(h), h


class TiedAutoencoder(nn.Module):
    """One tied-weight sigmoid autoencoder (eq. 3) around a shared encoder.

    ``H = f(W x + b)``, ``x_hat = f(W^T H + c)``; ``W`` and ``b`` belong to
    the encoder of the stacked network, ``c`` is discarded after pretraining.
    """

    def __init__(self, encoder):
        super().__init__()
        self.encoder = encoder
        self.decoder_bias = nn.Parameter(
            torch.zeros(encoder.in_features, dtype=encoder.weight.dtype)
        )

    def forward(self, x):
        h = torch.sigmoid(self.encoder(x))
        x_hat = nn.functional.linear(h, self.encoder.weight.t(), self.decoder_bias)
        return torch.sigmoid(x_hat)


class RowDataset(torch.utils.data.Dataset):
    """Tensors aligned by rows; ``y`` holds the targets, ``index`` the row ids.

    Items are ``(x_i, (y_i, i))`` so that a mini-batch knows which rows of
    the full data it holds (the graph term needs them).
    """

    def __init__(self, X, y):
        self.X = X
        self.y = y
        self.index = torch.arange(len(X), device=X.device)

    def __len__(self):
        return len(self.X)

    def __getitem__(self, i):
        return self.X[i], (self.y[i], self.index[i])


class OneBatchIterator:
    """Yield the whole data set as a single batch, every epoch.

    Replaces skorch's DataLoader at full batch: at n = 5000 the DataLoader
    collates n items one by one (~13x the cost of a plain torch epoch,
    measured), while the full batch is already two contiguous tensors.
    """

    def __init__(self, dataset, **kwargs):
        self.dataset = dataset

    def __len__(self):
        return 1

    def __iter__(self):
        ds = self.dataset
        yield ds.X, (ds.y, ds.index)


class NeighborhoodBatchIterator:
    """Mini-batches of graph neighbourhoods that cover every row once an epoch.

    Each epoch visits the graph's connected components in a random order,
    each breadth first from a random root, cuts that visiting order into
    patches of ``patch_size`` neighbouring rows, shuffles the patches and
    packs them into batches of ``batch_size`` rows. Most of a row's edges lie
    inside its patch, so inside its batch (with random batches of b out of n
    rows an edge falls inside with probability about (b / n)^2, and the
    graph term of eq. 6 is mostly zero, now and then huge); and a batch holds
    patches from all over the training buildings, not one building's rooms
    or corridor (batches cut straight from the visiting order were that,
    and Adam, stepping from one building to the next, stalled at the
    uniform guess: ``benchmarks/adam_layer_fit.py --patch-size``).

    Every batch is yielded with its graph scale: the total weight of the
    graph over the weight of the edges inside the epoch's batches, times
    ``n / b`` for a batch of b of the n rows. A batch's graph term is then an
    estimate of the full one, as its mean cross-entropy is of the full mean,
    so that a batch's loss weighs the two terms as the full-batch loss does
    (the patches play the part of Cluster-GCN's clusters, Chiang et al.
    2019).

    Parameters
    ----------
    dataset : RowDataset
    batch_size : int
    graph : _GraphEdges
    generator : torch.Generator
        Seeds the roots, the order of the components and of the patches.
    patch_size : int, default=32
        Rows per patch of the visiting order.
    """

    def __init__(self, dataset, batch_size, graph, generator, patch_size=32, **kwargs):
        self.dataset = dataset
        self.batch_size = int(batch_size)
        self.patch_size = max(1, int(patch_size))
        self.generator = generator
        n = len(dataset)
        rows = graph.rows.cpu().numpy()
        cols = graph.cols.cpu().numpy()
        weights = graph.weights.double().cpu().numpy()
        self._rows, self._cols, self._weights = rows, cols, weights
        self._total = float(weights.sum())
        adjacency = sp.csr_array(
            (np.ones(2 * rows.size), (np.r_[rows, cols], np.r_[cols, rows])),
            shape=(n, n),
        )
        n_components, component = connected_components(adjacency, directed=False)
        # The rows of each component, fixed for the whole fit.
        members = np.argsort(component, kind="stable")
        starts = np.searchsorted(component[members], np.arange(n_components + 1))
        self._components = [members[a:b] for a, b in zip(starts[:-1], starts[1:])]
        # Each component's own adjacency (its nodes are increasing, so local
        # indices keep the order of the global ones): a breadth-first search
        # costs the component's size, not n. On the whole graph, scipy's
        # search allocates and returns n-long arrays for every component,
        # O(n x components) time and memory an epoch.
        self._component_adjacency = [
            adjacency[nodes][:, nodes] if nodes.size > 1 else None
            for nodes in self._components
        ]

    def __len__(self):
        return -(-len(self.dataset) // self.batch_size)

    def _epoch_order(self):
        """Rows in the order of one epoch: components shuffled, each visited
        breadth first, the visiting order cut into patches, patches shuffled."""
        seed = int(torch.randint(2**31 - 1, (1,), generator=self.generator))
        rng = np.random.default_rng(seed)
        parts = []
        for c in rng.permutation(len(self._components)):
            nodes = self._components[c]
            root = rng.integers(nodes.size)
            if nodes.size == 1:
                parts.append(nodes)
            else:
                local = breadth_first_order(
                    self._component_adjacency[c],
                    root,
                    directed=False,
                    return_predecessors=False,
                )
                parts.append(nodes[local])
        if not parts:
            return np.empty(0, dtype=np.int64)
        order = np.concatenate(parts)
        patch = np.arange(order.size) // self.patch_size
        rank = rng.permutation(int(patch[-1]) + 1)
        return order[np.argsort(rank[patch], kind="stable")]

    def __iter__(self):
        order = self._epoch_order()
        b = self.batch_size
        batch_of = np.empty(order.size, dtype=np.int64)
        batch_of[order] = np.arange(order.size) // b
        edge_batch = batch_of[self._rows]
        inside = edge_batch == batch_of[self._cols]
        within = float(self._weights[inside].sum())
        ratio = self._total / within if within > 0 else 0.0
        # Each batch's own edges, found once an epoch (O(n + E)), not by
        # every batch scanning all n rows and E edges: in the graph's edge
        # order, with both ends as positions in the batch.
        position = np.empty(order.size, dtype=np.int64)
        position[order] = np.arange(order.size) % b
        edges = np.flatnonzero(inside)
        edges = edges[np.argsort(edge_batch[edges], kind="stable")]
        bounds = np.searchsorted(edge_batch[edges], np.arange(len(self) + 1))
        ds = self.dataset
        for k, start in enumerate(range(0, order.size, b)):
            index = torch.as_tensor(order[start : start + b])
            # A batch of b of the n rows stands for all n.
            scale = ratio * order.size / len(index)
            scale = torch.tensor(scale, dtype=torch.float64)
            own = edges[bounds[k] : bounds[k + 1]]
            batch_edges = tuple(
                torch.as_tensor(a)
                for a in (position[self._rows[own]], position[self._cols[own]], own)
            )
            yield ds.X[index], (ds.y[index], ds.index[index], scale, batch_edges)


class ReconstructionLoss(nn.Module):
    """``(1 / n) * ||X - X_hat||_F^2``: eq. 4 averaged over the rows."""

    def forward(self, y_pred, y_true):
        target, _ = y_true
        return (y_pred - target).pow(2).sum() / max(target.shape[0], 1)


class FineTuneLoss(nn.Module):
    """``J_label + J_graph`` (eq. 6) of one batch.

    ``J_label`` is the mean cross-entropy over the labelled rows of the
    batch (target ``-1`` = unlabelled); a batch without a labelled row gives
    0, not NaN. ``J_graph = lambda / n * sum s_ij ||h_i - h_j||^2`` over the
    entries of the graph with both ends in the batch; for a random mini-batch
    of b rows out of n it is multiplied by ``n (n - 1) / (b (b - 1))``, the
    inverse probability that an entry falls inside a random batch, so that
    its expectation is the full-batch term; a neighbourhood batch carries its
    own scale, to the same end (:class:`NeighborhoodBatchIterator`). The
    graph is attached with :meth:`set_graph` (never through skorch's
    ``fit_params``, which skorch would also hand to ``forward`` and to the
    train split).
    """

    def __init__(self, lambda_graph=0.0, class_weight=None):
        super().__init__()
        self.lambda_graph = lambda_graph
        # Per-class weights of the cross-entropy (None: all 1); a weighted
        # mean over the labelled rows, as torch's cross_entropy computes it.
        self.class_weight = class_weight
        self.graph = None
        self.sample_weight = None
        self.last_parts = None

    def set_graph(self, graph):
        self.graph = graph

    def set_sample_weight(self, sample_weight):
        """Per-row weights of the cross-entropy (a tensor over all rows, or
        None: all 1), attached like the graph, outside skorch's fit_params."""
        self.sample_weight = sample_weight

    def forward(self, y_pred, y_true):
        logits, h = y_pred
        # (targets, row ids) of a random batch; neighbourhood batches also
        # carry their epoch's graph scale (NeighborhoodBatchIterator).
        target, index = y_true[0], y_true[1]
        batch_scale = y_true[2] if len(y_true) > 2 else None
        # (rows, cols, edge ids) of the batch's own edges, batch positions.
        batch_edges = y_true[3] if len(y_true) > 3 else None
        labelled = target >= 0
        if bool(labelled.any()):
            weight = self.class_weight
            if weight is not None:
                weight = torch.as_tensor(
                    weight, dtype=logits.dtype, device=logits.device
                )
            if self.sample_weight is None:
                label_loss = nn.functional.cross_entropy(
                    logits[labelled], target[labelled], weight=weight
                )
            else:
                # The weighted mean torch's cross_entropy takes with class
                # weights, with each row's weight as a further factor.
                row_weight = self.sample_weight[index[labelled]].to(logits.dtype)
                if weight is not None:
                    row_weight = row_weight * weight[target[labelled]]
                loss = nn.functional.cross_entropy(
                    logits[labelled], target[labelled], reduction="none"
                )
                total = row_weight.sum()
                label_loss = (
                    (row_weight * loss).sum() / total
                    if bool(total > 0)
                    else logits.sum() * 0.0
                )
        else:
            label_loss = logits.sum() * 0.0
        graph_loss = h.sum() * 0.0
        if self.graph is not None and self.lambda_graph > 0:
            n = self.graph.n_samples
            b = h.shape[0]
            if b == n:
                graph_loss = self.graph.weighted_sum(h)
            elif batch_edges is not None:
                graph_loss = batch_scale.to(h.dtype) * self.graph.weighted_sum_of_edges(
                    h, *batch_edges
                )
            elif batch_scale is not None:
                graph_loss = batch_scale.to(h.dtype) * self.graph.weighted_sum(h, index)
            elif b > 1:
                scale = n * (n - 1) / (b * (b - 1))
                graph_loss = scale * self.graph.weighted_sum(h, index)
            graph_loss = self.lambda_graph / n * graph_loss
        self.last_parts = (label_loss.detach(), graph_loss.detach())
        return label_loss + graph_loss


class FirstPartsAccumulator:
    """skorch step accumulator that also keeps the loss parts of the first call.

    L-BFGS calls the closure several times per step; like skorch's default
    (FirstStepAccumulator) the recorded values are those of the first call.
    """

    def __init__(self, criterion):
        self.criterion = criterion
        self.step = None
        self.parts = None

    def store_step(self, step):
        if self.step is None:
            self.step = step
            self.parts = getattr(self.criterion, "last_parts", None)

    def get_step(self):
        return self.step


class SAENet(NeuralNet):
    """skorch net with an L2 penalty on the weights and optional loss parts.

    ``l2`` adds ``l2 / 2 * sum ||W||^2`` over the weight matrices (not the
    biases) to every loss, for every optimiser (torch's L-BFGS has no weight
    decay of its own).
    """

    def __init__(self, *args, l2=0.0, record_parts=False, **kwargs):
        super().__init__(*args, **kwargs)
        self.l2 = l2
        self.record_parts = record_parts

    def get_default_callbacks(self):
        callbacks = list(super().get_default_callbacks())
        if self.record_parts:
            for name in ("train_label_loss", "train_graph_loss"):
                callbacks.append((name, PassthroughScoring(name=name, on_train=True)))
        return callbacks

    def get_loss(self, y_pred, y_true, X=None, training=False):
        y_true = to_tensor(y_true, device=self.device)
        loss = self.criterion_(y_pred, y_true)
        if self.l2 > 0:
            penalty = sum(
                p.pow(2).sum()
                for name, p in self.module_.named_parameters()
                if name.endswith("weight")
            )
            loss = loss + 0.5 * self.l2 * penalty
        return loss

    def get_train_step_accumulator(self):
        return FirstPartsAccumulator(self.criterion_)

    def train_step(self, batch, **fit_params):
        accumulator = self.get_train_step_accumulator()

        def step_fn():
            self._zero_grad_optimizer()
            step = self.train_step_single(batch, **fit_params)
            accumulator.store_step(step)
            return step["loss"]

        self._step_optimizer(step_fn)
        if self.record_parts and accumulator.parts is not None:
            label_loss, graph_loss = accumulator.parts
            self.history.record_batch("train_label_loss", float(label_loss))
            self.history.record_batch("train_graph_loss", float(graph_loss))
        return accumulator.get_step()
