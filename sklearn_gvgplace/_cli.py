"""The ``gvgplace`` command line: demo, experiment, classify and building."""

import argparse
import hashlib
import io
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from .utils._files import atomic_write_bytes as _atomic_write_bytes

__all__ = ["main"]

QUICK_CLASSIFIER = dict(pretrain_epochs=3, finetune_epochs=10)


def _classifier_params(args):
    """Classifier settings of a run: the quick epochs, and torch's thread count.

    One torch thread per fit is the default: on a small shared machine torch's
    intra-op thread pool made a fit 10x slower (5 s against 60 s, measured on 2
    cores with another process running).
    """
    params = dict(QUICK_CLASSIFIER) if getattr(args, "quick", False) else {}
    params["torch_num_threads"] = args.torch_threads
    return params


# ---------------------------------------------------------------- output files
def _write_text(path, text):
    return _atomic_write_bytes(path, text.encode("utf-8"))


def _write_figure(path, fig):
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
    return _atomic_write_bytes(path, buffer.getvalue())


def _start(args):
    """The command's start time and its empty (or --force) output folder."""
    return time.perf_counter(), _prepare_out(args.out, args.force)


def _prepare_out(out, force):
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise SystemExit(f"gvgplace: --out {out} exists and is not a folder.")
    if out.exists() and any(out.iterdir()) and not force:
        raise SystemExit(
            f"gvgplace: --out {out} exists and is not empty; choose another folder "
            "or pass --force to overwrite its files."
        )
    out.mkdir(parents=True, exist_ok=True)
    return out


def _log(args, message):
    if not args.quiet:
        print(message, file=sys.stderr, flush=True)


def _versions():
    """The libraries a saved model records, and the machine a run ran on."""
    import torch

    from . import __version__
    from .persistence._api import _library_versions

    return {
        "sklearn_gvgplace": __version__,
        **_library_versions(),
        "platform": platform.platform(),
        # Networks trained with the same seeds differ between CPUs (the
        # kernels torch picks differ), so runs say which CPU they ran on.
        "cpu": _cpu_model(),
        "torch_cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "torch_threads": torch.get_num_threads(),
    }


def _cpu_model():
    """The CPU's name, family/model/stepping and a digest of its flags."""
    fields = {}
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                key, _, value = line.partition(":")
                key = key.strip()
                if not key:  # the first processor's block ends here
                    break
                fields[key] = value.strip()
    except OSError:
        pass
    if "model name" not in fields:
        return platform.processor() or platform.machine()
    flags = hashlib.sha1(fields.get("flags", "").encode()).hexdigest()[:8]
    return (
        f"{fields['model name']} (family {fields.get('cpu family', '?')} model "
        f"{fields.get('model', '?')} stepping {fields.get('stepping', '?')}, "
        f"flags {flags})"
    )


