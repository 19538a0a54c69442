"""The layers' receptive field on the real maps: what ``fusion_radius`` costs.

For the real maps of ``shared/data`` (COLD place graphs, ipa label maps, empty
and furnished), and each radius: the transform time (best of ``--repeat``, in
this process) and its ratio to the paper's neighbours-only fusion, the number
of scans fused per layer-2 node, the mean completeness of every layer, and
each layer's nodes as a share of layer 1's.

    python benchmarks/bench_receptive_field.py [--radii 1 2 4 growing]

(``growing``: ``fusion_radius="growing"``, the pipeline's default; its
"scans fused" column counts layer 2's 1 m.)
"""

import argparse
import time
from pathlib import Path

import numpy as np

from sklearn_gvgplace import MultiLayerGVGTransformer, NodeTable
from sklearn_gvgplace.experiments._real_maps import load_real_maps
from sklearn_gvgplace.multilayer import neighbor_lists

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def _edge_lengths(graph):
    p, e = graph.positions, graph.edges
    return np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument(
        "--radii",
        type=lambda v: v if v == "growing" else float(v),
        nargs="*",
        default=[1.0, 2.0, 4.0, "growing"],
    )
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args(argv)
    maps = load_real_maps(args.data_dir)
    X = NodeTable.from_graphs(list(maps.values()))
    print(f"{len(maps)} real maps, {len(X)} nodes")
    for name, g in maps.items():
        print(f"  {name}: median edge {np.median(_edge_lengths(g)):.2f} m")
    MultiLayerGVGTransformer().fit_transform(X[:50])  # numba compiled
    print(
        "\n| fusion_radius | transform s | ratio | scans fused per L2 node "
        "| mean q L1 / L2 / L3 | nodes L2 / L3 (% of L1) |"
    )
    print("|---|---|---|---|---|---|")
    reference = None
    for radius in [None, *args.radii]:
        trans = MultiLayerGVGTransformer(n_layers=3, fusion_radius=radius)
        times = []
        for _ in range(args.repeat):
            start = time.perf_counter()
            layered = trans.fit_transform(X)
            times.append(time.perf_counter() - start)
        best = min(times)
        reference = best if reference is None else reference
        bottom = layered.layers[0]
        indptr, _ = neighbor_lists(
            bottom.n_nodes,
            bottom.edges,
            positions=bottom.positions,
            radius=trans._fusion_radii()[0],
        )
        q = " / ".join(f"{layered.completeness(lv).mean():.3f}" for lv in range(3))
        share = " / ".join(
            f"{100 * layered.layers[lv].n_nodes / bottom.n_nodes:.1f}" for lv in (1, 2)
        )
        print(
            f"| {radius} | {best:.1f} | {best / reference:.2f} "
            f"| {np.diff(indptr).mean() + 1:.1f} | {q} | {share} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
