"""Synthetic office buildings: floor plans, GVGs and simulated laser scans.

The embedded default data of the package: the demo, the tests and the
benchmarks run on buildings made here. A building is drawn as a floor plan
(corridors, rooms, doors, furniture), rasterised to an occupancy grid and a
label raster of the paper's three classes, and turned into a place graph: the
generalized Voronoi graph of the grid with a simulated 180-degree laser scan
at every node. The buildings range from the clean floor plans of the original
five styles to scanned-looking maps (``furniture``, ``artefacts``,
``room_sizes``, ``resolution``), and :func:`make_buildings` draws that variety
per building (``variety="realistic"``), in parallel if asked (``n_jobs``).
"""

import inspect
import numbers
import os
import warnings

import numpy as np
from scipy.spatial import cKDTree
from sklearn.utils import check_random_state
from sklearn.utils._param_validation import Interval, StrOptions, validate_params

from ..._graph import PAPER_CLASS_NAMES, OccupancyGrid
from ...utils._parallel import parallel_starmap
from ...utils._sensor import DEFAULT_MAX_RANGE
from .._cache import BuildingCache, json_key
from .._grid_geometry import clear_specks_under, small_obstacles
from .._scans import scanned_place_graph
from ._artefacts import ARTEFACT_KINDS, apply_artefacts, check_artefacts
from ._floorplan import (
    CORRIDOR,
    add_dead_ends,
    ensure_classes,
    finish,
    merge_large_rooms,
    place_doors,
    rasterise,
    set_walls,
    wall_noise,
)
from ._floorplan import draw_shapes as _draw_shapes
from ._furniture import furnish
from ._layouts import make_plan

__all__ = [
    "ALL_BUILDING_STYLES",
    "ARTEFACT_KINDS",
    "BUILDING_STYLES",
    "GENERATOR_VERSION",
    "make_buildings",
    "make_office_building",
]

#: The original layouts, in the order :func:`make_buildings` cycles through
#: them by default (and the ones ``style=None`` picks from).
BUILDING_STYLES = ("corridor", "loop", "L", "T", "open_lab")

#: Every layout :func:`make_office_building` draws: the original five, then
#: ``"ring"`` (a ring corridor around a courtyard), ``"open_plan"`` (open-plan
#: office space with desk clusters and few walls) and ``"double_loaded"`` (one
#: long corridor with rooms of whole modules on both sides).
ALL_BUILDING_STYLES = BUILDING_STYLES + ("ring", "open_plan", "double_loaded")

#: The values of ``make_buildings(variety=...)``.
VARIETIES = ("styles", "realistic")

_SEED_MAX = np.iinfo(np.int32).max

# The furniture densities ``variety="realistic"`` draws from by default.
DEFAULT_FURNITURE_RANGE = (0.25, 3.0)
# The corridor-width factors it draws from (by default only 1: the styles' own).
DEFAULT_CORRIDOR_WIDTH_RANGE = (1.0, 1.0)

#: Version of the buildings this generator makes. Bump it with every change
#: that makes a different building from the same arguments (floor plans,
#: furniture, artefacts, GVG extraction, ray casting, the draws of
#: ``variety="realistic"``, ...): the dataset cache (``cache_dir``) keys every
#: file on it and serves only files of the current version.
#: ``tests/datasets/test_cache.py`` holds a fingerprint of a few buildings
#: that fails when their output changes, as a reminder.
GENERATOR_VERSION = 2


def _keepouts(plan, k, res):
    """Rectangles (m) of space ``k`` that furniture must leave free."""
    s = plan.spaces[k]
    out = []
    for d in plan.doors:
        if k not in (d.a, d.b):
            continue
        side = d.side_of(k)
        reach = 1.0
        pad = 0.3
        f = d.fixed * res
        lo, hi = d.lo * res - pad, d.hi * res + pad
        if side == "W":
            out.append((f, lo, f + reach, hi))
        elif side == "E":
            out.append((f - reach, lo, f, hi))
        elif side == "S":
            out.append((lo, f, hi, f + reach))
        else:
            out.append((lo, f - reach, hi, f))
    if s.label == CORRIDOR:
        # Junctions, and the mouths of alcoves and lounges, stay clear.
        grow = 1.2 if s.kind == "corridor" else 0.5
        a = s.rect
        for m, t in enumerate(plan.spaces):
            if m == k or t.label != CORRIDOR:
                continue
            b = t.rect
            o = (max(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), min(a[3], b[3]))
            if o[0] < o[2] and o[1] < o[3]:
                out.append(
                    (
                        o[0] * res - grow,
                        o[1] * res - grow,
                        o[2] * res + grow,
                        o[3] * res + grow,
                    )
                )
    return out


def _furniture(plan, rng, clutter, furniture=1.0, extra_rng=None, table_legs=None):
    """Furniture shapes of every space.

    ``furniture`` below 1 keeps each piece with probability
    ``clutter * furniture``; above 1 adds ``furniture - 1`` times the extra
    pieces of ``_furniture.add_extras`` (drawn from ``extra_rng``, so that the
    room's own pieces are those of ``furniture=1``).
    """
    res = plan.resolution
    extra = max(furniture - 1.0, 0.0)
    shapes, extras = [], []
    for k, s in enumerate(plan.spaces):
        if s.solid:
            continue
        i0, j0, i1, j1 = s.interior()
        box = (i0 * res, j0 * res, i1 * res, j1 * res)
        if box[2] - box[0] <= 0.5 or box[3] - box[1] <= 0.5:
            continue
        door_sides = [d.side_of(k) for d in plan.doors if k in (d.a, d.b)]
        width = min(box[2] - box[0], box[3] - box[1])
        room, n_own = furnish(
            s.kind,
            box,
            _keepouts(plan, k, res),
            door_sides,
            rng,
            res,
            s.area(res),
            width,
            extra=extra,
            extra_rng=extra_rng,
            table_legs=table_legs,
        )
        shapes += room[:n_own]
        extras += room[n_own:]
    keep_p = clutter * min(furniture, 1.0)
    if keep_p < 1.0 and shapes:
        keep = rng.random(len(shapes)) < keep_p
        shapes = [sh for sh, kept in zip(shapes, keep) if kept]
    if clutter < 1.0 and extras:
        keep = extra_rng.random(len(extras)) < clutter
        extras = [sh for sh, kept in zip(extras, keep) if kept]
    return shapes + extras


