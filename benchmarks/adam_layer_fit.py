"""How well one layer's network fits its training rows under Adam.

The shipped recipe's networks, trained with Adam on neighbourhood batches
(``bench_training_scale.py``'s settings: batches of 512, 5 pretraining and 30
fine-tuning epochs), on one layer of the recipe's synthetic buildings in the
paper's label space. Prints the training accuracy, the shares of the predicted
and the true classes and the fine-tuning loss per epoch (total, and its label
and graph parts): a network that cannot fit its own training rows, or that
predicts one class, shows here without a protocol run.

``--batch-sampling random`` shuffles the rows instead of drawing graph
neighbourhoods; ``--patch-size N`` sets the neighbourhood batches' patch
size (32; a size of at least the number of rows cuts the batches straight
from the breadth-first visit, as before 0.2.0's fix of the batches).

    python benchmarks/adam_layer_fit.py [--network ranges|hand]
        [--buildings 100] [--layer 1] [--optimizer adam|lbfgs]
        [--learning-rate LR] [--lambda-graph 1.0]
        [--batch-sampling neighborhood|random] [--patch-size 32]
        [--cache-dir DIR]
"""

import argparse
import time

import numpy as np

from sklearn_gvgplace import (
    GraphRegularizedSAEClassifier,
    MultiLayerGVGTransformer,
    NodeTable,
)
from sklearn_gvgplace.experiments import make_synthetic_training_set, to_label_space
from sklearn_gvgplace.neural_network._modules import NeighborhoodBatchIterator


def shares(labels):
    return {int(c): round(float(np.mean(labels == c)), 3) for c in np.unique(labels)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--network", choices=["ranges", "hand"], default="ranges")
    parser.add_argument("--buildings", type=int, default=100)
    parser.add_argument("--layer", type=int, default=1, help="0-based layer index")
    parser.add_argument(
        "--optimizer",
        choices=["adam", "lbfgs"],
        default="adam",
        help="lbfgs: the shipped recipe's full-batch fit, for comparison",
    )
    parser.add_argument("--learning-rate", type=float, default=None)
    parser.add_argument("--lambda-graph", type=float, default=1.0)
    parser.add_argument(
        "--batch-sampling", choices=["neighborhood", "random"], default="neighborhood"
    )
    parser.add_argument("--patch-size", type=int, default=None)
    parser.add_argument("--cache-dir", default=None)
    args = parser.parse_args(argv)
    if args.patch_size is not None:
        # The patch size is the iterator's, not an estimator parameter: its
        # only default argument.
        NeighborhoodBatchIterator.__init__.__defaults__ = (args.patch_size,)
    start = time.perf_counter()
    graphs = [
        to_label_space(g, "paper")
        for g in make_synthetic_training_set(args.buildings, cache_dir=args.cache_dir)
    ]
    layered = MultiLayerGVGTransformer(room_door_width=0.9).fit_transform(
        NodeTable.from_graphs(graphs)
    )
    y = np.concatenate([np.asarray(g.labels) for g in graphs])
    layer = layered.layers[args.layer]
    y_layer = layered.layer_labels(y, args.layer)
    print(
        f"{args.buildings} buildings, layer {args.layer + 1}: "
        f"{layer.features.shape[0]:,} rows, made in {time.perf_counter() - start:.0f} s"
    )
    adam = {
        "batch_size": 512,
        "pretrain_epochs": 5,
        "finetune_epochs": 30,
        "batch_sampling": args.batch_sampling,
    }
    network = GraphRegularizedSAEClassifier(
        optimizer=args.optimizer,
        **(adam if args.optimizer == "adam" else {}),
        hand_features=args.network == "hand",
        learning_rate=args.learning_rate,
        lambda_graph=args.lambda_graph,
        random_state=0,
    )
    start = time.perf_counter()
    network.fit(layer.features, y_layer, graph=layer.adjacency)
    labelled = y_layer >= 0
    pred = network.predict(layer.features)
    accuracy = 100 * np.mean(pred[labelled] == y_layer[labelled])
    print(
        f"{args.network}, {args.optimizer}, learning rate {args.learning_rate} "
        "(None: the optimizer's default), lambda_graph "
        f"{args.lambda_graph:g}, {args.batch_sampling} batches, patch size "
        f"{args.patch_size} (None: 32): fit {time.perf_counter() - start:.0f} s, "
        f"training accuracy {accuracy:.1f} %"
    )
    print("  predicted shares", shares(pred), "true shares", shares(y_layer[labelled]))
    for part in ("loss", "label_loss", "graph_loss"):
        losses = [round(v, 4) for v in network.history_[f"finetune_{part}"]]
        print(f"  fine-tuning {part.replace('_', ' ')} per epoch", losses)


if __name__ == "__main__":
    main()
