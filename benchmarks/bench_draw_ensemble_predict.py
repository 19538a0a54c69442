"""What a SyntheticDrawEnsemble of k draws costs to label a map, against one model.

The members are copies of the shipped model (a member's cost does not depend
on its weights), so nothing is trained. Each model labels Fr101 furnished
(683 nodes) from its NodeTable; the best of ``--repeats`` timings is printed
beside the single model's, timed in the same process, and their ratio. The
ensemble builds the layers once for all members, so a member adds its
networks and the fusion, not the transform.

Run: ``python benchmarks/bench_draw_ensemble_predict.py [--data-dir
../shared/data] [--draws 3 5] [--repeats 3]``
"""

import argparse
import copy
import time

import numpy as np
from _run_files import DEFAULT_DATA

from sklearn_gvgplace import NodeTable
from sklearn_gvgplace.ensemble import SyntheticDrawEnsemble
from sklearn_gvgplace.experiments import load_real_maps
from sklearn_gvgplace.pretrained import load_pretrained


def best_time(model, X, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        proba = model.predict_proba(X)
        times.append(time.perf_counter() - start)
    return min(times), proba


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", default=DEFAULT_DATA)
    parser.add_argument("--map", default="Fr101-furnished")
    parser.add_argument("--draws", type=int, nargs="+", default=[3, 5])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    graph = load_real_maps(args.data_dir, random_state=0)[args.map]
    X = NodeTable.from_graphs([graph])
    single = load_pretrained()
    single.predict_proba(X)  # numba compiles on the first call
    t_single, p_single = best_time(single, X, args.repeats)
    print(f"{args.map}: {len(X)} nodes; single model {t_single:.2f} s")
    for k in args.draws:
        ensemble = SyntheticDrawEnsemble(n_draws=k, random_state=0)
        ensemble.estimators_ = [copy.deepcopy(single) for _ in range(k)]
        ensemble.draw_seeds_ = list(range(k))
        ensemble.buildings_ = [[] for _ in range(k)]
        ensemble.classes_ = np.asarray(single.classes_)
        t, proba = best_time(ensemble, X, args.repeats)
        # k equal members vote what one of them says
        assert np.allclose(proba, p_single)
        print(f"{k} draws: {t:.2f} s, {t / t_single:.2f} x the single model")


if __name__ == "__main__":
    main()
