"""The loaders on the real files of ../shared/data (skipped when absent).

Expected figures are computed here from the files with independent, minimal
readings (plain string operations, PIL and yaml), not taken from the loaders.
"""

import os
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from sklearn_gvgplace import NodeTable
from sklearn_gvgplace.datasets import (
    assign_nearest_scans,
    load_cold,
    load_cold_sequences,
    load_labeled_grid,
    read_carmen_log,
    read_cold_room_outlines,
    read_ros_map,
)
from sklearn_gvgplace.datasets._grid_geometry import label_by_rooms


def _data_dir():
    env = os.environ.get("GVGPLACE_DATA_DIR")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2].parent / "shared" / "data"


DATA = _data_dir()
COLD = DATA / "cold"

# The README's node counts, checked against the files below.
README_COUNTS = {
    "Freiburg/seq1": 88,
    "Freiburg/seq2": 142,
    "Freiburg/seq3": 91,
    "Saarbrucken/seq1": 75,
    "Saarbrucken/seq2": 222,
    "Saarbrucken/seq3": 52,
    "Saarbrucken/seq4": 83,
}
SEQUENCES = sorted(README_COUNTS)

# The paper's classes exactly as the data README lists them.
README_PAPER = {
    1: ["1PO", "2PO", "PRO", "MPO", "LO", "KT", "BA", "PT", "PA", "UT", "ST", "EV"],
    2: ["MR", "LMR", "CF", "LAB", "RL", "LR", "TR", "WS"],
    3: ["CR", "AT"],
    -1: ["DW", "UN"],
}
PAPER_OF = {code: cls for cls, codes in README_PAPER.items() for code in codes}


def _need(path):
    if not path.exists():
        pytest.skip(f"real data not found at {path} (set GVGPLACE_DATA_DIR)")
    return path


def _topo_lines(seq):
    text = (_need(COLD / seq) / "topo_nodes.dat").read_text()
    return [line.split() for line in text.splitlines() if line.strip()]


def _raw_pixels(seq):
    """The map image and its YAML, read without the package."""
    folder = COLD / seq
    meta = yaml.safe_load((folder / "map.yaml").read_text())
    with Image.open(folder / "map.png") as im:
        return np.asarray(im), meta


@pytest.fixture(scope="module")
def topomaps():
    _need(COLD)
    graphs = load_cold_sequences(COLD, random_state=0)
    return {g.name: g for g in graphs}


def test_all_sequences_found(topomaps):
    assert sorted(topomaps) == SEQUENCES
    X = NodeTable.from_graphs(list(topomaps.values()))
    assert len(X) == sum(README_COUNTS.values())
    assert X.scans.shape == (len(X), 180)


@pytest.mark.parametrize("seq", SEQUENCES)
def test_cold_topomap_counts(topomaps, seq):
    lines = _topo_lines(seq)
    assert len(lines) == README_COUNTS[seq]
    g = topomaps[seq]
    assert g.n_nodes == len(lines)
    assert g.node_attrs["node_id"].tolist() == [int(t[0]) for t in lines]
    raw = Counter(t[8] for t in lines)
    assert Counter(g.node_attrs["category"].tolist()) == raw
    expected = Counter(PAPER_OF[t[8]] for t in lines)
    assert Counter(g.labels.tolist()) == expected
    assert g.class_names == {1: "room", 2: "group space", 3: "corridor"}


@pytest.mark.parametrize("seq", SEQUENCES)
def test_cold_topomap_edges_are_the_symmetric_neighbour_lists(topomaps, seq):
    lines = _topo_lines(seq)
    pairs = set()
    for t in lines:
        for k in range(10, len(t), 3):
            if t[k] != "-1":
                pairs.add(frozenset((int(t[0]), int(t[k]))))
    g = topomaps[seq]
    ids = g.node_attrs["node_id"]
    got = {frozenset((int(ids[i]), int(ids[j]))) for i, j in g.edges}
    assert got == pairs


@pytest.mark.parametrize("seq", SEQUENCES)
def test_cold_nodes_lie_on_free_cells(topomaps, seq):
    pixels, meta = _raw_pixels(seq)
    res = meta["resolution"]
    x0, y0 = meta["origin"][:2]
    lines = _topo_lines(seq)
    xy = np.array([[float(t[2]), float(t[3])] for t in lines])
    cols = np.floor((xy[:, 0] - x0) / res).astype(int)
    rows = pixels.shape[0] - 1 - np.floor((xy[:, 1] - y0) / res).astype(int)
    free_pixel = pixels[rows, cols] == 254
    # Measured: every node of every sequence is on a free pixel.
    assert free_pixel.mean() >= 0.95
    g = topomaps[seq]
    r, c = g.grid.world_to_cell(g.positions)
    assert np.array_equal(g.grid.free[r, c], free_pixel)