def _generate(
    style,
    rng,
    *,
    scale,
    resolution,
    clutter,
    noise,
    furniture=1.0,
    artefacts=None,
    room_sizes="uniform",
    doorway_depth=None,
    corridor_width=1.0,
    dead_ends=0.0,
    table_legs=None,
    large_rooms=0.0,
):
    """Floor plan, occupancy grid, label raster and room raster of a building.

    ``furniture`` above 1 and ``artefacts`` draw from generators spawned from
    ``rng`` (which does not advance it), so with ``furniture <= 1`` and no
    artefacts the building is the one of the same ``rng`` without them, and
    the extras come on top of the same plan and furniture.
    """
    amounts = check_artefacts(artefacts)
    any_artefact = any(v > 0 for v in amounts.values())
    extra_rng = art_rng = None
    if furniture > 1.0 or any_artefact:
        extra_rng, art_rng = rng.spawn(2)
    plan = make_plan(style, rng, scale, resolution, room_sizes, corridor_width)
    if dead_ends > 0:
        # From a stream of its own, spawned after the extras', so that the
        # furniture and artefacts' streams are those without dead ends.
        add_dead_ends(plan, rng.spawn(1)[0], dead_ends)
    if large_rooms > 0:
        # A stream of its own too (after the dead ends' when both are drawn).
        merge_large_rooms(plan, rng.spawn(1)[0], large_rooms)
    ensure_classes(plan, rng)
    plan.exterior_wall = max(2, plan.snap(rng.uniform(0.2, 0.3)))
    set_walls(plan, rng)
    place_doors(plan, rng)
    margin = max(2, plan.snap(1.0))
    raster = rasterise(plan, margin, doorway_depth)
    # Noise first: bumps belong to the walls, not to the furniture (they would
    # close the gaps between stair steps and stall partitions).
    wall_noise(raster, rng, noise, resolution)
    walls = raster.known & ~raster.free & ~raster.specks if any_artefact else None
    if clutter > 0 and furniture > 0:
        plan.furniture = _furniture(
            plan, rng, clutter, furniture, extra_rng, table_legs
        )
        _draw_shapes(raster, plan.furniture, resolution)
    data, labels, rooms = finish(raster)
    if any_artefact:
        placed = raster.known & ~raster.free & ~walls & ~raster.specks
        specks = apply_artefacts(plan, raster, data, walls, placed, amounts, art_rng)
        raster.specks = raster.specks | specks
        labels = np.where(data == 0, labels, 0).astype(labels.dtype)
        rooms = np.where(data == 0, rooms, -1)
    origin = (-margin * resolution, -margin * resolution, 0.0)
    grid = OccupancyGrid(data, resolution, origin)
    return plan, grid, labels, rooms, raster


def _clear_specks_at_nodes(grid, labels, raster, positions, radius=0.3):
    """Remove the noise specks within ``radius`` metres of a GVG node.

    The GVG extraction ignores specks, so a node can land next to (or on) one;
    a robot standing there would have cleared it from its map. The GVG does
    not change: the extraction drops these specks anyway.
    """
    if raster.specks is None or not raster.specks.any() or len(positions) == 0:
        return grid, labels
    rows, cols = np.nonzero(raster.specks)
    xy = grid.cell_to_world(rows, cols)
    dist, _ = cKDTree(positions).query(xy, distance_upper_bound=radius)
    near = np.isfinite(dist)
    if not near.any():
        return grid, labels
    data = grid.data.copy()
    data[rows[near], cols[near]] = 0
    labels = labels.copy()
    labels[rows[near], cols[near]] = raster.labels[rows[near], cols[near]]
    return OccupancyGrid(data, grid.resolution, grid.origin), labels


def _clear_obstacles_under_nodes(grid, labels, raster, positions, params):
    """Free the small obstacles (unknown cells included) that nodes sit on.

    The extraction drops obstacle components smaller than its
    ``min_speck_area``, unknown cells counted as obstacles; the specks the
    generator made are cleared near the nodes already, but a small patch of
    unknown cells (the "unknown" artefact cut by speckle) can be dropped too
    and a node can land on it: a robot standing there has seen that cell.
    """
    cleared = clear_specks_under(
        grid,
        positions,
        unknown=params.get("unknown", "occupied"),
        max_area=params.get("min_speck_area", 0.01),
    )
    if cleared is grid:
        return grid, labels
    freed = (cleared.data == 0) & (grid.data != 0)
    labels = labels.copy()
    labels[freed] = raster.labels[freed]
    return cleared, labels


