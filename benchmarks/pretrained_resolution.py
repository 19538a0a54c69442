"""The shipped model on the ipa maps drawn at other resolutions than 0.05 m.

A user's map may come from any SLAM package: 0.05 m per cell is
gmapping's and slam_toolbox's default, but 0.025 m and 0.1 m are common
too. This script redraws each ipa map (the empty label map, and the
furnished one) at 0.025 m (every cell split in four) and at 0.1 m (2 x 2
cells merged, a wall wherever one of the four is one: thin walls and
furniture stay closed), loads it with ``load_labeled_grid(resolution=...)``
as a user's map is loaded (its GVG extracted and its scans ray-cast at that
resolution), and labels it with the shipped model
(:func:`~sklearn_gvgplace.pretrained.load_pretrained`).

The shipped model was trained on these maps at 0.05 m (with their labels),
so the 0.05 m column is not a score on an unseen building; what the script
measures is how much the figures move when only the resolution changes. As
in ``pretrained_maps.py``: accuracy over the nodes of classes 1-3 (the
doorways, which the paper's classes do not have, left out; spaces for groups
count as rooms), beside the majority-class rate of the same nodes, the
number of nodes, and the seconds from loading to labels.

Run: ``python benchmarks/pretrained_resolution.py [--factors 0.5 1 2]``
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from _run_files import DEFAULT_DATA
from PIL import Image

from sklearn_gvgplace import NodeTable
from sklearn_gvgplace.datasets import load_labeled_grid
from sklearn_gvgplace.experiments._real_maps import IPA_FILES
from sklearn_gvgplace.pretrained import load_pretrained

NATIVE_RESOLUTION = 0.05
DOORWAY = 4


def redraw(image, factor, *, darkest=False):
    """``image`` (grey, 0 = wall) with cells ``factor`` times as wide. 1/k
    splits every cell into k x k. k merges k x k cells into one: with
    ``darkest``, the darkest of them (a furnished map, where grey below 250
    is an obstacle); else a wall if one of them is, and otherwise the value
    of the first (a label map, whose grey values are classes)."""
    if factor < 1:
        k = round(1 / factor)
        return np.repeat(np.repeat(image, k, axis=0), k, axis=1)
    k = round(factor)
    rows, cols = (image.shape[0] // k) * k, (image.shape[1] // k) * k
    blocks = image[:rows, :cols].reshape(rows // k, k, cols // k, k)
    lowest = blocks.min(axis=(1, 3))
    if darkest:
        return lowest
    return np.where(lowest == 0, 0, blocks[:, 0, :, 0])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument(
        "--factors",
        type=float,
        nargs="+",
        default=[0.5, 1.0, 2.0],
        help="cell size against the maps' 0.05 m (0.5: 0.025 m, 2: 0.1 m)",
    )
    args = parser.parse_args(argv)
    model = load_pretrained()
    ipa = args.data_dir / "ipa"
    header = " ".join(f"{f'{NATIVE_RESOLUTION * f:.3f} m':>22s}" for f in args.factors)
    print(f"{'map':16s} {header}")
    print(f"{'':16s} " + " ".join(f"{'acc maj nodes s':>22s}" for _ in args.factors))
    scores = {f: [] for f in args.factors}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name, (labels_png, furnished_png) in IPA_FILES.items():
            labels_image = np.asarray(Image.open(ipa / labels_png).convert("L"))
            furnished_image = np.asarray(Image.open(ipa / furnished_png).convert("L"))
            for furnished in (False, True):
                cells = []
                for factor in args.factors:
                    cells.append(
                        score(
                            model,
                            tmp,
                            name,
                            labels_image,
                            furnished_image if furnished else None,
                            factor,
                        )
                    )
                    scores[factor].append(cells[-1][0])
                label = f"{name}-furnished" if furnished else name
                print(
                    f"{label:16s} "
                    + " ".join(
                        f"{100 * a:6.1f} {100 * m:5.1f} {n:5d} {s:4.1f}"
                        for a, m, n, s in cells
                    ),
                    flush=True,
                )
    print(
        f"{'mean':16s} "
        + " ".join(f"{100 * np.mean(scores[f]):6.1f}{'':16s}" for f in args.factors)
    )


def score(model, folder, name, labels_image, furnished_image, factor):
    """Accuracy, majority rate, nodes and seconds of the shipped model on one
    map redrawn at ``factor`` times the native cell size."""
    labels = labels_image if factor == 1 else redraw(labels_image, factor)
    furnished = furnished_image
    if furnished is not None and factor != 1:
        furnished = redraw(furnished, factor, darkest=True)
    labels_path = folder / f"{name}-{factor}-labels.png"
    Image.fromarray(labels).save(labels_path)
    occupancy_path = None
    if furnished is not None:
        occupancy_path = folder / f"{name}-{factor}-furnished.png"
        Image.fromarray(furnished).save(occupancy_path)
    start = time.perf_counter()
    graph = load_labeled_grid(
        labels_path,
        resolution=NATIVE_RESOLUTION * factor,
        occupancy_png=occupancy_path,
        classes="mozos",
        random_state=0,
    )
    predicted = model.predict(NodeTable.from_graphs([graph]))
    seconds = time.perf_counter() - start
    truth = np.asarray(graph.labels)
    kept = (truth > 0) & (truth != DOORWAY)
    predicted = np.where(predicted == 2, 1, predicted)
    accuracy = float(np.mean(predicted[kept] == truth[kept]))
    majority = np.bincount(truth[kept]).max() / kept.sum()
    return accuracy, majority, int(kept.sum()), seconds


if __name__ == "__main__":
    main()
