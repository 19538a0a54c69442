"""Layer rows of the real maps whose virtual scan has a range of 0.

A range of 0 means the node's own cell was occupied in its fused grid (fixed
in 0.2.0: the fused nodes' cells are freed). Prints, per real map of
../shared/data and layer of ``MultiLayerGVGTransformer()``, the rows with a
zero range. ``--save F.npz`` stores every layer's features, ``--compare
A.npz B.npz`` prints how many rows differ between two such files (run
``--save`` at two commits to see what a change of the fusion moves).

Run: ``python benchmarks/virtual_scan_zeros.py [--save F.npz]`` or
``python benchmarks/virtual_scan_zeros.py --compare A.npz B.npz``
"""

import argparse
from pathlib import Path

import numpy as np
from _run_files import DEFAULT_DATA

from sklearn_gvgplace import MultiLayerGVGTransformer, NodeTable
from sklearn_gvgplace.experiments import load_real_maps


def compare(a_path, b_path):
    a, b = np.load(a_path), np.load(b_path)
    changed = total = 0
    for key in a.files:
        rows = np.abs(a[key] - b[key]).max(axis=1) > 0
        changed += int(rows.sum())
        total += rows.size
        if rows.any():
            print(f"{key}: {rows.sum()} of {rows.size} rows differ")
    print(f"rows that differ: {changed} of {total}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--save", type=Path, default=None)
    parser.add_argument("--compare", nargs=2, type=Path, default=None)
    args = parser.parse_args(argv)
    if args.compare:
        compare(*args.compare)
        return
    features = {}
    n_zero = n_rows = 0
    for name, graph in load_real_maps(args.data_dir).items():
        layered = MultiLayerGVGTransformer().fit_transform(
            NodeTable.from_graphs([graph])
        )
        for level, layer in enumerate(layered.layers):
            features[f"{name}|{level}"] = layer.features
            if level == 0:
                continue  # the real scans, not fused
            zero = (layer.features <= 0).any(axis=1)
            n_zero += int(zero.sum())
            n_rows += zero.size
            if zero.any():
                print(f"{name} layer {level + 1}: {zero.sum()} rows with a zero range")
    print(f"fused rows with a zero range: {n_zero} of {n_rows}")
    if args.save:
        np.savez(args.save, **features)


if __name__ == "__main__":
    main()
