"""Time and memory of a mini-batch (Adam, neighbourhood batches) fit against n.

A fit on n rows of 180 beams (float32, half of them unlabelled) with a chain
graph (each row joined to the next, as along a corridor of the GVG), 1
pretraining and 4 fine-tuning epochs (``--epochs``) of 512-row
neighbourhood batches, each size in a fresh process. Prints the fit's
seconds, seconds per 1000 rows (flat when an epoch costs O(n + E)), the
process's peak resident memory and that peak above the process before the
fit, per row.

    OMP_NUM_THREADS=1 python benchmarks/bench_minibatch_scaling.py
        [--sizes 25000 100000 300000] [--epochs 4]
"""

import argparse
import json
import resource
import subprocess
import sys
import time


def run_one(n, epochs):
    import numpy as np
    import psutil
    import scipy.sparse as sp
    import torch

    from sklearn_gvgplace import GraphRegularizedSAEClassifier

    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    y = rng.integers(0, 3, n)
    # Filled in float32 blocks: no float64 temporary of all rows raises the
    # process's peak before the fit.
    X = np.empty((n, 180), dtype=np.float32)
    for lo in range(0, n, 10000):
        rows = slice(lo, lo + 10000)
        X[rows] = (
            2.0 + 2.0 * y[rows, None] + rng.uniform(-1, 1, (X[rows].shape[0], 180))
        )
    y[rng.random(n) < 0.5] = -1
    graph = sp.diags_array([np.ones(n - 1)], offsets=[1], shape=(n, n)).tocsr()
    params = dict(
        optimizer="adam",
        batch_size=512,
        pretrain_epochs=1,
        random_state=0,
        torch_num_threads=1,
    )
    before = psutil.Process().memory_info().rss
    clf = GraphRegularizedSAEClassifier(finetune_epochs=epochs, **params)
    start = time.perf_counter()
    clf.fit(X, y, graph=graph)
    seconds = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return {
        "n": n,
        "fit_s": seconds,
        "peak_rss_gb": peak / 2**30,
        "kb_per_row": (peak - before) / n / 1024,
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--sizes", type=int, nargs="*", default=[25000, 50000, 100000, 200000]
    )
    parser.add_argument("--epochs", type=int, default=4, help="fine-tuning epochs")
    parser.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one is not None:
        print(json.dumps(run_one(args.one, args.epochs)))
        return
    print(
        "| rows | fit s | s per 1000 rows | peak GB "
        "| peak above the input, KB per row |"
    )
    print("|---:|---:|---:|---:|---:|")
    for n in args.sizes:
        out = subprocess.run(
            [sys.executable, __file__, "--one", str(n), "--epochs", str(args.epochs)],
            capture_output=True,
            text=True,
        )
        if out.returncode:
            print(out.stderr[-2000:], file=sys.stderr)
            raise SystemExit(f"size {n} failed")
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(
            f"| {r['n']:,} | {r['fit_s']:.1f} | {1000 * r['fit_s'] / r['n']:.3f} "
            f"| {r['peak_rss_gb']:.2f} | {r['kb_per_row']:.2f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
