"""Accuracy on real maps against the number of synthetic training buildings.

The synthetic-real protocol (no real label: trained on synthetic buildings of
realistic variety, every real map of ../shared/data tested, transductive) for
each number of training buildings, each size in a fresh process for a clean
peak memory. Prints, per size: buildings, training nodes, mean accuracy and
the worst map beside the majority-class rate, the time to make the buildings
and to fit, and the peak resident memory.

Mini-batch Adam on graph neighbourhoods keeps the network's memory per batch
bounded (``--recipe adam``, the default here; ``--recipe adam-lr0.001``
with a tenth of its step); ``--recipe default`` is the full-batch L-BFGS of
make_gvg_pipeline().

``--estimator paper`` (the default here, the figures of 0.2.0) trains the
paper's network; ``--estimator default`` the shipped recipe
(make_gvg_pipeline(): two networks per layer, the room vote with the rooms'
shapes, the doorway rule), the Adam settings applied to both networks.
``--inductive`` keeps the test maps out of training, as the headline
figures of docs/results.md do.

    python benchmarks/bench_training_scale.py [--sizes 10 30 100 300]
        [--recipe adam|adam-lr0.001|default] [--estimator paper|default] [--inductive]
        [--cache-dir DIR] [--json out.json]
"""

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
RECIPES = {
    "default": {},
    "adam": {
        "fuse__estimator__optimizer": "adam",
        "fuse__estimator__batch_size": 512,
        "fuse__estimator__finetune_epochs": 30,
        "fuse__estimator__pretrain_epochs": 5,
    },
}
# The same with a tenth of Adam's default step (0.01): at 100 buildings the
# recipe's layer-2 networks fitted their training rows far better with it
# under the neighbourhood batches before 99072db (benchmarks/adam_layer_fit.py).
RECIPES["adam-lr0.001"] = {**RECIPES["adam"], "fuse__estimator__learning_rate": 0.001}


def _recipe_params(recipe, estimator):
    """The recipe's settings under the estimator's parameter names (the
    default pipeline has two networks per layer, ``ranges`` and ``hand``)."""
    params = RECIPES[recipe]
    if estimator == "paper":
        return dict(params)
    prefix = "fuse__estimator__"
    return {
        f"{prefix}{network}__{key[len(prefix) :]}": value
        for key, value in params.items()
        for network in ("ranges", "hand")
    }


def run_one(n_buildings, recipe, data_dir, cache_dir, seed, estimator, inductive):
    """One size, in this process; returns a dict of figures."""
    import torch

    from sklearn_gvgplace.experiments import (
        load_real_maps,
        make_protocols,
        make_synthetic_training_set,
        protocol_estimators,
        run_protocols,
        summarize_protocols,
    )

    # One torch thread: on a loaded machine OpenMP threads spin at barriers.
    torch.set_num_threads(1)
    maps = load_real_maps(data_dir, random_state=seed)
    start = time.perf_counter()
    kwargs = {} if cache_dir is None else {"cache_dir": cache_dir}
    synthetic = make_synthetic_training_set(
        n_buildings, random_state=seed, n_jobs=2, **kwargs
    )
    make_time = time.perf_counter() - start
    params = {"gvg__n_jobs": 2, **_recipe_params(recipe, estimator)}
    estimators = protocol_estimators([estimator], random_state=seed, params=params)
    start = time.perf_counter()
    results = run_protocols(
        estimators,
        make_protocols(maps, protocols=["synthetic-real"]),
        maps,
        synthetic=synthetic,
        transductive=not inductive,
    )
    fit_time = time.perf_counter() - start
    summary = summarize_protocols(results)["synthetic-real"][estimator]
    return {
        "n_buildings": n_buildings,
        "n_nodes": int(sum(g.n_nodes for g in synthetic)),
        "recipe": recipe,
        "estimator": estimator,
        "inductive": inductive,
        "mean": summary["mean"],
        "worst": summary["worst"],
        "worst_map": summary["worst_map"],
        "majority": summary["majority"],
        "above_majority": summary["above_majority"],
        "n_maps": summary["n_maps"],
        "make_s": make_time,
        "fit_predict_s": fit_time,
        "peak_rss_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20,
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[10, 30, 100, 300])
    parser.add_argument("--recipe", choices=sorted(RECIPES), default="adam")
    parser.add_argument("--estimator", choices=["paper", "default"], default="paper")
    parser.add_argument(
        "--inductive", action="store_true", help="keep the test maps out of training"
    )
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--cache-dir", type=Path, default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one is not None:  # a child process: one size, JSON on stdout
        figures = run_one(
            args.one,
            args.recipe,
            args.data_dir,
            args.cache_dir,
            args.seed,
            args.estimator,
            args.inductive,
        )
        print(json.dumps(figures))
        return
    if not args.data_dir.is_dir():
        raise SystemExit(f"no data folder at {args.data_dir}")
    rows = []
    print(
        "| buildings | nodes | mean % | worst % (map) | majority % | above majority "
        "| make s | fit+predict s | peak RSS GB |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for n in args.sizes:
        command = [sys.executable, __file__, "--one", str(n), "--recipe", args.recipe]
        command += ["--data-dir", str(args.data_dir), "--seed", str(args.seed)]
        command += ["--estimator", args.estimator] + ["--inductive"] * args.inductive
        if args.cache_dir is not None:
            command += ["--cache-dir", str(args.cache_dir)]
        out = subprocess.run(command, capture_output=True, text=True)
        if out.returncode:
            print(out.stderr[-3000:], file=sys.stderr)
            raise SystemExit(f"size {n} failed")
        r = json.loads(out.stdout.strip().splitlines()[-1])
        rows.append(r)
        print(
            f"| {r['n_buildings']} | {r['n_nodes']:,} | {100 * r['mean']:.1f} "
            f"| {100 * r['worst']:.1f} ({r['worst_map']}) | {100 * r['majority']:.1f} "
            f"| {r['above_majority']}/{r['n_maps']} | {r['make_s']:.0f} "
            f"| {r['fit_predict_s']:.0f} | {r['peak_rss_gb']:.2f} |",
            flush=True,
        )
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
