"""Tests of the dataset cache (``cache_dir`` of the synthetic buildings)."""

import hashlib
import io
import warnings

import numpy as np
import pytest
from joblib import Parallel, delayed

from sklearn_gvgplace import OccupancyGrid, PlaceGraph
from sklearn_gvgplace.datasets import _cache, make_buildings, make_office_building
from sklearn_gvgplace.datasets._graph_npz import graph_from_npz, graph_to_npz_bytes
from sklearn_gvgplace.datasets._synthetic import _buildings

SMALL = dict(scale=0.3, random_state=0)


def assert_same_graph(a, b):
    """Every field equal, arrays bit for bit and of the same dtype."""
    assert (a.name, a.class_names, a.max_range) == (b.name, b.class_names, b.max_range)
    for key in ("positions", "edges", "headings", "scans", "beam_angles", "labels"):
        x, y = getattr(a, key), getattr(b, key)
        assert x.dtype == y.dtype and x.shape == y.shape, key
        assert x.tobytes() == y.tobytes(), key
    assert a.grid == b.grid and a.grid.data.dtype == b.grid.data.dtype
    assert a.label_raster.dtype == b.label_raster.dtype
    assert a.label_raster.tobytes() == b.label_raster.tobytes()
    assert list(a.node_attrs) == list(b.node_attrs)
    for key, x in a.node_attrs.items():
        y = b.node_attrs[key]
        assert x.dtype == y.dtype and np.array_equal(x, y), key


@pytest.fixture(scope="module")
def reference():
    """Three small buildings made without a cache."""
    return make_buildings(3, **SMALL)


def _files(folder):
    return sorted(p.name for p in folder.iterdir())


def test_miss_makes_and_stores_then_hit_loads_the_same(
    tmp_path, reference, monkeypatch
):
    folder = tmp_path / "not" / "yet"  # created on the first store
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        made = make_buildings(2, cache_dir=folder, **SMALL)
    assert [p.split("-")[:3] for p in _files(folder)] == [
        ["office", "0", "corridor"],
        ["office", "1", "loop"],
    ]
    for g, ref in zip(made, reference):
        assert_same_graph(g, ref)

    calls = []
    monkeypatch.setattr(_buildings, "_make_one", lambda *a: calls.append(a))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        loaded = make_buildings(2, cache_dir=str(folder), **SMALL)
    assert calls == []
    for g, ref in zip(loaded, reference):
        assert_same_graph(g, ref)


def test_make_office_building_cache_and_its_key(tmp_path, monkeypatch):
    g = make_office_building("corridor", cache_dir=tmp_path, **SMALL)
    (file,) = _files(tmp_path)
    # Defaults filled in: the same building asked for differently is one file.
    again = make_office_building(
        "corridor", clutter=1.0, n_beams=180, cache_dir=tmp_path, **SMALL
    )
    assert _files(tmp_path) == [file]
    assert_same_graph(g, again)
    # Every argument that changes the building changes the key.
    make_office_building("corridor", furniture=0.5, cache_dir=tmp_path, **SMALL)
    make_office_building("corridor", scale=0.3, random_state=1, cache_dir=tmp_path)
    assert len(_files(tmp_path)) == 3

    def refuse(*args, **kwargs):
        raise AssertionError("the generator was called")

    monkeypatch.setattr(_buildings, "_generate", refuse)
    assert_same_graph(make_office_building("corridor", cache_dir=tmp_path, **SMALL), g)


def test_another_generator_version_is_not_served(tmp_path, reference, monkeypatch):
    make_buildings(1, cache_dir=tmp_path, **SMALL)
    calls = []
    make_one = _buildings._make_one
    monkeypatch.setattr(
        _buildings, "_make_one", lambda *a: calls.append(a) or make_one(*a)
    )
    monkeypatch.setattr(
        _buildings, "GENERATOR_VERSION", _buildings.GENERATOR_VERSION + 1
    )
    (g,) = make_buildings(1, cache_dir=tmp_path, **SMALL)
    assert len(calls) == 1
    assert len(_files(tmp_path)) == 2  # one file per version
    assert_same_graph(g, reference[0])


def _truncate(path):
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def _garbage(path, where=100):
    data = bytearray(path.read_bytes())
    data[where : where + 3900] = np.random.default_rng(0).bytes(3900)
    path.write_bytes(bytes(data))


def _flipped_bit_in_the_scans(path):
    # The scans are stored uncompressed: only the members' CRCs catch this.
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x10
    path.write_bytes(bytes(data))


@pytest.mark.parametrize(
    "damage",
    [
        _truncate,
        _garbage,
        _flipped_bit_in_the_scans,
        lambda p: p.write_bytes(b""),
        lambda p: p.write_bytes(b"\x80\x04 a pickle"),
    ],
    ids=["truncated", "garbage", "flipped-bit", "empty", "pickle"],
)
def test_a_damaged_file_warns_and_is_made_again(tmp_path, reference, damage):
    make_buildings(1, cache_dir=tmp_path, **SMALL)
    (name,) = _files(tmp_path)
    damage(tmp_path / name)
    with pytest.warns(UserWarning, match=f"cannot read .*{name}.*making the building"):
        (g,) = make_buildings(1, cache_dir=tmp_path, **SMALL)
    assert_same_graph(g, reference[0])
    # The file was replaced by a good one.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert_same_graph(graph_from_npz(tmp_path / name)[0], reference[0])


