"""Cross-building protocols on the real maps of ../shared/data.

Every test map is scored beside its majority-class and stratified-random
rates. Estimators: the default pipeline, the paper's configuration, SPCoGVG,
SVM (and AdaBoost with --all). Synthetic buildings join every fold's training
data (``--synthetic N``; the synthetic-real protocol trains on them alone).

Run: ``python benchmarks/bench_generalization.py [--protocols cold-fr-sa ...]
[--synthetic 6] [--estimators default paper SPCoGVG SVM] [--json out.json]``
"""

import argparse
import json
import sys
import time
from pathlib import Path

import torch

from sklearn_gvgplace._cli import _versions
from sklearn_gvgplace.datasets import make_buildings
from sklearn_gvgplace.experiments import (
    DEFAULT_N_SYNTHETIC,
    PROTOCOL_NAMES,
    TRAINING_CORRIDOR_WIDTH_RANGE,
    calibration_summary,
    format_protocol_tables,
    load_real_maps,
    make_protocols,
    make_synthetic_training_set,
    protocol_estimators,
    run_protocols,
)

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--protocols", nargs="*", default=list(PROTOCOL_NAMES))
    parser.add_argument("--estimators", nargs="*", default=None)
    parser.add_argument("--synthetic", type=int, default=None)
    parser.add_argument("--variety", default="default")
    parser.add_argument("--scale", type=float, default=1.0)
    parser.add_argument(
        "--doorway-depth",
        type=float,
        default=None,
        help="make_office_building(doorway_depth=): synthetic doorway zone "
        "in metres (default: the wall gaps)",
    )
    parser.add_argument(
        "--furniture-range",
        type=float,
        nargs=2,
        action="append",
        default=None,
        metavar=("LOW", "HIGH"),
        help="make_buildings(furniture_range=): the furnished synthetic "
        "buildings' furniture densities (default: the training recipe's, "
        "experiments.TRAINING_FURNITURE_RANGE, 0.1 to 1; the generator's own "
        "is 0.25 3); "
        "given k times, k sets of buildings (seeds --seed, --seed + 1, ...), "
        "one per range",
    )
    parser.add_argument(
        "--corridor-width-range",
        type=float,
        nargs=2,
        default=None,
        metavar=("LOW", "HIGH"),
        help="make_buildings(corridor_width_range=): half of the synthetic "
        "buildings get corridors this many times as wide as their style's "
        "(default: the recipe's, TRAINING_CORRIDOR_WIDTH_RANGE: 1 2)",
    )
    parser.add_argument(
        "--dead-ends",
        type=float,
        default=None,
        metavar="MEAN",
        help="make_buildings(dead_ends=): narrow dead-end corridors per "
        "synthetic building, on average (default 0: none, as in the recipe)",
    )
    parser.add_argument(
        "--table-legs",
        type=float,
        default=None,
        metavar="P",
        help="make_buildings(table_legs=): the chance that a synthetic "
        "meeting room's table shows as its legs, not as a block (default: "
        "the generator's own, 0.4 for one table and 0.2 for seminar rows, "
        "as in the recipe)",
    )
    parser.add_argument(
        "--large-rooms",
        type=float,
        default=None,
        metavar="MEAN",
        help="make_buildings(large_rooms=): large rooms of class 1 (25-50 m2, "
        "two small rooms joined) per synthetic building, on average (default "
        "0: none, as in the recipe)",
    )
    parser.add_argument(
        "--empty-buildings",
        type=int,
        default=0,
        help="add this many empty synthetic buildings (realistic variety, "
        "furniture 0, the recipe's corridors; seed --seed + 1000, named "
        "'empty-...') to the recipe's (a measurement, not the recipe)",
    )
    parser.add_argument(
        "--exclude-style",
        default=None,
        metavar="STYLE",
        help="draw the recipe's buildings as usual but skip those of this "
        "style, keeping the first --synthetic others of a longer draw of the "
        "same seed (a measurement of the style mix, not the recipe)",
    )
    parser.add_argument(
        "--styles",
        nargs="+",
        default=None,
        metavar="STYLE",
        help="make_buildings(styles=): the styles the synthetic buildings "
        "take (default: the recipe's)",
    )
    parser.add_argument(
        "--stratify",
        action="store_true",
        help="make_buildings(stratify=True): every style once in every block "
        "of len(styles) buildings, half of them wide, their corridor widths "
        "spread over the range",
    )
    parser.add_argument("--params", default="{}", help="JSON set_params")
    parser.add_argument("--inductive", action="store_true")
    parser.add_argument(
        "--real-weight",
        type=float,
        default=1.0,
        help="weight of the labelled real maps' nodes against the synthetic ones' "
        "(sample_weight; default 1: no weights)",
    )
    parser.add_argument(
        "--unlabel-real",
        action="store_true",
        help="the real training maps take part without their labels (ablation: "
        "what the labels of the other real buildings are worth)",
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--network-seed",
        type=int,
        default=None,
        help="random_state of the estimators (default: --seed, which also "
        "seeds the synthetic buildings and the scans' headings)",
    )
    parser.add_argument(
        "--building-seed",
        type=int,
        default=None,
        help="seed of the synthetic buildings' draw (default: --seed); with "
        "--network-seed S --building-seed S and --seed 0, a run is member S "
        "of SyntheticDrawEnsemble(random_state=0) on seed 0's maps",
    )
    parser.add_argument(
        "--n-seeds",
        type=int,
        default=1,
        help="make_gvg_pipeline(n_seeds=): networks of each kind from seeds "
        "s, s + 1, ..., s the network seed (the pipelines built on it)",
    )
    parser.add_argument(
        "--n-draws",
        type=int,
        default=3,
        help="draws of buildings of the 'draws' estimator (a "
        "SyntheticDrawEnsemble, which draws its own buildings)",
    )
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--n-jobs", type=int, default=None, help="parallel fits")
    parser.add_argument(
        "--calibrate",
        type=int,
        default=None,
        metavar="K",
        help="calibrate on K folds of held-out training maps",
    )
    args = parser.parse_args(argv)
    if not args.data_dir.is_dir():
        raise SystemExit(f"no data folder at {args.data_dir}")
    torch.set_num_threads(1)
    start = time.perf_counter()
    maps = load_real_maps(args.data_dir, random_state=args.seed)
    variety = None if args.variety == "none" else args.variety
    synthetic = []
    building_seed = args.seed if args.building_seed is None else args.building_seed
    n_drawn = args.synthetic
    if args.exclude_style and len(args.furniture_range or [None]) > 1:
        raise SystemExit("--exclude-style takes one --furniture-range at most")
    if args.exclude_style:
        # Same seed, a longer draw: its first buildings are those of the
        # recipe's draw, so the ones kept are the recipe's minus that style,
        # topped up with the next ones of the same draw.
        n_kept = DEFAULT_N_SYNTHETIC if args.synthetic is None else args.synthetic
        n_drawn = 3 * n_kept
    for j, furniture in enumerate(args.furniture_range or [None]):
        synthetic += make_synthetic_training_set(
            n_drawn,
            variety=variety,
            scale=args.scale,
            random_state=building_seed + j,
            doorway_depth=args.doorway_depth,
            **({} if args.styles is None else {"styles": args.styles}),
            **({"stratify": True} if args.stratify else {}),
            **({} if furniture is None else {"furniture_range": tuple(furniture)}),
            **(
                {}
                if args.corridor_width_range is None
                else {"corridor_width_range": tuple(args.corridor_width_range)}
            ),
            **({} if args.dead_ends is None else {"dead_ends": args.dead_ends}),
            **({} if args.table_legs is None else {"table_legs": args.table_legs}),
            **({} if args.large_rooms is None else {"large_rooms": args.large_rooms}),
        )
    if args.exclude_style:
        kept = [g for g in synthetic if not g.name.endswith("-" + args.exclude_style)]
        if len(kept) < n_kept:
            raise SystemExit(f"fewer than {n_kept} buildings not {args.exclude_style}")
        synthetic = kept[:n_kept]
    print("buildings:", [g.name for g in synthetic], file=sys.stderr)
    if args.empty_buildings:
        empty = make_buildings(
            args.empty_buildings,
            variety="realistic",
            scale=args.scale,
            furniture_range=(0.0, 0.0),
            corridor_width_range=TRAINING_CORRIDOR_WIDTH_RANGE,
            random_state=args.seed + 1000,
        )
        for g in empty:
            g.name = "empty-" + g.name
        synthetic += empty
    print(
        f"loaded {len(maps)} real maps and {len(synthetic)} synthetic buildings "
        f"in {time.perf_counter() - start:.1f} s",
        file=sys.stderr,
    )
    estimators = protocol_estimators(
        args.estimators,
        random_state=args.seed if args.network_seed is None else args.network_seed,
        params=json.loads(args.params),
        calibrate_cv=args.calibrate,
        n_seeds=args.n_seeds,
        n_draws=args.n_draws,
    )
    print(f"estimators: {estimators}", file=sys.stderr)
    protocols = make_protocols(
        maps, protocols=args.protocols, real_labels=not args.unlabel_real
    )
    results = run_protocols(
        estimators,
        protocols,
        maps,
        synthetic=synthetic,
        transductive=not args.inductive,
        progress=True,
        n_jobs=args.n_jobs,
        real_map_weight=args.real_weight,
    )
    print(format_protocol_tables(results))
    for name in estimators:
        if "confidences" in results:
            s = calibration_summary(results, name, maps)
            print(
                f"{name}: expected calibration error {100 * s['ece']:.1f}% over "
                f"{s['n']} test nodes"
            )
    print(f"wall time {time.perf_counter() - start:.1f} s")
    if args.json:
        # Which machine: the same seeds give other networks on another CPU.
        results["machine"] = _versions()
        args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
