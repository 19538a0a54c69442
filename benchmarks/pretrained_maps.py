"""The shipped model on each real map of ``shared/data``, beside its majority rate.

The shipped model (:func:`~sklearn_gvgplace.pretrained.load_pretrained`) saw
these maps in training without their labels, so this is not a measurement
on unseen buildings (the protocols of ``bench_generalization.py`` are): it
shows what a rebuild changed, map by map. Accuracy over the nodes of
classes 1-3 (the ipa maps' doorways, which the paper's three classes do not
have, left out; spaces for groups count as rooms there), for the shipped
model and for every other model file given, e.g. the previous one
(``git show HEAD~1:sklearn_gvgplace/pretrained/_data/gvgplace-default.safetensors
> old.safetensors``).

Run: ``python benchmarks/pretrained_maps.py [OTHER.safetensors ...]``
"""

import argparse
from pathlib import Path

import numpy as np
from _run_files import DEFAULT_DATA

from sklearn_gvgplace import NodeTable
from sklearn_gvgplace.experiments import load_real_maps
from sklearn_gvgplace.pretrained import load_pretrained

DOORWAY = 4


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("others", nargs="*", type=Path, help="other model files")
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    args = parser.parse_args(argv)
    models = {"shipped": load_pretrained()}
    models.update({path.name: load_pretrained(path) for path in args.others})
    maps = load_real_maps(args.data_dir)
    print(f"{'map':20s} {'nodes':>5s} {'majority':>8s} " + " ".join(models))
    scores = {name: [] for name in models}
    for map_name, graph in maps.items():
        labels = np.asarray(graph.labels)
        # The ipa maps are in room / corridor / doorway.
        ipa = graph.class_names.get(DOORWAY) is not None
        kept = (labels > 0) & (labels != DOORWAY)
        X = NodeTable.from_graphs([graph])
        cells = []
        for name, model in models.items():
            pred = model.predict(X)
            if ipa:
                pred = np.where(pred == 2, 1, pred)
            accuracy = float(np.mean(pred[kept] == labels[kept]))
            scores[name].append(accuracy)
            cells.append(f"{100 * accuracy:{len(name)}.1f}")
        majority = np.bincount(labels[kept]).max() / kept.sum()
        print(
            f"{map_name:20s} {kept.sum():5d} {100 * majority:8.1f} " + " ".join(cells)
        )
    print(
        f"{'mean':35s} "
        + " ".join(f"{100 * np.mean(v):{len(n)}.1f}" for n, v in scores.items())
    )


if __name__ == "__main__":
    main()
