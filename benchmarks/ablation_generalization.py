"""Fast ablations of the generalization recipe on cached per-map layers.

The layers of every map (real and synthetic) do not depend on labels, so they
are computed once per transformer setting and cached on disk
(``benchmarks/.cache``). Each variant is a per-node classifier on features
of the layers, optionally smoothed on the GVG; every protocol of
``sklearn_gvgplace.experiments`` scores it, with the majority-class rate
beside it. The figures steer the choice of the default pipeline; the
default pipeline itself is then measured end to end by
``bench_generalization.py``.

Run: ``python benchmarks/ablation_generalization.py [--synthetic 12] [--variety]``
"""

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np

from sklearn_gvgplace import MultiLayerGVGTransformer, NodeTable
from sklearn_gvgplace.experiments import (
    load_real_maps,
    make_protocols,
    score_map,
    to_label_space,
)

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
CACHE = Path(__file__).resolve().parent / ".cache"


N_QUANTILES = 16
WIDTH = 36 + 2 * N_QUANTILES + 1


def quantile_features(F, max_range=30.0):
    """Quantiles of the ranges and of the absolute consecutive differences.

    Sorted ranges are the paper's rotation-invariant input; their quantiles
    are the same information at a fixed, small width, whatever the beams.
    """
    R = np.minimum(F, max_range)
    D = np.abs(np.diff(R, axis=1, append=R[:, :1]))
    qs = np.linspace(0.03, 0.97, N_QUANTILES)
    return np.hstack([np.quantile(R, qs, axis=1).T, np.quantile(D, qs, axis=1).T])


def layered_features(graph, transformer, featurizer):
    """Per layer-1 node: [laser | quantiles | q] of every layer, spread down."""
    layered = transformer.fit_transform(NodeTable.from_graphs([graph]))
    blocks = []
    for level in range(layered.n_layers):
        F = layered.features(level)
        up = layered.ancestors(level)
        blocks.append(featurizer(F)[up])
        blocks.append(quantile_features(F)[up])
        blocks.append(layered.completeness(level)[up][:, None])
    return np.hstack(blocks).astype(np.float32), layered.adjacency(0)


def cached(key, compute):
    CACHE.mkdir(exist_ok=True)
    path = CACHE / (hashlib.sha1(key.encode()).hexdigest()[:16] + ".npz")
    if path.exists():
        with np.load(path) as z:
            from scipy import sparse

            A = sparse.csr_matrix(
                (z["data"], z["indices"], z["indptr"]), shape=tuple(z["shape"])
            )
            return z["F"], A
    F, A = compute()
    A = A.tocsr()
    np.savez(path, F=F, data=A.data, indices=A.indices, indptr=A.indptr, shape=A.shape)
    return F, A


def laser_features(F):
    from sklearn_gvgplace.baselines import LaserScanFeatures

    return LaserScanFeatures().fit_transform(F)


def smooth(P, A, alpha, n_iter=10):
    """Label propagation of class probabilities on the (binary) GVG edges."""
    if alpha <= 0:
        return P
    from scipy import sparse

    B = (A > 0).astype(np.float64)
    deg = np.asarray(B.sum(axis=1)).ravel()
    W = sparse.diags(1.0 / np.maximum(deg, 1)) @ B
    Q = P.copy()
    for _ in range(n_iter):
        Q = (1 - alpha) * P + alpha * (W @ Q)
    return Q


def make_classifier(kind, seed):
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    if kind == "hgb":
        return HistGradientBoostingClassifier(
            max_iter=100,
            max_leaf_nodes=15,
            learning_rate=0.1,
            class_weight="balanced",
            random_state=seed,
        )
    if kind == "hgb-unbalanced":
        return HistGradientBoostingClassifier(
            max_iter=100, max_leaf_nodes=15, random_state=seed
        )
    if kind == "logreg":
        return make_pipeline(
            StandardScaler(), LogisticRegression(max_iter=2000, class_weight="balanced")
        )
    if kind == "mlp":
        from sklearn.neural_network import MLPClassifier

        return make_pipeline(
            StandardScaler(),
            MLPClassifier((100, 24), max_iter=300, random_state=seed, alpha=1e-3),
        )
    raise ValueError(kind)


def columns(layers, kinds=("laser", "quant", "q")):
    """Column indices of the chosen layers and feature kinds."""
    spans = {
        "laser": (0, 36),
        "quant": (36, 36 + 2 * N_QUANTILES),
        "q": (WIDTH - 1, WIDTH),
    }
    cols = []
    for level in layers:
        for kind in kinds:
            lo, hi = spans[kind]
            cols.extend(range(level * WIDTH + lo, level * WIDTH + hi))
    return np.array(cols)


