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
vote (w = 0.5, two looks) and the doorway rule. ``--with-prior`` drops the
division by pi (the ablation: the rooms' class frequencies counted twice).
It prints the protocol means, class-2 recall, the expected calibration
error and each protocol's three worst maps for every ``beta``.

Run: ``python benchmarks/room_shape_runs.py RUN.json[:EST] [--betas 0 0.5 1 2]
[--with-prior] [--no-doorways] [--log-linear]``
"""

import argparse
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
from scipy.special import log_softmax
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from sklearn_gvgplace.experiments import (
    LABEL_SPACES,
    calibration_summary,
    load_real_maps,
    make_synthetic_training_set,
    to_label_space,
)
from sklearn_gvgplace.fusion import doorway_rule
from sklearn_gvgplace.gvg import node_doorways, node_rooms, room_shapes, segment_rooms


def map_rooms(g):
    rooms = segment_rooms(g.grid)
    return rooms, node_rooms(g, rooms) - 1, node_doorways(g, rooms) - 1


def training_rooms(graphs):
    """Features and majority labels of the rooms with nodes."""
    X, y = [], []
    for g in graphs:
        rooms, node_room, _ = map_rooms(g)
        feats = room_shapes(g.grid, rooms)
        labels = np.asarray(g.labels)
        for r in np.unique(node_room[node_room >= 0]):
            values, counts = np.unique(labels[node_room == r], return_counts=True)
            X.append(feats[r])
            y.append(values[counts.argmax()])
    return np.asarray(X), np.asarray(y)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="RUN.json[:ESTIMATOR]")
    parser.add_argument("--betas", type=float, nargs="+", default=[0, 0.5, 1, 2])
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
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    args = parser.parse_args(argv)
    maps = load_real_maps(args.data_dir)
    path, run, estimator = load_run(args.run)
    synthetic = make_synthetic_training_set()
    models = {}
    for space in LABEL_SPACES:
        X, y = training_rooms([to_label_space(g, space) for g in synthetic])
        models[space] = make_pipeline(
            StandardScaler(), LogisticRegression(max_iter=1000)
        ).fit(X, y)
        models[space].class_prior_ = np.unique(y, return_counts=True)[1] / y.size
        print(space, "training rooms", dict(zip(*np.unique(y, return_counts=True))))
    per_map = {}
    for name, g in maps.items():
        rooms, node_room, doors = map_rooms(g)
        per_map[name] = (room_shapes(g.grid, rooms), node_room, doors)

    reliability = {"predictions": {}, "confidences": {}}

    def relabel(protocol, row, stored, beta):
        feats, node_room, doors = per_map[row["map"]]
        classes = np.asarray(stored["classes"])
        proba = np.asarray(stored["proba"], dtype=np.float64)
        space = "mozos" if 4 in classes else "paper"
        model = models[space]
        q = np.full((feats.shape[0], classes.size), 1e-6)
        qm = model.predict_proba(feats) if feats.shape[0] else q
        prior = np.ones(len(model.classes_)) if args.with_prior else model.class_prior_
        for j, c in enumerate(model.classes_):
            if c in classes:
                q[:, int(np.flatnonzero(classes == c)[0])] = qm[:, j] / prior[j]
        known = node_room >= 0
        out = proba.copy()
        ids, inverse, counts = np.unique(
            node_room[known], return_inverse=True, return_counts=True
        )
        logp = np.log(np.clip(proba[known], 1e-6, 1))
        sums = np.zeros((ids.size, classes.size))
        np.add.at(sums, inverse, logp)
        looks = np.minimum(2.0, counts)[:, None]
        logits = looks * sums / counts[:, None] + beta * np.log(q[ids])
        pooled = np.exp(log_softmax(logits, axis=1))
        if args.log_linear:
            # The measurement of a geometric mix: p^(1-w) room^w, normalised.
            mixed = np.sqrt(np.clip(proba[known], 1e-6, 1) * pooled[inverse])
            out[known] = mixed / mixed.sum(axis=1, keepdims=True)
        else:
            out[known] = 0.5 * proba[known] + 0.5 * pooled[inverse]
        if 4 in classes and not args.no_doorways:
            out = doorway_rule(
                out, node_room, doors, doorway=int(np.flatnonzero(classes == 4)[0])
            )
        labels = classes[out.argmax(axis=1)]
        key = probability_key(protocol, row, f"beta {beta}")
        reliability["predictions"][key] = labels
        reliability["confidences"][key] = out.max(axis=1)
        return labels

    print(f"{path} ({estimator}): " + summary_line(run, estimator))
    for beta in args.betas:
        name = f"beta {beta}"
        scored = rescore_run(
            run, estimator, maps, lambda p, r, s, b=beta: relabel(p, r, s, b), name
        )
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


if __name__ == "__main__":
    main()
