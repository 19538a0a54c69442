"""Draw each protocol's worst test map, errors circled, from a stored run.

``bench_generalization.py --json RUN.json`` keeps every test map's
predictions; this script reloads the real maps (the same ``--seed``, which
seeds the COLD scans' headings) and writes ``worst-<protocol>.png`` with
:func:`sklearn_gvgplace.experiments.save_worst_map_figures`, as
``gvgplace benchmark`` does at the end of its run:

    python benchmarks/worst_map_figures.py RUN.json --out docs/_static
"""

import argparse
import json
from pathlib import Path

from sklearn_gvgplace.experiments import load_real_maps, save_worst_map_figures

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a bench_generalization.py --json")
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--seed", type=int, default=0, help="the run's --seed")
    parser.add_argument("--estimator", default=None, help="default: the first")
    parser.add_argument(
        "--show-grid", action="store_true", help="draw the occupancy grid too"
    )
    args = parser.parse_args(argv)
    results = json.loads(args.run.read_text())
    if "predictions" not in results:
        raise SystemExit(f"{args.run}: no 'predictions' (not a stored run?)")
    maps = load_real_maps(args.data_dir, random_state=args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    names = save_worst_map_figures(
        results,
        maps,
        args.out,
        estimator=args.estimator,
        show_grid=args.show_grid,
    )
    for name in names:
        print(args.out / name)


if __name__ == "__main__":
    main()
