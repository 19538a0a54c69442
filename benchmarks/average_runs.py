"""Score the mean of two protocol runs' class probabilities, map by map.

Both runs (JSON of ``bench_generalization.py``, made with the same protocols,
folds and training data) store every test node's class probabilities; this
script averages them and scores the result as the protocols score a model:
what a soft vote of the two fitted pipelines would give, without refitting.
Printed beside each run's own summary, with the majority-class rate and the
recall of class 2 and of doorways pooled over the test nodes, and,
per protocol, how far the two runs are apart: the largest and the mean
absolute per-map accuracy difference and the share of test nodes they label
differently (two seeds of one recipe: the run-to-run spread).

Run: ``python benchmarks/average_runs.py A.json:EST B.json:EST [--weight 0.5]``;
a side may join the runs of several protocols, ``A1.json+A2.json:EST``.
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

from sklearn_gvgplace.experiments import load_real_maps


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--weight", type=float, default=0.5, help="weight of B")
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    args = parser.parse_args(argv)
    (_, ra, ea), (_, rb, eb) = load_run(args.a), load_run(args.b)
    maps = load_real_maps(args.data_dir)

    def relabel(protocol, row, a):
        key_b = probability_key(protocol, row, eb)
        b = rb["probabilities"][key_b]
        if a["classes"] != b["classes"]:
            raise SystemExit(f"{key_b}: the runs' classes differ")
        mean = (1 - args.weight) * np.asarray(a["proba"]) + args.weight * np.asarray(
            b["proba"]
        )
        return np.asarray(a["classes"])[mean.argmax(axis=1)]

    averaged = rescore_run(ra, ea, maps, relabel, "mean")
    for name, run, est in (("A", ra, ea), ("B", rb, eb), ("mean", averaged, "mean")):
        print(
            f"{name}: " + summary_line(run, est) + " | pooled recall: class 2 "
            f"{100 * class_recall(run, 2, est):.1f}, doorways "
            f"{100 * class_recall(run, 4, est):.1f}"
        )
    for protocol, diffs, changed, nodes in run_differences(ra, ea, rb, eb):
        print(
            f"A - B, {protocol}: per-map accuracy difference up to "
            f"{np.abs(diffs).max():.1f} points (mean {np.abs(diffs).mean():.1f}); "
            f"{changed} of {nodes} test nodes ({100 * changed / nodes:.1f} %) "
            "labelled differently"
        )


def run_differences(ra, ea, rb, eb):
    """Per protocol of run A: its name, the per-map accuracy differences A - B
    (points), and how many of its test nodes the runs label differently."""
    accuracy_b = {
        (p["name"], r["fold"], r["map"]): r["accuracy"]
        for p in rb["protocols"]
        for r in p["rows"]
        if r["estimator"] == eb
    }
    for protocol in ra["protocols"]:
        diffs, changed, nodes = [], 0, 0
        for row in protocol["rows"]:
            if row["estimator"] != ea:
                continue
            key = (protocol["name"], row["fold"], row["map"])
            diffs.append(100 * (row["accuracy"] - accuracy_b[key]))
            a = ra["probabilities"][probability_key(protocol["name"], row, ea)]
            b = rb["probabilities"][probability_key(protocol["name"], row, eb)]
            pa = np.asarray(a["proba"]).argmax(axis=1)
            pb = np.asarray(b["proba"]).argmax(axis=1)
            changed += int(np.sum(pa != pb))
            nodes += pa.size
        if diffs:
            yield protocol["name"], np.asarray(diffs), changed, nodes


if __name__ == "__main__":
    main()
