"""Benchmark of the baselines: CRF inference and hand-engineered laser features.

Run ``python benchmarks/bench_baselines.py``. Prints, for this machine:

- MAP (max-product) and marginal (sum-product) inference of
  ``GraphCRFClassifier`` on a 30,000-node GVG-like graph with loops
  (a lattice of junctions joined by corridors, plus dead-end spurs into
  rooms; degree <= 4), and exact inference on a 30,000-node tree; ratios
  against plain damped flooding BP on the whole graph, vectorised in numpy
  (the textbook implementation) and as a Python loop per message
  (extrapolated from one iteration);
- ``LaserScanFeatures`` on 10,000 scans of 180 beams, and the ratio against
  the same features computed scan by scan in a Python loop.

Targets (issue 7): each CRF inference < 2 s, features < 2 s.
"""

import argparse
import time

import numpy as np
import scipy.sparse as sp

from sklearn_gvgplace.baselines import LaserScanFeatures
from sklearn_gvgplace.baselines._crf import _undirected_edges
from sklearn_gvgplace.baselines._potts import (
    _chain_decomposition,
    _peel_trees,
    _potts_inference,
)


def best_of(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def gvg_like_graph(n_target=30_000, seed=0):
    """Corridor lattice with cycles plus dead-end spurs into rooms."""
    rng = np.random.default_rng(seed)
    side, seg = 20, 24  # 20 x 20 junctions, corridors of 23 nodes
    junction = np.arange(side * side).reshape(side, side)
    n = side * side
    u, v, region = [], [], list(np.zeros(n, dtype=int))
    pairs = [
        (junction[r, c], junction[r, c + 1])
        for r in range(side)
        for c in range(side - 1)
    ]
    pairs += [
        (junction[r, c], junction[r + 1, c])
        for r in range(side - 1)
        for c in range(side)
    ]
    for a, b in pairs:
        chain = [a, *range(n, n + seg - 1), b]
        n += seg - 1
        u += chain[:-1]
        v += chain[1:]
        region += [2] * (seg - 1)  # corridor nodes
    # spurs into rooms from distinct corridor nodes (degree 2 -> 3)
    starts = iter(rng.permutation(np.arange(side * side, n)))
    while n < n_target:
        start = int(next(starts))
        length = int(rng.integers(3, 12))
        cls = int(rng.integers(0, 2))
        prev = start
        for _ in range(min(length, n_target - n)):
            u.append(prev)
            v.append(n)
            region.append(cls)
            prev = n
            n += 1
    return n, np.array(u), np.array(v), np.array(region)


def unaries(region, seed=0):
    rng = np.random.default_rng(seed)
    logits = 1.5 * np.eye(3)[region] + rng.normal(scale=1.0, size=(len(region), 3))
    p = np.exp(logits)
    return np.log(p / p.sum(axis=1, keepdims=True))


def flooding_bp(theta, u, v, w, mode, damping=0.5, max_iter=2000, tol=1e-6):
    """Reference: plain damped flooding BP on the whole graph, (2E, K) arrays."""
    n, K = theta.shape
    E = len(u)
    src, dst = np.r_[u, v], np.r_[v, u]
    ws = np.r_[w, w][:, None]
    rev = np.r_[np.arange(E, 2 * E), np.arange(E)]
    msg = np.zeros((2 * E, K))
    it = 0
    while it < max_iter:
        it += 1
        belief = theta.copy()
        np.add.at(belief, dst, msg)
        h = belief[src] - msg[rev]
        hmax = h.max(axis=1, keepdims=True)
        if mode == "max":
            new = np.maximum(h, hmax - ws)
        else:
            p = np.exp(h - hmax)
            new = np.log((1 - np.exp(-ws)) * p + np.exp(-ws) * p.sum(1, keepdims=True))
        new -= new.max(axis=1, keepdims=True)
        new = damping * msg + (1 - damping) * new
        new -= new.max(axis=1, keepdims=True)
        delta = np.abs(new - msg).max()
        msg = new
        if delta < tol:
            break
    belief = theta.copy()
    np.add.at(belief, dst, msg)
    return belief, it


def python_bp_iteration(theta, u, v, w, mode):
    """Seconds for one flooding BP iteration with a Python loop per message."""
    n, K = theta.shape
    nbrs = [[] for _ in range(n)]
    for a, b in zip(u, v):
        nbrs[a].append(b)
        nbrs[b].append(a)
    msg = {}
    for a, b in zip(u, v):
        msg[a, b] = np.zeros(K)
        msg[b, a] = np.zeros(K)
    off = 1.0 - np.eye(K)
    t0 = time.perf_counter()
    new = {}
    for e, (a, b) in enumerate(zip(u, v)):
        for s, t in ((a, b), (b, a)):
            h = theta[s].copy()
            for c in nbrs[s]:
                if c != t:
                    h += msg[c, s]
            pair = h[:, None] - w[e] * off
            m = pair.max(axis=0) if mode == "max" else np.logaddexp.reduce(pair, axis=0)
            new[s, t] = m - m.max()
    return time.perf_counter() - t0


def bench_crf(repeat):
    n, u, v, region = gvg_like_graph()
    theta = unaries(region)
    w = np.full(len(u), 1.0)
    _, _, _, core = _peel_trees(n, u, v, w)
    chains = _chain_decomposition(n, u, v, w, core)
    n_contracted = int(np.sum(chains["s"] != chains["e"]))
    print(
        f"GVG-like loopy graph: {n} nodes, {len(u)} edges, max degree "
        f"{np.bincount(np.r_[u, v]).max()}, {len(u) - n + 1} independent cycles; "
        f"BP runs on {chains['branch'].size} branch nodes and {n_contracted} "
        "contracted chains"
    )
    graph = sp.coo_matrix((w, (u, v)), shape=(n, n))
    graph = (graph + graph.T).tocsr()
    t_check, _ = best_of(lambda: _undirected_edges(graph, n), repeat)
    print(f"  graph validation in predict (symmetry, signs): {t_check:.3f} s")
    acc_base = np.mean(theta.argmax(1) == region)
    modes = (("max", "MAP (max-product)"), ("sum", "marginals (sum-product)"))
    for mode, what in modes:
        t, out = best_of(lambda m=mode: _potts_inference(theta, u, v, w, m), repeat)
        labels = out if mode == "max" else out.argmax(1)
        info = {}
        _potts_inference(theta, u, v, w, mode, info=info)
        print(
            f"  {what:26s}: {t:6.3f} s  ({info['n_iter']} BP iterations; accuracy "
            f"{acc_base:.3f} -> {np.mean(labels == region):.3f})"
        )
        t_ref, (belief, iters) = best_of(
            lambda m=mode: flooding_bp(theta, u, v, w, m), max(1, repeat - 1)
        )
        if mode == "max":
            agree = np.mean(belief.argmax(1) == labels)
            same = f"same labels on {100 * agree:.2f}% of nodes"
        else:
            ref = np.exp(belief - belief.max(1, keepdims=True))
            ref /= ref.sum(1, keepdims=True)
            same = f"max |marginal difference| {np.abs(ref - out).max():.1e}"
        print(
            f"  {'':26s}  flooding-BP numpy reference: {t_ref:6.3f} s ({iters} "
            f"iterations), ratio {t_ref / t:.1f}x; {same}"
        )
        t_py = python_bp_iteration(theta, u, v, w, mode)
        print(
            f"  {'':26s}  Python-loop flooding BP: {t_py:.2f} s/iteration, "
            f"{t_py * iters:.0f} s for {iters} iterations, "
            f"ratio {t_py * iters / t:.0f}x"
        )

    # a 30,000-node tree: the exact dynamic programme
    rng = np.random.default_rng(1)
    nt = 30_000
    parent = np.array([rng.integers(max(0, i - 30), i) for i in range(1, nt)])
    tu, tv = np.arange(1, nt), parent
    theta_t = unaries(rng.integers(0, 3, nt), seed=2)
    wt = np.ones(nt - 1)
    for mode, what in (
        ("max", "exact MAP on a tree"),
        ("sum", "exact marginals on a tree"),
    ):
        t, _ = best_of(lambda m=mode: _potts_inference(theta_t, tu, tv, wt, m), repeat)
        print(f"  {what:26s}: {t:6.3f} s  ({nt} nodes)")


def bench_features(repeat, n_scans=10_000, n_beams=180):
    rng = np.random.default_rng(0)
    X = rng.uniform(0.3, 12.0, size=(n_scans, n_beams))
    X[rng.random(X.shape) < 0.05] = np.inf  # some beams without a return
    est = LaserScanFeatures().fit(X)
    t, F = best_of(lambda: est.transform(X), repeat)
    k = 1_000  # the loop reference on a tenth of the scans, extrapolated
    t0 = time.perf_counter()
    F_loop = np.vstack([est.transform(X[i : i + 1]) for i in range(k)])
    t_loop = (time.perf_counter() - t0) * n_scans / k
    assert np.allclose(F_loop, F[:k], rtol=1e-10, atol=1e-12)
    print(
        f"LaserScanFeatures: {n_scans} scans x {n_beams} beams -> "
        f"{F.shape[1]} features: {t:.3f} s ({n_scans / t:,.0f} scans/s)"
    )
    print(
        f"  per-scan Python loop reference (extrapolated from {k}): "
        f"{t_loop:.2f} s, ratio {t_loop / t:.0f}x"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="best of N runs")
    args = parser.parse_args()
    bench_features(args.repeat)
    bench_crf(args.repeat)


if __name__ == "__main__":
    main()
