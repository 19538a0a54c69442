"""Labelled floor maps: grey images whose values code room, corridor and doorway."""

from __future__ import annotations

import numbers
from pathlib import Path

import numpy as np
from scipy import ndimage

from .._graph import OccupancyGrid
from ..utils._sensor import DEFAULT_MAX_RANGE
from . import _io
from ._grid_geometry import clear_specks_under, component_areas
from ._scans import scanned_place_graph

__all__ = [
    "LABELED_GRID_CODES",
    "MOZOS_CLASS_NAMES",
    "load_labeled_grid",
]

#: Grey values of the ipa_room_segmentation training maps.
LABELED_GRID_CODES = {"room": 77, "corridor": 115, "doorway": 179}

#: Classes of ``classes="mozos"`` (room and corridor keep the paper's codes).
MOZOS_CLASS_NAMES = {1: "room", 3: "corridor", 4: "doorway"}

_MOZOS_CODE = {"room": 1, "corridor": 3, "doorway": 4}
_PAPER_NAMES = {1: "room", 2: "group space", 3: "corridor"}


def _check_codes(codes):
    if not isinstance(codes, dict) or not codes:
        raise ValueError(
            "load_labeled_grid: codes must be a non-empty dict from 'room', "
            f"'corridor', 'doorway' to grey values, got {_io.safe_repr(codes)}."
        )
    unknown = [k for k in codes if k not in _MOZOS_CODE]
    if unknown:
        raise ValueError(
            f"load_labeled_grid: unknown label {unknown[0]!r} in codes; the labels "
            f"are {sorted(_MOZOS_CODE)}."
        )
    for key, value in codes.items():
        if (
            isinstance(value, bool)
            or not isinstance(value, numbers.Integral)
            or not 1 <= value <= 255
        ):
            raise ValueError(
                f"load_labeled_grid: codes[{key!r}] must be a grey value in "
                f"1..255 (0 is wall), got {_io.safe_repr(value)}."
            )
    values = list(codes.values())
    if len(set(values)) != len(values):
        raise ValueError(
            f"load_labeled_grid: two labels share a grey value in codes={codes}."
        )
    return {k: int(v) for k, v in codes.items()}


def _furnished_free_cells(occupancy_png, shape, free_threshold, label_path):
    """Free cells of a furnished map that lies on the label map's grid."""
    if (
        isinstance(free_threshold, bool)
        or not isinstance(free_threshold, numbers.Integral)
        or not 1 <= free_threshold <= 255
    ):
        raise ValueError(
            "load_labeled_grid: free_threshold must be a grey value in 1..255, "
            f"got {_io.safe_repr(free_threshold)}."
        )
    occ_path = _io.as_path(occupancy_png, "load_labeled_grid: occupancy_png")
    grey, _ = _io.read_image(occ_path, what="occupancy map")
    if grey.shape != shape:
        raise _io.fail(
            occ_path,
            f"the occupancy map is {grey.shape[1]} x {grey.shape[0]} pixels but the "
            f"label map {label_path} is {shape[1]} x {shape[0]}; both must lie on "
            "the same grid.",
        )
    free = grey >= free_threshold
    if not free.any():
        raise _io.fail(
            occ_path,
            f"no pixel of the occupancy map is free (grey >= {free_threshold}).",
        )
    return free


