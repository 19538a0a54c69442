"""Metrics and scorers for semi-supervised place classification."""

from ._labelled import (
    labelled_accuracy,
    labelled_accuracy_score,
    labelled_confusion_matrix,
)

__all__ = ["labelled_accuracy", "labelled_accuracy_score", "labelled_confusion_matrix"]
