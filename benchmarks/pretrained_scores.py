"""Write the protocol scores of the pretrained recipe beside the shipped model.

Takes ``bench_generalization.py`` JSON files of the default recipe (``NAME=FILE:
ESTIMATOR[:PROTOCOL,...]``, as ``combine_generalization.py``, optionally with
the protocols to take from that file) and writes, per name and
protocol, the mean and worst-map accuracy, the balanced accuracy and the mean
majority-class rate into ``sklearn_gvgplace/pretrained/_data/
gvgplace-default.scores.json``, which :func:`pretrained_report` returns under
``"protocols"``.

Run: ``python benchmarks/pretrained_scores.py "inductive=ind.json:default"
"transductive=d2.json:paper:cold-fr-sa,ipa-lobo" ...``; a protocol given by
two files is an error.
"""

import json
import sys
from pathlib import Path

from sklearn_gvgplace.experiments import summarize_protocols

OUT = (
    Path(__file__).resolve().parents[1]
    / "sklearn_gvgplace"
    / "pretrained"
    / "_data"
    / "gvgplace-default.scores.json"
)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if not argv or any(a in ("-h", "--help") for a in argv):
        # Without runs the shipped scores would be overwritten with nothing.
        raise SystemExit(__doc__)
    bad = [a for a in argv if "=" not in a or ":" not in a.partition("=")[2]]
    if bad:
        raise SystemExit(f"expected NAME=FILE:ESTIMATOR[:PROTOCOL,...], got {bad[0]!r}")
    scores = {}
    for arg in argv:
        name, _, source = arg.partition("=")
        path, _, rest = source.partition(":")
        estimator, _, wanted = rest.partition(":")
        wanted = set(wanted.split(",")) if wanted else None
        results = json.loads(Path(path).read_text())
        summary = summarize_protocols(results)
        for protocol, per in summary.items():
            if estimator in per and (wanted is None or protocol in wanted):
                if protocol in scores.get(name, {}):
                    raise SystemExit(f"{name}: {protocol} given twice ({path})")
                scores.setdefault(name, {})[protocol] = {
                    k: round(v, 4) if isinstance(v, float) else v
                    for k, v in per[estimator].items()
                }
    OUT.write_text(json.dumps(scores, indent=1, sort_keys=True) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
