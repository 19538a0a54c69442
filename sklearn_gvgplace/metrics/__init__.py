"""Metrics and scorers for semi-supervised place classification."""

from ..utils._deprecation import renamed_names_getattr
from ._calibration import expected_calibration_error, reliability_bins
from ._labeled import (
    labeled_accuracy,
    labeled_accuracy_score,
    labeled_confusion_matrix,
)

__all__ = [
    "expected_calibration_error",
    "labeled_accuracy",
    "labeled_accuracy_score",
    "labeled_confusion_matrix",
    "reliability_bins",
]

# Renamed in 0.2.0 (one, American, spelling of the API); the old names
# still resolve, with a FutureWarning, until 0.4.0.
__getattr__ = renamed_names_getattr(
    __name__,
    {
        "labelled_accuracy": "labeled_accuracy",
        "labelled_accuracy_score": "labeled_accuracy_score",
        "labelled_confusion_matrix": "labeled_confusion_matrix",
    },
    since="0.2.0",
    removed="0.4.0",
)
