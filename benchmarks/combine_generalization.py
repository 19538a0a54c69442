"""Merge the JSON files of several ``bench_generalization.py`` runs into one table.

Each argument is ``NAME=FILE[:ESTIMATOR]``: the rows of ESTIMATOR (default:
the file's only estimator) in FILE are shown under NAME. Protocols missing
from a file are left blank for that column.

Run: ``python benchmarks/combine_generalization.py "default=d.json"
"SPCoGVG=b.json:SPCoGVG" ... > tables.md``; ``--summary`` prints one line
per NAME instead: mean accuracy (worst map) per protocol, with the mean
majority-class rate as the first line. Files written on different
machines (their ``"machine"`` record, absent in older files) are named on
stderr: the same seeds train other networks on another CPU.
"""

import json
import sys

from sklearn_gvgplace.experiments import format_protocol_tables, summarize_protocols

ORDER = ["cold-fr-sa", "cold-sa-fr", "cold-loso", "ipa-lobo", "synthetic-real"]


def summary_table(protocols, names):
    summary = summarize_protocols({"protocols": protocols})
    present = [p for p in ORDER if p in summary]
    lines = [
        "| Recipe | " + " | ".join(present) + " |",
        "|:---|" + "---:|" * len(present),
    ]
    first = {p: next(iter(summary[p].values())) for p in present}
    lines.append(
        "| majority-class rate | "
        + " | ".join(f"{100 * first[p]['majority']:.1f}" for p in present)
        + " |"
    )
    for name in names:
        cells = []
        for p in present:
            s = summary[p].get(name)
            cells.append(
                ""
                if s is None
                else f"{100 * s['mean']:.1f} ({100 * s['worst']:.1f}; "
                f"{s['above_majority']}/{s['n_maps']})"
            )
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    summary = "--summary" in argv
    argv = [a for a in argv if a != "--summary"]
    names = []
    merged = {}
    descriptions = {}
    machines = {}
    for arg in argv:
        name, _, source = arg.partition("=")
        names.append(name)
        path, _, estimator = source.partition(":")
        with open(path) as fh:
            results = json.load(fh)
        machine = results.get("machine", {})
        machines[path] = (
            machine.get("cpu", "unrecorded"),
            machine.get("torch_cpu_capability", "unrecorded"),
        )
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
    protocols = [
        {"name": p, "description": descriptions[p], "rows": merged[p]}
        for p in ORDER
        if p in merged
    ]
    if len(set(machines.values())) > 1:
        # The same seeds train other networks on another CPU: a difference
        # between these files is partly the machines'.
        print("note: the runs come from different machines:", file=sys.stderr)
        for path, (cpu, capability) in machines.items():
            print(f"  {path}: {cpu}, {capability}", file=sys.stderr)
    if summary:
        print(summary_table(protocols, list(dict.fromkeys(names))))
    else:
        print(format_protocol_tables({"protocols": protocols}))


if __name__ == "__main__":
    main()
