"""What averaging models trained on different draws of buildings would give.

Each argument is ``NAME=FILE``, a stored ``bench_generalization.py
--protocols synthetic-real --json FILE`` run (or a ``gvgplace benchmark``
``results.json``) of one draw of the synthetic buildings (``--seed S``).
For every subset of k runs, the soft vote (the mean of their stored
``predict_proba``, node by node) labels the 13 real maps; printed per k:
the mean over the subsets of the 13 maps' mean accuracy, its standard
deviation, the worst and best subset, and how many maps stay above their
majority-class rate. Then the vote of every run, map by map, beside the
majority-class rate. No network is trained: the figures are those of an
ensemble whose members are the stored runs' pipelines.

    python benchmarks/draw_ensemble_runs.py 0=b0.json 1=b1.json ... \
        [--data-dir ../shared/data] [--estimator default]

The runs' COLD scans differ in their headings (``--seed`` draws them too):
each member saw its own, where an ensemble would see one set; the node sets
are the same.
"""

import argparse
import itertools
import json
from pathlib import Path

import numpy as np
from _run_files import DEFAULT_DATA, soft_vote

from sklearn_gvgplace.experiments import load_real_maps


def _probabilities(path, estimator):
    results = json.loads(Path(path).read_text())
    out = {}
    for key, value in results.get("probabilities", {}).items():
        protocol, _, name, test_map = key.split("|", 3)
        if protocol == "synthetic-real" and name == estimator:
            out[test_map] = value
    if not out:
        raise SystemExit(f"{path}: no synthetic-real probabilities of {estimator!r}")
    return out


def vote(members, test_map, labels):
    """Accuracy of the mean of the members' probabilities on one map."""
    proba, classes = soft_vote([m[test_map] for m in members], test_map, len(labels))
    predicted = classes[proba.argmax(axis=1)]
    known = labels != -1
    return float(np.mean(predicted[known] == labels[known]))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", metavar="NAME=FILE")
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--estimator", default="default")
    args = parser.parse_args(argv)
    runs = {}
    for arg in args.runs:
        name, _, path = arg.partition("=")
        runs[name] = _probabilities(path, args.estimator)
    maps = load_real_maps(args.data_dir, random_state=0)
    names = sorted(next(iter(runs.values())))
    labels = {m: np.asarray(maps[m].labels) for m in names}
    majority = {}
    for m in names:
        known = labels[m][labels[m] != -1]
        majority[m] = np.unique(known, return_counts=True)[1].max() / len(known)
    members = list(runs.values())

    print(
        "| runs averaged | subsets | mean % | std | worst subset % | best subset % "
        "| maps above their majority rate (fewest, mean) |"
    )
    print("|---:|---:|---:|---:|---:|---:|:---|")
    for k in range(1, len(members) + 1):
        means, above = [], []
        for subset in itertools.combinations(members, k):
            acc = {m: vote(subset, m, labels[m]) for m in names}
            means.append(100 * np.mean(list(acc.values())))
            above.append(sum(acc[m] > majority[m] for m in names))
        means = np.array(means)
        print(
            f"| {k} | {len(means)} | {means.mean():.1f} | {means.std():.1f} "
            f"| {means.min():.1f} | {means.max():.1f} "
            f"| {min(above)}, {np.mean(above):.1f} of {len(names)} |"
        )
    print(f"\nThe vote of all {len(members)} runs, map by map:\n")
    print("| test map | majority % | vote % |")
    print("|:---|---:|---:|")
    for m in names:
        accuracy = vote(members, m, labels[m])
        print(f"| {m} | {100 * majority[m]:.1f} | {100 * accuracy:.1f} |")


if __name__ == "__main__":
    main()
