"""The paper's protocol on real buildings (../shared/data).

- COLD: train on the Freiburg sequences, test on the Saarbruecken ones, and the
  reverse (the test buildings unlabelled in training). Freiburg holds no class-2
  node, so a model trained on it cannot name class 2: that ceiling is printed.
- IPA labelled maps: train on the Intel lab, test on Freiburg 52 and 101, with
  room / corridor / doorway.

Prints the paper's tables (per test map, per layer, with and without graph
regularisation, fusion, SPCoGVG / SVM / AdaBoost) and the time of each run.

Run: ``python benchmarks/bench_real_data.py [--data-dir ../shared/data] [--graph gvg]``
"""

import argparse
import time
from pathlib import Path

import numpy as np

from sklearn_gvgplace.datasets import load_cold_sequences, load_labeled_grid
from sklearn_gvgplace.experiments import format_tables, run_paper_protocol

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def ceilings(graphs, train_names):
    """Per test map, the share of labelled nodes whose class occurs in training."""
    train = {c for g in graphs if g.name in train_names for c in np.unique(g.labels)}
    out = {}
    for g in graphs:
        if g.name not in train_names:
            test = g.labels[g.labels != -1]
            out[g.name] = np.isin(test, list(train)).mean()
    return out


def run(title, graphs, train_maps, args):
    start = time.perf_counter()
    results = run_paper_protocol(
        graphs,
        train_maps=train_maps,
        classifier_params={"torch_num_threads": 1},
        random_state=args.seed,
        n_jobs=2,
    )
    elapsed = time.perf_counter() - start
    print(f"\n## {title}\n")
    for g in graphs:
        print(f"- {g.name}: {g.n_nodes} nodes, labels {g.class_counts()}")
    for train in train_maps:
        reach = ", ".join(
            f"{name} {100 * v:.2f}%" for name, v in ceilings(graphs, train).items()
        )
        print(
            f"- trained on {' + '.join(train)}: best reachable accuracy per test "
            f"map (classes absent from training cannot be named): {reach}"
        )
    print(f"- layers: {results['layer_sizes']} nodes; wall time {elapsed:.1f} s\n")
    print(format_tables(results))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--graph", choices=["topomap", "gvg"], default="topomap")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if not args.data_dir.is_dir():
        raise SystemExit(f"no data folder at {args.data_dir}")

    cold = load_cold_sequences(
        args.data_dir / "cold", graph=args.graph, random_state=args.seed
    )
    fr = [g.name for g in cold if g.name.startswith("Freiburg")]
    sa = [g.name for g in cold if g.name.startswith("Saar")]
    run(f"COLD ({args.graph}): Freiburg <-> Saarbruecken", cold, [fr, sa], args)

    ipa = [
        load_labeled_grid(
            args.data_dir / "ipa" / f"training_{name}.png", random_state=args.seed
        )
        for name in ("intel", "Fr52", "Fr101")
    ]
    run(
        "IPA labelled maps (room / corridor / doorway): Intel -> Fr52, Fr101",
        ipa,
        [[ipa[0].name]],
        args,
    )


if __name__ == "__main__":
    main()
