"""Score the rooms' shapes in the room vote on a stored run, without refit.

What ``ConfidenceTreeFuser(room_shape=beta)`` does, on the stored
probabilities of a protocol run made without it: each map's rooms
(:func:`~sklearn_gvgplace.gvg.segment_rooms`) get their shape features
(:func:`~sklearn_gvgplace.gvg.room_shapes`); a standardised logistic
regression trained on the rooms of the recipe's synthetic buildings (the
shipped recipe's only labelled maps; each room labelled by its nodes'
majority, in each label space) gives each test room class probabilities q;
the room's pooled distribution becomes ``softmax(k * mean log p + beta *
log(q / pi))``, pi the classes' shares among the training rooms, before the
vote (weight w, k looks: 0.5 and 2, the default's, unless ``--weights`` and
``--evidence`` ask for others) and the doorway rule. ``--with-prior`` drops the
division by pi (the ablation: the rooms' class frequencies counted twice).
It prints the protocol means, class-2 recall, the expected calibration
error and each protocol's three worst maps for every ``beta``, ``w`` and
``k``.

Run: ``python benchmarks/room_shape_runs.py RUN.json[:EST] [--betas 0 0.5 1 2]
[--weights 0.5] [--evidence 2] [--room-weight nodes|rooms] [--with-prior]
[--no-doorways] [--log-linear] [--room-degree] [--room-scan]
[--shape-model logistic|poly2|hgb] [--rooms-of MAP ...] [--json OUT.json]``

``--room-weight``: what each training room counts for in the shape
classifier, its labelled nodes (the package's ``room_shape_weight``
default) or one (the recipe of before).
"""

import argparse
import itertools
import json
from pathlib import Path

import numpy as np
from _run_files import (
    DEFAULT_DATA,
    class_recall,
    load_run,
    probability_key,
    rescore_run,
    summary_line,
)

from sklearn_gvgplace import MultiLayerGVGTransformer, NodeTable
from sklearn_gvgplace.experiments import (
    LABEL_SPACES,
    calibration_summary,
    load_real_maps,
    make_synthetic_training_set,
    to_label_space,
)
from sklearn_gvgplace.fusion import doorway_rule, room_vote
from sklearn_gvgplace.fusion._room_shape import (
    fit_room_shape_classifier,
    room_shape_log_likelihood,
)
from sklearn_gvgplace.gvg import ROOM_SHAPE_FEATURES
from sklearn_gvgplace.utils import DEFAULT_MAX_RANGE, labeled_mask


def room_degree(graphs, rooms, n_rooms):
    """log(1 + number of other rooms each room shares a GVG edge with)."""
    pairs, offset = [np.zeros((0, 2), dtype=np.int64)], 0
    for g in graphs:
        a, b = (rooms[np.asarray(g.edges)[:, k] + offset] for k in (0, 1))
        offset += g.n_nodes
        across = (a >= 0) & (b >= 0) & (a != b)
        pairs.append(np.stack([a[across], b[across]], axis=1))
    pairs = np.unique(np.sort(np.concatenate(pairs), axis=1), axis=0)
    return np.log1p(np.bincount(pairs.ravel(), minlength=n_rooms))


def room_scan_range(graphs, rooms, n_rooms, max_range=DEFAULT_MAX_RANGE):
    """log of the mean range of the scans of each room's nodes (no return
    and beams past ``max_range`` counted as ``max_range``, as the
    hand-engineered features count them); 0 for a room without nodes."""
    scans = np.concatenate([np.asarray(g.scans, dtype=np.float64) for g in graphs])
    node_mean = np.where(np.isfinite(scans), scans, max_range).clip(0, max_range)
    node_mean = node_mean.mean(axis=1)
    inside = rooms >= 0
    total = np.bincount(rooms[inside], weights=node_mean[inside], minlength=n_rooms)
    count = np.bincount(rooms[inside], minlength=n_rooms)
    return np.log(np.where(count > 0, total / np.maximum(count, 1), 1.0))


def regions(graphs, with_degree=False, with_scan=False):
    """Rooms, doorway candidates and room shapes of maps, as the default
    pipeline's transformer computes them (one layer: nothing else is read);
    ``with_degree`` adds :func:`room_degree` and ``with_scan``
    :func:`room_scan_range` as further shape features."""
    layered = MultiLayerGVGTransformer(n_layers=1, room_door_width=0.9).fit_transform(
        NodeTable.from_graphs(graphs)
    )
    rooms, shapes = layered.rooms, layered.room_shapes
    if with_degree:
        degree = room_degree(graphs, rooms, shapes.shape[0])
        shapes = np.column_stack([shapes, degree])
    if with_scan:
        scan = room_scan_range(graphs, rooms, shapes.shape[0])
        shapes = np.column_stack([shapes, scan])
    return rooms, layered.door_rooms, shapes


