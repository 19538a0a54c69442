"""``gvgplace classify`` end to end on a 60 m x 40 m ROS map with the shipped model.

A synthetic office floor is written as a ROS map (YAML + PGM, 0.05 m cells);
``gvgplace classify`` then runs in a fresh process, as a user runs it: once
with an empty numba cache (the first run after install) and twice warm. The
steps' times come from the command's own log. Target: <= 10 s warm.

Run: ``python benchmarks/bench_classify.py``
"""

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from sklearn_gvgplace.datasets import make_office_building, write_ros_map


def main():
    work = Path(tempfile.mkdtemp())
    # A "double_loaded" floor at scale 1.2 spans about 60 m x 40 m with its wings.
    g = make_office_building("T", scale=1.0, random_state=0)
    xmin, xmax, ymin, ymax = g.grid.extent
    print(f"map: {xmax - xmin:.0f} m x {ymax - ymin:.0f} m, {g.grid.shape} cells")
    yaml_path = write_ros_map(g.grid, work / "map.yaml")
    cache = work / "numba-cache"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), TQDM_DISABLE="1")
    for run in ("first (empty numba cache)", "warm", "warm"):
        out = work / "out"
        start = time.perf_counter()
        proc = subprocess.run(
            [
                sys.executable,
                "-m",
                "sklearn_gvgplace",
                "classify",
                str(yaml_path),
                "--out",
                str(out),
                "--force",
            ],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
        elapsed = time.perf_counter() - start
        steps = [line for line in proc.stderr.splitlines() if line.startswith("wrote")]
        print(f"{run}: {elapsed:.1f} s; {steps[-1] if steps else ''}")
        print("   ", proc.stdout.strip())
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
