"""Reliability diagram and expected calibration error of protocol runs.

Reads the JSON of ``bench_generalization.py`` runs (they store each test
node's confidence, the probability of its predicted class), prints the ECE of
each estimator and draws the reliability diagram.

Run: ``python benchmarks/plot_calibration.py RUN.json [RUN2.json ...]
--out docs/_static/calibration.png``
"""

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sklearn_gvgplace.experiments import calibration_summary, load_real_maps  # noqa: E402

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    maps = load_real_maps(args.data_dir)
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot([0, 1], [0, 1], "k--", lw=1, label="perfect calibration")
    for path in args.runs:
        results = json.loads(path.read_text())
        names = {k.split("|")[2] for k in results.get("confidences", {})}
        for name in sorted(names):
            s = calibration_summary(results, name, maps)
            label = f"{name} ({path.stem}): ECE {100 * s['ece']:.1f}%"
            print(f"{label}, {s['n']} nodes")
            for b in s["bins"]:
                print(
                    f"   confidence {b['confidence']:.2f}: accuracy "
                    f"{b['accuracy']:.2f} ({b['count']} nodes)"
                )
            xs = [b["confidence"] for b in s["bins"]]
            ys = [b["accuracy"] for b in s["bins"]]
            ax.plot(xs, ys, "o-", label=label)
    ax.set(
        xlabel="confidence (probability of the predicted class)",
        ylabel="accuracy",
        xlim=(0, 1),
        ylim=(0, 1),
        title="Reliability on the test maps",
    )
    ax.legend(fontsize=7, loc="upper left")
    if args.out:
        fig.savefig(args.out, dpi=110, bbox_inches="tight")
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
