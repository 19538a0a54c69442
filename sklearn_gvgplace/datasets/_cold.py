"""The COLD database (Pronobis & Caputo, IJRR 2009): place graphs of real buildings.

A COLD sequence folder holds ``map.yaml`` + ``map.png`` (a ROS ``map_server``
laser map), ``topo_nodes.dat`` (a place graph with room categories),
``topo_rooms.dat`` (the room of each node) and ``labels.json`` (room outlines
in metres).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from scipy import ndimage

from .._graph import PAPER_CLASS_NAMES
from ..utils._sensor import DEFAULT_MAX_RANGE
from . import _io
from ._grid_geometry import (
    clear_specks_under,
    crop_to_known,
    label_by_rooms,
    rasterize_rooms,
)
from ._ros import read_ros_map
from ._scans import scanned_place_graph

__all__ = [
    "COLD_CATEGORIES",
    "COLD_PAPER_CLASSES",
    "load_cold",
    "load_cold_sequences",
    "read_cold_topo_nodes",
    "read_cold_room_outlines",
]

#: Every COLD place category code, in the order of ``categories_full.yaml``.
COLD_CATEGORIES = (
    "OC",
    "DW",
    "CR",
    "AT",
    "ST",
    "EV",
    "1PO",
    "2PO",
    "PRO",
    "MPO",
    "LO",
    "LAB",
    "RL",
    "LR",
    "TR",
    "BA",
    "KT",
    "MR",
    "LMR",
    "CF",
    "UT",
    "WS",
    "PT",
    "PA",
    "UN",
)

#: The paper's class of each COLD category: 1 space for few people, 2 space
#: for groups, 3 corridor, -1 no class (doorways, unknown, and ``OC``).
COLD_PAPER_CLASSES = {
    **dict.fromkeys(
        ("1PO", "2PO", "PRO", "MPO", "LO", "KT", "BA", "PT", "PA", "UT", "ST", "EV"),
        1,
    ),
    **dict.fromkeys(("MR", "LMR", "CF", "LAB", "RL", "LR", "TR", "WS"), 2),
    **dict.fromkeys(("CR", "AT"), 3),
    **dict.fromkeys(("DW", "UN", "OC"), -1),
}

# Metres around the room outlines that the GVG of gvg_region="rooms" may use.
_ROOM_MARGIN = 0.5

_RAW_CLASS_NAMES = dict(enumerate(COLD_CATEGORIES))
_RAW_CODE = {code: k for k, code in _RAW_CLASS_NAMES.items()}
_ROOM_NAME = re.compile(r"^[^-\s]+-([^-\s]+)-[^-\s]+$")

# topo_nodes.dat: the fixed fields of a line, then (neighbour, distance, view).
_NODE_FIELDS = (
    "id",
    "placeholder",
    "x",
    "y",
    "x2",
    "y2",
    "anchor_x",
    "anchor_y",
    "label",
    "timestamp",
)


def _check_category(code, path, line, field):
    if code not in _RAW_CODE:
        raise _io.fail(
            path,
            f"{_io.safe_repr(code)} is not a COLD place category (known: "
            f"{', '.join(COLD_CATEGORIES)}).",
            line,
            field,
        )
    return code


def read_cold_topo_nodes(path):
    """Read a COLD ``topo_nodes.dat`` place graph.

    One node a line: ``id placeholder x y x2 y2 anchor_x anchor_y LABEL
    timestamp`` followed by any number of ``neighbour_id distance view_index``
    triples (``neighbour_id = -1``: no neighbour in that slot). ``(x, y)`` is
    the node's position in metres, ``LABEL`` a COLD category code
    (:data:`COLD_CATEGORIES`).

    Parameters
    ----------
    path : str or path-like
        The ``topo_nodes.dat`` file.

    Returns
    -------
    nodes : dict
        ``"node_id"`` (n,) int, ``"positions"`` (n, 2), ``"category"`` (n,)
        str, ``"timestamp"`` (n,), ``"edges"`` (E, 2) row indices, each
        undirected pair once (neighbour lists made symmetric: a pair listed by
        either node is an edge), ``"n_asymmetric"``: pairs listed by one node
        only, ``"lines"`` (n,): the 1-based line of each node.

    Raises
    ------
    ValueError
        Naming the file, line and field: a truncated line, neighbour fields
        that do not come in triples, a non-numeric or NaN field, an unknown
        category, a duplicate node id, a neighbour id that is no node, a node
        listed as its own neighbour, or a file without nodes.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from sklearn_gvgplace.datasets import read_cold_topo_nodes
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "topo_nodes.dat"
    >>> _ = f.write_text("0 0 0.0 0.0 0 0 0 0 CR 1.0 1 0.4 2 -1 -1.0 0\\n"
    ...                  "1 0 0.4 0.0 0 0 0 0 1PO 2.0 -1 -1.0 3\\n")
    >>> nodes = read_cold_topo_nodes(f)
    >>> nodes["category"].tolist(), nodes["edges"].tolist(), nodes["n_asymmetric"]
    (['CR', '1PO'], [[0, 1]], 1)
    """
    path = _io.as_path(path, "read_cold_topo_nodes: path")
    text = _io.read_text(path)
    ids, lines, xy, cats, stamps, links = [], [], [], [], [], []
    n_fixed = len(_NODE_FIELDS)
    for line, tokens in _io.split_lines(text):
        if len(tokens) < n_fixed:
            raise _io.fail(
                path,
                f"a node line needs at least {n_fixed} fields "
                f"({' '.join(_NODE_FIELDS)}), this one has {len(tokens)}.",
                line,
            )
        extra = len(tokens) - n_fixed
        if extra % 3:
            raise _io.fail(
                path,
                f"the neighbour fields must come in triples (neighbour_id distance "
                f"view_index); there are {extra} after the timestamp.",
                line,
            )
        ids.append(_io.to_int(tokens[0], path, line, "id"))
        _io.to_int(tokens[1], path, line, "placeholder")
        for k, name in enumerate(_NODE_FIELDS[2:8], start=2):
            _io.to_float(tokens[k], path, line, name)
        xy.append((float(tokens[2]), float(tokens[3])))
        cats.append(_check_category(tokens[8], path, line, "label"))
        stamps.append(_io.to_float(tokens[9], path, line, "timestamp"))
        for k in range(n_fixed, len(tokens), 3):
            slot = (k - n_fixed) // 3
            nid = _io.to_int(tokens[k], path, line, f"neighbour_id[{slot}]")
            _io.to_float(tokens[k + 1], path, line, f"distance[{slot}]")
            _io.to_int(tokens[k + 2], path, line, f"view_index[{slot}]")
            if nid == -1:
                continue
            if nid < -1:
                raise _io.fail(
                    path,
                    f"{nid} is no node id (-1 marks an empty slot).",
                    line,
                    f"neighbour_id[{slot}]",
                )
            links.append((len(ids) - 1, nid, line, slot))
        lines.append(line)
    if not ids:
        raise _io.fail(path, "holds no node.")
    index = _io.index_ids(ids, path, lines)
    pairs = []
    for row, nid, line, slot in links:
        if nid not in index:
            raise _io.fail(
                path,
                f"node {ids[row]} lists neighbour {nid}, which is no node of the file.",
                line,
                f"neighbour_id[{slot}]",
            )
        if index[nid] == row:
            raise _io.fail(
                path,
                f"node {ids[row]} lists itself as a neighbour.",
                line,
                f"neighbour_id[{slot}]",
            )
        pairs.append((row, index[nid]))
    pairs = np.array(pairs, dtype=np.int64).reshape(-1, 2)
    directed = np.unique(pairs, axis=0)
    canonical = np.unique(np.sort(directed, axis=1), axis=0)
    n_asymmetric = 2 * canonical.shape[0] - directed.shape[0]
    return {
        "node_id": np.array(ids, dtype=np.int64),
        "positions": np.array(xy, dtype=float).reshape(-1, 2),
        "category": np.array(cats, dtype=object).astype(str),
        "timestamp": np.array(stamps, dtype=float),
        "edges": canonical,
        "n_asymmetric": int(n_asymmetric),
        "lines": np.array(lines, dtype=np.int64),
    }


def _read_topo_rooms(path, node_ids):
    """Room id (a string such as ``"1-CR-1"``) of each node, "" when not listed."""
    text = _io.read_text(path)
    index = {int(v): k for k, v in enumerate(node_ids)}
    rooms = [""] * len(node_ids)
    first = {}
    for line, tokens in _io.split_lines(text):
        if len(tokens) != 2:
            raise _io.fail(
                path,
                f"a line must be 'node_id room_id', this one has {len(tokens)} fields.",
                line,
            )
        nid = _io.to_int(tokens[0], path, line, "node_id")
        if nid not in index:
            raise _io.fail(
                path, f"node {nid} is not in topo_nodes.dat.", line, "node_id"
            )
        if nid in first:
            raise _io.fail(
                path,
                f"node {nid} is given twice (first on line {first[nid]}).",
                line,
                "node_id",
            )
        first[nid] = line
        rooms[index[nid]] = tokens[1]
    return np.array(rooms, dtype=object).astype(str)


def read_cold_room_outlines(path):
    """Read the room outlines of a COLD ``labels.json``.

    The file maps room names ``"<floor>-<CATEGORY>-<n>"`` to outlines, each a
    list of wall segments ``[[x1, y1, z], [x2, y2, z]]`` in metres. A
    room's polygon is the closed chain of its segments in file order (each
    segment's end is joined to the next one's start, the last one's to the
    first's), which also closes the small gaps the outlines have.

    Parameters
    ----------
    path : str or path-like
        The ``labels.json`` file.

    Returns
    -------
    rooms : list of (str, str, ndarray of shape (k, 2, 2))
        ``(room_name, category, edges)`` per room, ``edges`` the closed
        polygon's edges as start and end points.

    Raises
    ------
    ValueError
        Naming the file and the room: invalid JSON, a missing ``"rooms"``
        mapping or ``"outline"``, a segment that is not two points of two or
        three finite numbers, a name without a known category code.

    Examples
    --------
    >>> import json, tempfile, pathlib
    >>> from sklearn_gvgplace.datasets import read_cold_room_outlines
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "labels.json"
    >>> square = [[[0, 0, 0], [2, 0, 0]], [[2, 0, 0], [2, 2, 0]],
    ...           [[2, 2, 0], [0, 2, 0]], [[0, 2, 0], [0, 0, 0]]]
    >>> _ = f.write_text(json.dumps({"rooms": {"1-KT-1": {"outline": square}}}))
    >>> [(name, cat, edges.shape) for name, cat, edges in read_cold_room_outlines(f)]
    [('1-KT-1', 'KT', (4, 2, 2))]
    """
    path = _io.as_path(path, "read_cold_room_outlines: path")
    doc = _io.load_json(path)
    if not isinstance(doc, dict) or not isinstance(doc.get("rooms"), dict):
        raise _io.fail(path, "must be an object with a 'rooms' mapping.")
    out = []
    for name, room in doc["rooms"].items():
        field = f"rooms.{name}"
        match = _ROOM_NAME.match(name)
        if match is None:
            raise _io.fail(
                path,
                "a room name must read '<floor>-<CATEGORY>-<n>'.",
                field=field,
            )
        category = _check_category(match.group(1), path, None, field)
        outline = room.get("outline") if isinstance(room, dict) else None
        if not isinstance(outline, list) or len(outline) < 2:
            raise _io.fail(
                path,
                "must hold an 'outline' list of at least two wall segments.",
                field=field,
            )
        segments = np.empty((len(outline), 2, 2))
        for k, seg in enumerate(outline):
            ok = (
                isinstance(seg, list)
                and len(seg) == 2
                and all(
                    isinstance(p, list)
                    and len(p) in (2, 3)
                    and all(
                        isinstance(v, (int, float)) and not isinstance(v, bool)
                        for v in p
                    )
                    for p in seg
                )
            )
            if ok:
                segments[k] = [seg[0][:2], seg[1][:2]]
                ok = bool(np.all(np.isfinite(segments[k])))
            if not ok:
                raise _io.fail(
                    path,
                    f"segment {k} must be two points [x, y, z] of finite numbers, "
                    f"got {_io.safe_repr(seg)}.",
                    field=f"{field}.outline",
                )
        starts = segments[:, 0]
        ends = segments[:, 1]
        # The closed chain: every segment, plus the joins end[k] -> start[k+1].
        joins = np.stack([ends, np.roll(starts, -1, axis=0)], axis=1)
        gap = np.linalg.norm(joins[:, 0] - joins[:, 1], axis=1) > 0
        out.append((name, category, np.concatenate([segments, joins[gap]])))
    return out


def _class_labels(categories, classes):
    if classes == "paper":
        labels = np.array([COLD_PAPER_CLASSES.get(c, -1) for c in categories])
        return labels.astype(np.int64), dict(PAPER_CLASS_NAMES)
    labels = np.array([_RAW_CODE.get(c, -1) for c in categories])
    return labels.astype(np.int64), dict(_RAW_CLASS_NAMES)


def _sequence_name(folder):
    folder = Path(folder).resolve()
    return f"{folder.parent.name}/{folder.name}"


def load_cold(
    sequence_dir,
    graph="topomap",
    *,
    classes="paper",
    unknown="occupied",
    heading="neighbor",
    n_beams=180,
    fov=np.pi,
    max_range=DEFAULT_MAX_RANGE,
    noise_std=0.0,
    crop=True,
    gvg_region="rooms",
    gvg_params=None,
    random_state=None,
    max_pixels=_io.DEFAULT_MAX_PIXELS,
    name=None,
):
    """Load a COLD sequence folder as a labelled place graph with laser scans.

    The folder holds ``map.yaml`` + ``map.png`` (read with
    :func:`read_ros_map`; the YAML names ``map.pgm``, the PNG with the same
    pixels is read instead), ``topo_nodes.dat``, ``topo_rooms.dat`` and
    ``labels.json``. Scans are ray-cast on the map at the node positions
    (:func:`sklearn_gvgplace.raycast.simulate_scans`): COLD ships no laser
    scans with its place graphs.

    Parameters
    ----------
    sequence_dir : str or path-like
        A sequence folder, e.g. ``.../cold/Freiburg/seq1``.
    graph : {"topomap", "gvg"}, default="topomap"
        ``"topomap"``: the nodes of ``topo_nodes.dat`` at their ``(x, y)``,
        with their categories; the neighbour lists are made symmetric (a pair
        listed by either node is an edge). ``"gvg"``: the generalized Voronoi
        graph of the map (:func:`sklearn_gvgplace.gvg.extract_gvg`), each node
        labelled by the room outline of ``labels.json`` that contains it (the
        smallest one where outlines overlap, e.g. a doorway inside a room);
        nodes in no outline are unlabelled.
    classes : {"paper", "raw"}, default="paper"
        ``"paper"``: the paper's three classes (:data:`COLD_PAPER_CLASSES`:
        1 offices, kitchens, bathrooms, printer rooms, stairs, elevators;
        2 meeting rooms, labs, workshops; 3 corridors and anterooms); doorways
        (DW), unknown (UN) and OC are unlabelled (-1). ``"raw"``: one class
        per COLD category, its index in :data:`COLD_CATEGORIES`, named by its
        code. Either way the codes are in ``node_attrs["category"]``.
    unknown : {"occupied", "free"}, default="occupied"
        Whether unknown map cells stop a ray (and block the GVG) like
        occupied cells, or count as free.
    heading : {"neighbor", "random", "zero"} or array-like, default="neighbor"
        Heading policy of :func:`~sklearn_gvgplace.raycast.simulate_scans`.
    n_beams : int, default=180
        Beams per scan, spread over ``fov`` and centred on the heading.
    fov : float, default=pi
        Field of view of the scans, radians.
    max_range : float, default=30.0
        Range of the simulated sensor, metres.
    noise_std : float, default=0.0
        Gaussian range noise in metres. The map is a real SLAM map and
        carries real noise already, hence no extra noise by default.
    crop : bool, default=True
        Crop the map to its known cells (:func:`crop_to_known`) before
        anything else: COLD maps are about 5,000 x 5,000 cells, almost all
        unknown. Results do not change, only the time.
    gvg_region : {"rooms", "map"}, default="rooms"
        ``graph="gvg"`` only. ``"rooms"``: the GVG of the free space inside
        the room outlines (cells outside every outline block it), so every
        node lies in an annotated room; the scans still see the whole map.
        ``"map"``: the GVG of the whole map; the COLD maps show much more than
        the annotated rooms (the laser saw into rooms never visited), and
        30-85 % of those nodes lie in an outline.
    gvg_params : dict, default=None
        Keyword arguments for :func:`~sklearn_gvgplace.gvg.extract_gvg`
        (``graph="gvg"`` only).
    random_state : int, RandomState instance or None, default=None
        Seeds the headings and the noise.
    max_pixels : int, default=100_000_000
        Pixel limit of the map image.
    name : str, default=None
        Name of the graph; None gives ``"<building>/<sequence>"`` from the
        folder, e.g. ``"Freiburg/seq1"``.

    Returns
    -------
    graph : PlaceGraph
        With ``scans``, ``labels``, ``class_names``, ``grid`` (the cropped
        map; for ``"gvg"`` with the few obstacle specks that GVG nodes sit on
        made free, see :func:`clear_specks_under`), ``label_raster`` (for
        ``"gvg"``: the class of each cell by the room outlines, 0 = none) and
        node attributes ``"category"`` (COLD codes, ``""`` for a GVG node
        outside every room) and ``"room"`` (room name such as ``"1-CR-1"``);
        for ``"topomap"`` also ``"node_id"`` (the ids of ``topo_nodes.dat``)
        and ``"timestamp"``; for ``"gvg"`` also
        ``"clearance"``.

    Raises
    ------
    ValueError
        For a missing file or a malformed one, naming the file, line and
        field (see :func:`read_cold_topo_nodes`, :func:`read_ros_map`,
        :func:`read_cold_room_outlines`).

    See Also
    --------
    load_cold_sequences : every sequence under a COLD root folder.

    Examples
    --------
    A tiny sequence folder, written on the fly:

    >>> import json, tempfile, pathlib
    >>> import numpy as np
    >>> from PIL import Image
    >>> from sklearn_gvgplace.datasets import load_cold
    >>> seq = pathlib.Path(tempfile.mkdtemp()) / "Tiny" / "seq1"
    >>> seq.mkdir(parents=True)
    >>> pixels = np.full((60, 100), 205, dtype=np.uint8)   # unknown
    >>> pixels[10:50, 10:90] = 0                           # walls
    >>> pixels[12:48, 12:88] = 254                         # a 3.04 m x 1.44 m room
    >>> Image.fromarray(pixels).save(seq / "map.png")
    >>> _ = (seq / "map.yaml").write_text(
    ...     "image: map.pgm\\nresolution: 0.04\\norigin: [0.0, 0.0, 0.0]\\n"
    ...     "negate: 0\\noccupied_thresh: 0.65\\nfree_thresh: 0.196\\n")
    >>> _ = (seq / "topo_nodes.dat").write_text(
    ...     "0 0 1.0 1.2 0 0 0 0 CR 1.0 1 0.5 0\\n"
    ...     "1 0 1.5 1.2 0 0 0 0 CR 2.0 0 0.5 4 2 0.5 0\\n"
    ...     "2 0 2.0 1.2 0 0 0 0 DW 3.0 1 0.5 4\\n")
    >>> _ = (seq / "topo_rooms.dat").write_text("0 1-CR-1\\n1 1-CR-1\\n2 1-DW-1\\n")
    >>> g = load_cold(seq, random_state=0)
    >>> g.name, g.n_nodes, g.n_edges, g.labels.tolist()
    ('Tiny/seq1', 3, 2, [3, 3, -1])
    >>> g.node_attrs["category"].tolist(), g.scans.shape
    (['CR', 'CR', 'DW'], (3, 180))
    """
    if graph not in ("topomap", "gvg"):
        raise ValueError(f"load_cold: graph must be 'topomap' or 'gvg', got {graph!r}.")
    if classes not in ("paper", "raw"):
        raise ValueError(
            f"load_cold: classes must be 'paper' or 'raw', got {classes!r}."
        )
    if unknown not in ("occupied", "free"):
        raise ValueError(
            f"load_cold: unknown must be 'occupied' or 'free', got {unknown!r}."
        )
    if gvg_region not in ("rooms", "map"):
        raise ValueError(
            f"load_cold: gvg_region must be 'rooms' or 'map', got {gvg_region!r}."
        )
    folder = _io.as_dir(sequence_dir, "load_cold: sequence_dir")
    name = _sequence_name(folder) if name is None else str(name)
    grid = read_ros_map(folder / "map.yaml", max_pixels=max_pixels).grid
    if crop:
        grid = crop_to_known(grid)

    if graph == "topomap":
        nodes = read_cold_topo_nodes(folder / "topo_nodes.dat")
        rooms_file = folder / "topo_rooms.dat"
        if rooms_file.is_file():
            rooms = _read_topo_rooms(rooms_file, nodes["node_id"])
        else:
            rooms = np.full(nodes["node_id"].size, "", dtype=str)
        categories = nodes["category"]
        labels, class_names = _class_labels(categories, classes)
        outside = ~grid.contains(nodes["positions"])
        if outside.any():
            k = int(np.flatnonzero(outside)[0])
            raise _io.fail(
                folder / "topo_nodes.dat",
                f"node {nodes['node_id'][k]} at {tuple(nodes['positions'][k])} lies "
                f"outside the map (extent {grid.extent}).",
                int(nodes["lines"][k]),
            )
        positions, edges, label_raster = nodes["positions"], nodes["edges"], None
        node_attrs = {
            "node_id": nodes["node_id"],
            "category": categories,
            "room": rooms,
            "timestamp": nodes["timestamp"],
        }
    else:
        from ..gvg import extract_gvg

        rooms = read_cold_room_outlines(folder / "labels.json")
        params = dict(gvg_params or {})
        params.setdefault("unknown", unknown)
        room_of_cell = rasterize_rooms(grid, rooms)
        if gvg_region == "rooms":
            # The map shows more than the annotated rooms (the laser saw into
            # rooms never visited): the GVG keeps to the annotated space, the
            # scans still see the whole map.
            # Outlines are drawn along the walls; a margin lets the real walls,
            # not the outlines, shape the passages through the doors.
            outside = (
                ndimage.distance_transform_edt(room_of_cell < 0) * grid.resolution
                > _ROOM_MARGIN
            )
            blocked = grid.obstacle_mask(params.pop("unknown")) | outside
            args = (blocked, grid.resolution, grid.origin)
            where = "inside the room outlines of labels.json"
        else:
            args = (grid,)
            where = "on the map"
        try:
            gvg = extract_gvg(*args, name=name, **params)
        except ValueError as exc:
            raise _io.fail(
                folder / "map.yaml", f"no GVG can be extracted {where}: {exc}"
            ) from None
        grid = clear_specks_under(
            grid, gvg.positions, unknown, params.get("min_speck_area", 0.01)
        )
        room_names, categories = label_by_rooms(gvg.positions, rooms)
        labels, class_names = _class_labels(categories, classes)
        cell_cats = np.array([cat for _, cat, _ in rooms] + [""], dtype=object)
        room_labels, _ = _class_labels(cell_cats, classes)
        label_raster = np.maximum(room_labels, 0)[room_of_cell]
        positions, edges = gvg.positions, gvg.edges
        node_attrs = dict(gvg.node_attrs)
        node_attrs.update(category=categories, room=room_names)
    # Duplicate on purpose: this loader and load_labeled_grid pass their own
    # public parameters by name to the one scan step they share.
    return scanned_place_graph(
        positions,
        edges,
        labels=labels,
        class_names=class_names,
        grid=grid,
        label_raster=label_raster,
        name=name,
        node_attrs=node_attrs,
        n_beams=n_beams,
        fov=fov,
        max_range=max_range,
        noise_std=noise_std,
        heading=heading,
        unknown=unknown,
        random_state=random_state,
    )


def _sequence_key(path):
    digits = re.findall(r"\d+", path.name)
    return (int(digits[-1]) if digits else -1, path.name)


def load_cold_sequences(root, buildings=None, **kwargs):
    """Load every COLD sequence under ``root`` (``<root>/<Building>/<seqN>/``).

    Parameters
    ----------
    root : str or path-like
        The COLD folder, holding one folder per building, each holding one
        folder per sequence with a ``topo_nodes.dat``.
    buildings : sequence of str, default=None
        Only these buildings (folder names, e.g. ``["Freiburg"]``); None
        loads all.
    **kwargs
        Passed to :func:`load_cold` (``graph``, ``classes``,
        ``random_state``, ...). An integer ``random_state`` is offset by the
        sequence's position, so sequences get different headings.

    Returns
    -------
    graphs : list of PlaceGraph
        Ordered by building, then sequence number; named
        ``"<building>/<sequence>"``.

    Examples
    --------
    >>> import tempfile
    >>> from sklearn_gvgplace.datasets import load_cold_sequences
    >>> load_cold_sequences(tempfile.mkdtemp())
    Traceback (most recent call last):
    ...
    ValueError: load_cold_sequences: no COLD sequence folder ...
    """
    root = _io.as_dir(root, "load_cold_sequences: root")
    if isinstance(buildings, str):
        buildings = [buildings]
    folders = []
    for building in sorted(p for p in root.iterdir() if p.is_dir()):
        if buildings is not None and building.name not in buildings:
            continue
        seqs = [p for p in building.iterdir() if (p / "topo_nodes.dat").is_file()]
        folders.extend(sorted(seqs, key=_sequence_key))
    if buildings is not None:
        found = {p.parent.name for p in folders}
        missing = sorted(set(buildings) - found)
        if missing:
            raise ValueError(
                f"load_cold_sequences: no sequence of building(s) {missing} under "
                f"{str(root)!r}."
            )
    if not folders:
        raise ValueError(
            "load_cold_sequences: no COLD sequence folder "
            f"(<building>/<seq>/topo_nodes.dat) under {str(root)!r}."
        )
    seed = kwargs.pop("random_state", None)
    graphs = []
    for k, folder in enumerate(folders):
        rs = seed + k if isinstance(seed, (int, np.integer)) else seed
        graphs.append(load_cold(folder, random_state=rs, **kwargs))
    return graphs
