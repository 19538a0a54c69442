"""Reliability diagram and expected calibration error of protocol runs.

Reads the JSON of ``bench_generalization.py`` runs, which store every test
node's class probabilities, and prints, per run and estimator, the expected
calibration error (ECE) over all test nodes with the reliability bins, then
draws the reliability diagram.

- A run made with ``--calibrate K`` holds probabilities calibrated by
  ``MapCalibratedClassifierCV`` (temperature scaling on maps held out of each
  fold's training) and each fold's temperature: the script shows them and
  the network's own probabilities before calibration (recovered exactly:
  ``p ~ p_calibrated ** T``).
- ``--held-out-buildings`` calibrates an uncalibrated run afterwards, one
  building at a time: the temperature that labels a building's nodes is
  fitted on the test nodes of every *other* building (COLD Freiburg,
  Saarbruecken, Intel, Fr52, Fr101; a furnished map counts as its
  building), pooled over the protocols.

Run: ``python benchmarks/plot_calibration.py RUN.json[:ESTIMATOR][@LABEL] ...
[--held-out-buildings] --out docs/_static/calibration.png``
"""

import argparse
import json
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sklearn_gvgplace.calibration import fit_temperature  # noqa: E402
from sklearn_gvgplace.calibration._held_out import _scaled_proba  # noqa: E402
from sklearn_gvgplace.experiments import load_real_maps  # noqa: E402
from sklearn_gvgplace.metrics import reliability_bins  # noqa: E402

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def _building(map_name):
    return map_name.split("/")[0].removesuffix("-furnished")


def _test_nodes(run, estimator, maps):
    """Per test map of a run: building, classes, probabilities, labels, T."""
    temperature = {
        (p["name"], r["fold"]): r["temperature"]
        for p in run["protocols"]
        for r in p["rows"]
        if r["estimator"] == estimator and "temperature" in r
    }
    out = []
    for key, stored in run["probabilities"].items():
        protocol, fold, est, name = key.split("|")
        if est != estimator:
            continue
        labels = maps[name].labels
        classes = np.asarray(stored["classes"])
        keep = np.isin(labels, classes)  # labelled, of a class in training
        proba = np.asarray(stored["proba"])[keep]
        proba /= proba.sum(axis=1, keepdims=True)  # stored rounded
        out.append(
            {
                "building": _building(name),
                "classes": classes,
                "proba": proba,
                "y": labels[keep],
                "temperature": temperature.get((protocol, int(fold))),
            }
        )
    return out


def _summary(nodes, which):
    correct = np.concatenate(
        [n["classes"][n[which].argmax(axis=1)] == n["y"] for n in nodes]
    )
    conf = np.concatenate([n[which].max(axis=1) for n in nodes])
    return reliability_bins(correct, conf)


def _held_out_buildings(nodes):
    for building in sorted({n["building"] for n in nodes}):
        others = [n for n in nodes if n["building"] != building]
        # One temperature for every class, so maps of either label space
        # (three classes each) pool into one fit.
        proba = np.vstack([n["proba"] for n in others])
        y_index = np.concatenate(
            [np.searchsorted(n["classes"], n["y"]) for n in others]
        )
        t = fit_temperature(proba, y_index)
        print(f"   temperature without {building}: {t:.2f}")
        for n in nodes:
            if n["building"] == building:
                n["calibrated"] = _scaled_proba(n["proba"], t)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--held-out-buildings", action="store_true")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    maps = load_real_maps(args.data_dir)
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot([0, 1], [0, 1], "k--", lw=1, label="perfect calibration")
    for spec in args.runs:
        spec, _, shown = spec.partition("@")
        path, _, estimator = spec.partition(":")
        estimator = estimator or "default"
        shown = shown or estimator
        run = json.loads(Path(path).read_text())
        nodes = _test_nodes(run, estimator, maps)
        if not nodes:
            raise SystemExit(f"{path}: no probabilities of {estimator!r}")
        curves = {}
        if all(n["temperature"] is not None for n in nodes):
            for n in nodes:
                n["calibrated"] = n["proba"]
                raw = n["proba"] ** n["temperature"]
                n["proba"] = raw / raw.sum(axis=1, keepdims=True)
            temps = sorted({round(n["temperature"], 2) for n in nodes})
            print(f"{shown} ({Path(path).stem}): fold temperatures {temps}")
            curves = {
                "raw": "proba",
                "calibrated on held-out training maps": "calibrated",
            }
        else:
            curves = {"raw": "proba"}
            if args.held_out_buildings:
                print(f"{shown} ({Path(path).stem}):")
                _held_out_buildings(nodes)
                curves["calibrated on the other buildings"] = "calibrated"
        for title, which in curves.items():
            s = _summary(nodes, which)
            label = f"{shown} {title}: ECE {100 * s['ece']:.1f}%"
            print(f"{label} ({Path(path).stem}), {s['n']} nodes")
            for b in s["bins"]:
                print(
                    f"   confidence {b['confidence']:.2f}: accuracy "
                    f"{b['accuracy']:.2f} ({b['count']} nodes)"
                )
            ax.plot(
                [b["confidence"] for b in s["bins"]],
                [b["accuracy"] for b in s["bins"]],
                "o-" if which == "proba" else "s-",
                label=label,
            )
    ax.set(
        xlabel="confidence (probability of the predicted class)",
        ylabel="accuracy",
        xlim=(0, 1),
        ylim=(0, 1),
        title="Reliability on buildings never seen in training",
    )
    ax.legend(fontsize=6, loc="upper left")
    if args.out:
        fig.savefig(args.out, dpi=110, bbox_inches="tight")
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
