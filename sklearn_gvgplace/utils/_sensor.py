"""Sensor constants shared by the simulator, the layers and the classifiers."""

__all__ = ["DEFAULT_MAX_RANGE", "P_HIT", "P_MAX", "P_MIN", "P_MISS"]

#: Maximum range of the simulated and assumed laser, in metres (the SICK
#: class of sensor of the paper's data).
DEFAULT_MAX_RANGE = 30.0

#: Probabilities of the inverse sensor model (Thrun et al., Probabilistic
#: Robotics, ch. 9): a cell at a return, and a cell a beam crossed.
P_HIT = 0.7
P_MISS = 0.4

#: Clamping bounds of a cell's occupancy probability (those of OctoMap,
#: Hornung et al. 2013), so that a cell seen often still changes its mind.
P_MIN = 0.1192
P_MAX = 0.971