def print_rooms(title, truth, rooms, shapes, q, proba, classes, labels, least=3):
    """The rooms of a test map with ``least`` wrong nodes or more: their
    nodes' classes, the networks' and the final labels, shape and q."""
    truth = np.asarray(truth)
    known = truth >= 0
    wrong = known & (labels != truth)
    print(f"  rooms of {title}: {int(wrong.sum())} of {int(known.sum())} nodes wrong")
    column = {name: i for i, name in enumerate(ROOM_SHAPE_FEATURES)}
    for room in np.unique(rooms[wrong]):
        sel = known & (rooms == room)
        n_wrong = int((wrong & sel).sum())
        if n_wrong < least:
            continue
        nets = classes[proba[sel].argmax(axis=1)]
        cells = [
            "/".join(str(int((v == c).sum())) for c in classes)
            for v in (truth[sel], nets, labels[sel])
        ]
        shape = ""
        if room >= 0:
            area, clearance, elongation = (
                shapes[room, column[k]]
                for k in ("log_area", "max_clearance", "log_elongation")
            )
            shape = (
                f"area {np.exp(area):5.1f} m2, max clearance {clearance:.2f} m, "
                f"elongation {np.exp(elongation):.2f}, "
                f"q {np.round(q[room], 2).tolist()}"
            )
        print(
            f"    room {room:4d}: {int(sel.sum()):3d} nodes, {n_wrong:3d} "
            f"wrong; per class {classes.tolist()}: truth {cells[0]}, networks "
            f"{cells[1]}, labels {cells[2]}; {shape}"
        )


