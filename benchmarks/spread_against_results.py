"""How far a rerun's per-map accuracies are from the tables of docs/results.md.

Same code, seeds and data give bit-identical fits in one environment, but
other package versions or another CPU change the last bits of the inputs,
and the fits amplify that into other networks. This script puts a rerun of
``bench_generalization.py`` (its JSON) beside the per-protocol tables of
``docs/results.md`` (the first estimator column, ``default``): per protocol
the two means, the largest and the mean absolute per-map difference, and
each map's two accuracies beside its majority-class rate.

Run: ``python benchmarks/spread_against_results.py RUN.json [RUN.json ...]
[--estimator default]``
"""

import argparse
import json
import re
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).resolve().parents[1] / "docs" / "results.md"
# | map | nodes | majority | stratified | ceiling | first estimator (bal.) | ...
ROW = re.compile(r"\| ([\w/-]+) \| \d+ \| ([\d.]+) \| [\d.]+ \| [\d.]+ \| ([\d.]+) ")


def stored_table(text, protocol):
    """``{map: (majority %, accuracy %)}`` of a protocol's table in results.md."""
    start = text.find(f"### {protocol}:")
    if start < 0:
        raise SystemExit(f"{RESULTS}: no table for protocol {protocol!r}")
    end = text.find("Recall %", start)
    table = {}
    for line in text[start:end].splitlines():
        m = ROW.match(line)
        if m:
            table[m.group(1)] = (float(m.group(2)), float(m.group(3)))
    return table


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--estimator", default="default")
    args = parser.parse_args(argv)
    text = RESULTS.read_text()
    for path in args.runs:
        run = json.loads(path.read_text())
        for protocol in run["protocols"]:
            stored = stored_table(text, protocol["name"])
            rows = [r for r in protocol["rows"] if r["estimator"] == args.estimator]
            missing = [r["map"] for r in rows if r["map"] not in stored]
            if missing:
                raise SystemExit(f"{protocol['name']}: results.md has no {missing}")
            then = np.array([stored[r["map"]][1] for r in rows])
            now = np.array([100 * r["accuracy"] for r in rows])
            diff = now - then
            majority = np.mean([100 * r["majority"] for r in rows])
            print(
                f"{protocol['name']}: results.md {then.mean():.1f}, rerun "
                f"{now.mean():.1f} (majority {majority:.1f}); "
                f"per map |difference| max {np.abs(diff).max():.1f}, mean "
                f"{np.abs(diff).mean():.2f}"
            )
            for r, a, b in zip(rows, then, now):
                share = 100 * r["majority"]
                print(f"  {r['map']}: {a:.1f} -> {b:.1f} (majority {share:.1f})")


if __name__ == "__main__":
    main()
