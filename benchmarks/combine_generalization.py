"""Merge the JSON files of several ``bench_generalization.py`` runs into one table.

Each argument is ``NAME=FILE[:ESTIMATOR]``: the rows of ESTIMATOR (default:
the file's only estimator) in FILE are shown under NAME. Protocols missing
from a file are left blank for that column.

Run: ``python benchmarks/combine_generalization.py "default=d.json"
"SPCoGVG=b.json:SPCoGVG" ... > tables.md``
"""

import json
import sys

from sklearn_gvgplace.experiments import format_protocol_tables


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    merged = {}
    descriptions = {}
    for arg in argv:
        name, _, source = arg.partition("=")
        path, _, estimator = source.partition(":")
        with open(path) as fh:
            results = json.load(fh)
        for protocol in results["protocols"]:
            descriptions[protocol["name"]] = protocol["description"]
            rows = [
                {**r, "estimator": name}
                for r in protocol["rows"]
                if not estimator or r["estimator"] == estimator
            ]
            for r in rows:
                # JSON turned the integer class keys into strings.
                r["recall"] = {int(k): v for k, v in r["recall"].items()}
            merged.setdefault(protocol["name"], []).extend(rows)
    order = ["cold-fr-sa", "cold-sa-fr", "cold-loso", "ipa-lobo", "synthetic-real"]
    protocols = [
        {"name": p, "description": descriptions[p], "rows": merged[p]}
        for p in order
        if p in merged
    ]
    print(format_protocol_tables({"protocols": protocols}))


if __name__ == "__main__":
    main()
