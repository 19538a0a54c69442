"""Layer 1's network on N synthetic buildings, without and with its graph.

The paper network with the Adam recipe of ``bench_training_scale.py`` (512-row
batches, 5 pretraining and 30 fine-tuning epochs), fitted on the layer-1 rows
of N buildings from the dataset cache: once without a graph (random batches)
and once with the layer's eq. 7 graph (neighbourhood batches). Prints each
fit's seconds and its peak resident memory above the process before it, per
row (sampled every 20 ms): what the graph term and its batches cost.

    OMP_NUM_THREADS=1 python benchmarks/bench_layer_fit_graph.py [--buildings 100]
"""

import argparse
import time

from bench_training_memory import CACHE, PeakSampler


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--buildings", type=int, default=100)
    args = parser.parse_args(argv)

    import numpy as np
    import torch
    from sklearn.base import clone

    from sklearn_gvgplace import NodeTable, make_paper_pipeline
    from sklearn_gvgplace.experiments import make_synthetic_training_set

    torch.set_num_threads(1)
    graphs = make_synthetic_training_set(
        args.buildings, random_state=0, cache_dir=CACHE
    )
    X = NodeTable.from_graphs(graphs)
    pipe = make_paper_pipeline(
        random_state=0,
        optimizer="adam",
        batch_size=512,
        finetune_epochs=30,
        pretrain_epochs=5,
    )
    layered = pipe.named_steps["gvg"].fit_transform(X)
    layer = layered.layers[0]
    y = layered.layer_labels(np.asarray(X.labels), 0)
    print(f"{args.buildings} buildings, layer 1: {layer.n_nodes:,} rows")
    print("| graph | fit s | peak above start, KB per row |")
    print("|---|---:|---:|")
    with PeakSampler() as sampler:
        for name, graph in (("none", None), ("eq. 7", layer.adjacency)):
            start_rss = sampler.rss()
            sampler.reset()
            start = time.perf_counter()
            clone(pipe.named_steps["fuse"].estimator).fit(
                layer.features, y, graph=graph
            )
            seconds = time.perf_counter() - start
            per_row = (sampler.peak() - start_rss) / layer.n_nodes / 1024
            print(f"| {name} | {seconds:.0f} | {per_row:.2f} |", flush=True)


if __name__ == "__main__":
    main()
