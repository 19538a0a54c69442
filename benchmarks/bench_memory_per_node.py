"""Peak memory per node of transform + predict, from 10 k to 1 M nodes.

Labels a NodeTable of ``n`` nodes with the pretrained pipeline
(:func:`~sklearn_gvgplace.pretrained.load_pretrained`): the multi-layer
transform (GVG hierarchy, fused virtual scans) and the prediction of every
layer and the fusion. The table is made of synthetic buildings (10 of
realistic variety from the dataset cache, ``--cache-dir``, cycled), as many
as reach ``n`` nodes;
each size runs in a fresh process so that its peak resident memory is its
own. Prints nodes, time, peak RSS, and the peak above a process that has
loaded the buildings and the model and labelled one building (so numba's
kernels are compiled): the cost of transform + predict, per node. The
issue's target is that figure flat within 20 % from 10 k to 1 M nodes.

    python benchmarks/bench_memory_per_node.py [--sizes 10000 100000 1000000]
"""

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

CACHE = Path(__file__).resolve().parent / ".cache" / "buildings"


def _peak_gb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20


def run_one(n_nodes, cache_dir, predict):
    import torch

    from sklearn_gvgplace import NodeTable
    from sklearn_gvgplace.datasets import make_buildings

    torch.set_num_threads(1)
    buildings = make_buildings(
        10, variety="realistic", random_state=0, cache_dir=cache_dir
    )
    graphs, total = [], 0
    while total < n_nodes:  # whole buildings, cycling, up to n_nodes
        g = buildings[len(graphs) % len(buildings)]
        graphs.append(g)
        total += g.n_nodes
    X = NodeTable.from_graphs(graphs)
    model = None
    if predict:
        from sklearn_gvgplace.pretrained import load_pretrained

        model = load_pretrained()
    # The fixed costs (the model, numba's compiled kernels) out of the way.
    warm = NodeTable.from_graphs(buildings[:1])
    warm_layers = (model[0] if model is not None else _transformer()).transform(warm)
    if model is not None:
        model[-1].predict(warm_layers)
    del warm, warm_layers
    base = _peak_gb()
    start = time.perf_counter()
    layered = (model[0] if model is not None else _transformer()).transform(X)
    transform_s = time.perf_counter() - start
    start = time.perf_counter()
    if model is not None:
        labels = model[-1].predict(layered)
        assert labels.shape == (len(X),)
    predict_s = time.perf_counter() - start
    return {
        "nodes": len(X),
        "layer_nodes": [layer.n_nodes for layer in layered.layers],
        "transform_s": transform_s,
        "predict_s": predict_s,
        "base_gb": base,
        "peak_gb": _peak_gb(),
    }


def _transformer():
    from sklearn_gvgplace import MultiLayerGVGTransformer

    return MultiLayerGVGTransformer(n_layers=3)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--sizes", type=int, nargs="*", default=[10_000, 30_000, 100_000, 300_000]
    )
    parser.add_argument("--cache-dir", type=Path, default=CACHE)
    parser.add_argument("--transform-only", action="store_true")
    parser.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one is not None:
        print(json.dumps(run_one(args.one, args.cache_dir, not args.transform_only)))
        return
    print(
        "| nodes | transform s | predict s | peak RSS GB | above loading GB "
        "| KB per node (above loading) |"
    )
    print("|---|---|---|---|---|---|")
    for n in args.sizes:
        command = [sys.executable, __file__, "--one", str(n)]
        command += ["--cache-dir", str(args.cache_dir)]
        if args.transform_only:
            command.append("--transform-only")
        out = subprocess.run(command, capture_output=True, text=True)
        if out.returncode:
            print(out.stderr[-3000:], file=sys.stderr)
            raise SystemExit(f"size {n} failed")
        r = json.loads(out.stdout.strip().splitlines()[-1])
        above = r["peak_gb"] - r["base_gb"]
        print(
            f"| {r['nodes']:,} | {r['transform_s']:.1f} | {r['predict_s']:.1f} "
            f"| {r['peak_gb']:.2f} | {above:.2f} | {above * 2**20 / r['nodes']:.2f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