@pytest.mark.parametrize("seq", SEQUENCES)
def test_cold_scans(topomaps, seq):
    g = topomaps[seq]
    assert g.scans.shape == (g.n_nodes, 180)
    hit = np.isfinite(g.scans)
    assert np.all(g.scans[hit] <= g.max_range)
    # Indoors, every node sees walls.
    assert hit.mean(axis=1).min() > 0.5


@pytest.mark.parametrize("seq", SEQUENCES)
def test_cold_room_outlines_agree_with_node_categories(seq):
    """The outline holding a topo node is a room of the node's category."""
    lines = _topo_lines(seq)
    rooms = read_cold_room_outlines(COLD / seq / "labels.json")
    xy = np.array([[float(t[2]), float(t[3])] for t in lines])
    names, cats = label_by_rooms(xy, rooms)
    category = np.array([t[8] for t in lines])
    known = category != "UN"
    assert np.array_equal(cats[known], category[known])
    topo_rooms = dict(
        line.split()
        for line in (COLD / seq / "topo_rooms.dat").read_text().splitlines()
        if line.strip()
    )
    expected_rooms = np.array([topo_rooms[t[0]] for t in lines])
    assert np.array_equal(names[known], expected_rooms[known])


def test_read_ros_map_cold():
    seq = "Freiburg/seq1"
    m = read_ros_map(_need(COLD / seq) / "map.yaml")
    pixels, meta = _raw_pixels(seq)
    assert m.image_path.name == "map.png"  # the YAML names map.pgm
    assert m.metadata == meta
    assert m.grid.shape == pixels.shape
    assert m.grid.resolution == meta["resolution"]
    assert m.grid.origin == tuple(float(v) for v in meta["origin"])
    values, counts = np.unique(m.grid.data, return_counts=True)
    assert dict(zip(values.tolist(), counts.tolist())) == {
        -1: int((pixels == 205).sum()),
        0: int((pixels == 254).sum()),
        100: int((pixels == 0).sum()),
    }


@pytest.mark.parametrize("seq", ["Freiburg/seq1", "Saarbrucken/seq2"])
def test_cold_gvg_labels_most_nodes(seq):
    folder = _need(COLD / seq)
    g = load_cold(folder, graph="gvg", random_state=0)
    assert g.n_nodes > README_COUNTS[seq]
    labelled = g.labels != -1
    # Measured: 84-95 % labelled over the seven sequences (the rest are
    # doorways and nodes in the margin around the outlines).
    assert labelled.mean() > 0.8
    assert set(g.labels[labelled].tolist()) <= {1, 2, 3}
    r, c = g.grid.world_to_cell(g.positions)
    # extract_gvg clears obstacle specks first and may put a node on one
    # (measured 6 of 531 in Saarbruecken seq2); the loader frees those specks,
    # so no scan starts inside an obstacle.
    assert g.grid.free[r, c].all()
    assert np.all(g.scans > 0)
    assert g.node_attrs["clearance"].min() >= 0.25
    # Node labels agree with the label raster of the outlines.
    raster = g.label_raster[r, c]
    assert np.array_equal(raster[labelled], g.labels[labelled])
    if seq.startswith("Saarbrucken"):
        assert (g.labels == 2).sum() > 0


def test_cold_gvg_whole_map():
    g = load_cold(
        _need(COLD / "Freiburg/seq1"), graph="gvg", gvg_region="map", random_state=0
    )
    inside = g.node_attrs["category"] != ""
    # Measured 57 %: the map shows rooms the robot never visited.
    assert 0.3 < inside.mean() < 0.95
    assert np.all(g.labels[~inside] == -1)


@pytest.fixture(scope="module")
def intel():
    return _need(DATA / "ipa" / "training_intel.png")


