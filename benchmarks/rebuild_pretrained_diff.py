"""Rebuild the shipped model here and compare its tensors with the shipped file.

Two builds in the same environment are the same file bit for bit; this
script shows how far a build in *this* environment (its package versions and
CPU) is from the shipped one: the number of tensors that differ and, for
each, its largest absolute difference. About 15 minutes on one core.

Run: ``python benchmarks/rebuild_pretrained_diff.py [--data-dir ../shared/data]
[--out /tmp/rebuilt.safetensors]``
"""

import argparse
import time
from pathlib import Path

import numpy as np
from safetensors.numpy import load_file

from sklearn_gvgplace.pretrained import PRETRAINED_FILE, build_pretrained
from sklearn_gvgplace.pretrained._model import _shipped

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--out", type=Path, default=Path("/tmp/rebuilt.safetensors"))
    args = parser.parse_args(argv)
    start = time.perf_counter()
    build_pretrained(args.out, args.data_dir, progress=True)
    print(f"built in {time.perf_counter() - start:.0f} s")
    shipped = load_file(str(_shipped(PRETRAINED_FILE)))
    rebuilt = load_file(str(args.out))
    if set(shipped) != set(rebuilt):
        raise SystemExit("the two files hold different tensors")
    differ = [
        name
        for name in sorted(shipped, key=lambda k: (len(k), k))
        if shipped[name].shape != rebuilt[name].shape
        or not np.array_equal(shipped[name], rebuilt[name])
    ]
    print(f"{len(differ)} of {len(shipped)} tensors differ")
    for name in differ:
        a, b = shipped[name].astype(np.float64), rebuilt[name].astype(np.float64)
        gap = np.abs(a - b).max() if a.shape == b.shape else float("nan")
        print(f"  {name} {shipped[name].shape}: largest difference {gap:.3g}")


if __name__ == "__main__":
    main()