@validate_params(
    {
        "style": [StrOptions(set(ALL_BUILDING_STYLES)), None],
        "scale": [Interval(numbers.Real, 0.2, 3.0, closed="both")],
        "resolution": [Interval(numbers.Real, 0.02, 0.2, closed="both")],
        "n_beams": [Interval(numbers.Integral, 1, None, closed="left")],
        "max_range": [Interval(numbers.Real, 0, None, closed="neither")],
        "noise_std": [Interval(numbers.Real, 0, None, closed="left")],
        "clutter": [Interval(numbers.Real, 0, 1, closed="both")],
        "wall_noise": [Interval(numbers.Real, 0, None, closed="left")],
        "furniture": [Interval(numbers.Real, 0, 3, closed="both")],
        "artefacts": [Interval(numbers.Real, 0, 1, closed="both"), dict, None],
        "room_sizes": [StrOptions({"uniform", "real"})],
        "corridor_width": [Interval(numbers.Real, 0.5, 3.0, closed="both")],
        "dead_ends": [Interval(numbers.Real, 0, 20, closed="both")],
        "table_legs": [Interval(numbers.Real, 0, 1, closed="both"), None],
        "large_rooms": [Interval(numbers.Real, 0, 20, closed="both")],
        "doorway_depth": [Interval(numbers.Real, 0, 5, closed="both"), None],
        "gvg_params": [dict, None],
        "random_state": ["random_state"],
        "name": [str, None],
        "cache_dir": [str, os.PathLike, None],
    },
    prefer_skip_nested_validation=True,
)
def make_office_building(
    style=None,
    *,
    scale=1.0,
    resolution=0.05,
    n_beams=180,
    max_range=DEFAULT_MAX_RANGE,
    noise_std=0.01,
    clutter=1.0,
    wall_noise=1.0,
    furniture=1.0,
    artefacts=None,
    room_sizes="uniform",
    corridor_width=1.0,
    dead_ends=0.0,
    table_legs=None,
    large_rooms=0.0,
    doorway_depth=None,
    gvg_params=None,
    random_state=None,
    name=None,
    cache_dir=None,
):
    """Make a synthetic office building: its GVG with simulated laser scans.

    The building is a floor plan of corridors and rooms in one of several
    layouts, rasterised to an occupancy grid (0.05 m cells by default) and a
    label raster of the paper's three classes:

    * 1, rooms for few people: single offices (about 9-20 m^2), double offices
      (20-30 m^2), kitchens, bathrooms with stalls, printer rooms, stairwells
      (the steps show as a pattern of thin lines) and elevator lobbies;
    * 2, space for groups: meeting rooms (20-100 m^2, a table and chairs) and
      labs (50-200 m^2, benches along the walls, islands or desk pods);
    * 3, corridors (1.5-3 m wide) with junctions, dead ends, loops, alcoves
      and lounges.

    Walls are 0.1-0.3 m thick, doors 0.8-1.2 m wide (labs have double doors,
    open labs a wide opening). Furniture (desks, tables, chairs, cabinets,
    benches, pillars) and wall noise (small bumps along the walls, specks) make
    what a laser sees of a room depend on more than its size: room sizes of
    classes 1 and 2 overlap, large rooms are cluttered, corridors have alcoves
    and can be wider than an office. Every room has a door to a corridor or to
    a room that has one; every style has rooms of all three classes.

    The generalized Voronoi graph (GVG) of the grid is extracted with
    :func:`sklearn_gvgplace.gvg.extract_gvg` (each node takes the class of its
    cell in the label raster, with a fallback for nodes in doorways) and a
    scan is simulated at every node with
    :func:`sklearn_gvgplace.raycast.simulate_scans`, facing a neighbour.

    Parameters
    ----------
    style : str or None, default=None
        The layout, one of :data:`ALL_BUILDING_STYLES`. ``"corridor"``: a
        straight corridor with rooms on both sides and dead-end branches;
        ``"loop"``: a corridor loop around a core of service and meeting rooms
        (like the Intel lab); ``"L"`` and ``"T"``: two wings whose corridors
        meet at a corner or a T junction; ``"open_lab"``: large labs and open
        lab space between two corridors joined into loops; ``"ring"``: a ring
        corridor around a courtyard with rooms on both of its sides;
        ``"open_plan"``: open-plan office space (desk clusters, wide openings
        instead of doors) split by service cores, along a corridor with
        enclosed offices and meeting rooms; ``"double_loaded"``: one long
        corridor (40-80 m at ``scale=1``) with rooms of whole structural
        modules on both sides. None picks one of the original five
        (:data:`BUILDING_STYLES`) with ``random_state``.
    scale : float, default=1.0
        Size of the building, in [0.2, 3]. At 1 the footprint spans about
        30 m x 11 m (a narrow corridor wing) to 62 m x 45 m (the bounding box
        of an L or a T), 400-1,400 m^2, and the GVG has about 400 to 1,500
        nodes; lengths along the corridors scale with ``scale``, the depths of
        the room rows less (room sizes stay plausible), so 0.5 gives roughly a
        quarter to a third of the nodes (quick demos and tests) and 1.3 reaches
        80 m.
    resolution : float, default=0.05
        Cell size of the grid in metres, in [0.02, 0.2] (the maps of real
        buildings come at 0.025-0.1 m). Every length of the building is in
        metres, so the building does not depend on it, only its raster; at
        cells coarser than about 0.063 m the GVG extraction drops obstacles
        of up to two cells (``min_speck_area`` of ``2.5 * resolution**2``
        instead of 0.01 m^2, unless ``gvg_params`` sets it), so that wall
        noise and table legs stay out of the GVG there too.
    n_beams : int, default=180
        Number of beams of the simulated scans (over 180 degrees).
    max_range : float, default=30.0
        Sensor range in metres; beams without a return are ``inf``.
    noise_std : float, default=0.01
        Standard deviation in metres of the Gaussian range noise.
    clutter : float, default=1.0
        Fraction of the furniture that is drawn, in [0, 1] (each piece is kept
        with this probability); 0 gives empty rooms.
    wall_noise : float, default=1.0
        Amount of wall-edge jitter and specks (0 disables them).
    furniture : float, default=1.0
        Furniture density, in [0, 3]: 0 gives empty rooms, 1 the rooms'
        own furniture, values in between keep each piece with probability
        ``clutter * furniture``, and values above 1 add about
        ``furniture - 1`` times a per-kind number of extra pieces per square
        metre (desks with chairs, cabinets, shelves and boxes along the walls,
        chairs, carts and equipment; cabinets and boxes in corridors wide
        enough), on top of the same own furniture: 3 is a packed building.
        Extra pieces keep clear of the doors and of each other.
    artefacts : float, dict or None, default=None
        Artefacts of a scanned (SLAM) map, added to the occupancy grid only
        (the label raster keeps the floor plan's classes; cells that end up
        occupied or unknown get class 0). A dict gives the amount in [0, 1]
        of each kind in :data:`ARTEFACT_KINDS` (missing kinds 0), a float the
        same amount of every kind, None (or 0) none:

        * ``"thick_walls"``: walls grown into free space by up to 0.12 m, in
          patches of about 1 m (never into a doorway);
        * ``"broken_walls"``: gaps of 0.2-0.7 m in walls, inner and outer,
          where the laser saw through or did not see;
        * ``"glass_walls"``: wall segments between rooms and corridors (and
          between some rooms) missing, or dotted (frames every 0.8-1.6 m and
          a few reflections);
        * ``"speckle"``: isolated occupied specks and a few clumps in free
          space, free holes in walls and furniture;
        * ``"unknown"``: unknown (-1) cells inside the building: unexplored
          rooms (never the largest room of class 1 or 2), the space behind
          furniture and corners the robot did not look into.
    room_sizes : {"uniform", "real"}, default="uniform"
        How room areas are drawn: ``"uniform"`` log-uniformly from each
        kind's range; ``"real"`` from log-normals of real office buildings
        (single offices mostly 10-16 m^2 within 9-20, double offices about
        21-27 within 20-30, meeting rooms 20-60 with a tail to 100, labs
        60-130 with a tail to 200; single offices that come out over 24 m^2
        are double offices), so the two classes still overlap.
    corridor_width : float, default=1.0
        Factor on the widths of the corridors, in [0.5, 3]. At 1 each style
        draws its own, 1.5-3.0 m (the main corridors 1.6-3.0 m, branches and
        cross corridors 1.5-2.4 m); real buildings range wider, from 1.5 m
        in narrow office wings to halls of 4-6 m. The rest of the building
        is drawn as at 1 (the footprint grows by the extra width).
    dead_ends : float, default=0.0
        Mean number of narrow dead-end corridors cut into the room strips,
        in [0, 20] (the number is drawn from a Poisson law; fewer where the
        plan has fewer rooms to cut them from). Each is 1.2-2.0 m wide and
        runs from a corridor through the whole depth of the room it is cut
        from, sometimes closed by a small room; that room keeps the rest and
        may open onto it. The styles draw few such stubs themselves; real
        floors (the Intel lab) have several. At 0 the building is the one
        drawn before this option existed; above 0, the rooms beside the
        stubs and their doors differ.
    table_legs : float or None, default=None
        Chance, in [0, 1], that a meeting room's table is drawn as a laser
        below the table top sees it, by its legs, rather than as a solid
        block (a real scan of a meeting room is mostly open floor ringed by
        chairs). None keeps each layout's own chance: 0.4 for one table,
        0.2 for seminar rows. The floor plan is the same whatever the
        value; the furniture kept at ``furniture`` below 1 differs.
    large_rooms : float, default=0.0
        Mean number of large rooms of class 1 (25-50 m^2) made by joining
        two neighbouring offices, printer rooms or kitchens of one strip,
        in [0, 20] (a Poisson draw; fewer where the plan has fewer such
        pairs). The styles' rooms of class 1 stay under 30 m^2, so without
        them a room's size alone tells class 1 from class 2. At 0 the
        building is the one drawn before this option existed.
    doorway_depth : float or None, default=None
        Which nodes have the category ``"doorway"`` (class 4 of the room /
        corridor / doorway label space): None, those in a door's wall gap
        (0.1-0.3 m deep); a depth in metres, those in a zone that deep
        across the wall around each gap (and at least the gap), whatever
        room kind their cell has. The ipa label maps draw doorways about
        1 m deep (0.9-1.25 m, median of each map); ``doorway_depth=1.0``
        matches them (7 % of the nodes of the default training buildings
        against 1.5 % with the gaps). It changes categories only: grids,
        graphs and the paper-class labels are the same.
    gvg_params : dict, default=None
        Extra keyword arguments of :func:`~sklearn_gvgplace.gvg.extract_gvg`
        (``min_clearance``, ``node_spacing``, ...).
    random_state : int, RandomState instance or None, default=None
        Seeds the style (when None), the floor plan, the furniture, the noise,
        the artefacts, the headings and the scan noise. The same int gives the
        same building; the extra furniture and the artefacts come on top of
        the building the same int gives without them.
    name : str, default=None
        Name of the map; defaults to ``"office-<style>"``.
    cache_dir : str or path-like, default=None
        Folder of a dataset cache (see :func:`make_buildings`): the building
        is loaded from there if it was made before with the same arguments
        (and :data:`GENERATOR_VERSION`), else made and stored there. Needs an
        int ``random_state``. None makes the building without a cache.

    Returns
    -------
    graph : PlaceGraph
        The building's GVG: ``positions`` and ``edges`` of the nodes,
        ``labels`` (1, 2, 3, or -1 for a node with no class nearby),
        ``headings`` and ``scans`` (n_nodes, n_beams), ``grid`` (an
        :class:`~sklearn_gvgplace.OccupancyGrid`: 0 free, 100 occupied, -1
        unknown outside the building, in free pockets cut off by furniture
        and, with ``artefacts``, in unexplored rooms and behind furniture),
        ``label_raster`` (the class of every cell, 0 for walls,
        furniture, doorways and outside) and the node attributes
        ``"clearance"`` (metres, from the GVG), ``"category"`` (the room kind
        of the node's cell: ``"office"``, ``"lab"``, ``"corridor"``, ...,
        ``"doorway"`` or ``"none"``; see ``doorway_depth``) and ``"room"``
        (index of the room in the floor plan, -1 for none).

    See Also
    --------
    make_buildings : A varied set of buildings with distinct names.
    sklearn_gvgplace.gvg.extract_gvg : The GVG of any occupancy grid.
    sklearn_gvgplace.raycast.simulate_scans : Laser scans on any grid.

    Examples
    --------
    >>> from sklearn_gvgplace.datasets import make_office_building
    >>> g = make_office_building("corridor", scale=0.4, random_state=0)
    >>> g.name, g.scans.shape[1], g.grid.resolution
    ('office-corridor', 180, 0.05)
    >>> sorted(set(g.labels.tolist()) - {-1})
    [1, 2, 3]
    >>> bool((g.label_raster[g.grid.occupied] == 0).all())
    True

    A scanned-looking building: packed, thick broken walls, glass, specks and
    unknown rooms, on 0.1 m cells.

    >>> s = make_office_building(
    ...     "double_loaded", scale=0.4, random_state=0, resolution=0.1,
    ...     furniture=2.5, artefacts=0.8, room_sizes="real",
    ... )
    >>> sorted(set(s.labels.tolist()) - {-1})
    [1, 2, 3]
    >>> bool((s.label_raster[s.grid.occupied] == 0).all())
    True
    """
    if cache_dir is not None:
        # Every argument but the folder keys the building.
        params = {k: v for k, v in locals().items() if k not in ("style", "cache_dir")}
        return _cached_building(cache_dir, style, params)
    from ...gvg import extract_gvg

    check_artefacts(artefacts)
    rs = check_random_state(random_state)
    if style is None:
        style = BUILDING_STYLES[rs.randint(len(BUILDING_STYLES))]
    plan_seed, scan_seed = rs.randint(_SEED_MAX, size=2)
    name = f"office-{style}" if name is None else name
    plan, grid, labels, rooms, raster = _generate(
        style,
        np.random.default_rng(plan_seed),
        scale=scale,
        resolution=resolution,
        clutter=clutter,
        noise=wall_noise,
        furniture=furniture,
        artefacts=artefacts,
        room_sizes=room_sizes,
        doorway_depth=doorway_depth,
        corridor_width=corridor_width,
        dead_ends=dead_ends,
        table_legs=table_legs,
        large_rooms=large_rooms,
    )
    params = dict(gvg_params or {})
    coarse = "min_speck_area" not in params and 2.5 * resolution**2 > 0.01
    if coarse:
        params["min_speck_area"] = 2.5 * resolution**2
    if coarse or check_artefacts(artefacts) != check_artefacts(None):
        # Every obstacle the GVG extraction drops (glass frames, wall
        # fragments, table legs at coarse cells) is cleared near the nodes.
        raster.specks = raster.specks | small_obstacles(
            grid, params.get("min_speck_area", 0.01)
        )
    for key in ("labels", "name", "class_names", "resolution", "origin"):
        if key in params:
            raise ValueError(
                f"make_office_building: gvg_params may not set {key!r}; it is "
                "given by the building."
            )
    graph = extract_gvg(
        grid,
        labels=labels,
        name=name,
        class_names=dict(PAPER_CLASS_NAMES),
        **params,
    )
    grid, labels = _clear_specks_at_nodes(grid, labels, raster, graph.positions)
    grid, labels = _clear_obstacles_under_nodes(
        grid, labels, raster, graph.positions, params
    )
    rows, cols = grid.world_to_cell(graph.positions)
    room = rooms[rows, cols]
    kinds = np.array([s.kind for s in plan.spaces] + ["none"], dtype=object)
    category = kinds[np.where(room >= 0, room, len(plan.spaces))]
    if raster.doorway is None:
        doorway = (room < 0) & raster.door_zone[rows, cols]
    else:
        doorway = raster.doorway[rows, cols]
    category[doorway] = "doorway"
    node_attrs = dict(graph.node_attrs)
    node_attrs["category"] = category.astype(str)
    node_attrs["room"] = room
    return scanned_place_graph(
        graph.positions,
        graph.edges,
        labels=graph.labels,
        class_names=graph.class_names,
        grid=grid,
        label_raster=labels,
        name=name,
        node_attrs=node_attrs,
        n_beams=n_beams,
        max_range=max_range,
        noise_std=noise_std,
        random_state=int(scan_seed),
    )


