"""How long the scans of each map are: real maps against the synthetic training set.

Prints, for the 13 real maps of ../shared/data and for the default synthetic
training buildings (``make_synthetic_training_set``), the map's typical range
(the median over its nodes of their scan's median return, what
``MultiLayerGVGTransformer(map_scale=)`` scales to) and the same median per
class. ``--furniture-range LOW HIGH`` makes the synthetic buildings with
another furniture range of the realistic variety; ``--sweep`` prints one
building (``make_office_building(random_state=3)``) at furniture 0, 0.5, 1.5
and 3. It also prints the furniture density each synthetic building was
drawn with (0: an empty building).

Run: ``python benchmarks/scan_scale_stats.py [--furniture-range 0.1 1.0] [--sweep]``
"""

import argparse
from pathlib import Path

import numpy as np
from bench_dask_worker import building_jobs

from sklearn_gvgplace import MultiLayerGVGTransformer
from sklearn_gvgplace.datasets import make_office_building
from sklearn_gvgplace.experiments import (
    DEFAULT_N_SYNTHETIC,
    DEFAULT_VARIETY,
    TRAINING_CORRIDOR_WIDTH_RANGE,
    TRAINING_FURNITURE_RANGE,
    load_real_maps,
    make_synthetic_training_set,
)
from sklearn_gvgplace.multilayer._transformer import _median_returns

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def typical_range(graph):
    """The median over the map's nodes of their scan's median return (m)."""
    return 1.0 / MultiLayerGVGTransformer(map_scale=1.0)._map_scale_factor(graph)


def per_class_medians(graph, max_range=30.0):
    medians = _median_returns(graph.scans, max_range)
    labels = np.asarray(graph.labels)
    return {
        int(c): float(np.nanmedian(medians[labels == c]))
        for c in np.unique(labels[labels > 0])
    }


def line(name, graph):
    cells = " ".join(f"class {c} {m:.2f}" for c, m in per_class_medians(graph).items())
    typical = typical_range(graph)
    return f"{name:24s} {graph.n_nodes:6d} nodes  typical {typical:.2f} m  ({cells})"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--furniture-range", type=float, nargs=2, default=None)
    parser.add_argument("--sweep", action="store_true")
    args = parser.parse_args(argv)
    if args.sweep:
        for furniture in (0.0, 0.5, 1.5, 3.0):
            graph = make_office_building(furniture=furniture, random_state=3)
            print(line(f"furniture {furniture}", graph))
    kwargs = {}
    if args.furniture_range is not None:
        kwargs["furniture_range"] = tuple(args.furniture_range)
    real = load_real_maps(args.data_dir)
    synthetic = make_synthetic_training_set(**kwargs)
    print("median return per map and per class, in metres")
    for name, graph in real.items():
        print(line(name, graph))
    plan = building_jobs(
        DEFAULT_N_SYNTHETIC,
        variety=DEFAULT_VARIETY,
        furniture_range=kwargs.get("furniture_range", TRAINING_FURNITURE_RANGE),
        corridor_width_range=TRAINING_CORRIDOR_WIDTH_RANGE,
    )
    for graph, (style, params) in zip(synthetic, plan, strict=True):
        # The plan is the recipe's only if it draws the same buildings.
        assert graph.name.endswith(style), (graph.name, style)
        print(line(graph.name, graph) + f"  furniture {params['furniture']:.2f}")
    for title, graphs in (("real", list(real.values())), ("synthetic", synthetic)):
        typical = [typical_range(g) for g in graphs]
        print(f"{title}: typical range {min(typical):.2f} to {max(typical):.2f} m")


if __name__ == "__main__":
    main()
