"""Benchmark of GraphRegularizedSAEClassifier (paper Section IV).

Prints, on synthetic 360-beam scans of rectangular rooms (3 classes, nodes
chained along each room like a GVG, rooms linked by doors):

1. fit time of the estimator (skorch inside) against a plain torch loop doing
   the same work (same fixed layer, initialisation, L-BFGS settings, epochs
   and losses) in the same process; target ratio <= 1.3;
2. the cost of skorch's own DataLoader at batch_size=-1 against the one-batch
   iterator the estimator uses, per epoch;
3. accuracy on the unlabelled rows with and without the graph term, against
   scikit-learn's MLPClassifier(hidden_layer_sizes=(100, 24)) on the same
   data (labelled rows only: it has no use for the others);
4. peak memory growth of a fit for growing n (separate processes), to show it
   is O(n + E), next to what one dense n x n float32 matrix would take.

Run: ``python benchmarks/bench_sae.py`` (``--help`` for sizes). Timings on a
shared machine are noisy: each timed fit is repeated and the best is kept,
skorch and plain loop alternating.
"""

import argparse
import contextlib
import ctypes
import gc
import json
import os
import resource
import subprocess
import sys
import time
import warnings

import numpy as np
import scipy.sparse as sp
import torch
from sklearn.exceptions import ConvergenceWarning
from sklearn.neural_network import MLPClassifier
from sklearn.utils import check_random_state
from torch import nn

from sklearn_gvgplace.neural_network import GraphRegularizedSAEClassifier
from sklearn_gvgplace.neural_network._graph_loss import _GraphEdges
from sklearn_gvgplace.neural_network._modules import (
    LBFGS_HISTORY_SIZE,
    LBFGS_ITER_PER_EPOCH,
    OneBatchIterator,
    RowDataset,
    SAEModule,
    SAENet,
    glorot_init_,
)
from sklearn_gvgplace.neural_network._sae import _fixed_layer
from sklearn_gvgplace.utils import check_graph, check_ranges

MAX_RANGE = 30.0


# ----------------------------------------------------------------- the data
def _rect_ranges(W, H, px, py, theta):
    """Exact ranges from (px, py) inside the box [0, W] x [0, H]."""
    c, s = np.cos(theta), np.sin(theta)
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(c > 1e-12, (W - px) / c, np.where(c < -1e-12, -px / c, np.inf))
        ty = np.where(s > 1e-12, (H - py) / s, np.where(s < -1e-12, -py / s, np.inf))
    return np.minimum(tx, ty)


