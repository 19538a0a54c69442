"""Calibrated confidence: probabilities a robot can act on, on unseen maps."""

from ._held_out import MapCalibratedClassifierCV, fit_temperature

__all__ = ["MapCalibratedClassifierCV", "fit_temperature"]
