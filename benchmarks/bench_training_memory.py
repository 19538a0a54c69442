"""Where the memory of a training fit goes: resident memory per phase, per node.

Fits the paper's pipeline (``make_paper_pipeline``, Adam on neighbourhood
batches, the recipe of ``bench_training_scale.py``) on N synthetic buildings
of realistic variety, from the dataset cache, and samples the process's
resident memory every 20 ms. Prints, for each phase (buildings, node table,
multi-layer transform, each layer's network), the memory when it starts and
ends and its peak, in MB and in KB per training node, so that the phase whose
memory grows with the buildings shows.

    OMP_NUM_THREADS=1 python benchmarks/bench_training_memory.py [--buildings 30]
        [--cache-dir benchmarks/.cache/buildings]
"""

import argparse
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import psutil

CACHE = Path(__file__).resolve().parent / ".cache" / "buildings"


class PeakSampler:
    """The resident memory of this process, sampled in a thread."""

    def __init__(self, every=0.02):
        self._process = psutil.Process()
        self._every = every
        self._peak = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        while not self._stop.is_set():
            self._peak = max(self._peak, self._process.memory_info().rss)
            time.sleep(self._every)

    def rss(self):
        return self._process.memory_info().rss

    def reset(self):
        self._peak = self.rss()

    def peak(self):
        return max(self._peak, self.rss())

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--buildings", type=int, default=30)
    parser.add_argument("--cache-dir", type=Path, default=CACHE)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    import numpy as np
    import torch

    from sklearn_gvgplace import NodeTable, make_paper_pipeline
    from sklearn_gvgplace.experiments import make_synthetic_training_set

    torch.set_num_threads(1)
    rows = []
    n_nodes = [1]
    with PeakSampler() as sampler:

        @contextmanager
        def phase(name):
            start = sampler.rss()
            sampler.reset()
            t0 = time.perf_counter()
            yield
            rows.append(
                (name, start, sampler.rss(), sampler.peak(), time.perf_counter() - t0)
            )

        with phase("imports (before)"):
            pass
        with phase("make_synthetic_training_set (cache)"):
            graphs = make_synthetic_training_set(
                args.buildings, random_state=args.seed, cache_dir=args.cache_dir
            )
        n_nodes[0] = sum(g.n_nodes for g in graphs)
        with phase("NodeTable.from_graphs"):
            X = NodeTable.from_graphs(graphs)
            y = np.asarray(X.labels)
        pipe = make_paper_pipeline(
            random_state=args.seed,
            optimizer="adam",
            batch_size=512,
            finetune_epochs=30,
            pretrain_epochs=5,
        )
        gvg, fuse = pipe.named_steps["gvg"], pipe.named_steps["fuse"]
        with phase("MultiLayerGVGTransformer.fit_transform"):
            layered = gvg.fit_transform(X)
        estimator = fuse.estimator
        from sklearn.base import clone

        fitted = []
        for level, layer in enumerate(layered.layers):
            with phase(f"layer {level + 1} network fit ({layer.n_nodes} nodes)"):
                est = clone(estimator)
                est.fit(
                    layer.features,
                    layered.layer_labels(y, level),
                    graph=layer.adjacency,
                )
                fitted.append(est)

    n = n_nodes[0]
    print(f"{args.buildings} buildings, {n:,} training nodes")
    print(
        "| phase | s | RSS at start MB | at end MB | peak MB "
        "| peak above start KB/node |"
    )
    print("|---|---:|---:|---:|---:|---:|")
    for name, start, end, peak, seconds in rows:
        print(
            f"| {name} | {seconds:.1f} | {start / 2**20:.0f} | {end / 2**20:.0f} "
            f"| {peak / 2**20:.0f} | {(peak - start) / n / 1024:.2f} |"
        )
    print(f"process peak: {max(r[3] for r in rows) / 2**30:.2f} GB")


if __name__ == "__main__":
    main()