def evaluate(variant, protocols, data, synthetic_names, seed=0):
    """Scores of one variant on every protocol: {protocol: [rows]}."""
    out = {}
    for protocol in protocols:
        rows = []
        for fold in protocol.folds:
            space = fold.label_space
            n_syn = variant.get("n_synthetic", len(synthetic_names))
            train = list(fold.train) + [f"{s}@{space}" for s in synthetic_names[:n_syn]]
            if not train:
                continue  # synthetic-real without synthetic buildings
            Xtr = np.vstack([data[n]["F"] for n in train])[:, variant["cols"]]
            ytr = np.concatenate([data[n]["y"] for n in train])
            real = np.concatenate(
                [np.full(len(data[n]["y"]), "@" not in n) for n in train]
            )
            keep = ytr != -1
            # Real maps as a whole weigh real_weight times the synthetic ones.
            w = np.ones(len(ytr))
            share = variant.get("real_weight")
            if share is not None and real[keep].any() and (~real[keep]).any():
                w[real] = share * (~real & keep).sum() / (real & keep).sum()
            clf = make_classifier(variant["clf"], seed)
            fit_kw = {}
            if share is not None:
                last = clf.steps[-1][0] if hasattr(clf, "steps") else None
                key = f"{last}__sample_weight" if last else "sample_weight"
                fit_kw[key] = w[keep]
            clf.fit(Xtr[keep], ytr[keep], **fit_kw)
            for t in fold.test:
                P = clf.predict_proba(data[t]["F"][:, variant["cols"]])
                P = smooth(P, data[t]["A"], variant.get("smooth", 0.0))
                pred = clf.classes_[P.argmax(axis=1)]
                rows.append(
                    {"map": t, **score_map(data[t]["y"], pred, train_labels=ytr)}
                )
        out[protocol.name] = rows
    return out


def summary_line(name, scores):
    parts = []
    for proto, rows in scores.items():
        acc = np.array([r["accuracy"] for r in rows])
        maj = np.array([r["majority"] for r in rows])
        parts.append(
            f"{proto} {100 * acc.mean():5.1f} (w {100 * acc.min():4.1f}, "
            f"maj {100 * maj.mean():4.1f}, >maj {int((acc > maj).sum())}/{len(acc)})"
        )
    return f"{name:28s} " + " | ".join(parts)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--synthetic", type=int, default=12)
    parser.add_argument("--variety", default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--transformer", default="{}", help="JSON parameters")
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--only", nargs="*", default=None)
    parser.add_argument("--max-rows-per-building", type=int, default=300)
    args = parser.parse_args(argv)
    start = time.perf_counter()
    from sklearn_gvgplace.datasets import make_buildings

    maps = load_real_maps(args.data_dir, random_state=args.seed)
    kwargs = {} if args.variety is None else {"variety": args.variety}
    synthetic = make_buildings(args.synthetic, random_state=args.seed, **kwargs)
    tparams = json.loads(args.transformer)
    transformer = MultiLayerGVGTransformer(n_layers=3, n_jobs=1, **tparams)
    data = {}
    graphs = dict(maps)
    for g in synthetic:
        for space in ("paper", "mozos"):
            graphs[f"{g.name}@{space}"] = to_label_space(g, space)
    for name, g in graphs.items():
        base = name.split("@")[0]
        key = f"{base}|{args.seed}|{args.variety}|{tparams}|laser-quant-v2"
        F, A = cached(key, lambda g=g: layered_features(g, transformer, laser_features))
        y = g.labels
        if "@" in name and args.max_rows_per_building:
            # GVG nodes 0.5 m apart are near-duplicates: a random subset of
            # each synthetic building keeps the fits fast.
            rng = np.random.default_rng(0)
            drop = rng.permutation(len(y))[args.max_rows_per_building :]
            y = y.copy()
            y[drop] = -1
        data[name] = {"F": F, "A": A, "y": y}
    print(f"features ready in {time.perf_counter() - start:.1f} s", file=sys.stderr)
    protocols = make_protocols(maps)
    names = [g.name for g in synthetic]
    all3 = columns([0, 1, 2])
    variants = {
        "L123 hgb": {"cols": all3, "clf": "hgb"},
        "L123 hgb real=1": {"cols": all3, "clf": "hgb", "real_weight": 1.0},
        "L123 hgb real-only": {"cols": all3, "clf": "hgb", "n_synthetic": 0},
        "L123 laser hgb real=1": {
            "cols": columns([0, 1, 2], ["laser", "q"]),
            "clf": "hgb",
            "real_weight": 1.0,
        },
        "L123 quant hgb real=1": {
            "cols": columns([0, 1, 2], ["quant", "q"]),
            "clf": "hgb",
            "real_weight": 1.0,
        },
        "L1 hgb real=1": {"cols": columns([0]), "clf": "hgb", "real_weight": 1.0},
        "L123 hgb real=1 smooth.5": {
            "cols": all3,
            "clf": "hgb",
            "real_weight": 1.0,
            "smooth": 0.5,
        },
        "L123 logreg real=1": {"cols": all3, "clf": "logreg", "real_weight": 1.0},
        "L123 mlp": {"cols": all3, "clf": "mlp"},
    }
    if args.only:
        variants = {k: v for k, v in variants.items() if k in args.only}
    results = {}
    for vname, variant in variants.items():
        t0 = time.perf_counter()
        scores = evaluate(variant, protocols, data, names, seed=args.seed)
        results[vname] = scores
        print(summary_line(vname, scores), f"[{time.perf_counter() - t0:.0f} s]")
        sys.stdout.flush()
    if args.json:
        args.json.write_text(json.dumps(results, indent=1, default=str))


if __name__ == "__main__":
    main()
