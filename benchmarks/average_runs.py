"""Score the mean of two protocol runs' class probabilities, map by map.

Both runs (JSON of ``bench_generalization.py``, made with the same protocols,
folds and training data) store every test node's class probabilities; this
script averages them and scores the result as the protocols score a model:
what a soft vote of the two fitted pipelines would give, without refitting.
Printed beside each run's own summary, with the majority-class rate.

Run: ``python benchmarks/average_runs.py A.json:EST B.json:EST [--weight 0.5]``
"""

import argparse
from pathlib import Path

import numpy as np
from _run_files import DEFAULT_DATA, load_run, rescored_row, summary_line

from sklearn_gvgplace.experiments import load_real_maps, score_map


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--weight", type=float, default=0.5, help="weight of B")
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    args = parser.parse_args(argv)
    (_, ra, ea), (_, rb, eb) = load_run(args.a), load_run(args.b)
    maps = load_real_maps(args.data_dir)
    protocols = []
    for pa in ra["protocols"]:
        rows = []
        for row in pa["rows"]:
            if row["estimator"] != ea:
                continue
            key_a = f"{pa['name']}|{row['fold']}|{ea}|{row['map']}"
            key_b = f"{pa['name']}|{row['fold']}|{eb}|{row['map']}"
            a, b = ra["probabilities"][key_a], rb["probabilities"][key_b]
            if a["classes"] != b["classes"]:
                raise SystemExit(f"{key_a}: the runs' classes differ")
            mean = (1 - args.weight) * np.asarray(
                a["proba"]
            ) + args.weight * np.asarray(b["proba"])
            pred = np.asarray(a["classes"])[mean.argmax(axis=1)]
            labels = maps[row["map"]].labels
            scores = score_map(labels, pred, classes=row["classes"])
            rows.append(rescored_row(row, scores, "mean"))
        protocols.append({"name": pa["name"], "rows": rows})
    averaged = {"protocols": protocols}
    for name, run, est in (("A", ra, ea), ("B", rb, eb), ("mean", averaged, "mean")):
        print(f"{name}: " + summary_line(run, est))


if __name__ == "__main__":
    main()
