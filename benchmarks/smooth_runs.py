"""Score a Potts CRF over a protocol run's fused probabilities, map by map.

A run of ``bench_generalization.py`` stores every test node's class
probabilities. This script takes them as the unary terms of a Potts CRF on
the test map's own graph (unit edge weights times ``w``) and scores its MAP
labels (or the argmax of its marginals, ``--mode sum``) for each ``w``, as
the protocols score a model, beside the run's own scores and the
majority-class rate. It answers, without refitting, whether smoothing the
default's output along the GVG helps on buildings never seen in training.

Run: ``python benchmarks/smooth_runs.py RUN.json[:EST] [RUN2.json[:EST] ...]
[--weights 0.25 0.5 1 2] [--mode max|sum]``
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

from sklearn_gvgplace.baselines._potts import _potts_inference
from sklearn_gvgplace.experiments import load_real_maps

# Probabilities are floored before the log, as GraphCRFClassifier does.
PROBA_FLOOR = 1e-6


def smoothed_labels(proba, classes, edges, weight, mode):
    """Potts CRF labels of one map from its nodes' class probabilities."""
    proba = np.asarray(proba, dtype=np.float64)
    if weight == 0 or len(edges) == 0:
        return np.asarray(classes)[proba.argmax(axis=1)]
    theta = np.log(np.clip(proba, PROBA_FLOOR, 1.0))
    u, v = np.asarray(edges).T
    res = _potts_inference(theta, u, v, np.full(len(u), float(weight)), mode)
    idx = res if mode == "max" else res.argmax(axis=1)
    return np.asarray(classes)[idx]


def smooth_run(run, estimator, maps, weight, mode):
    """The run's rows of ``estimator``, re-scored after the CRF."""

    def relabel(_, row, stored):
        edges = maps[row["map"]].edges
        return smoothed_labels(stored["proba"], stored["classes"], edges, weight, mode)

    return rescore_run(run, estimator, maps, relabel, f"w={weight:g}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="RUN.json[:ESTIMATOR]")
    parser.add_argument("--weights", type=float, nargs="+", default=[0.5, 1, 2])
    parser.add_argument("--mode", choices=("max", "sum"), default="max")
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    args = parser.parse_args(argv)
    maps = load_real_maps(args.data_dir)
    for spec in args.runs:
        path, run, estimator = load_run(spec)
        print(f"{path} ({estimator}, mode={args.mode})")
        for weight in [0.0, *args.weights]:
            smoothed = smooth_run(run, estimator, maps, weight, args.mode)
            print(
                f"  w={weight:<5g} class-2 recall "
                f"{100 * class_recall(smoothed, 2):.1f} | doorway recall "
                f"{100 * class_recall(smoothed, 4):.1f} | "
                + summary_line(smoothed, f"w={weight:g}")
            )


if __name__ == "__main__":
    main()