def test_intel_lab_mozos_classes(intel):
    g = load_labeled_grid(intel, random_state=0)
    counts = g.class_counts()
    assert counts.get(1, 0) > 0 and counts.get(3, 0) > 0 and counts.get(4, 0) > 0
    assert g.class_names == {1: "room", 3: "corridor", 4: "doorway"}
    with Image.open(intel) as im:
        pixels = np.asarray(im)
    r, c = g.grid.world_to_cell(g.positions)
    code_of = {77: 1, 115: 3, 179: 4}
    on_cell = np.array([code_of.get(int(v), -1) for v in pixels[r, c]])
    # Nodes on a labelled pixel take its class.
    assert np.array_equal(g.labels[on_cell > 0], on_cell[on_cell > 0])
    assert g.grid.shape == pixels.shape and g.grid.resolution == 0.05
    labelled = np.isin(pixels, list(code_of))
    # Free = labelled pixels, plus at most a few specks under nodes.
    assert np.all(g.grid.free[labelled])
    assert g.grid.free.sum() - labelled.sum() < 20
    assert g.grid.free[r, c].all() and np.all(g.scans > 0)


def test_intel_lab_paper_classes(intel):
    mozos = load_labeled_grid(intel, random_state=0)
    paper = load_labeled_grid(intel, classes="paper", random_state=0)
    assert paper.n_nodes == mozos.n_nodes
    assert set(paper.class_counts()) == {-1, 1, 2, 3}
    rooms = mozos.labels == 1
    assert np.isin(paper.labels[rooms], [1, 2]).all()
    assert np.array_equal(
        paper.labels[mozos.labels == 3], mozos.labels[mozos.labels == 3]
    )
    assert np.all(paper.labels[mozos.labels == 4] == -1)
    big = paper.node_attrs["room_area"] >= 30.0
    assert np.all(paper.labels[rooms & big] == 2)
    assert np.all(paper.labels[rooms & ~big] == 1)


@pytest.mark.parametrize("name", ["training_Fr52.png", "training_Fr101.png"])
def test_freiburg_labelled_maps(name):
    g = load_labeled_grid(_need(DATA / "ipa" / name), random_state=0)
    assert {1, 3, 4} <= set(g.class_counts())
    assert g.scans.shape == (g.n_nodes, 180)


@pytest.fixture(scope="module")
def csail():
    return _need(DATA / "carmen" / "csail.log")


def test_csail_log(csail):
    lines = [t.split() for t in csail.read_text().splitlines() if t.strip()]
    lasers = [t for t in lines if t[0] == "ROBOTLASER1"]
    log = read_carmen_log(csail)
    assert log.ranges.shape == (686, 361) == (len(lasers), int(lasers[0][8]))
    assert np.allclose(log.angles[[0, -1]], [-np.pi / 2, np.pi / 2], atol=1e-3)
    assert np.allclose(np.diff(log.angles), np.deg2rad(0.5), atol=1e-5)
    n_no_return = sum(
        float(v) >= float(t[5]) for t in lasers for v in t[9 : 9 + int(t[8])]
    )
    assert np.isinf(log.ranges).sum() == n_no_return
    assert set(np.unique(log.no_return_code).tolist()) <= {81.91, np.inf}
    assert np.all(log.max_range == 80.0)
    tail = np.array([[float(v) for v in t[-14:-8]] for t in lasers])
    assert np.allclose(log.poses, tail[:, :3]) and np.allclose(
        log.odometry, tail[:, 3:]
    )
    assert np.all(np.diff(log.timestamps) >= 0)


def test_csail_scans_at_nodes(csail):
    from sklearn_gvgplace import PlaceGraph

    log = read_carmen_log(csail)
    pick = np.arange(0, log.n_scans, 50)
    xy = log.poses[pick, :2]
    # Scan poses repeat while the robot stands still: compare ranges of the
    # scan found, which sits at zero distance.
    g = PlaceGraph(xy, np.column_stack([np.arange(len(xy) - 1), np.arange(1, len(xy))]))
    g2, dist = assign_nearest_scans(g, log)
    assert np.allclose(dist, 0.0)
    found = g2.node_attrs["scan_index"]
    assert np.allclose(log.poses[found, :2], xy)
    assert np.allclose(np.cos(g2.headings), np.cos(log.poses[found, 2]))
    # 361 beams at 0.5 degree from -90: the 1-degree beams at -89.5 + j are
    # source beams 1 + 2 j.
    assert np.array_equal(g2.scans, log.ranges[found][:, 1::2][:, :180])
    moved = PlaceGraph(xy + 0.3, g.edges)
    _, dist_moved = assign_nearest_scans(moved, log)
    assert np.all(dist_moved <= np.hypot(0.3, 0.3) + 1e-9)