def shape_model(name):
    """The classifier of the rooms' shapes a ``--shape-model`` names (None:
    the package's standardised logistic regression)."""
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import PolynomialFeatures, StandardScaler

    if name == "logistic":
        return None
    if name == "poly2":
        return make_pipeline(
            StandardScaler(),
            PolynomialFeatures(2, include_bias=False),
            StandardScaler(),
            LogisticRegression(max_iter=5000),
        )
    if name == "hgb":
        return HistGradientBoostingClassifier(
            max_depth=3, learning_rate=0.1, max_iter=100, random_state=0
        )
    raise ValueError(name)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="RUN.json[:ESTIMATOR]")
    parser.add_argument("--betas", type=float, nargs="+", default=[0, 0.5, 1, 2])
    parser.add_argument("--weights", type=float, nargs="+", default=[0.5])
    parser.add_argument("--evidence", type=float, nargs="+", default=[2.0])
    parser.add_argument(
        "--with-prior",
        action="store_true",
        help="do not divide q by the training rooms' class shares (the "
        "ablation: the room prior counted twice)",
    )
    parser.add_argument(
        "--no-doorways", action="store_true", help="leave the doorway rule out"
    )
    parser.add_argument(
        "--log-linear",
        action="store_true",
        help="mix each node with its room geometrically (normalised "
        "p^0.5 room^0.5) instead of linearly (a measurement, not the package's)",
    )
    parser.add_argument(
        "--room-degree",
        action="store_true",
        help="add each room's number of neighbouring rooms (over GVG edges) "
        "to its shape features (a measurement, not the package's)",
    )
    parser.add_argument(
        "--room-scan",
        action="store_true",
        help="add the log of the mean scan range of each room's nodes to its "
        "shape features (a measurement, not the package's)",
    )
    parser.add_argument(
        "--shape-model",
        choices=["logistic", "poly2", "hgb"],
        default="logistic",
        help="the classifier of the rooms' shapes: the package's standardised "
        "logistic regression, the same on the features' products and squares, "
        "or gradient-boosted trees of depth 3 (measurements, not the package's)",
    )
    parser.add_argument(
        "--rooms-of",
        nargs="+",
        default=[],
        metavar="MAP",
        help="print these test maps room by room (rooms with 3 wrong nodes or more)",
    )
    parser.add_argument(
        "--room-weight",
        choices=["nodes", "rooms"],
        default="nodes",
        help="what a training room counts for in the shape classifier: its "
        "labelled nodes (the package's default), or one (the recipe of before; "
        "room_shape_weight of the fuser)",
    )
    parser.add_argument(
        "--json", type=Path, default=None, help="write every re-scored run here"
    )
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    args = parser.parse_args(argv)
    maps = load_real_maps(args.data_dir)
    path, run, estimator = load_run(args.run)
    synthetic = make_synthetic_training_set()
    # The shape classifier of each label space, fitted as the fuser fits it
    # on the recipe's labelled maps (the synthetic buildings).
    models = {}
    for space, names in LABEL_SPACES.items():
        graphs = [to_label_space(g, space) for g in synthetic]
        rooms, _, shapes = regions(graphs, args.room_degree, args.room_scan)
        labels = np.concatenate([np.asarray(g.labels) for g in graphs])
        labelled = labeled_mask(labels)
        classes = np.array(sorted(names))
        classifier, prior, _ = fit_room_shape_classifier(
            shapes,
            rooms[labelled],
            np.searchsorted(classes, labels[labelled]),
            classes.size,
            weight=args.room_weight,
            estimator=shape_model(args.shape_model),
        )
        if args.with_prior:
            prior = np.ones(classes.size)
        models[space] = (classes, classifier, prior)
        # How much of the training is slivers (the case for room_shape_weight).
        sizes = np.unique(rooms[labelled & (rooms >= 0)], return_counts=True)[1]
        small = sizes <= 5
        print(
            f"training rooms ({space}): {sizes.size}, {100 * small.mean():.0f} % of "
            f"them of <= 5 labelled nodes, holding "
            f"{100 * sizes[small].sum() / sizes.sum():.1f} % of the nodes"
        )
    per_map = {
        name: regions([g], args.room_degree, args.room_scan) for name, g in maps.items()
    }

    reliability = {"predictions": {}, "confidences": {}}

    def relabel(protocol, row, stored, beta, weight, evidence, name):
        rooms, door_rooms, shapes = per_map[row["map"]]
        classes = np.asarray(stored["classes"])
        proba = np.asarray(stored["proba"], dtype=np.float64)
        trained, classifier, prior = models["mozos" if 4 in classes else "paper"]
        assert np.array_equal(trained, classes), (trained, classes)
        extra = beta * room_shape_log_likelihood(
            classifier, prior, shapes, rooms, classes.size
        )
        if args.log_linear:
            # The measurement of a geometric mix: p^(1-w) room^w, normalised.
            pooled = room_vote(
                proba, rooms, weight=1.0, evidence=evidence, room_log_likelihood=extra
            )
            mixed = np.sqrt(np.clip(proba, 1e-6, 1) * pooled)
            out = np.where(
                rooms[:, None] >= 0, mixed / mixed.sum(axis=1, keepdims=True), proba
            )
        else:
            out = room_vote(
                proba,
                rooms,
                weight=weight,
                evidence=evidence,
                room_log_likelihood=extra,
            )
        if 4 in classes and not args.no_doorways:
            out = doorway_rule(
                out, rooms, door_rooms, doorway=int(np.flatnonzero(classes == 4)[0])
            )
        labels = classes[out.argmax(axis=1)]
        if row["map"] in args.rooms_of:
            print_rooms(
                f"{protocol} {row['map']} ({name})",
                maps[row["map"]].labels,
                rooms,
                shapes,
                classifier.predict_proba(shapes),
                proba,
                classes,
                labels,
            )
        key = probability_key(protocol, row, name)
        reliability["predictions"][key] = labels
        reliability["confidences"][key] = out.max(axis=1)
        return labels

    print(f"{path} ({estimator}): " + summary_line(run, estimator))
    rescored = {}
    for beta, weight, evidence in itertools.product(
        args.betas, args.weights, args.evidence
    ):
        name = f"beta {beta}"
        if args.weights != [0.5] or args.evidence != [2.0]:
            name += f" w {weight} k {evidence}"
        scored = rescore_run(
            run,
            estimator,
            maps,
            lambda p, r, s, b=beta, w=weight, k=evidence, n=name: relabel(
                p, r, s, b, w, k, n
            ),
            name,
        )
        rescored[name] = scored
        ece = 100 * calibration_summary(reliability, name, maps)["ece"]
        print(
            f"{name}: class-2 recall {100 * class_recall(scored, 2):.1f}, "
            f"ECE {ece:.1f} | " + summary_line(scored, name)
        )
        for protocol in scored["protocols"]:
            worst = sorted(protocol["rows"], key=lambda r: r["accuracy"])[:3]
            print(
                "   ",
                protocol["name"],
                ", ".join(f"{r['map']} {100 * r['accuracy']:.1f}" for r in worst),
            )

    if args.json is not None:
        args.json.write_text(json.dumps(rescored))


if __name__ == "__main__":
    main()