def _json_ready(value):
    if isinstance(value, dict):
        return {str(k): _json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_ready(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def _write_results(args, out, results, graphs, parameters, started):
    from .experiments import format_tables, save_figures

    tables = format_tables(results)
    figures = save_figures(results, graphs, out, write=_write_figure)
    layered = results.pop("layered")
    record = {
        "parameters": parameters,
        "versions": _versions(),
        "layer_sizes": [layer.n_nodes for layer in layered.layers],
        "wall_time_s": time.perf_counter() - started,
        "figures": figures,
        **results,
    }
    _write_text(out / "results.json", json.dumps(_json_ready(record), indent=1))
    header = (
        f"# {parameters['title']}\n\nMaps: "
        + ", ".join(f"{g.name} ({g.n_nodes} nodes)" for g in graphs)
        + f"\n\nNodes per layer (all maps): {record['layer_sizes']}\n\n"
        f"Wall time: {record['wall_time_s']:.1f} s\n\n"
    )
    _write_text(out / "results.md", header + tables)
    print(tables)
    _log(args, f"wrote results.json, results.md and {len(figures)} figures to {out}")
    return record


def _run_paper_protocol(args, graphs, train_maps, classifier):
    """The paper's protocol with the command line's settings (demo, experiment)."""
    from .experiments import run_paper_protocol

    return run_paper_protocol(
        graphs,
        train_maps=train_maps,
        n_layers=args.n_layers,
        classifier_params=classifier,
        random_state=args.seed,
        n_jobs=args.n_jobs,
        progress=not args.quiet,
    )


# -------------------------------------------------------------------- commands
def _cmd_demo(args):
    from .datasets import make_buildings

    started, out = _start(args)
    n_buildings = 4 if args.quick else 6
    scale = 0.4 if args.quick else 1.0
    _log(args, f"building {n_buildings} synthetic offices (scale {scale})...")
    graphs = make_buildings(
        n_buildings=n_buildings, scale=scale, random_state=args.seed
    )
    classifier = _classifier_params(args)
    parameters = {
        "title": "gvgplace demo: the paper's protocol on synthetic buildings",
        "quick": args.quick,
        "seed": args.seed,
        "n_buildings": n_buildings,
        "scale": scale,
        "n_layers": args.n_layers,
        "lambdas": [0.0, 1.0],
        "train_maps": [0, 1],
        "classifier": classifier,
    }
    results = _run_paper_protocol(args, graphs, (0, 1), classifier)
    _write_results(args, out, results, graphs, parameters, started)
    return 0


def _cmd_experiment(args):
    from .datasets import load_cold_sequences, load_labeled_grid, paper_train_maps

    started, out = _start(args)
    data_dir = Path(args.data_dir)
    if args.dataset == "cold":
        graphs = load_cold_sequences(data_dir, graph=args.graph, random_state=args.seed)
        other_maps = [[g.name] for g in graphs[:2]]
    else:
        files = sorted(data_dir.glob("*.png"))
        if not files:
            raise SystemExit(f"gvgplace: no labelled PNG maps in {data_dir}.")
        graphs = [
            load_labeled_grid(f, classes=args.classes, random_state=args.seed)
            for f in files
        ]
        other_maps = [[graphs[0].name]]
    try:
        train_maps = paper_train_maps(
            [g.name for g in graphs], "cold" if args.dataset == "cold" else "ipa"
        )
    except ValueError as exc:
        # Other maps than the paper's: train on the first ones, and say so.
        _log(args, f"{exc} Training on {other_maps} instead.")
        train_maps = other_maps
    _log(args, "maps: " + ", ".join(f"{g.name} ({g.n_nodes})" for g in graphs))
    classifier = _classifier_params(args)
    results = _run_paper_protocol(args, graphs, train_maps, classifier)
    parameters = {
        "title": f"gvgplace experiment on {args.dataset} ({data_dir})",
        "dataset": args.dataset,
        "seed": args.seed,
        "n_layers": args.n_layers,
        "train_maps": train_maps,
        "classifier": classifier,
    }
    _write_results(args, out, results, graphs, parameters, started)
    return 0


def _cmd_benchmark(args):
    from . import experiments as ex

    if args.n_draws < 1:
        raise SystemExit(f"gvgplace: --n-draws must be >= 1, got {args.n_draws}.")
    started, out = _start(args)
    data_dir = Path(args.data_dir)
    if not data_dir.is_dir():
        raise SystemExit(f"gvgplace: --data-dir {data_dir} is not a folder.")
    maps = ex.load_real_maps(data_dir, random_state=args.seed)
    if not maps:
        raise SystemExit(
            f"gvgplace: no COLD or ipa map under {data_dir} (expected cold/ and ipa/)."
        )
    protocols = ex.make_protocols(
        maps,
        protocols=args.protocols or ex.PROTOCOL_NAMES,
        real_labels=not args.unlabel_real,
    )
    n_synthetic = 2 if args.quick and args.synthetic is None else args.synthetic
    synthetic = ex.make_synthetic_training_set(n_synthetic, random_state=args.seed)
    _log(
        args,
        f"{len(maps)} real maps, {len(synthetic)} synthetic buildings; protocols: "
        + ", ".join(p.name for p in protocols),
    )
    estimators = ex.protocol_estimators(
        args.estimators,
        random_state=args.seed,
        calibrate_cv=args.calibrate,
        n_draws=args.n_draws,
    )
    results = ex.run_protocols(
        estimators,
        protocols,
        maps,
        synthetic=synthetic,
        transductive=not args.inductive,
        progress=not args.quiet,
        n_jobs=args.n_jobs,
    )
    tables = ex.format_protocol_tables(results)
    calibration = {
        name: ex.calibration_summary(results, name, maps)
        for name in estimators
        if any(k.split("|")[2] == name for k in results.get("confidences", {}))
    }
    for name, summary in calibration.items():
        tables += (
            f"\n{name}: expected calibration error {100 * summary['ece']:.1f} % "
            f"over {summary['n']} test nodes\n"
        )
    figures = ex.save_worst_map_figures(results, maps, out, write=_write_figure)
    record = {
        "parameters": {
            "data_dir": str(data_dir),
            "protocols": [p.name for p in protocols],
            "estimators": list(estimators),
            "n_synthetic": len(synthetic),
            "transductive": not args.inductive,
            "real_labels": not args.unlabel_real,
            "calibrate": args.calibrate,
            "n_draws": args.n_draws,
            "seed": args.seed,
        },
        "calibration": calibration,
        "versions": _versions(),
        "summary": ex.summarize_protocols(results),
        "wall_time_s": time.perf_counter() - started,
        "figures": figures,
        **results,
    }
    _write_text(out / "results.json", json.dumps(_json_ready(record), indent=1))
    _write_text(out / "results.md", "# gvgplace benchmark\n\n" + tables)
    print(tables)
    _log(args, f"wrote results.json, results.md and {len(figures)} figures to {out}")
    return 0


def _load_user_map(args):
    from .datasets import load_cold, read_ros_map
    from .gvg import extract_gvg
    from .raycast import simulate_scans

    path = Path(args.map)
    if path.is_dir():
        return load_cold(path, graph=args.graph, random_state=args.seed)
    if path.suffix.lower() in (".yaml", ".yml"):
        ros = read_ros_map(path)
        # ROS maps are often all called map.yaml: name them by their folder.
        name = (
            path.parent.name if path.stem == "map" and path.parent.name else path.stem
        )
        graph = extract_gvg(ros.grid, name=name)
        return simulate_scans(graph, random_state=args.seed)
    raise SystemExit(
        f"gvgplace: {path} is neither a ROS map YAML nor a COLD sequence folder."
    )


class _Steps:
    """One progress bar over the steps of a command, each step timed."""

    def __init__(self, args, names):
        from tqdm.auto import tqdm

        self._bar = tqdm(
            total=len(names), desc="gvgplace", disable=args.quiet, leave=False
        )
        self.times = {}

    def run(self, name, func, *a, **kw):
        self._bar.set_description(name)
        start = time.perf_counter()
        result = func(*a, **kw)
        self.times[name] = time.perf_counter() - start
        self._bar.update()
        return result

    def close(self):
        self._bar.close()


def _places_yaml(user, labels, confidence, names, frame_id="map"):
    """The labelled places as YAML a navigation stack can read (metres, map frame)."""
    import yaml

    neighbours = [[] for _ in range(user.n_nodes)]
    for a, b in user.edges.tolist():
        neighbours[a].append(b)
        neighbours[b].append(a)
    places = [
        {
            "id": i,
            "x": round(float(x), 3),
            "y": round(float(y), 3),
            "label": int(lab),
            "class": names.get(int(lab), ""),
            "confidence": round(float(c), 4),
            "neighbors": sorted(neighbours[i]),
        }
        for i, ((x, y), lab, c) in enumerate(zip(user.positions, labels, confidence))
    ]
    doc = {
        "frame_id": frame_id,
        "map": user.name,
        "classes": {int(k): v for k, v in names.items()},
        "places": places,
    }
    return yaml.safe_dump(doc, sort_keys=False)


def _cmd_classify(args):
    from ._graph import PAPER_CLASS_NAMES, NodeTable

    started, out = _start(args)
    steps = _Steps(args, ["map", "model", "labels", "files"])
    user = steps.run("GVG and scans", _load_user_map, args)
    user = user.with_labels(np.full(user.n_nodes, -1))
    _log(args, f"{user.name}: {user.n_nodes} nodes, {user.n_edges} edges")
    from .persistence import load_model

    try:
        if args.model:
            model = steps.run("loading the model", load_model, args.model)
        else:
            from .pretrained import load_pretrained

            model = steps.run("loading the pretrained model", load_pretrained)
    except (OSError, ValueError) as exc:
        raise SystemExit(f"gvgplace: cannot load the model: {exc}") from None
    X = NodeTable.from_graphs([user])
    if args.adapt:
        from .pretrained import adapt_to_map

        _log(args, "adapting the model to the map (transductive refit, minutes)...")
        (labels,), model = steps.run(
            "adapting", adapt_to_map, model, [user], random_state=args.seed
        )
        proba = model.predict_proba(X)
    else:
        proba = steps.run("labelling", model.predict_proba, X)
        labels = model.classes_[np.argmax(proba, axis=1)]
    confidence = proba.max(axis=1)
    if args.save_model:
        from .persistence import save_model

        save_model(model, args.save_model)
    names = dict(PAPER_CLASS_NAMES)
    names.update({int(k): v for k, v in user.class_names.items()})
    lines = ["node,x,y,label,class,confidence"] + [
        f"{i},{x:.3f},{y:.3f},{lab},{names.get(int(lab), '')},{c:.4f}"
        for i, ((x, y), lab, c) in enumerate(zip(user.positions, labels, confidence))
    ]

    def write_files():
        _write_text(out / "labels.csv", "\n".join(lines) + "\n")
        _write_text(out / "places.yaml", _places_yaml(user, labels, confidence, names))
        import matplotlib

        from .plotting import plot_place_graph

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(9, 7))
        plot_place_graph(
            user, ax, labels=labels, title=f"{user.name}: predicted places"
        )
        _write_figure(out / "labels.png", fig)
        plt.close(fig)

    steps.run("writing", write_files)
    steps.close()
    counts = dict(zip(*np.unique(labels, return_counts=True)))
    print(
        f"{user.name}: "
        + ", ".join(
            f"class {k} ({names.get(int(k), '')}): {v}" for k, v in counts.items()
        )
        + f"; {time.perf_counter() - started:.1f} s"
    )
    _log(
        args,
        f"wrote labels.csv, places.yaml and labels.png to {out} ("
        + ", ".join(f"{k} {v:.1f} s" for k, v in steps.times.items())
        + ")",
    )
    return 0


def _cmd_building(args):
    import matplotlib

    from .datasets import make_office_building
    from .plotting import plot_place_graph

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    start = time.perf_counter()
    g = make_office_building(style=args.style, scale=args.scale, random_state=args.seed)
    fig, axes = plt.subplots(1, 2, figsize=(14, 6), width_ratios=[2, 1])
    plot_place_graph(g, axes[0], node_size=6)
    from .plotting import plot_scan

    node = int(np.argmax(g.degree()))
    plot_scan(g, node, axes[1])
    out = Path(args.out)
    if out.exists() and not args.force:
        raise SystemExit(f"gvgplace: {out} exists; pass --force to overwrite it.")
    out.parent.mkdir(parents=True, exist_ok=True)
    _write_figure(out, fig)
    counts = g.class_counts()
    print(
        f"{g.name}: {g.n_nodes} GVG nodes, {g.n_edges} edges, classes {counts}; "
        f"{time.perf_counter() - start:.1f} s; wrote {out}"
    )
    return 0


def _parser():
    parser = argparse.ArgumentParser(
        prog="gvgplace",
        description="Place classification on generalized Voronoi graphs "
        "(Liao et al. 2016).",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    def common(p, out_default):
        p.add_argument("--out", default=out_default, help="output folder")
        p.add_argument("--force", action="store_true", help="overwrite --out")
        p.add_argument("--seed", type=int, default=0, help="random seed")
        p.add_argument("--quiet", action="store_true", help="no progress output")
        p.add_argument("--n-jobs", type=int, default=2, help="parallel maps")
        p.add_argument("--n-layers", type=int, default=3, help="GVG layers")
        p.add_argument(
            "--torch-threads",
            type=int,
            default=1,
            help="torch threads per classifier fit (default 1: fastest here)",
        )

    demo = sub.add_parser(
        "demo", help="the paper's experiment on the built-in synthetic buildings"
    )
    common(demo, "gvgplace-demo")
    demo.add_argument("--quick", action="store_true", help="small and fast (< 60 s)")
    demo.set_defaults(func=_cmd_demo)

    exp = sub.add_parser("experiment", help="the paper's tables on real data")
    common(exp, "gvgplace-experiment")
    exp.add_argument("--dataset", choices=["cold", "labelled-grid"], required=True)
    exp.add_argument("--data-dir", required=True, help="COLD root or IPA map folder")
    exp.add_argument(
        "--graph",
        choices=["topomap", "gvg"],
        default="topomap",
        help="COLD: the recorded place graph or the GVG of the map",
    )
    exp.add_argument(
        "--classes",
        choices=["mozos", "paper"],
        default="mozos",
        help="labelled grids: room/corridor/doorway or the paper's",
    )
    exp.add_argument("--quick", action="store_true", help="fewer epochs")
    exp.set_defaults(func=_cmd_experiment)

    bench = sub.add_parser(
        "benchmark",
        help="cross-building protocols on the real maps, with trivial baselines",
    )
    common(bench, "gvgplace-benchmark")
    bench.add_argument(
        "--data-dir", required=True, help="folder with cold/ and ipa/ (shared/data)"
    )
    bench.add_argument(
        "--protocols", nargs="*", default=None, help="subset of the protocols"
    )
    bench.add_argument(
        "--estimators",
        nargs="*",
        default=None,
        help="among default, paper, ensemble, self-training, draws, SPCoGVG, "
        "SVM, AdaBoost",
    )
    bench.add_argument(
        "--n-draws",
        type=int,
        default=3,
        help="draws of synthetic buildings of the 'draws' estimator (a "
        "SyntheticDrawEnsemble: it draws its own, --synthetic does not change it)",
    )
    bench.add_argument(
        "--synthetic",
        type=int,
        default=None,
        help="synthetic buildings added to training (default: the recipe's)",
    )
    bench.add_argument(
        "--inductive",
        action="store_true",
        help="keep the test maps out of training (default: unlabelled in it)",
    )
    bench.add_argument(
        "--unlabel-real",
        action="store_true",
        help="the real training maps take part without their labels, only the "
        "synthetic buildings are labelled (the shipped model's recipe)",
    )
    bench.add_argument(
        "--calibrate",
        type=int,
        default=None,
        metavar="K",
        help="calibrate predict_proba on K folds of held-out training maps",
    )
    bench.add_argument("--quick", action="store_true", help="2 synthetic buildings")
    bench.set_defaults(func=_cmd_benchmark)

    cls = sub.add_parser("classify", help="label the places of your own map")
    common(cls, "gvgplace-classify")
    cls.add_argument("map", help="a ROS map YAML or a COLD sequence folder")
    cls.add_argument(
        "--model",
        help="a fitted model saved by sklearn_gvgplace.save_model (pickles are "
        "refused: loading one can run any code)",
    )
    cls.add_argument(
        "--save-model",
        help="save the freshly trained model here (safetensors, no pickle)",
    )
    cls.add_argument("--graph", choices=["topomap", "gvg"], default="gvg")
    cls.add_argument(
        "--adapt",
        action="store_true",
        help="refit transductively with the map unlabelled in training (minutes)",
    )
    cls.set_defaults(func=_cmd_classify)

    bld = sub.add_parser(
        "building", help="one synthetic building with its labelled GVG, as a PNG"
    )
    bld.add_argument(
        "--style", default=None, choices=["corridor", "loop", "L", "T", "open_lab"]
    )
    bld.add_argument("--scale", type=float, default=1.0)
    bld.add_argument("--seed", type=int, default=0)
    bld.add_argument("--out", default="building.png")
    bld.add_argument("--force", action="store_true")
    bld.set_defaults(func=_cmd_building)
    return parser


def main(argv=None):
    """Entry point of the ``gvgplace`` console script."""
    args = _parser().parse_args(argv)
    if getattr(args, "quiet", False):
        os.environ.setdefault("TQDM_DISABLE", "1")
    return args.func(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