def make_scans(n_samples=5000, n_beams=360, labelled_fraction=0.3, random_state=0):
    """Scans of rooms (1), large cluttered rooms (2) and corridors (3).

    Room sizes of classes 1 and 2 overlap and every scan may be occluded by
    up to five sectors of short returns, so single scans are ambiguous.

    Returns X (n, n_beams) in metres with np.inf for no return, y_true,
    the adjacency S (eq. 7 weights on chain + door edges, symmetric CSR) and
    a mask of the labelled rows (the first rooms, ~labelled_fraction of n).
    """
    rng = np.random.RandomState(random_state)
    angles = np.linspace(0, 2 * np.pi, n_beams, endpoint=False)
    X, y, place, pos, rows, cols = [], [], [], [], [], []
    n = p = 0
    while n < n_samples:
        cls = rng.choice([1, 2, 3], p=[0.6, 0.25, 0.15])
        if cls == 1:
            W, H = rng.uniform(2.5, 5.5, 2)
        elif cls == 2:
            W, H = rng.uniform(4.5, 12, 2)
        else:
            W, H = rng.uniform(10, 40), rng.uniform(1.5, 3.0)
        k = min(int(np.clip(max(W, H) / 0.5, 2, 60)), n_samples - n)
        t = np.linspace(0.15, 0.85, k)
        if W >= H:
            px, py = t * W, H / 2 + rng.normal(0, 0.05 * H, k)
        else:
            px, py = W / 2 + rng.normal(0, 0.05 * W, k), t * H
        heading = rng.uniform(0, 2 * np.pi)
        for j in range(k):
            r = _rect_ranges(W, H, px[j], py[j], angles + heading)
            r = r + rng.normal(0, 0.03, n_beams)
            if cls == 2 or rng.rand() < 0.3:  # furniture shortens a few sectors
                for _ in range(rng.randint(1, 6)):
                    idx = (
                        rng.randint(n_beams) + np.arange(rng.randint(3, 25))
                    ) % n_beams
                    r[idx] = np.minimum(r[idx], rng.uniform(0.4, 0.9) * r[idx])
            for _ in range(rng.randint(0, 6)):  # people, chairs near the sensor
                idx = (rng.randint(n_beams) + np.arange(rng.randint(5, 60))) % n_beams
                r[idx] = np.minimum(r[idx], rng.uniform(0.3, 2.5))
            r[r > MAX_RANGE] = np.inf
            X.append(r)
            y.append(cls)
            place.append(p)
            pos.append((px[j] + 100 * p, py[j]))
            if j > 0:
                rows.append(n - 1)
                cols.append(n)
            n += 1
        p += 1
    X, y, place, pos = map(np.asarray, (X, y, place, pos))
    for start in np.flatnonzero(np.r_[True, place[1:] != place[:-1]])[1:]:
        rows.append(start)  # a door to some earlier room
        cols.append(rng.randint(0, start))
    rows, cols = np.asarray(rows), np.asarray(cols)
    Xc = np.minimum(X, MAX_RANGE)
    d = np.minimum(np.linalg.norm(pos[rows] - pos[cols], axis=1), 5.0)
    dx = np.mean((Xc[rows] - Xc[cols]) ** 2, axis=1)
    w = 2 / 3 / np.maximum(d, 0.05) + 1 / 3 / np.maximum(dx, 1e-3)  # eq. 7
    S = sp.coo_array((w, (rows, cols)), shape=(n, n)).tocsr()
    S = (S + S.T).tocsr()
    labelled = place < place[int(labelled_fraction * n)]
    return X, y, S, labelled


# ------------------------------------------------------ the plain torch loop
def plain_torch_fit(X, y, S, params):
    """The estimator's algorithm written directly in torch (no skorch)."""
    rng = check_random_state(params["random_state"])
    rng.randint(np.iinfo(np.int32).max)  # the estimator draws a shuffling seed
    labelled = y != -1
    classes, targets = np.unique(y[labelled], return_inverse=True)
    target = torch.full((len(y),), -1, dtype=torch.int64)
    target[torch.as_tensor(labelled)] = torch.as_tensor(targets)
    F = _fixed_layer(check_ranges(X, max_range=MAX_RANGE), MAX_RANGE)
    l2 = params["weight_decay"]
    lam = params["lambda_graph"]
    edges = _GraphEdges(check_graph(S, len(y))) if lam > 0 else None

    module = SAEModule(F.shape[1], params["hidden_layer_sizes"], len(classes))
    for enc in module.encoders:
        glorot_init_(enc, rng, gain=4.0)
    glorot_init_(module.output, rng)

    def lbfgs(parameters):
        return torch.optim.LBFGS(
            parameters,
            lr=1.0,
            max_iter=LBFGS_ITER_PER_EPOCH,
            history_size=LBFGS_HISTORY_SIZE,
            line_search_fn="strong_wolfe",
        )

    history = {"pretrain_loss": [], "finetune_loss": []}
    H = torch.as_tensor(F, dtype=torch.float32)
    for i, enc in enumerate(module.encoders):
        c = nn.Parameter(torch.zeros(enc.in_features))
        # the order of TiedAutoencoder.parameters(): L-BFGS's flat vectors
        # then sum in the same order as in the estimator
        opt = lbfgs([c, enc.weight, enc.bias])

        def closure(enc=enc, c=c, opt=opt, H=H):
            opt.zero_grad()
            h = torch.sigmoid(enc(H))
            x_hat = torch.sigmoid(nn.functional.linear(h, enc.weight.t(), c))
            loss = (x_hat - H).pow(2).sum() / H.shape[0]
            loss = loss + 0.5 * l2 * enc.weight.pow(2).sum()
            loss.backward()
            return loss.detach()

        # opt.step returns the loss at the start of the step (skorch records it)
        history["pretrain_loss"].append(
            [float(opt.step(closure)) for _ in range(params["pretrain_epochs"])]
        )
        if i + 1 < len(module.encoders):
            with torch.no_grad():
                H = torch.sigmoid(enc(H))

    Xt = torch.as_tensor(F, dtype=torch.float32)
    opt = lbfgs(module.parameters())
    weights = [p for name, p in module.named_parameters() if name.endswith("weight")]

    def closure():
        opt.zero_grad()
        logits, h = module(Xt)
        loss = nn.functional.cross_entropy(logits[target >= 0], target[target >= 0])
        if edges is not None:
            loss = loss + lam / len(y) * edges.weighted_sum(h)
        loss = loss + 0.5 * l2 * sum(w.pow(2).sum() for w in weights)
        loss.backward()
        return loss.detach()

    history["finetune_loss"] = [
        float(opt.step(closure)) for _ in range(params["finetune_epochs"])
    ]
    with torch.no_grad():
        logits, _ = module.double()(torch.as_tensor(F))
    return classes[logits.argmax(1).numpy()], history


