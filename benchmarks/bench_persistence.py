"""Benchmark of sklearn_gvgplace.persistence against joblib on the full pipeline.

Fits ``make_gvg_pipeline()`` (paper settings: 3 layers, hidden layers
(100, 24), 10 + 20 epochs) on ``make_buildings(6, random_state=0)``, half of
the maps unlabelled, then reports the size of the saved file (target
<= 5 MB), the save time, the load time (best of 5, target <= 0.5 s) and the
ratio against ``joblib.load`` of the same model in the same process. The
round trip is checked to give identical predictions.

Usage::

    python benchmarks/bench_persistence.py [--scale 1.0] [--repeat 5]
"""

import argparse
import os
import tempfile
import time

import joblib
import numpy as np
import torch

from sklearn_gvgplace import NodeTable, make_gvg_pipeline
from sklearn_gvgplace.datasets import make_buildings
from sklearn_gvgplace.persistence import load_model, save_model


def _best(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return min(times), out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", type=float, default=1.0)
    parser.add_argument("--buildings", type=int, default=6)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    start = time.perf_counter()
    X = NodeTable.from_graphs(
        make_buildings(args.buildings, scale=args.scale, random_state=0)
    )
    y = X.labels.copy()
    y[X.map_ids % 2 == 1] = -1
    pipe = make_gvg_pipeline(random_state=0).fit(X, y)
    print(
        f"data: {args.buildings} buildings, scale {args.scale}, {len(X)} nodes; "
        f"fit in {time.perf_counter() - start:.1f} s"
    )

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "model.safetensors")
        pkl = os.path.join(tmp, "model.joblib")
        t_save, _ = _best(lambda: save_model(pipe, path), args.repeat)
        t_dump, _ = _best(lambda: joblib.dump(pipe, pkl), args.repeat)
        size, size_pkl = os.path.getsize(path), os.path.getsize(pkl)
        t_load, loaded = _best(lambda: load_model(path), args.repeat)
        t_joblib, _ = _best(lambda: joblib.load(pkl), args.repeat)

    np.testing.assert_array_equal(loaded.predict(X), pipe.predict(X))
    np.testing.assert_array_equal(loaded.predict_proba(X), pipe.predict_proba(X))

    mb = 1024 * 1024
    print(
        f"file size   : {size / mb:.2f} MiB ({size} bytes; target <= 5 MB) - "
        f"joblib {size_pkl / mb:.2f} MiB"
    )
    print(f"save time   : {t_save * 1e3:.1f} ms (best of {args.repeat})")
    print(
        f"load time   : {t_load * 1e3:.1f} ms (best of {args.repeat}; target <= 500 ms)"
    )
    print(f"joblib.load : {t_joblib * 1e3:.1f} ms (best of {args.repeat})")
    print(f"ratio       : load_model / joblib.load = {t_load / t_joblib:.2f}")
    print("round trip  : identical predict and predict_proba")


if __name__ == "__main__":
    main()
