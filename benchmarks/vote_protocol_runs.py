"""The soft vote of stored protocol runs, scored on every protocol they share.

Each argument is ``NAME=FILE``, a ``bench_generalization.py --json FILE`` run
(or a ``gvgplace benchmark`` ``results.json``). Every prediction key
(protocol, fold, estimator, map; per-layer ones too) that all runs hold is
predicted by the mean of the runs' stored ``predict_proba`` and scored with
``score_map``; the result is written in ``run_protocols``' format, so that
``format_protocol_tables``, ``summarize_protocols``, ``pretrained_scores.py``
and ``combine_generalization.py`` read it as any other run. The tables are
printed.

When run ``k`` is ``bench_generalization.py --seed 0 --building-seed k
--network-seed k`` (member ``k`` of ``SyntheticDrawEnsemble(random_state=0)``
on seed 0's maps, and ``k = 0`` the plain run at seed 0), the vote of runs
``0 .. n-1`` is what the ensemble of ``n`` draws predicts in the protocols
(tests/ensemble/test_draws.py checks that the ensemble is the mean of its
members fitted one by one). The stratified-random rate of a vote row is the
mean of the runs' (their training labels differ by their buildings); fit
times add up.

    python benchmarks/vote_protocol_runs.py 0=cli_now/results.json \\
        1=e4_1.json 2=e4_2.json --name draws --json vote3.json \\
        [--data-dir ../shared/data]
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from _run_files import DEFAULT_DATA, probability_key, soft_vote

from sklearn_gvgplace.experiments import (
    format_protocol_tables,
    load_real_maps,
    score_map,
)


def vote_runs(runs, maps, name=None):
    """The soft vote of ``runs`` (a list of run_protocols results)."""
    shared = set(runs[0].get("probabilities", {}))
    for run in runs[1:]:
        shared &= set(run.get("probabilities", {}))
    if not shared:
        raise SystemExit("the runs share no stored probabilities")
    first = runs[0]
    rows_of = [
        {
            (r["protocol"], r["fold"], r["estimator"], r["map"]): r
            for p in run["protocols"]
            for r in p["rows"]
        }
        for run in runs
    ]
    out = {
        "protocols": [],
        "predictions": {},
        "confidences": {},
        "probabilities": {},
        "transductive": first.get("transductive"),
        "voted_runs": len(runs),
    }
    for protocol in first["protocols"]:
        rows = []
        for row in protocol["rows"]:
            key = probability_key(row["protocol"], row, row["estimator"])
            if key not in shared:
                continue
            labels = np.asarray(maps[row["map"]].labels)
            proba, classes = soft_vote(
                [run["probabilities"][key] for run in runs], key, len(labels)
            )
            predicted = classes[proba.argmax(axis=1)]
            index = (row["protocol"], row["fold"], row["estimator"], row["map"])
            members = [rows[index] for rows in rows_of]
            scores = score_map(labels, predicted, classes=row["classes"])
            scores["stratified"] = float(np.mean([m["stratified"] for m in members]))
            scores["ceiling"] = row["ceiling"]
            label = row["estimator"]
            if name is not None:
                # "default L2" -> "draws L2": the per-layer rows keep their suffix.
                base, _, layer = label.partition(" ")
                label = name + (f" {layer}" if layer else "")
            rows.append(
                {
                    **row,
                    **scores,
                    "estimator": label,
                    "fit_time": float(sum(m["fit_time"] for m in members)),
                }
            )
            vote_key = probability_key(row["protocol"], row, label)
            out["predictions"][vote_key] = predicted.tolist()
            out["confidences"][vote_key] = proba.max(axis=1).tolist()
            out["probabilities"][vote_key] = {
                "classes": classes.tolist(),
                "proba": np.round(proba, 6).tolist(),
            }
        if rows:
            out["protocols"].append({**protocol, "rows": rows})
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", metavar="NAME=FILE")
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument(
        "--name", default=None, help="estimator name of the vote's rows"
    )
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    runs = []
    for arg in args.runs:
        _, sep, path = arg.partition("=")
        if not sep:
            raise SystemExit(f"expected NAME=FILE, got {arg!r}")
        runs.append(json.loads(Path(path).read_text()))
    maps = load_real_maps(args.data_dir, random_state=0)
    voted = vote_runs(runs, maps, args.name)
    print(f"soft vote of {len(runs)} runs", file=sys.stderr)
    print(format_protocol_tables(voted))
    if args.json:
        args.json.write_text(json.dumps(voted, indent=1))


if __name__ == "__main__":
    main()
