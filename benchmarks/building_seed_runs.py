"""One column per stored synthetic -> real run: how the buildings' draw moves it.

Each argument is ``NAME=FILE[:ESTIMATOR]``, a ``bench_generalization.py
--protocols synthetic-real --json FILE`` run (or a ``gvgplace benchmark``
``results.json``); ESTIMATOR defaults to ``default``. Prints, per run, the
mean accuracy over the 13 real maps, the worst map, how many maps are above
their majority-class rate, the means over COLD's maps and over ipa's empty
and furnished maps, and the recall of Saarbruecken seq2's spaces for groups
(class 2); then the mean and standard deviation of the runs' means:

    python benchmarks/building_seed_runs.py 0=b0.json 1=b1.json ...
"""

import json
import sys
from pathlib import Path

import numpy as np

IPA_EMPTY = ("intel", "Fr52", "Fr101")
LABS = ("Saarbrucken/seq2", 2)


def _rows(path, estimator):
    results = json.loads(Path(path).read_text())
    protocol = [p for p in results["protocols"] if p["name"] == "synthetic-real"]
    if not protocol:
        raise SystemExit(f"{path}: no synthetic-real protocol")
    rows = [r for r in protocol[0]["rows"] if r["estimator"] == estimator]
    if not rows:
        raise SystemExit(f"{path}: no rows of estimator {estimator!r}")
    return rows


def _recall(rows, name, label):
    for r in rows:
        if r["map"] == name and label in r["classes"]:
            k = r["classes"].index(label)
            total = sum(r["confusion"][k])
            return r["confusion"][k][k] / total if total else np.nan
    return np.nan


def column(rows):
    acc = {r["map"]: r["accuracy"] for r in rows}
    worst = min(acc, key=acc.get)
    group = {
        "COLD": [a for m, a in acc.items() if "/" in m],
        "ipa empty": [a for m, a in acc.items() if m in IPA_EMPTY],
        "ipa furnished": [a for m, a in acc.items() if m.endswith("-furnished")],
    }
    return {
        "mean %": 100 * np.mean(list(acc.values())),
        "worst map %": f"{100 * acc[worst]:.1f} ({worst})",
        "maps above their majority rate": (
            f"{sum(r['accuracy'] > r['majority'] for r in rows)} of {len(rows)}"
        ),
        **{f"{k}, mean %": 100 * np.mean(v) if v else np.nan for k, v in group.items()},
        "Saarbruecken seq2's labs, recall %": 100 * _recall(rows, *LABS),
    }


def main(argv=None):
    args = sys.argv[1:] if argv is None else argv
    if not args:
        raise SystemExit(__doc__)
    columns = {}
    for arg in args:
        name, _, rest = arg.partition("=")
        path, _, estimator = rest.partition(":")
        columns[name] = column(_rows(path, estimator or "default"))
    names = list(columns)
    print("| run | " + " | ".join(names) + " |")
    print("|:---|" + "---:|" * len(names))
    for key in next(iter(columns.values())):
        cells = [columns[n][key] for n in names]
        text = [c if isinstance(c, str) else f"{c:.1f}" for c in cells]
        print(f"| {key} | " + " | ".join(text) + " |")
    means = np.array([columns[n]["mean %"] for n in names])
    print(f"\nmean of the runs' means {means.mean():.1f} % (std {means.std():.1f})")


if __name__ == "__main__":
    main()
