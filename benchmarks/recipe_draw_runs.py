"""A recipe and a candidate side by side, draw by draw, with the figures a
decision rule reads.

Each group is a list of ``bench_generalization.py --json`` runs of the
recipe's four protocols, one per draw of the buildings and networks
(``--building-seed K --network-seed K``), in the same order for both
groups. Printed per draw and group: each protocol's mean accuracy, their
mean, the maps above their majority-class rate and the recall of class 2
on Freiburg -> Saarbruecken (the spaces for groups, the recipe's weakest
class); then the mean over the draws, beside the majority-class rates. No
refit.

    python benchmarks/recipe_draw_runs.py --recipe m_0.json m_1.json m_2.json \\
        --candidate l_0.json l_1.json l_2.json [--names recipe "table legs"] \\
        [--estimator default]

Runs written on different machines are named (their ``"machine"`` record):
the same seeds train other networks on another CPU.
"""

import argparse
import json
from pathlib import Path

import numpy as np
from _run_files import class_recall

from sklearn_gvgplace.experiments import summarize_protocols

PROTOCOLS = ("cold-fr-sa", "cold-sa-fr", "ipa-lobo", "synthetic-real")
CLASS2_PROTOCOL = "cold-fr-sa"


def draw_figures(path, estimator):
    """Per-protocol means, their mean, maps above majority, class-2 recall."""
    run = json.loads(Path(path).read_text())
    summary = summarize_protocols(run)
    missing = [p for p in PROTOCOLS if estimator not in summary.get(p, {})]
    if missing:
        raise SystemExit(f"{path}: no {estimator!r} rows for {', '.join(missing)}")
    per = {p: summary[p][estimator] for p in PROTOCOLS}
    return {
        "means": {p: 100 * per[p]["mean"] for p in PROTOCOLS},
        "majority": {p: 100 * per[p]["majority"] for p in PROTOCOLS},
        "mean": 100 * float(np.mean([per[p]["mean"] for p in PROTOCOLS])),
        "above": sum(per[p]["above_majority"] for p in PROTOCOLS),
        "n_maps": sum(per[p]["n_maps"] for p in PROTOCOLS),
        "class2": 100 * class_recall(run, 2, estimator, CLASS2_PROTOCOL),
        "machine": run.get("machine"),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--recipe", nargs="+", required=True, metavar="RUN.json")
    parser.add_argument("--candidate", nargs="+", required=True, metavar="RUN.json")
    parser.add_argument("--estimator", default="default")
    parser.add_argument(
        "--names", nargs=2, default=("recipe", "candidate"), metavar=("A", "B")
    )
    args = parser.parse_args(argv)
    if len(args.recipe) != len(args.candidate):
        raise SystemExit("--recipe and --candidate need one run per draw each")
    groups = {
        args.names[0]: [draw_figures(f, args.estimator) for f in args.recipe],
        args.names[1]: [draw_figures(f, args.estimator) for f in args.candidate],
    }
    machines = {
        json.dumps(d["machine"], sort_keys=True) for g in groups.values() for d in g
    }
    if len(machines) > 1:
        print("runs from more than one machine:", *sorted(machines), sep="\n  ")
    first = groups[args.names[0]][0]
    header = " | ".join(PROTOCOLS)
    print(
        f"| draw | group | {header} | mean | maps above majority "
        "| class-2 recall F -> S |"
    )
    print("|---:|:---|" + "---:|" * (len(PROTOCOLS) + 3))
    majority = " | ".join(f"{first['majority'][p]:.1f}" for p in PROTOCOLS)
    mean_majority = np.mean(list(first["majority"].values()))
    print(f"| | majority-class rate | {majority} | {mean_majority:.1f} | | |")
    for k in range(len(args.recipe)):
        for name, draws in groups.items():
            d = draws[k]
            cells = " | ".join(f"{d['means'][p]:.1f}" for p in PROTOCOLS)
            print(
                f"| {k} | {name} | {cells} | {d['mean']:.1f} | "
                f"{d['above']}/{d['n_maps']} | {d['class2']:.1f} |"
            )
    for name, draws in groups.items():
        cells = " | ".join(
            f"{np.mean([d['means'][p] for d in draws]):.1f}" for p in PROTOCOLS
        )
        above = sum(d["above"] for d in draws)
        n_maps = sum(d["n_maps"] for d in draws)
        print(
            f"| mean | {name} | {cells} | "
            f"**{np.mean([d['mean'] for d in draws]):.1f}** | {above}/{n_maps} | "
            f"{np.mean([d['class2'] for d in draws]):.1f} |"
        )


if __name__ == "__main__":
    main()
