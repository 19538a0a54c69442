"""Exact grid ray casting, occupancy-grid insertion and laser scan simulation."""

from ._simulate import simulate_scans
from ._traversal import (
    P_HIT,
    P_MAX,
    P_MIN,
    P_MISS,
    cast_rays,
    integrate_scans,
    log_odds,
)

__all__ = [
    "P_HIT",
    "P_MAX",
    "P_MIN",
    "P_MISS",
    "cast_rays",
    "integrate_scans",
    "log_odds",
    "simulate_scans",
]
