"""``python -m sklearn_gvgplace.pretrained build``: rebuild the shipped model."""

import argparse
import sys
from pathlib import Path

from ._model import PRETRAINED_FILE, build_pretrained

_DEFAULT_OUT = Path(__file__).resolve().parent / "_data" / PRETRAINED_FILE


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python -m sklearn_gvgplace.pretrained",
        description="Rebuild the pretrained model (one torch thread, same file "
        "each time).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    build = sub.add_parser("build", help="train and save the shipped model")
    build.add_argument("--data-dir", required=True, help="folder with cold/, ipa/")
    build.add_argument("--out", default=str(_DEFAULT_OUT), help="model file")
    build.add_argument("--exclude", nargs="*", default=(), help="maps left out")
    build.add_argument(
        "--real-label-weight",
        type=float,
        default=0.0,
        help="weight of the real maps' labels against the synthetic ones' "
        "(default 0: the real maps take part unlabelled)",
    )
    build.add_argument("--seed", type=int, default=0)
    build.add_argument(
        "--n-draws",
        type=int,
        default=None,
        help="an ensemble of that many draws of synthetic buildings "
        "(SyntheticDrawEnsemble); default: one pipeline on one draw",
    )
    build.add_argument(
        "--n-jobs", type=int, default=None, help="ensemble members in parallel"
    )
    args = parser.parse_args(argv)
    if not Path(args.data_dir).is_dir():
        raise SystemExit(f"no data folder at {args.data_dir}")
    _, report = build_pretrained(
        args.out,
        args.data_dir,
        exclude=args.exclude,
        real_label_weight=args.real_label_weight,
        random_state=args.seed,
        n_draws=args.n_draws,
        n_jobs=args.n_jobs,
        progress=True,
    )
    print(
        f"wrote {args.out}: {len(report['training_maps'])} maps, "
        f"{report['n_nodes']} nodes, {report['fit_time_s']} s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