def test_a_file_of_another_key_is_not_served(tmp_path, reference):
    make_buildings(2, cache_dir=tmp_path, **SMALL)
    first, second = _files(tmp_path)
    (tmp_path / first).write_bytes((tmp_path / second).read_bytes())
    with pytest.warns(UserWarning, match=f"{first}.* holds another building"):
        graphs = make_buildings(2, cache_dir=tmp_path, **SMALL)
    for g, ref in zip(graphs, reference):
        assert_same_graph(g, ref)


def test_parallel_with_a_partial_cache_equals_serial(tmp_path, reference):
    make_buildings(1, cache_dir=tmp_path, **SMALL)  # building 0 only
    graphs = make_buildings(3, n_jobs=2, cache_dir=tmp_path, **SMALL)
    assert len(_files(tmp_path)) == 3
    for g, ref in zip(graphs, reference):
        assert_same_graph(g, ref)


def test_two_processes_making_the_same_building_at_once(tmp_path):
    graphs = Parallel(n_jobs=2)(
        delayed(make_office_building)("corridor", cache_dir=tmp_path, **SMALL)
        for _ in range(2)
    )
    assert_same_graph(*graphs)
    (name,) = _files(tmp_path)  # no temporary file left over
    assert_same_graph(graph_from_npz(tmp_path / name)[0], graphs[0])


def test_an_unwritable_folder_warns_once_and_a_read_only_cache_serves(
    tmp_path, reference, monkeypatch
):
    make_buildings(1, cache_dir=tmp_path, **SMALL)

    def cannot_write(path, data):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(_cache, "atomic_write_bytes", cannot_write)
    with pytest.warns(UserWarning, match="cannot write to the cache folder") as record:
        graphs = make_buildings(3, cache_dir=tmp_path, **SMALL)
    assert len([w for w in record if "cannot write" in str(w.message)]) == 1
    assert len(_files(tmp_path)) == 1
    for g, ref in zip(graphs, reference):
        assert_same_graph(g, ref)


def test_bad_cache_arguments_are_refused(tmp_path):
    file = tmp_path / "a_file"
    file.write_text("")
    with pytest.raises(ValueError, match="a_file' is a file, not a folder"):
        make_buildings(1, cache_dir=file, **SMALL)
    with pytest.raises(ValueError, match="needs an int random_state"):
        make_office_building("corridor", scale=0.3, cache_dir=tmp_path)
    with pytest.raises(ValueError, match=r"\['gvg_params'\]\['x'\] is <object"):
        make_office_building(
            "corridor", gvg_params={"x": object()}, cache_dir=tmp_path, **SMALL
        )


def test_npz_round_trip_of_a_bare_graph_and_object_attributes():
    g = PlaceGraph(
        [[0, 0], [1, 0.5]],
        [[0, 1]],
        class_names={0: "a", 7: "b"},
        max_range=0.1 + 0.2,
        name="bare/ë",
        node_attrs={"a key/with.odd chars": np.array([1.5, -0.0], dtype=np.float32)},
    )
    back, extra = graph_from_npz(io.BytesIO(graph_to_npz_bytes(g, [1])))
    assert extra == [1]
    assert back.scans is None and back.grid is None and back.label_raster is None
    assert (back.name, back.class_names, back.max_range) == (
        "bare/ë",
        g.class_names,
        0.1 + 0.2,
    )
    attr = back.node_attrs["a key/with.odd chars"]
    assert attr.dtype == np.float32 and np.signbit(attr[1])
    g.node_attrs["ids"] = np.array(["x", 3], dtype=object)
    with pytest.raises(ValueError, match="'ids' is an object array"):
        graph_to_npz_bytes(g)


def test_grid_only_graph_round_trips():
    grid = OccupancyGrid(np.array([[-1, 0], [100, 37]]), 0.05, (1.5, -2.0, 0.0))
    g = PlaceGraph(
        np.zeros((0, 2)), None, grid=grid, label_raster=np.eye(2, dtype=bool)
    )
    back, _ = graph_from_npz(io.BytesIO(graph_to_npz_bytes(g)))
    assert back.grid == grid and back.label_raster.dtype == bool


# Fingerprints of a few buildings at the current GENERATOR_VERSION (exact
# integer arrays and positions to 1e-6, and the node categories; the scans
# are left out, their last bits may depend on the platform's libm).
FINGERPRINTS = {
    1: {"corridor": "e755197334f28272", "ring": "2689c6a6ff96a9a8"},
    # 2: small patches of unknown cells under GVG nodes are cleared. (Since
    # make_office_building(doorway_depth=) the categories are hashed too.)
    2: {"corridor": "a6a5ca3f3384f458", "ring": "249f1e73644ff6e9"},
}


@pytest.mark.parametrize("style", ["corridor", "ring"])
def test_generator_version_is_bumped_when_the_buildings_change(style):
    g = make_office_building(
        style, scale=0.3, random_state=0, artefacts=0.5, furniture=2.0
    )
    h = hashlib.sha256()
    for a in (np.round(g.positions, 6), g.edges, g.labels, g.grid.data, g.label_raster):
        h.update(np.ascontiguousarray(a).tobytes())
    h.update("|".join(g.node_attrs["category"].tolist()).encode())
    assert h.hexdigest()[:16] == FINGERPRINTS[_buildings.GENERATOR_VERSION][style], (
        "the generator makes other buildings than before: bump GENERATOR_VERSION "
        "(sklearn_gvgplace/datasets/_synthetic/_buildings.py), so that caches do "
        "not serve the old ones, and record the new fingerprints here."
    )


def test_the_folder_may_start_with_a_tilde(tmp_path, monkeypatch):
    monkeypatch.setenv("HOME", str(tmp_path))
    make_office_building("corridor", cache_dir="~/buildings", **SMALL)
    assert len(_files(tmp_path / "buildings")) == 1
