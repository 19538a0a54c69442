"""Semi-supervised training on unlabelled maps: class-balanced self-training."""

from ._self_training import ClassBalancedSelfTrainingClassifier, select_pseudo_labels

__all__ = ["ClassBalancedSelfTrainingClassifier", "select_pseudo_labels"]
