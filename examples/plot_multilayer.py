"""
===================================================
The layers of a GVG and a fused 360-degree scan
===================================================

:class:`~sklearn_gvgplace.MultiLayerGVGTransformer` builds the paper's
multi-layer inputs (Algorithm 1). Layer :math:`l+1` keeps the nodes of layer
:math:`l` that have more than one neighbour and removes the end-nodes; each
kept node gets a virtual 360-degree scan ray-cast in a local occupancy grid
fused from its own scan and its neighbours' scans. The share of the virtual
beams that hit something is the node's completeness :math:`q` (eq. 1); the
missing beams are interpolated to give 360 values, :math:`\\hat r`.

This example draws the layers of one building (the paper's Figure 3) and one
layer-2 node's fused scan before and after interpolation (Figure 4).
"""

# %%
# Build the layers
# ----------------
import matplotlib.pyplot as plt
import numpy as np

from sklearn_gvgplace import MultiLayerGVGTransformer, NodeTable
from sklearn_gvgplace.datasets import make_office_building
from sklearn_gvgplace.plotting import plot_fused_scan, plot_layers

building = make_office_building(scale=0.4, random_state=0)
X = NodeTable.from_graphs([building])
layered = MultiLayerGVGTransformer(n_layers=3).fit_transform(X)
print(layered)
for level in range(layered.n_layers):
    q = layered.completeness(level)
    print(
        f"layer {level + 1}: {layered.features(level).shape[0]:4d} nodes, "
        f"{layered.features(level).shape[1]} features, mean q = {q.mean():.2f}"
    )

# %%
# The layers (Figure 3)
# ---------------------
# Red stars are end-nodes, removed in the next layer; black nodes are kept.
# Each layer strips the dead ends of the one below.
fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
plot_layers(layered, axes=axes, grid=building.grid, node_size=6)
fig.tight_layout()

# %%
# A fused scan (Figure 4)
# -----------------------
# Pick the layer-2 node whose completeness is closest to 0.9. Left: its own
# 180-degree scan and those of its layer-1 neighbours, in the world frame,
# which were inserted into its local occupancy grid, and the returns of the
# virtual 360-degree scan cast in that grid. Right: the virtual scan as a
# range profile; the beams without a return (magenta) are interpolated.
layer = 1  # 0-based: the paper's layer 2
q = layered.completeness(layer)
node = int(np.argmin(np.abs(q - 0.9)))
bottom, upper = layered.layers[0], layered.layers[layer]
row = upper.node_index[node]  # the layer-1 row this node is
edges = bottom.edges
neighbours = np.r_[edges[edges[:, 0] == row, 1], edges[edges[:, 1] == row, 0]]

fig = plt.figure(figsize=(13, 6))
ax = fig.add_subplot(1, 2, 1)
ax.imshow(
    ~building.grid.occupied,
    cmap="gray",
    vmin=0,
    vmax=1.15,
    origin="upper",
    extent=building.grid.extent,
)
for k, i in enumerate([row, *neighbours]):
    hit = np.isfinite(bottom.ranges[i])
    ends = (
        bottom.positions[i]
        + bottom.ranges[i][hit, None]
        * np.c_[np.cos(bottom.angles[i][hit]), np.sin(bottom.angles[i][hit])]
    )
    ax.scatter(*ends.T, s=4, label="own scan" if k == 0 else f"neighbour {i}")
    ax.scatter(*bottom.positions[i], marker="*", s=150, c="black" if k == 0 else "red")
hit = np.isfinite(upper.ranges[node])
ends = (
    upper.positions[node]
    + upper.ranges[node][hit, None]
    * np.c_[np.cos(upper.angles[node][hit]), np.sin(upper.angles[node][hit])]
)
ax.scatter(
    *ends.T,
    s=14,
    facecolors="none",
    edgecolors="k",
    linewidths=0.5,
    label="virtual scan returns",
)
x, y = upper.positions[node]
xmin, xmax, ymin, ymax = building.grid.extent
ax.set_xlim(max(x - 6, xmin), min(x + 6, xmax))
ax.set_ylim(max(y - 6, ymin), min(y + 6, ymax))
ax.set_aspect("equal")
ax.legend(loc="upper right", fontsize="small")
ax.set_title(f"layer-1 scans fused at layer-2 node {node}")
plot_fused_scan(layered, layer, node, ax=fig.add_subplot(1, 2, 2, projection="polar"))
fig.tight_layout()

# %%
# The confidence trees
# --------------------
# Every layer-1 node has exactly one ancestor in each layer. A kept node is
# its own parent; a removed end-node's parent is its only neighbour. The
# layer-3 nodes are the roots of the trees that the decision of Algorithm 2
# works on.
parent = layered.parents()[0]
n_children = np.bincount(parent, minlength=layered.features(1).shape[0])
counts = np.bincount(n_children).tolist()
print("layer-2 nodes by number of children:", {k: v for k, v in enumerate(counts) if v})
tree_size = np.bincount(layered.ancestors(2))
print(f"{tree_size.size} trees; largest: {tree_size.max()} layer-1 nodes")
