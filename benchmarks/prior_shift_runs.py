"""Re-score stored protocol runs after per-map prior adaptation (EM), no refit.

A test map's class frequencies differ from training (Freiburg has no space
for groups, Saarbruecken seq2 is mostly labs). The EM of Saerens, Latinne and
Decaestecker (2002) re-estimates each test map's class priors from the
model's probabilities and reweighs them by new prior / training prior. This
script applies it to every test map of stored runs (the training prior is
that of each fold's labelled rows) and prints each run without and with it,
beside the majority-class rate.

Run: ``python benchmarks/prior_shift_runs.py RUN.json[:ESTIMATOR] ...``
"""

import argparse
from pathlib import Path

import numpy as np
from _run_files import (
    DEFAULT_DATA,
    class_recall,
    load_run,
    rescore_run,
    summary_line,
)

from sklearn_gvgplace.experiments import (
    load_real_maps,
    make_protocols,
    make_synthetic_training_set,
)
from sklearn_gvgplace.experiments._generalization import _fold_table


def adapt_priors(proba, train_prior, *, max_iter=200, tol=1e-8):
    """EM re-estimate of a map's class priors; the adapted probabilities."""
    prior = np.clip(train_prior, 1e-6, None)
    new = prior.copy()
    for _ in range(max_iter):
        post = proba * (new / prior)
        post /= post.sum(axis=1, keepdims=True)
        updated = post.mean(axis=0)
        converged = np.abs(updated - new).max() < tol
        new = updated
        if converged:
            break
    post = proba * (new / prior)
    return post / post.sum(axis=1, keepdims=True)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="RUN.json[:ESTIMATOR]")
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    args = parser.parse_args(argv)
    maps = load_real_maps(args.data_dir)
    synthetic = make_synthetic_training_set()
    protocols = {p.name: p for p in make_protocols(maps)}
    priors = {}

    def train_prior(protocol, fold, classes):
        if (protocol, fold) not in priors:
            X, _ = _fold_table(protocols[protocol].folds[fold], maps, synthetic, True)
            y = np.asarray(X.labels)
            y = y[y != -1]
            priors[protocol, fold] = {c: np.mean(y == c) for c in np.unique(y)}
        return np.array([priors[protocol, fold].get(c, 0.0) for c in classes])

    for spec in args.runs:
        path, run, estimator = load_run(spec)
        for adapt in (False, True):

            def relabel(protocol, row, stored, adapt=adapt):
                proba = np.asarray(stored["proba"])
                if adapt:
                    prior = train_prior(protocol, row["fold"], stored["classes"])
                    proba = adapt_priors(proba, prior)
                return np.asarray(stored["classes"])[proba.argmax(axis=1)]

            scored = rescore_run(run, estimator, maps, relabel, estimator)
            name = "EM priors" if adapt else "as run"
            print(
                f"{path} {name}: class-2 recall "
                f"{100 * class_recall(scored, 2):.1f} | doorway recall "
                f"{100 * class_recall(scored, 4):.1f} | "
                + summary_line(scored, estimator)
            )


if __name__ == "__main__":
    main()