def load_labeled_grid(
    png_path,
    resolution=0.05,
    *,
    origin=(0.0, 0.0, 0.0),
    codes=None,
    classes="mozos",
    room_area_threshold=30.0,
    heading="neighbor",
    n_beams=180,
    fov=np.pi,
    max_range=DEFAULT_MAX_RANGE,
    noise_std=0.0,
    gvg_params=None,
    random_state=None,
    max_pixels=_io.DEFAULT_MAX_PIXELS,
    name=None,
    occupancy_png=None,
    free_threshold=250,
):
    """Load a labelled floor map as a place graph: GVG, labels and laser scans.

    The map is an 8-bit grey image (row 0 at the top) whose grey values code
    the place category of each free cell, as the training maps of
    ``ipa_room_segmentation``: by default 77 room, 115 corridor, 179 doorway.
    Every other value (0 = wall or outside, and the stray values such maps
    hold) is an obstacle. The GVG of the free cells is extracted
    (:func:`sklearn_gvgplace.gvg.extract_gvg`), each node takes the class of
    its cell (or the most common class within the extractor's
    ``label_radius``), and scans are ray-cast at the nodes
    (:func:`sklearn_gvgplace.raycast.simulate_scans`).

    Parameters
    ----------
    png_path : str or path-like
        The image (any format PIL reads, 8-bit grey, mode ``"L"``).
    resolution : float, default=0.05
        Metres per pixel.
    origin : tuple of (x, y[, yaw]), default=(0, 0, 0)
        World position of the lower-left corner of the map.
    codes : dict, default=None
        Grey value of each label: keys among ``"room"``, ``"corridor"``,
        ``"doorway"``; None means :data:`LABELED_GRID_CODES`. Any other key
        is a ValueError.
    classes : {"mozos", "paper"}, default="mozos"
        ``"mozos"``: the three classes of Mozos et al., 1 room, 3 corridor,
        4 doorway (:data:`MOZOS_CLASS_NAMES`). ``"paper"``: the paper's
        classes; a room becomes class 1 (space for few people) or 2 (space for
        groups) by the area of its connected room region (4-connected room
        pixels; doors, which have their own code, separate the regions):
        class 2 when the area is at least ``room_area_threshold``. Corridors
        are 3, doorways unlabelled (-1).
    room_area_threshold : float, default=30.0
        Area in square metres from which a room region is a space for groups
        (``classes="paper"`` only). 30 m^2 is the upper end of a double
        office (single offices are ~9-20 m^2, double offices 20-30 m^2; the
        Intel lab's rooms are 2-35 m^2 with one of 84 m^2).
    heading : {"neighbor", "random", "zero"} or array-like, default="neighbor"
        Heading policy of :func:`~sklearn_gvgplace.raycast.simulate_scans`.
    n_beams : int, default=180
        Beams per scan.
    fov : float, default=pi
        Field of view, radians.
    max_range : float, default=30.0
        Range of the simulated sensor, metres.
    noise_std : float, default=0.0
        Gaussian range noise in metres.
    gvg_params : dict, default=None
        Keyword arguments for :func:`~sklearn_gvgplace.gvg.extract_gvg`.
    random_state : int, RandomState instance or None, default=None
        Seeds the headings and the noise.
    max_pixels : int, default=100_000_000
        Pixel limit of the image (checked from its header before decoding).
    name : str, default=None
        Name of the graph; None gives the file's stem (of ``occupancy_png``
        when it is given).
    occupancy_png : str or path-like, default=None
        A map of the same building on the same grid (same size, same
        resolution) that defines what is free, for instance the furnished
        maps of ``ipa_room_segmentation`` (``*_furnitures.png``): a cell is
        free where its grey value (colour images are averaged over their
        channels) is at least ``free_threshold``; everything darker is a wall,
        furniture or outside. The occupancy grid, the GVG and the scans then
        come from this map, and each free cell keeps the class of
        ``png_path`` at that pixel (free cells with no class there are free
        but unlabelled). None: the free cells are the labelled ones.
    free_threshold : int, default=250
        Grey value from which a pixel of ``occupancy_png`` is free.

    Returns
    -------
    graph : PlaceGraph
        With scans, labels, class names, ``grid`` (obstacles = every pixel
        that is no label code, except the few specks GVG nodes sit on),
        ``label_raster`` (the class of each cell, 0 = none; doorways 0 with
        ``"paper"``) and node attributes
        ``"category"`` (``"room"``, ``"corridor"``, ``"doorway"`` or ``""``),
        ``"room_area"`` (m^2 of the node's room region, 0 for other nodes) and
        ``"clearance"``.

    Raises
    ------
    ValueError
        For an unknown label in ``codes``, a grey value out of range, an image
        that is missing, unreadable, too large or not 8-bit grey, a map
        without free cells.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from PIL import Image
    >>> from sklearn_gvgplace.datasets import load_labeled_grid
    >>> img = np.zeros((70, 120), dtype=np.uint8)
    >>> img[5:25, 5:115] = 115          # a 5.5 m x 1 m corridor
    >>> img[35:65, 30:90] = 77          # a 3 m x 1.5 m room below it
    >>> img[25:35, 55:65] = 179         # its door
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "floor.png"
    >>> Image.fromarray(img).save(path)
    >>> g = load_labeled_grid(path, random_state=0)
    >>> sorted(g.class_counts())
    [1, 3, 4]
    >>> g.scans.shape[1], g.class_names[4]
    (180, 'doorway')
    >>> load_labeled_grid(path, codes={"office": 77})
    Traceback (most recent call last):
    ...
    ValueError: load_labeled_grid: unknown label 'office' in codes; ...
    """
    from ..gvg import extract_gvg

    codes = _check_codes(LABELED_GRID_CODES if codes is None else codes)
    if classes not in ("mozos", "paper"):
        raise ValueError(
            f"load_labeled_grid: classes must be 'mozos' or 'paper', got {classes!r}."
        )
    if (
        isinstance(room_area_threshold, bool)
        or not isinstance(room_area_threshold, numbers.Real)
        or not np.isfinite(room_area_threshold)
        or room_area_threshold < 0
    ):
        raise ValueError(
            "load_labeled_grid: room_area_threshold must be a number >= 0 (m^2), "
            f"got {room_area_threshold!r}."
        )
    path = _io.as_path(png_path, "load_labeled_grid: png_path")
    stem_of = path if occupancy_png is None else occupancy_png
    name = Path(stem_of).stem if name is None else str(name)
    pixels, _ = _io.read_image(
        path, max_pixels=max_pixels, what="labelled map", modes=("L",)
    )
    grid_probe = OccupancyGrid(np.zeros((1, 1)), resolution, origin)  # validates

    category = np.zeros(pixels.shape, dtype=np.int64)  # internal: _MOZOS_CODE
    for key, value in codes.items():
        category[pixels == value] = _MOZOS_CODE[key]
    free = category > 0
    if occupancy_png is not None:
        free = _furnished_free_cells(occupancy_png, pixels.shape, free_threshold, path)
        category[~free] = 0
    if not free.any():
        raise _io.fail(
            path,
            f"the labelled map holds none of the grey values {codes}; is it the "
            "right file and are the codes right?",
        )
    grid = OccupancyGrid.from_occupied(~free, grid_probe.resolution, grid_probe.origin)

    room = category == _MOZOS_CODE["room"]
    # Doors have their own code, so 4-connected room cells are one room.
    regions, area = component_areas(room, grid.resolution, connectivity=4)
    area[0] = 0.0
    cell_area = area[regions]

    params = dict(gvg_params or {})
    try:
        gvg = extract_gvg(grid, labels=category, name=name, **params)
    except ValueError as exc:
        raise _io.fail(path, f"no GVG can be extracted: {exc}") from None
    grid = clear_specks_under(
        grid, gvg.positions, max_area=params.get("min_speck_area", 0.01)
    )
    rows, cols = grid.world_to_cell(gvg.positions)
    node_cat = gvg.labels  # internal codes, -1 where no class nearby
    inv = {v: k for k, v in _MOZOS_CODE.items()}
    cat_names = np.array([inv.get(int(c), "") for c in node_cat], dtype=object)
    node_area = np.where(node_cat == _MOZOS_CODE["room"], cell_area[rows, cols], 0.0)
    # A room node on a wall-adjacent cell takes its label from nearby: give it
    # the area of the nearest room region instead of 0.
    missing = (node_cat == _MOZOS_CODE["room"]) & (node_area == 0)
    if missing.any():
        _, (ri, ci) = ndimage.distance_transform_edt(regions == 0, return_indices=True)
        node_area[missing] = cell_area[
            ri[rows[missing], cols[missing]], ci[rows[missing], cols[missing]]
        ]

    if classes == "mozos":
        labels = node_cat.copy()
        class_names = dict(MOZOS_CLASS_NAMES)
        raster = category
    else:
        big = node_area >= room_area_threshold
        labels = np.select(
            [node_cat == 1, node_cat == 3],
            [np.where(big, 2, 1), 3],
            default=-1,
        )
        class_names = dict(_PAPER_NAMES)
        raster = np.select(
            [category == 1, category == 3],
            [np.where(cell_area >= room_area_threshold, 2, 1), 3],
            default=0,
        )
    node_attrs = dict(gvg.node_attrs)
    node_attrs.update(category=cat_names.astype(str), room_area=node_area)
    # Duplicate on purpose: see the same call in _cold.load_cold.
    return scanned_place_graph(
        gvg.positions,
        gvg.edges,
        labels=labels,
        class_names=class_names,
        grid=grid,
        label_raster=raster,
        name=name,
        node_attrs=node_attrs,
        n_beams=n_beams,
        fov=fov,
        max_range=max_range,
        noise_std=noise_std,
        heading=heading,
        random_state=random_state,
    )
