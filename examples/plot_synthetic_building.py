"""
===========================================
A synthetic building and its labelled GVG
===========================================

:func:`~sklearn_gvgplace.datasets.make_office_building` draws an office floor
(offices, meeting rooms, labs and corridors, with doors, furniture and wall
noise), rasterises it to an occupancy grid, extracts the generalized Voronoi
graph (GVG) and simulates a 180-degree laser scan at every node. Each node
takes the class of the cell it lies in: the paper's three classes, 1 = space
for few people (offices, kitchens, ...), 2 = space for groups (meeting rooms,
labs) and 3 = corridor.
"""

# %%
# Make a small building
# ---------------------
# ``scale`` sets the size of the building; 0.4 keeps this example fast.
import matplotlib.pyplot as plt
import numpy as np

from sklearn_gvgplace.datasets import make_office_building
from sklearn_gvgplace.plotting import plot_place_graph

building = make_office_building(scale=0.4, random_state=0)
print(building)
print("grid:", building.grid.shape, "cells of", building.grid.resolution, "m")
print("scans:", building.scans.shape)

# %%
# Nodes per class:
for code, count in sorted(building.class_counts().items()):
    print(f"{code} ({building.class_names.get(code, 'unlabelled')}): {count}")

# %%
# The map with its GVG
# --------------------
# Walls are black, free space white, unknown grey; the GVG runs along the
# middle of every corridor and room, with a dead end into every room.
fig, ax = plt.subplots(figsize=(9, 6))
plot_place_graph(building, ax=ax, node_size=8)
fig.tight_layout()

# %%
# The GVG as a graph
# ------------------
# Most nodes lie on a branch (degree 2); dead ends (degree 1) end the branches
# into rooms, and meet-points (degree 3 or more) are the junctions.
degree = building.degree()
print("nodes by degree:", dict(enumerate(np.bincount(degree).tolist())))
print(f"mean edge length: {building.edge_lengths().mean():.2f} m")
