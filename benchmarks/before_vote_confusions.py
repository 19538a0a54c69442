"""How many nodes of one class a stored run calls another, before and after
the room vote, map by map.

A run of ``bench_generalization.py`` stores, beside each test map's final
probabilities (``"<estimator>"``), every layer's own (``"<estimator> L<l>"``,
spread down to the layer-1 nodes). Their mean is the layers' fusion of
``make_gvg_pipeline()`` (``fusion="mean"``, equal weights) before the room
vote and the doorway rule, so comparing the two says whether a confusion
comes from the networks or from what the rooms add. No refit.

    python benchmarks/before_vote_confusions.py RUN.json[:EST] \\
        --true 1 --called 2 [--protocols cold-sa-fr synthetic-real] \\
        [--maps Freiburg/seq1 Freiburg/seq2]
"""

import argparse
from pathlib import Path

import numpy as np
from _run_files import DEFAULT_DATA, load_run, probability_key

from sklearn_gvgplace.experiments import load_real_maps


def layer_keys(stored, protocol, row, estimator):
    """The keys in ``stored`` of the layers of one test map, in layer order."""
    keys = []
    while (
        key := probability_key(protocol, row, f"{estimator} L{len(keys) + 1}")
    ) in stored:
        keys.append(key)
    return keys


def argmax_labels(entries):
    """The classes of the mean of stored ``{"classes", "proba"}`` entries."""
    classes = np.asarray(entries[0]["classes"])
    proba = np.mean([np.asarray(e["proba"]) for e in entries], axis=0)
    return classes[proba.argmax(axis=1)]


def labels_before_and_after(path, stored, protocol, row, estimator, n_nodes):
    """A stored test map's labels before the room vote (the mean of its
    stored layers) and after (the run's), with a clear error when the run
    stored no layers or holds another number of nodes than the map."""
    keys = layer_keys(stored, protocol, row, estimator)
    if not keys:
        raise SystemExit(
            f"{path}: no layer probabilities stored for "
            f"{protocol} {row['map']} (a run made before they were?)"
        )
    before = argmax_labels([stored[k] for k in keys])
    after = argmax_labels([stored[probability_key(protocol, row, estimator)]])
    if before.size != n_nodes or after.size != n_nodes:
        raise SystemExit(
            f"{path}: {protocol} {row['map']}: {before.size} stored "
            f"nodes, the map has {n_nodes} (another --seed or data?)"
        )
    return before, after


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="RUN.json[:ESTIMATOR] (default: 'default')")
    parser.add_argument("--true", type=int, required=True, help="the true class")
    parser.add_argument("--called", type=int, required=True, help="the class given")
    parser.add_argument("--protocols", nargs="+", default=None)
    parser.add_argument("--maps", nargs="+", default=None)
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--seed", type=int, default=0, help="the run's --seed")
    args = parser.parse_args(argv)
    path, run, estimator = load_run(args.run)
    stored = run["probabilities"]
    maps = load_real_maps(args.data_dir, random_state=args.seed)
    print(
        f"{path} ({estimator}): nodes of class {args.true} called {args.called}, "
        "before the room vote (the mean of the layers) and after (the run's)"
    )
    for protocol in run["protocols"]:
        if args.protocols and protocol["name"] not in args.protocols:
            continue
        for row in protocol["rows"]:
            if row["estimator"] != estimator:
                continue
            if args.maps and row["map"] not in args.maps:
                continue
            labels = np.asarray(maps[row["map"]].labels)
            chosen = labels == args.true
            if not chosen.any():
                continue
            before, after = labels_before_and_after(
                path, stored, protocol["name"], row, estimator, labels.size
            )
            print(
                f"{protocol['name']:15s} {row['map']:18s} of {chosen.sum():4d}: "
                f"before {np.sum(before[chosen] == args.called):4d}, "
                f"after {np.sum(after[chosen] == args.called):4d}"
            )


if __name__ == "__main__":
    main()
