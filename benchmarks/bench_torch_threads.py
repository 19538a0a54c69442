"""What one torch thread per network fit costs against two, and what it buys.

The networks train on one torch thread by default (``torch_num_threads=1``)
because torch's sums, and a fit's local optimum with them, depend on the
thread count. This script fits the paper's network (default parameters) on
the layer-1 scans of synthetic buildings with 1 and with 2 torch threads,
alternating, best of ``--repeats``, and prints the times, their ratio and
whether the two networks' probabilities are equal.

Run: ``python benchmarks/bench_torch_threads.py [--buildings 3] [--repeats 2]``
"""

import argparse
import time

import numpy as np

from sklearn_gvgplace import (
    GraphRegularizedSAEClassifier,
    MultiLayerGVGTransformer,
    NodeTable,
)
from sklearn_gvgplace.datasets import make_buildings


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--buildings", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args(argv)
    table = NodeTable.from_graphs(make_buildings(args.buildings, random_state=0))
    layer = MultiLayerGVGTransformer(n_layers=1).fit_transform(table).layers[0]
    X, y = layer.features, np.asarray(table.labels)
    print(f"{X.shape[0]} nodes, {X.shape[1]} beams, {np.unique(y).size} classes")
    best, proba = {1: np.inf, 2: np.inf}, {}
    for _ in range(args.repeats):
        for threads in (1, 2):
            clf = GraphRegularizedSAEClassifier(
                random_state=0, torch_num_threads=threads
            )
            start = time.perf_counter()
            clf.fit(X, y, graph=layer.adjacency)
            best[threads] = min(best[threads], time.perf_counter() - start)
            proba[threads] = clf.predict_proba(X)
    print(f"fit, 1 torch thread: {best[1]:.1f} s; 2 threads: {best[2]:.1f} s")
    speed_up = best[1] / best[2]
    print(f"2 threads / 1 thread: {best[2] / best[1]:.2f} (speed-up {speed_up:.2f}x)")
    same = np.array_equal(proba[1], proba[2])
    diff = np.abs(proba[1] - proba[2]).max()
    agree = (proba[1].argmax(axis=1) == proba[2].argmax(axis=1)).mean()
    print(
        f"probabilities equal: {same} (largest difference {diff:.3g}; "
        f"{100 * agree:.1f} % of the labels agree)"
    )


if __name__ == "__main__":
    main()