def _cache_key(style, params):
    """The dataset-cache key of ``make_office_building(style, **params)``.

    Every argument of :func:`make_office_building` (defaults filled in, so
    a building keys the same however it was asked for) and the generator's
    version.
    """
    bound = inspect.signature(make_office_building).bind(style, **params)
    bound.apply_defaults()
    arguments = dict(bound.arguments)
    arguments.pop("cache_dir")
    # Without dead ends (and with the layouts' own tables) the building is
    # the one drawn before the option existed: it keeps the key it was
    # cached under.
    if arguments["dead_ends"] == 0:
        arguments.pop("dead_ends")
    if arguments["table_legs"] is None:
        arguments.pop("table_legs")
    if arguments["large_rooms"] == 0:
        arguments.pop("large_rooms")
    seed = arguments["random_state"]
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise ValueError(
            "make_office_building: cache_dir needs an int random_state (the "
            f"same int makes the same building), got {seed!r}."
        )
    return {
        "name": arguments["name"] or "office",
        "generator": "make_office_building",
        "generator_version": GENERATOR_VERSION,
        "arguments": json_key(arguments, "make_office_building's arguments"),
    }


def _cached_building(cache_dir, style, params):
    cache = BuildingCache(cache_dir)
    keys = [_cache_key(style, params)]
    cached = cache.load_all(keys)
    made = [make_office_building(style, **params)] if cached[0] is None else []
    return cache.store_missing(keys, cached, made)[0]


