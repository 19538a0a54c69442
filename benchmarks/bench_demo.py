"""Wall time of the main job, ``gvgplace demo`` (full, or ``--quick``).

Run: ``python benchmarks/bench_demo.py [--quick]``; the tables go to stdout and
every output file to a temporary folder.
"""

import argparse
import tempfile
import time

from sklearn_gvgplace._cli import main as gvgplace


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        gvgplace(
            ["demo", "--out", out, "--force", "--quiet"]
            + (["--quick"] if args.quick else [])
        )
        elapsed = time.perf_counter() - start
    kind = "gvgplace demo --quick" if args.quick else "gvgplace demo"
    print(f"{kind}: {elapsed:.1f} s wall")


if __name__ == "__main__":
    main()
