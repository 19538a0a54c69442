"""Whether two stored ``bench_generalization.py`` runs have the same layers.

Two recipes that differ only after the layers (the room vote, its voices)
must give the same per-layer probabilities (the ``"<estimator> L<k>"``
entries of the runs' ``probabilities``) when both ran on one machine with
the same seeds: the same networks, bit for bit. Equal layers are what
makes a comparison of the two runs a comparison of the recipes and not of
two machines. Prints how many layer-and-map entries the runs share and
how many of them are equal.

Run: ``python benchmarks/same_layers.py A.json B.json``
"""

import json
import sys


def layer_entries(path):
    with open(path) as fh:
        stored = json.load(fh)["probabilities"]
    # Keys are protocol|fold|estimator|map; the layers' estimators end in " L<k>".
    return {
        key: value
        for key, value in stored.items()
        if key.split("|")[2].rsplit(" ", 1)[-1].startswith("L")
    }


def main(argv):
    if len(argv) != 2:
        raise SystemExit(__doc__)
    a, b = (layer_entries(path) for path in argv)
    shared = sorted(set(a) & set(b))
    equal = sum(a[key] == b[key] for key in shared)
    print(
        f"{len(shared)} layer-and-map entries in both runs ({len(a)} and {len(b)} "
        f"in each), {equal} equal bit for bit"
    )
    for key in shared:
        if a[key] != b[key]:
            print(f"  differs: {key}")


if __name__ == "__main__":
    main(sys.argv[1:])
