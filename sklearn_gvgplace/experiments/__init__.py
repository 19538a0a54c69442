"""Experiments: the paper's protocol and the cross-building protocols."""

from ._generalization import (
    DEFAULT_N_SYNTHETIC,
    LABEL_SPACES,
    PROTOCOL_NAMES,
    Fold,
    Protocol,
    calibration_summary,
    format_protocol_tables,
    load_real_maps,
    make_protocols,
    make_synthetic_training_set,
    protocol_estimators,
    run_protocols,
    save_worst_map_figures,
    score_map,
    summarize_protocols,
    to_label_space,
)
from ._protocol import default_baselines, run_paper_protocol
from ._report import format_tables, save_figures

__all__ = [
    "DEFAULT_N_SYNTHETIC",
    "LABEL_SPACES",
    "PROTOCOL_NAMES",
    "Fold",
    "Protocol",
    "calibration_summary",
    "default_baselines",
    "format_protocol_tables",
    "format_tables",
    "load_real_maps",
    "make_synthetic_training_set",
    "make_protocols",
    "protocol_estimators",
    "run_paper_protocol",
    "run_protocols",
    "save_figures",
    "save_worst_map_figures",
    "score_map",
    "summarize_protocols",
    "to_label_space",
]
