"""Import times of the package, each in a fresh interpreter.

Prints the median wall time of each statement over ``--repeat`` fresh
processes, whether it loaded torch, and its ratio to a reference measured in
the same run (``import sklearn.base``, which every estimator needs anyway).
Issue 13's target: ``import sklearn_gvgplace`` under 1 s, without torch.

    python benchmarks/bench_import.py [--repeat 5]
"""

import argparse
import statistics
import subprocess
import sys

STATEMENTS = [
    "import sklearn.base",  # the reference
    "import sklearn_gvgplace",
    "import sklearn_gvgplace.datasets",
    "import sklearn_gvgplace.multilayer",
    "from sklearn_gvgplace import make_gvg_pipeline",
    "from sklearn_gvgplace.baselines import make_spcogvg_pipeline",
    "from sklearn_gvgplace import GraphRegularizedSAEClassifier",
]

PROBE = """
import sys, time
t = time.perf_counter()
{statement}
print(time.perf_counter() - t, 'torch' in sys.modules)
"""


def measure(statement, repeat):
    times, torch = [], False
    for _ in range(repeat):
        out = subprocess.run(
            [sys.executable, "-c", PROBE.format(statement=statement)],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.split()
        times.append(float(out[0]))
        torch = out[1] == "True"
    return statistics.median(times), torch


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    results = [measure(statement, args.repeat) for statement in STATEMENTS]
    reference = results[0][0]
    print(f"median of {args.repeat} fresh interpreters; reference: {STATEMENTS[0]}")
    print(f"{'statement':<62} {'s':>6} {'x ref':>6}  torch")
    for statement, (seconds, torch) in zip(STATEMENTS, results):
        print(
            f"{statement:<62} {seconds:6.3f} {seconds / reference:6.2f}  "
            f"{'yes' if torch else 'no'}"
        )


if __name__ == "__main__":
    main()