def _realistic_params(
    seed,
    scale,
    furniture_range=DEFAULT_FURNITURE_RANGE,
    corridor_width_range=DEFAULT_CORRIDOR_WIDTH_RANGE,
):
    """The style and keyword arguments of a building of ``variety="realistic"``.

    Drawn from a generator of the building's own ``seed`` (independent of the
    stream :func:`make_office_building` draws from the same seed).
    """
    rng = np.random.default_rng([int(seed), 0x5EED])
    style = ALL_BUILDING_STYLES[int(rng.integers(len(ALL_BUILDING_STYLES)))]
    low, high = furniture_range
    furniture = 0.0 if rng.random() < 0.1 else float(rng.uniform(low, high))
    artefacts = {
        k: (0.0 if rng.random() < 0.3 else float(rng.uniform(0.0, 1.0)))
        for k in ARTEFACT_KINDS
    }
    params = {
        "scale": float(np.clip(scale * rng.uniform(0.6, 1.4), 0.2, 3.0)),
        "resolution": float(rng.choice([0.025, 0.05, 0.1], p=[0.25, 0.5, 0.25])),
        "furniture": furniture,
        "artefacts": artefacts,
        "room_sizes": "real" if rng.random() < 0.6 else "uniform",
        "wall_noise": float(rng.uniform(0.0, 2.0)),
        "noise_std": float(rng.uniform(0.0, 0.03)),
    }
    # Drawn last, so that the draws above are those of the buildings made
    # before the corridor widths were drawn.
    wide = rng.random() >= 0.5
    width = float(rng.uniform(*corridor_width_range))
    params["corridor_width"] = width if wide else 1.0
    return style, params


