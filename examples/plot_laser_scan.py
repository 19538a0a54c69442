"""
===================================
Laser scans by exact ray casting
===================================

Every node of a place graph carries a 180-degree laser scan: 180 beams, one
degree apart, centred on the node's heading, up to 30 m. The package
simulates them with an exact grid traversal (Amanatides and Woo), which
visits every cell a beam crosses. This example shows one node's scan on the
map, and why exactness matters: a one-cell-thick diagonal wall stops an
exact ray, while a ray sampled at fixed steps slips through it.
"""

# %%
# One node's scan
# ---------------
import matplotlib.pyplot as plt
import numpy as np

from sklearn_gvgplace.datasets import make_office_building
from sklearn_gvgplace.plotting import plot_scan
from sklearn_gvgplace.raycast import cast_rays

building = make_office_building(scale=0.4, random_state=0)

# The node of a room for few people (class 1) that lies farthest from the
# walls: a robot in the middle of an office, facing along the GVG.
clearance = building.node_attrs["clearance"]
node = int(np.argmax(np.where(building.labels == 1, clearance, -np.inf)))

fig, ax = plt.subplots(figsize=(7, 6))
plot_scan(building, node, ax=ax)
# Zoom on what the scan sees.
angles = building.headings[node] + building.beam_angles
ranges = np.minimum(building.scans[node], 10.0)
ends = (
    building.positions[node] + ranges[:, None] * np.c_[np.cos(angles), np.sin(angles)]
)
(xmin, ymin), (xmax, ymax) = ends.min(axis=0) - 1.5, ends.max(axis=0) + 1.5
ax.set_xlim(xmin, xmax)
ax.set_ylim(ymin, ymax)
fig.tight_layout()

# %%
# The scan as a range profile: beam angle relative to the heading against
# range. Beams without a return are ``inf``.
scan = building.scans[node]
fig, ax = plt.subplots(figsize=(7, 3))
ax.plot(np.rad2deg(building.beam_angles), np.where(np.isinf(scan), np.nan, scan))
ax.set_xlabel("beam angle relative to the heading [deg]")
ax.set_ylabel("range [m]")
ax.set_title(f"node {node}: {np.isinf(scan).sum()} beams without return")
fig.tight_layout()

# %%
# A diagonal wall one cell thick
# ------------------------------
# The cells of the wall touch only at their corners. A ray from the left
# towards the wall must stop on it.
resolution = 0.1
occupied = np.zeros((40, 40), dtype=bool)
rows = np.arange(5, 35)
occupied[rows, rows] = True  # the diagonal, from top-left to bottom-right
origin = (0.0, 0.0)
start = np.array([[0.55, 0.85]])
angles = np.deg2rad(np.arange(10.0, 80.0, 5.0))  # 14 beams up and to the right
exact = cast_rays(occupied, resolution, origin, start, angles, max_range=6.0)[0]


# %%
# For comparison, a naive ray marcher that samples the ray every 0.7 cells
# and tests the cell of each sample; it steps over the corners where the
# diagonal's cells meet.
def ray_march(occupied, resolution, start, angle, max_range, step=0.07):
    h = occupied.shape[0]
    for t in np.arange(0.0, max_range, step):
        x = start[0] + t * np.cos(angle)
        y = start[1] + t * np.sin(angle)
        r, c = int(h - 1 - np.floor(y / resolution)), int(np.floor(x / resolution))
        if not (0 <= r < h and 0 <= c < occupied.shape[1]):
            return np.inf
        if occupied[r, c]:
            return t
    return np.inf


marched = np.array([ray_march(occupied, resolution, start[0], a, 6.0) for a in angles])
print("exact traversal: rays through the wall:", int(np.isinf(exact).sum()))
print("ray marching:    rays through the wall:", int(np.isinf(marched).sum()))

fig, axes = plt.subplots(1, 2, figsize=(10, 5), sharey=True)
extent = (0, 40 * resolution, 0, 40 * resolution)
for ax, ranges, title in [
    (axes[0], exact, "exact grid traversal"),
    (axes[1], marched, "ray marching (0.07 m steps)"),
]:
    ax.imshow(~occupied, cmap="gray", origin="upper", extent=extent, vmin=0, vmax=1)
    for angle, r in zip(angles, ranges):
        length = 6.0 if np.isinf(r) else r
        end = start[0] + length * np.array([np.cos(angle), np.sin(angle)])
        ax.plot(*np.c_[start[0], end], color="tab:red" if np.isinf(r) else "tab:blue")
    ax.set_xlim(extent[:2])
    ax.set_ylim(extent[2:])
    ax.set_title(f"{title}: {int(np.isinf(ranges).sum())} leaks (red)")
    ax.set_aspect("equal")
fig.tight_layout()
