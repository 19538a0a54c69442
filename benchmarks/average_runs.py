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
from _run_files import DEFAULT_DATA, load_run, rescore_run, summary_line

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
        key_b = f"{protocol}|{row['fold']}|{eb}|{row['map']}"
        b = rb["probabilities"][key_b]
        if a["classes"] != b["classes"]:
            raise SystemExit(f"{key_b}: the runs' classes differ")
        mean = (1 - args.weight) * np.asarray(a["proba"]) + args.weight * np.asarray(
            b["proba"]
        )
        return np.asarray(a["classes"])[mean.argmax(axis=1)]

    averaged = rescore_run(ra, ea, maps, relabel, "mean")
    for name, run, est in (("A", ra, ea), ("B", rb, eb), ("mean", averaged, "mean")):
        print(f"{name}: " + summary_line(run, est))


if __name__ == "__main__":
    main()