def _restrict_style(style, styles, seed):
    """``style`` if it is one of ``styles``, else one of ``styles`` drawn
    uniformly from a stream of the building's own ``seed``.

    When ``style`` is uniform over :data:`ALL_BUILDING_STYLES`, the result is
    uniform over ``styles`` (kept with probability k/8, else redrawn), and
    the buildings whose style is allowed stay exactly what they were.
    """
    if style in styles:
        return style
    rng = np.random.default_rng([int(seed), 0x57E1E])
    return styles[int(rng.integers(len(styles)))]


def _stratified_draws(n_buildings, styles, corridor_width_range, rs):
    """The style and corridor-width factor of every building of a stratified set.

    Every block of ``len(styles)`` buildings holds every style once, in an
    order drawn from ``rs``. Half of the buildings (drawn from ``rs``; the
    odd one out by a coin) are wide, and their factors take one value in
    each of as many equal parts of ``corridor_width_range`` (uniform within
    it, in a random order); the others keep 1.
    """
    n, k = int(n_buildings), len(styles)
    blocks = [rs.permutation(k) for _ in range(-(-n // k))]
    drawn = [styles[j] for j in np.concatenate(blocks)[:n]]
    n_wide = n // 2 + int(n % 2 == 1 and rs.random_sample() < 0.5)
    low, high = corridor_width_range
    strata = (rs.permutation(n_wide) + rs.random_sample(n_wide)) / max(n_wide, 1)
    widths = np.ones(n)
    widths[rs.permutation(n)[:n_wide]] = low + (high - low) * strata
    return [(style, float(w)) for style, w in zip(drawn, widths)]


def _plan_buildings(
    n_buildings,
    seeds,
    variety,
    scale,
    kwargs,
    furniture_range=DEFAULT_FURNITURE_RANGE,
    corridor_width_range=DEFAULT_CORRIDOR_WIDTH_RANGE,
    styles=None,
    stratified=None,
):
    """(name, style, keyword arguments) of every building of a set.

    ``styles`` restricts the styles (None: the variety's own); ``stratified``
    is a list of one (style, corridor-width factor) per building that
    overrides the drawn ones.
    """
    if styles is None and variety != "realistic":
        styles = ALL_BUILDING_STYLES if variety == "styles" else BUILDING_STYLES
    jobs = []
    for i, seed in enumerate(seeds):
        if variety == "realistic":
            style, params = _realistic_params(
                seed, scale, furniture_range, corridor_width_range
            )
            if stratified is not None:
                style, params["corridor_width"] = stratified[i]
            elif styles is not None:
                style = _restrict_style(style, styles, seed)
        else:
            style, params = styles[i % len(styles)], {"scale": scale}
        # What the caller passes wins over what the variety draws.
        params.update(kwargs)
        params.update(random_state=seed, name=f"office-{i}-{style}")
        jobs.append((style, params))
    return jobs


def _plan_set(
    n_buildings,
    variety,
    scale,
    kwargs,
    furniture_range,
    corridor_width_range,
    styles,
    stratify,
    random_state,
):
    """The (style, keyword arguments) of every building ``make_buildings``
    makes with these (checked) arguments, without making any."""
    rs = check_random_state(random_state)
    seeds = rs.randint(_SEED_MAX, size=int(n_buildings)).tolist()
    # Drawn after the seeds, so that the seeds do not depend on it.
    stratified = None
    if stratify and variety == "realistic":
        stratified = _stratified_draws(
            n_buildings,
            ALL_BUILDING_STYLES if styles is None else styles,
            corridor_width_range,
            rs,
        )
    return _plan_buildings(
        n_buildings,
        seeds,
        variety,
        scale,
        kwargs,
        furniture_range,
        corridor_width_range,
        styles,
        stratified,
    )


def _check_range(value, name, what, minimum, maximum=np.inf):
    """``(low, high)`` as floats, minimum <= low <= high <= maximum (finite);
    else a clear error."""
    try:
        low, high = (float(v) for v in value)
    except (TypeError, ValueError):
        low = high = np.nan
    if not (np.isfinite(high) and minimum <= low <= high <= maximum):
        bound = "" if maximum == np.inf else f" <= {maximum:g}"
        raise ValueError(
            f"make_buildings: {name} must be two finite {what} (low, high) "
            f"with {minimum:g} <= low <= high{bound}, got {value!r}."
        )
    return low, high


def _check_styles(styles):
    """``styles`` as a tuple of distinct known style names (or None); else a
    clear error."""
    if styles is None:
        return None
    styles = tuple(styles)
    unknown = [s for s in styles if s not in ALL_BUILDING_STYLES]
    if not styles or unknown or len(set(styles)) != len(styles):
        what = (
            f"unknown style(s) {unknown!r}"
            if unknown
            else ("no style" if not styles else "a style given twice")
        )
        raise ValueError(
            f"make_buildings: styles must be distinct names among "
            f"{list(ALL_BUILDING_STYLES)}, got {what} in {styles!r}."
        )
    return styles


def _make_one(style, params):
    return make_office_building(style, **params)


@validate_params(
    {
        "n_buildings": [Interval(numbers.Integral, 1, None, closed="left")],
        "n_jobs": [numbers.Integral, None],
        "variety": [StrOptions(set(VARIETIES)), None],
        "scale": [Interval(numbers.Real, 0.2, 3.0, closed="both")],
        "furniture_range": ["array-like"],
        "corridor_width_range": ["array-like"],
        "styles": ["array-like", None],
        "stratify": ["boolean"],
        "random_state": ["random_state"],
        "cache_dir": [str, os.PathLike, None],
    },
    prefer_skip_nested_validation=False,
)
def make_buildings(
    n_buildings=6,
    *,
    n_jobs=None,
    variety=None,
    scale=1.0,
    furniture_range=DEFAULT_FURNITURE_RANGE,
    corridor_width_range=DEFAULT_CORRIDOR_WIDTH_RANGE,
    styles=None,
    stratify=False,
    random_state=0,
    cache_dir=None,
    **kwargs,
):
    """Make a varied set of synthetic office buildings with distinct names.

    Building ``i`` is named ``"office-<i>-<style>"`` and gets its own seed,
    drawn from ``random_state`` before any building is made (so the set does
    not depend on ``n_jobs``). By default (``variety=None``) building ``i``
    has style ``BUILDING_STYLES[i % 5]`` (a straight corridor, a loop, an L,
    a T, open labs, then again) and the arguments given here.
    ``variety="styles"`` cycles through all of :data:`ALL_BUILDING_STYLES`
    instead; ``variety="realistic"`` draws, for every building from its own
    seed, what makes real maps differ:

    * the style, from all of :data:`ALL_BUILDING_STYLES`;
    * ``furniture``: empty (0) one time in ten, else uniform in
      ``furniture_range`` (by default [0.25, 3]: sparse to packed);
    * ``artefacts``: every kind of :data:`ARTEFACT_KINDS` absent with
      probability 0.3, else uniform in [0, 1];
    * ``resolution``: 0.025, 0.05 or 0.1 m (probabilities 0.25, 0.5, 0.25);
    * ``scale``: ``scale`` times a factor uniform in [0.6, 1.4] (clipped to
      [0.2, 3]);
    * ``room_sizes``: ``"real"`` (probability 0.6) or ``"uniform"``;
    * ``wall_noise`` uniform in [0, 2] and ``noise_std`` in [0, 0.03] m;
    * ``corridor_width``: 1 (each style's own widths) one time in two, else
      uniform in ``corridor_width_range`` (by default [1, 1]: always 1).

    Keyword arguments given in ``**kwargs`` override the drawn values.
    Every style is drawn so that it holds nodes of all three classes; should
    a building lack one all the same, a :class:`UserWarning` names the
    building and the class.

    Parameters
    ----------
    n_buildings : int, default=6
        Number of buildings (the paper uses six maps).
    n_jobs : int, default=None
        Number of processes that make the buildings (joblib; -1 uses all
        cores). None or 1 makes them one after the other in this process.
        The buildings are the same whatever ``n_jobs``.
    variety : {"styles", "realistic"} or None, default=None
        How the buildings differ (see above). None keeps the original
        five-style cycle with the given arguments.
    scale : float, default=1.0
        Size of the buildings (see :func:`make_office_building`); with
        ``variety="realistic"`` the centre of the drawn sizes.
    furniture_range : (float, float), default=(0.25, 3.0)
        With ``variety="realistic"``, the interval the furnished buildings'
        ``furniture`` density is drawn from (uniformly; one building in ten
        stays empty). The other varieties ignore it.
    corridor_width_range : (float, float), default=(1.0, 1.0)
        With ``variety="realistic"``, the interval half of the buildings'
        ``corridor_width`` factor is drawn from (uniformly, within [0.5, 3];
        the other half keep 1). ``(1, 2)`` gives corridors and halls up to
        6 m wide. The buildings' other draws do not depend on it. The other
        varieties ignore it.
    styles : sequence of str or None, default=None
        The styles the buildings take, a subset of
        :data:`ALL_BUILDING_STYLES`; None means the variety's own (the five
        :data:`BUILDING_STYLES` for ``variety=None``, all of them else). The
        default and ``"styles"`` varieties cycle through ``styles`` in the
        given order. With ``variety="realistic"`` every building's style is
        uniform over ``styles``: a building whose drawn style is in
        ``styles`` is exactly the building made without it, the others keep
        every draw but the style, which is drawn again from ``styles``.
    stratify : bool, default=False
        With ``variety="realistic"``, draw the set's styles and corridor
        widths stratified instead of building by building, so that a small
        set is not made of one style, or of narrow corridors only, by
        chance: every block of ``len(styles)`` consecutive buildings holds
        every style once, in an order drawn from ``random_state``; half of
        the buildings (drawn from it) get wide corridors, whose factors take
        one value in each of as many equal parts of
        ``corridor_width_range``; the others keep 1. The buildings' other
        draws stay theirs. The other varieties ignore it: their cycle
        already holds every style once per block.
    random_state : int, RandomState instance or None, default=0
        Seeds the buildings; the default gives the same set every time.
    cache_dir : str or path-like, default=None
        Folder of a dataset cache, so that a second run loads the buildings
        instead of making them again. Every building made is stored there as
        one ``.npz`` file (no pickle; see :doc:`/data_formats`), keyed by
        :data:`GENERATOR_VERSION` and every argument that makes it (style,
        the drawn variety, ``scale``, its seed, ``**kwargs``, ...); a
        building found there under its key is loaded, bit for bit the one
        made, the others are made (with ``n_jobs``) and stored. A file of
        another version or key is never served; one that cannot be read
        (truncated, corrupt) is made again with a :class:`UserWarning`
        naming it. The folder is created if missing; one that cannot be
        written gives a :class:`UserWarning` and the buildings are made
        without being stored (a read-only cache still serves what it holds).
        Processes may share the folder: files are written whole, through a
        temporary file and a rename. None (default) uses no cache.
    **kwargs : dict
        Further keyword arguments of :func:`make_office_building`
        (``resolution``, ``noise_std``, ``clutter``, ``furniture``,
        ``artefacts``, ...); not ``style``, ``name`` or ``random_state``.

    Returns
    -------
    graphs : list of PlaceGraph
        The buildings, ready for :meth:`NodeTable.from_graphs
        <sklearn_gvgplace.NodeTable.from_graphs>`.

    Examples
    --------
    >>> from sklearn_gvgplace import NodeTable
    >>> from sklearn_gvgplace.datasets import make_buildings
    >>> graphs = make_buildings(2, scale=0.3, random_state=0)
    >>> [g.name for g in graphs]
    ['office-0-corridor', 'office-1-loop']
    >>> X = NodeTable.from_graphs(graphs)
    >>> X.n_maps, len(X) == sum(g.n_nodes for g in graphs)
    (2, True)

    Buildings of realistic variety (``n_jobs=2`` would give the same ones):

    >>> mixed = make_buildings(3, scale=0.3, variety="realistic")
    >>> [g.name for g in mixed]
    ['office-0-ring', 'office-1-open_lab', 'office-2-ring']
    >>> sorted({g.grid.resolution for g in mixed})
    [0.025, 0.05, 0.1]

    The same draw without open-plan buildings (only the open-plan one
    changes, and only its style), and a draw that holds every style once:

    >>> styles = [s for s in ALL_BUILDING_STYLES if s != "open_plan"]
    >>> kwargs = dict(scale=0.3, variety="realistic", random_state=5)
    >>> [g.name for g in make_buildings(2, **kwargs)]
    ['office-0-double_loaded', 'office-1-open_plan']
    >>> [g.name for g in make_buildings(2, styles=styles, **kwargs)]
    ['office-0-double_loaded', 'office-1-corridor']
    >>> [g.name for g in make_buildings(3, styles=["ring", "L", "T"],
    ...                                 stratify=True, **kwargs)]
    ['office-0-T', 'office-1-ring', 'office-2-L']

    With a dataset cache, a second run loads the buildings the first made:

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     made = make_buildings(2, scale=0.3, cache_dir=folder)
    ...     loaded = make_buildings(2, scale=0.3, cache_dir=folder)
    >>> bool((loaded[1].scans == made[1].scans).all()), loaded[1].name
    (True, 'office-1-loop')
    """
    for key in ("style", "name", "random_state"):
        if key in kwargs:
            raise ValueError(
                f"make_buildings: {key!r} is set per building; it cannot be "
                "passed through **kwargs."
            )
    if "artefacts" in kwargs:
        check_artefacts(kwargs["artefacts"], caller="make_buildings")
    furniture_range = _check_range(furniture_range, "furniture_range", "densities", 0.0)
    corridor_width_range = _check_range(
        corridor_width_range, "corridor_width_range", "factors", 0.5, 3.0
    )
    jobs = _plan_set(
        n_buildings,
        variety,
        scale,
        kwargs,
        furniture_range,
        corridor_width_range,
        _check_styles(styles),
        stratify,
        random_state,
    )
    if cache_dir is not None:
        cache = BuildingCache(cache_dir)
        keys = [_cache_key(style, params) for style, params in jobs]
        cached = cache.load_all(keys)
        jobs = [job for job, graph in zip(jobs, cached) if graph is None]
    graphs = parallel_starmap(_make_one, jobs, n_jobs=n_jobs)
    if cache_dir is not None:
        graphs = cache.store_missing(keys, cached, graphs)
    for g in graphs:
        present = set(np.unique(g.labels).tolist())
        for c in sorted(set(PAPER_CLASS_NAMES) - present):
            warnings.warn(
                f"make_buildings: building {g.name!r} has no node of class {c} "
                f"({PAPER_CLASS_NAMES[c]!r}).",
                UserWarning,
                stacklevel=2,
            )
    return graphs