def time_it(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


# -------------------------------------------------- DataLoader per-epoch cost
def epoch_cost(F, target, n_epochs=8):
    """Best seconds per full-batch Adam epoch through three training loops."""
    from sklearn_gvgplace.neural_network._modules import FineTuneLoss

    def build():
        torch.manual_seed(0)
        return SAEModule(F.shape[1], (100, 24), 3)

    Xt = torch.as_tensor(F, dtype=torch.float32)
    results = {}
    for name, iterator in [
        ("skorch DataLoader(batch_size=-1)", torch.utils.data.DataLoader),
        ("skorch one-batch iterator", OneBatchIterator),
    ]:
        net = SAENet(
            module=build(),
            criterion=FineTuneLoss,
            optimizer=torch.optim.Adam,
            lr=1e-3,
            max_epochs=n_epochs,
            batch_size=-1,
            train_split=None,
            iterator_train=iterator,
            iterator_valid=OneBatchIterator,
            verbose=0,
        )
        net.fit(RowDataset(Xt, target))
        results[name] = min(net.history[:, "dur"])  # skorch's own epoch timer
    module = build()
    opt = torch.optim.Adam(module.parameters(), lr=1e-3)
    loss_fn = FineTuneLoss()
    index = torch.arange(len(Xt))
    durations = []
    for _ in range(n_epochs):
        t0 = time.perf_counter()
        opt.zero_grad()
        loss = loss_fn(module(Xt), (target, index))
        loss.backward()
        opt.step()
        durations.append(time.perf_counter() - t0)
    results["plain torch"] = min(durations)
    return results


# ------------------------------------------------------------------- memory
def _status_kb(field):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise KeyError(field)


def memory_child(n, n_beams):
    """Print the peak RSS growth of one fit (Linux: VmHWM reset before it)."""
    X, y_true, S, labelled = make_scans(n, n_beams)
    y = np.where(labelled, y_true, -1)
    est = GraphRegularizedSAEClassifier(pretrain_epochs=1, finetune_epochs=2)
    est.set_params(random_state=0).fit(X[:50], y[:50])  # warm up torch/skorch
    gc.collect()
    with contextlib.suppress(OSError, AttributeError):
        # Hand the heap freed by the data generation back to the OS, so that
        # the fit cannot hide its allocations in it.
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")  # resets the peak RSS (VmHWM) to the current RSS
        before = _status_kb("VmRSS")
        peak = lambda: _status_kb("VmHWM")  # noqa: E731
    except OSError:
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        peak = lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # noqa: E731
    est.fit(X, y, graph=S)
    print(json.dumps({"n": n, "E": int(S.nnz), "delta_kb": peak() - before}))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-samples", type=int, default=5000)
    parser.add_argument("--n-beams", type=int, default=360)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=None, help="torch threads")
    parser.add_argument("--pretrain-epochs", type=int, default=None)
    parser.add_argument("--finetune-epochs", type=int, default=None)
    parser.add_argument(
        "--memory-sizes", type=int, nargs="*", default=[2500, 5000, 10000, 20000]
    )
    parser.add_argument(
        "--memory-child", type=int, default=None, help=argparse.SUPPRESS
    )
    args = parser.parse_args()
    if args.threads is not None:
        torch.set_num_threads(args.threads)
    if args.memory_child is not None:
        memory_child(args.memory_child, args.n_beams)
        return

    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads")
    X, y_true, S, labelled = make_scans(args.n_samples, args.n_beams)
    y = np.where(labelled, y_true, -1)
    n, m = X.shape
    print(
        f"data: {n} scans x {m} beams, {labelled.sum()} labelled, classes "
        f"{np.bincount(y_true)[1:].tolist()}, graph {S.nnz} stored entries"
    )

    est = GraphRegularizedSAEClassifier(random_state=0)
    if args.pretrain_epochs is not None:
        est.set_params(pretrain_epochs=args.pretrain_epochs)
    if args.finetune_epochs is not None:
        est.set_params(finetune_epochs=args.finetune_epochs)
    params = est.get_params()
    print(
        f"model: {2 * m}-{'-'.join(map(str, params['hidden_layer_sizes']))}-3, "
        f"{params['optimizer']}, pretrain_epochs={params['pretrain_epochs']}, "
        f"finetune_epochs={params['finetune_epochs']} "
        f"(an L-BFGS epoch = one step of up to {LBFGS_ITER_PER_EPOCH} iterations)"
    )

    # 1. skorch against plain torch, alternating, best of `repeats`, after a
    # warm-up of both (first calls into MKL/oneDNN and skorch are slower).
    small = {**params, "pretrain_epochs": 1, "finetune_epochs": 1}
    clone_fit(est.set_params(**small), X[:500], y[:500], S[:500, :500])
    plain_torch_fit(X[:500], y[:500], S[:500, :500], small)
    est.set_params(**params)
    t_skorch, t_plain = [], []
    for _ in range(args.repeats):
        dt, fitted = time_it(lambda: clone_fit(est, X, y, S))
        t_skorch.append(dt)
        dt, (pred_plain, hist_plain) = time_it(lambda: plain_torch_fit(X, y, S, params))
        t_plain.append(dt)
    unl = ~labelled
    acc_graph = np.mean(fitted.transduction_[unl] == y_true[unl])
    acc_plain = np.mean(pred_plain[unl] == y_true[unl])
    agree = np.mean(fitted.predict(X) == pred_plain)
    same = all(
        fitted.history_[key] == hist_plain[key]
        for key in ("pretrain_loss", "finetune_loss")
    )
    print(f"\n== fit time, lambda_graph=1.0 (best of {args.repeats})")
    print(f"GraphRegularizedSAEClassifier (skorch) {min(t_skorch):8.2f} s", end="")
    print(f"  {_fmt(t_skorch)}")
    print(f"plain torch loop, same epochs         {min(t_plain):8.2f} s", end="")
    print(f"  {_fmt(t_plain)}")
    print(f"ratio skorch / plain: {min(t_skorch) / min(t_plain):.3f}  (target <= 1.3)")
    print(
        f"same work: per-epoch losses identical to the last bit: {same}; "
        f"final fine-tuning loss {fitted.history_['finetune_loss'][-1]:.6f} / "
        f"{hist_plain['finetune_loss'][-1]:.6f}; prediction agreement {agree:.4f}"
    )

    # 2. per-epoch cost of skorch's DataLoader at batch_size=-1.
    F = _fixed_layer(check_ranges(X, max_range=MAX_RANGE), MAX_RANGE)
    target = torch.as_tensor(np.searchsorted([1, 2, 3], y_true), dtype=torch.int64)
    cost = epoch_cost(F, target)
    print("\n== one full-batch Adam epoch, best of 8 (forward + backward + step)")
    for name, dt in cost.items():
        ratio = dt / cost["plain torch"]
        print(f"{name:34s} {dt * 1e3:9.1f} ms  {ratio:6.2f}x plain")

    # 3. accuracy with and without the graph term; MLPClassifier.
    print("\n== accuracy on the unlabelled rows")
    t0, no_graph = time_it(lambda: clone_fit(est.set_params(lambda_graph=0.0), X, y, S))
    acc_no_graph = np.mean(no_graph.transduction_[unl] == y_true[unl])
    print(f"SAE lambda_graph=0.0:  {acc_no_graph:.4f}   fit {t0:7.2f} s")
    print(f"SAE lambda_graph=1.0:  {acc_graph:.4f}   fit {min(t_skorch):7.2f} s")
    print(f"plain torch, lambda=1: {acc_plain:.4f}")
    Xs = np.minimum(X, MAX_RANGE) / MAX_RANGE
    for name, Z in [("raw ranges / max_range", Xs), ("fixed-layer features", F)]:
        for solver in ("adam", "lbfgs"):
            mlp = MLPClassifier(
                hidden_layer_sizes=(100, 24), solver=solver, random_state=0
            )
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConvergenceWarning)
                dt, _ = time_it(lambda m=mlp, Z=Z: m.fit(Z[labelled], y_true[labelled]))
            acc = mlp.score(Z[unl], y_true[unl])
            print(
                f"MLPClassifier(100, 24) {solver:5s} on {name:22s}: {acc:.4f}   "
                f"fit {dt:7.2f} s ({mlp.n_iter_} iterations)"
            )

    # 4. memory, one process per size.
    print(
        "\n== peak RSS growth of one fit (1 + 2 epochs, own process, malloc mmap 64 KB)"
    )
    header = ("n", "E", "growth MB", "KB per row", "dense n^2 MB")
    print("".join(f"{h:>13s}" for h in header))
    sizes, growth = [], []
    for size in args.memory_sizes:
        cmd = [sys.executable, __file__, "--memory-child", str(size)]
        cmd += ["--n-beams", str(m)]
        if args.threads is not None:
            cmd += ["--threads", str(args.threads)]
        # A fixed mmap threshold: glibc then returns every large freed block
        # to the OS, so RSS follows live memory (with its default, adaptive
        # threshold, freed 10-30 MB blocks stay resident and blur the curve).
        env = {**os.environ, "MALLOC_MMAP_THRESHOLD_": "65536"}
        out = subprocess.run(
            cmd, capture_output=True, text=True, check=True, env=env
        ).stdout
        rec = json.loads(out.strip().splitlines()[-1])
        mb = rec["delta_kb"] / 1024
        dense = rec["n"] ** 2 * 4 / 2**20
        per_row = rec["delta_kb"] / rec["n"]
        print(f"{rec['n']:13d}{rec['E']:13d}{mb:13.1f}{per_row:13.2f}{dense:13.1f}")
        sizes.append(rec["n"])
        growth.append(mb)
    if len(sizes) >= 2:
        slope, intercept = np.polyfit(sizes, growth, 1)
        quad = np.polyfit(sizes, growth, 2)[0] if len(sizes) >= 3 else 0.0
        print(
            f"least squares: growth = {intercept:.0f} MB + {slope * 1024:.1f} KB x n"
            f" (quadratic coefficient {quad * 1024:.2g} KB / n^2; one dense n x n"
            " float32 would add 4 n^2 bytes)"
        )


def _fmt(times):
    return "[" + ", ".join(f"{t:.2f}" for t in times) + "]"


def clone_fit(est, X, y, S):
    from sklearn.base import clone

    return clone(est).fit(X, y, graph=S)


if __name__ == "__main__":
    main()
