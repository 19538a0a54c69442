"""Simulated 2D laser scans at the nodes of a place graph or at given positions."""

import numbers

import numpy as np
from sklearn.utils import check_random_state
from sklearn.utils._param_validation import Interval, StrOptions, validate_params

from .._graph import OccupancyGrid, PlaceGraph, default_beam_angles
from ..utils import symmetric_csr
from ..utils._sensor import DEFAULT_MAX_RANGE
from ._traversal import cast_rays


def _neighbor_headings(positions, edges, rng):
    """Heading from each node towards one of its neighbours, chosen at random.

    Isolated nodes, and nodes whose chosen neighbour sits at the same position,
    get a uniformly random heading. Returns the headings and the chosen
    neighbour of each node (-1 where there is none).
    """
    n = positions.shape[0]
    i, j = edges[:, 0], edges[:, 1]
    adj = symmetric_csr(n, i, j)
    adj.sort_indices()
    degree = np.diff(adj.indptr)
    # One uniform draw per node in a fixed order, whatever the degrees.
    u = rng.uniform(size=n)
    fallback = rng.uniform(-np.pi, np.pi, size=n)
    has = degree > 0
    pick = np.full(n, -1, dtype=np.int64)
    offset = np.minimum((u[has] * degree[has]).astype(np.int64), degree[has] - 1)
    pick[has] = adj.indices[adj.indptr[:-1][has] + offset]
    heading = fallback.copy()
    d = positions[pick[has]] - positions[has]
    moved = np.hypot(d[:, 0], d[:, 1]) > 0
    idx = np.flatnonzero(has)[moved]
    heading[idx] = np.arctan2(d[moved, 1], d[moved, 0])
    return heading, pick


