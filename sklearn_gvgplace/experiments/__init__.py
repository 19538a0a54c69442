"""Experiments: the paper's protocol and the cross-building protocols."""

from ._generalization import (
    PROTOCOL_NAMES,
    Fold,
    Protocol,
    make_protocols,
    protocol_estimators,
    run_protocols,
    score_map,
)
from ._generalization_report import (
    calibration_summary,
    format_protocol_tables,
    save_worst_map_figures,
    summarize_protocols,
)
from ._protocol import default_baselines, run_paper_protocol
from ._real_maps import (
    DEFAULT_N_SYNTHETIC,
    DEFAULT_VARIETY,
    LABEL_SPACES,
    TRAINING_CORRIDOR_WIDTH_RANGE,
    TRAINING_FURNITURE_RANGE,
    TRAINING_STRATIFY,
    TRAINING_STYLES,
    load_real_maps,
    make_synthetic_training_set,
    to_label_space,
)
from ._report import format_tables, save_figures

__all__ = [
    "DEFAULT_N_SYNTHETIC",
    "DEFAULT_VARIETY",
    "LABEL_SPACES",
    "PROTOCOL_NAMES",
    "TRAINING_CORRIDOR_WIDTH_RANGE",
    "TRAINING_FURNITURE_RANGE",
    "TRAINING_STRATIFY",
    "TRAINING_STYLES",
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
