"""
=========================================
Decision on confidence trees (Figure 5)
=========================================

The multi-layer classifiers give every place several answers: its own
layer's and those of its ancestors. Algorithm 2 of the paper decides
bottom-up: a node whose confidence :math:`c = p \\times q` (eq. 2) is at least
the mean optimised confidence of its children imposes its label on all its
descendants; otherwise the children keep theirs, and pass their mean on.

This example runs :func:`~sklearn_gvgplace.fuse_confidence_trees` on the
worked example of the paper's Figure 5 and draws the tree.
"""

# %%
# The example
# -----------
# Eight layer-1 nodes, three layer-2 nodes (the paper's :math:`v_1, v_2,
# v_6`) and one layer-3 node. ``parents[l][i]`` is the parent, in layer
# ``l + 1``, of node ``i`` of layer ``l`` (counted from 0).
import matplotlib.pyplot as plt
import numpy as np

from sklearn_gvgplace import fuse_confidence_trees

parents = [np.array([0, 1, 1, 1, 0, 2, 2, 2]), np.array([0, 0, 0])]
labels = [
    np.array([0, 1, 1, 2, 2, 0, 1, 2]),
    np.array([1, 0, 2]),
    np.array([0]),
]
confidences = [
    np.array([0.6, 0.5, 0.4, 0.4, 0.6, 0.3, 0.3, 0.3]),
    np.array([0.8, 0.3, 0.9]),
    np.array([0.6]),
]
fused, source = fuse_confidence_trees(parents, labels, confidences, return_layer=True)
print("fused labels:         ", fused.tolist())
print("from layer (0-based): ", source.tolist())

# %%
# Step by step, the optimised confidences: a layer-2 node against the mean of
# its children, then the layer-3 node against the mean of the layer-2 winners.
optimised = [confidences[0]]
for level in (1, 2):
    below = optimised[-1]
    counts = np.bincount(parents[level - 1])
    mean_children = np.bincount(parents[level - 1], weights=below) / counts
    wins = confidences[level] >= mean_children
    print(
        f"layer {level + 1}: own {confidences[level].round(4).tolist()}, "
        f"children's mean {mean_children.round(4).tolist()}, "
        f"parent wins {wins.tolist()}"
    )
    optimised.append(np.maximum(confidences[level], mean_children))

# %%
# With a very confident top node, its label wins everywhere:
top_confident = confidences[:2] + [np.array([0.95])]
print(fuse_confidence_trees(parents, labels, top_confident).tolist())

# %%
# Draw the tree
# -------------
# Each node shows its label and confidence; the nodes whose label reached the
# leaves are outlined, and the leaves show their fused label underneath.
# The leaves are drawn grouped by parent.
colours = {0: "#0072b2", 1: "#e69f00", 2: "#009e73"}
order = np.lexsort((np.arange(8), parents[0]))  # leaves grouped by parent
x = [np.empty(8)]
x[0][order] = np.arange(8)
for level in (1, 2):
    below = parents[level - 1]
    x.append(np.bincount(below, weights=x[-1]) / np.bincount(below))

fig, ax = plt.subplots(figsize=(10, 4.8))
for level in (1, 2):
    for child, parent in enumerate(parents[level - 1]):
        ax.plot(
            [x[level - 1][child], x[level][parent]], [level - 1, level], color="#999999"
        )
names = [[f"$v_{i + 1}$" for i in range(8)], ["$v_1$", "$v_2$", "$v_6$"], ["$v_1$"]]
for level in range(3):
    # The nodes whose label some leaf took.
    ancestors = np.arange(8)
    for lower in range(level):
        ancestors = parents[lower][ancestors]
    used = set(ancestors[source == level].tolist())
    for i, (xi, lab, conf) in enumerate(
        zip(x[level], labels[level], confidences[level])
    ):
        ax.scatter(
            xi,
            level,
            s=1000,
            c=colours[int(lab)],
            edgecolors="black" if i in used else "none",
            linewidths=3,
            zorder=3,
        )
        ax.annotate(
            f"{lab}\n{conf:.2f}",
            (xi, level),
            ha="center",
            va="center",
            color="white",
            fontsize=8,
            zorder=4,
        )
        ax.annotate(
            names[level][i], (xi + 0.3, level + 0.2), fontsize=10, ha="left", zorder=4
        )
for i, lab in enumerate(fused):
    ax.annotate(f"→ {lab}", (x[0][i], -0.5), ha="center", fontsize=11)
ax.set_yticks([0, 1, 2], ["layer 1", "layer 2", "layer 3"])
ax.set_xticks([])
ax.set_xlim(-0.7, 7.9)
ax.set_ylim(-0.75, 2.5)
ax.set_title("Figure 5: label and confidence; outlined = label the leaves took")
for side in ("top", "right", "bottom"):
    ax.spines[side].set_visible(False)
fig.tight_layout()
