"""Occupancy grid maps in the ROS ``map_server`` convention."""

import numbers

import numpy as np

__all__ = ["OCCUPIED_THRESHOLD", "OccupancyGrid"]

OCCUPIED_THRESHOLD = 50


class OccupancyGrid:
    """An occupancy grid map in the ROS ``map_server`` convention.

    Parameters
    ----------
    data : array-like of shape (H, W)
        Cell values as in ``nav_msgs/OccupancyGrid``: -1 unknown, 0 free,
        100 occupied (values in between are occupancy probabilities in percent).
        Row 0 is the top of the map (the largest y), as in the map image.
    resolution : float
        Size of a cell in metres.
    origin : tuple of (x, y) or (x, y, yaw), default=(0, 0, 0)
        Pose of the lower-left corner of the map in the world frame. Only
        ``yaw = 0`` is supported by the ray caster.

    Attributes
    ----------
    occupied, free, unknown : ndarray of bool, shape (H, W)
        Cells with ``data >= 50``, ``0 <= data < 50`` and ``data < 0``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace import OccupancyGrid
    >>> occ = np.zeros((4, 6), dtype=bool)
    >>> occ[0, :] = True
    >>> grid = OccupancyGrid.from_occupied(occ, resolution=0.5)
    >>> grid.shape, grid.extent
    ((4, 6), (0.0, 3.0, 0.0, 2.0))
    >>> grid.cell_to_world([3], [0])
    array([[0.25, 0.25]])
    """

    def __init__(self, data, resolution, origin=(0.0, 0.0, 0.0)):
        data = np.asarray(data)
        if data.ndim != 2 or data.size == 0:
            raise ValueError(
                f"OccupancyGrid: data must be a non-empty 2-D array, got shape "
                f"{data.shape}."
            )
        if data.dtype == bool:
            data = np.where(data, 100, 0)
        if not np.issubdtype(data.dtype, np.number):
            raise ValueError(f"OccupancyGrid: data must be numeric, got {data.dtype}.")
        if np.issubdtype(data.dtype, np.floating) and not np.all(np.isfinite(data)):
            raise ValueError("OccupancyGrid: data holds NaN or infinite values.")
        if data.min() < -1 or data.max() > 100:
            raise ValueError(
                "OccupancyGrid: cell values must lie in [-1, 100] (-1 unknown, "
                f"0 free, 100 occupied); got [{data.min()}, {data.max()}]."
            )
        self.data = data.astype(np.int8)
        if not (
            isinstance(resolution, numbers.Real)
            and np.isfinite(resolution)
            and resolution > 0
        ):
            raise ValueError(
                f"OccupancyGrid: resolution must be a positive number of metres, "
                f"got {resolution!r}."
            )
        self.resolution = float(resolution)
        origin = tuple(float(v) for v in origin)
        if len(origin) == 2:
            origin = (*origin, 0.0)
        if len(origin) != 3 or not np.all(np.isfinite(origin)):
            raise ValueError(
                f"OccupancyGrid: origin must be finite (x, y[, yaw]), got {origin!r}."
            )
        self.origin = origin

    @classmethod
    def from_occupied(cls, occupied, resolution, origin=(0.0, 0.0, 0.0)):
        """Grid from a boolean obstacle mask (True = occupied, False = free)."""
        occupied = np.asarray(occupied, dtype=bool)
        return cls(np.where(occupied, 100, 0).astype(np.int8), resolution, origin)

    @property
    def shape(self):
        return self.data.shape

    @property
    def occupied(self):
        return self.data >= OCCUPIED_THRESHOLD

    @property
    def free(self):
        return (self.data >= 0) & (self.data < OCCUPIED_THRESHOLD)

    @property
    def unknown(self):
        return self.data < 0

    @property
    def extent(self):
        """``(xmin, xmax, ymin, ymax)`` of the map in metres."""
        h, w = self.shape
        x0, y0 = self.origin[:2]
        return (x0, x0 + w * self.resolution, y0, y0 + h * self.resolution)

    def obstacle_mask(self, unknown="occupied"):
        """Cells that stop a ray or block the GVG.

        Parameters
        ----------
        unknown : {"occupied", "free"}, default="occupied"
            Whether unknown cells count as obstacles.
        """
        if unknown == "occupied":
            return self.occupied | self.unknown
        if unknown == "free":
            return self.occupied
        raise ValueError(f"unknown must be 'occupied' or 'free', got {unknown!r}.")

    def world_to_cell(self, xy):
        """Row and column indices of the cells holding world points ``xy`` (n, 2)."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        h = self.shape[0]
        cols = np.floor((xy[:, 0] - self.origin[0]) / self.resolution).astype(np.int64)
        rows = h - 1 - np.floor((xy[:, 1] - self.origin[1]) / self.resolution)
        return rows.astype(np.int64), cols

    def cell_to_world(self, rows, cols):
        """World coordinates (n, 2) of the centres of cells ``(rows, cols)``."""
        rows = np.asarray(rows, dtype=float)
        cols = np.asarray(cols, dtype=float)
        h = self.shape[0]
        x = self.origin[0] + (cols + 0.5) * self.resolution
        y = self.origin[1] + (h - rows - 0.5) * self.resolution
        return np.column_stack([x, y])

    def contains(self, xy):
        """Whether the world points ``xy`` (n, 2) lie inside the map."""
        rows, cols = self.world_to_cell(xy)
        h, w = self.shape
        return (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)

    def __repr__(self):
        return (
            f"OccupancyGrid(shape={self.shape}, resolution={self.resolution}, "
            f"origin={self.origin})"
        )

    def __eq__(self, other):
        return (
            isinstance(other, OccupancyGrid)
            and self.resolution == other.resolution
            and self.origin == other.origin
            and np.array_equal(self.data, other.data)
        )

    __hash__ = None