@validate_params(
    {
        "source": [PlaceGraph, OccupancyGrid],
        "positions": ["array-like", None],
        "n_beams": [Interval(numbers.Integral, 1, None, closed="left")],
        "fov": [Interval(numbers.Real, 0, 2 * np.pi, closed="right")],
        "max_range": [Interval(numbers.Real, 0, None, closed="neither")],
        "noise_std": [Interval(numbers.Real, 0, None, closed="left")],
        "heading": [StrOptions({"neighbor", "random", "zero"}), "array-like"],
        "unknown": [StrOptions({"occupied", "free"})],
        "random_state": ["random_state"],
    },
    prefer_skip_nested_validation=True,
)
def simulate_scans(
    source,
    positions=None,
    *,
    n_beams=180,
    fov=np.pi,
    max_range=DEFAULT_MAX_RANGE,
    noise_std=0.01,
    heading="neighbor",
    unknown="occupied",
    random_state=None,
):
    """Simulate 2D laser scans by exact ray casting on an occupancy grid.

    The beams are spread evenly over a field of view centred on the heading:
    relative angles ``(arange(n_beams) - (n_beams - 1) / 2) * fov / n_beams``,
    i.e. by default 180 beams 1 degree apart over 180 degrees (the paper's
    sensor, as the default ``beam_angles`` of :class:`PlaceGraph`).

    Parameters
    ----------
    source : PlaceGraph or OccupancyGrid
        A place graph with a ``grid`` (scans are simulated at its nodes), or a
        grid (scans at ``positions``).
    positions : array-like of shape (n, 2), default=None
        Sensor positions in metres; required with a grid, not allowed with a
        graph.
    n_beams : int, default=180
        Number of beams.
    fov : float, default=np.pi
        Field of view in radians, in (0, 2 pi].
    max_range : float, default=30.0
        Sensor range in metres; beams without a return within it are ``inf``.
    noise_std : float, default=0.01
        Standard deviation in metres of the Gaussian noise added to returns.
        Noisy returns are clipped to ``[0, max_range]``, so noise never turns a
        return into a "no return" or the reverse.
    heading : {"neighbor", "random", "zero"} or array-like of shape (n,), \
            default="neighbor"
        Orientation of the sensor. ``"neighbor"``: towards a neighbour in the
        graph chosen at random (the way a robot travelling the graph faces);
        isolated nodes, nodes of a grid source and nodes whose neighbour sits
        at the same position get a random heading. ``"random"``: uniform in
        [-pi, pi). ``"zero"``: along +x. An array gives the headings in
        radians.
    unknown : {"occupied", "free"}, default="occupied"
        Whether unknown grid cells stop a beam (see
        :meth:`OccupancyGrid.obstacle_mask`).
    random_state : int, RandomState instance or None, default=None
        Seeds the headings and the noise; headings are drawn first, so the
        headings for a given seed do not depend on ``noise_std``.

    Returns
    -------
    graph : PlaceGraph
        For a graph source: a copy with ``scans`` (n_nodes, n_beams),
        ``beam_angles``, ``headings`` and ``max_range`` set.
    (ranges, headings) : tuple of ndarrays of shape (n, n_beams) and (n,)
        For a grid source.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace import OccupancyGrid, PlaceGraph
    >>> from sklearn_gvgplace.raycast import simulate_scans
    >>> occ = np.zeros((40, 60), dtype=bool)              # 3 m x 2 m at 0.05 m
    >>> occ[[0, -1], :] = occ[:, [0, -1]] = True          # walls all around
    >>> grid = OccupancyGrid.from_occupied(occ, 0.05)
    >>> g = PlaceGraph([[1.0, 1.0], [2.0, 1.0]], [[0, 1]], grid=grid)
    >>> g = simulate_scans(g, noise_std=0.0, random_state=0)
    >>> g.scans.shape, g.headings.round(3).tolist()
    ((2, 180), [0.0, 3.142])
    >>> float(g.scans[0, 90].round(2))      # 0.5 degrees left of the heading
    1.95
    >>> ranges, headings = simulate_scans(grid, [[1.5, 1.0]], n_beams=4,
    ...                                   fov=2 * np.pi, heading=[np.pi / 4],
    ...                                   noise_std=0.0)
    >>> ranges.round(2)                     # down, right, up, left
    array([[0.95, 1.45, 0.95, 1.45]])
    """
    rng = check_random_state(random_state)
    if isinstance(source, PlaceGraph):
        if source.grid is None:
            raise ValueError(
                f"simulate_scans: map {source.name!r} has no occupancy grid to "
                "ray-cast in; build the PlaceGraph with grid=..."
            )
        if positions is not None:
            raise ValueError(
                "simulate_scans: positions must be None for a PlaceGraph source (the "
                "scans are taken at its nodes)."
            )
        grid = source.grid
        pos = source.positions
        edges = source.edges
        where = f"map {source.name!r}"
    else:
        if positions is None:
            raise ValueError(
                "simulate_scans: positions (n, 2) are required for an OccupancyGrid "
                "source."
            )
        grid = source
        pos = np.asarray(positions, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[1] != 2:
            raise ValueError(
                f"simulate_scans: positions must have shape (n, 2), got {pos.shape}."
            )
        edges = np.empty((0, 2), dtype=np.int64)
        where = "positions"
    if not np.all(np.isfinite(pos)):
        row = int(np.flatnonzero(~np.all(np.isfinite(pos), axis=1))[0])
        raise ValueError(
            f"simulate_scans: {where}: node {row} has a non-finite position."
        )
    n = pos.shape[0]

    if isinstance(heading, str):
        if heading == "neighbor":
            headings, _ = _neighbor_headings(pos, edges, rng)
        elif heading == "random":
            headings = rng.uniform(-np.pi, np.pi, size=n)
        else:
            headings = np.zeros(n)
    else:
        headings = np.asarray(heading, dtype=np.float64)
        if headings.shape != (n,) or not np.all(np.isfinite(headings)):
            raise ValueError(
                f"simulate_scans: heading must be 'neighbor', 'random', 'zero' or a "
                f"finite array of shape ({n},), got shape {headings.shape}."
            )

    rel = default_beam_angles(int(n_beams), float(fov))
    ranges = cast_rays(
        grid.obstacle_mask(unknown),
        grid.resolution,
        grid.origin,
        pos,
        headings[:, None] + rel[None, :],
        float(max_range),
    )
    if noise_std > 0:
        hit = np.isfinite(ranges)
        noisy = ranges[hit] + rng.normal(0.0, noise_std, size=int(hit.sum()))
        ranges[hit] = np.clip(noisy, 0.0, max_range)

    if isinstance(source, PlaceGraph):
        return source.with_scans(
            ranges, beam_angles=rel, headings=headings, max_range=float(max_range)
        )
    return ranges, headings
