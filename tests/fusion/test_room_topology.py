"""What the rooms' topology says of corridors, in the room vote
(ConfidenceTreeFuser(room_topology))."""

import numpy as np
import pytest
from _room_pipelines import (
    reference_room_classifier,
    room_pipeline,
    training_rooms,
    two_buildings,
)
from hypothesis import given, settings
from hypothesis import strategies as st

from sklearn_gvgplace import (
    LayeredGraph,
    NodeTable,
    load_model,
    make_gvg_pipeline,
    save_model,
)
from sklearn_gvgplace.fusion import room_vote
from sklearn_gvgplace.gvg import (
    ROOM_SHAPE_FEATURES,
    ROOM_TOPOLOGY_FEATURES,
    room_topology,
    segment_rooms,
)

CORRIDOR = 3


@pytest.fixture(scope="module")
def buildings():
    return two_buildings()


def pipeline(topology=1.0, shape=0.0, n_layers=2, **params):
    pipe = room_pipeline(
        n_layers=n_layers, room_vote=0.5, room_shape=shape, room_topology=topology
    )
    return pipe.set_params(gvg__room_topology=True, **params)


def test_the_transformer_gives_each_room_its_topology(buildings):
    # A third map without a grid: its rows are in no room.
    bare = buildings[0]._replace(grid=None, name="no grid")
    X = NodeTable.from_graphs([*buildings, bare])
    plain = pipeline()[0].set_params(room_topology=False).transform(X)
    layered = pipeline()[0].transform(X)
    assert plain.room_topology is None
    assert layered.room_shapes.shape[1] == len(ROOM_SHAPE_FEATURES)
    np.testing.assert_array_equal(layered.room_shapes, plain.room_shapes)
    np.testing.assert_array_equal(layered.rooms, plain.rooms)
    assert (layered.rooms[X.map_ids == 2] == -1).all()
    # room_topology of each map's rooms, in the numbering across the maps.
    per_map = [room_topology(segment_rooms(g.grid, door_width=0.9)) for g in buildings]
    assert layered.room_topology.shape == (
        layered.room_shapes.shape[0],
        len(ROOM_TOPOLOGY_FEATURES),
    )
    np.testing.assert_allclose(layered.room_topology, np.vstack(per_map))


def test_the_transformer_merges_slivers_for_the_topology_only(buildings):
    X = NodeTable.from_graphs(buildings)
    plain = pipeline()[0].transform(X)
    merged = pipeline()[0].set_params(room_topology_min_area=4.0).transform(X)
    # The rooms and their shapes stay; only the topology counts slivers
    # as part of a neighbour.
    np.testing.assert_array_equal(merged.rooms, plain.rooms)
    np.testing.assert_array_equal(merged.room_shapes, plain.room_shapes)
    per_map = [
        room_topology(
            segment_rooms(g.grid, door_width=0.9),
            resolution=g.grid.resolution,
            min_area=4.0,
        )
        for g in buildings
    ]
    np.testing.assert_allclose(merged.room_topology, np.vstack(per_map))
    # These furnished buildings have slivers, so the merging shows.
    assert not np.allclose(merged.room_topology, plain.room_topology)


def test_the_topology_speaks_of_corridors_only(buildings):
    X = NodeTable.from_graphs(buildings)
    y = X.labels.copy()
    y[X.map_ids == 0] = -1  # the first map unlabelled: its rooms do not train
    on = pipeline(1.0, shape=0.5).fit(X, y)
    fuser = on[-1]
    layered = on[0].transform(X)
    rooms, topology = layered.rooms, layered.room_topology
    # The reference: each training room corridor or not by the majority of
    # its labelled rows, a standardised logistic regression on its topology,
    # each room counted by its labelled rows.
    ids, label, size = training_rooms(y, rooms, fuser.classes_)
    is_corridor = fuser.classes_[label] == CORRIDOR
    ref = reference_room_classifier()
    ref.fit(topology[ids], is_corridor, logisticregression__sample_weight=size)
    share = np.sum(size * is_corridor) / size.sum()
    np.testing.assert_allclose(fuser.room_topology_prior_, [1 - share, share])
    q = np.clip(ref.predict_proba(topology), 1e-6, 1)
    per_room = np.empty((topology.shape[0], fuser.classes_.size))
    per_room[:] = (np.log(q[:, 0]) - np.log(1 - share))[:, None]
    column = list(fuser.classes_).index(CORRIDOR)
    per_room[:, column] = np.log(q[:, 1]) - np.log(share)
    topology_evidence = np.where(
        rooms[:, None] >= 0, per_room[np.maximum(rooms, 0)], 0.0
    )
    # With the shapes as they were: the vote adds both.
    shapes_only = pipeline(0.0, shape=0.5).fit(X, y)
    unvoted = pipeline(0.0, shape=0.0).set_params(fuse__room_vote=0.0).fit(X, y)
    shape_evidence = shapes_only[-1]._room_shape_evidence(layered, rooms)
    np.testing.assert_allclose(
        on.predict_proba(X),
        room_vote(
            unvoted.predict_proba(X),
            rooms,
            weight=0.5,
            room_log_likelihood=shape_evidence + topology_evidence,
        ),
        atol=1e-10,
    )
    # The weight scales it at prediction; 0 leaves the shapes alone.
    on.set_params(fuse__room_topology=0.0)
    np.testing.assert_allclose(on.predict_proba(X), shapes_only.predict_proba(X))


@pytest.fixture(scope="module")
def fitted_with_topology(buildings):
    X = NodeTable.from_graphs(buildings)
    fitted = pipeline(1.0).fit(X, X.labels)
    return fitted[-1], fitted[0].transform(X)


@settings(max_examples=25, deadline=None)
@given(weight=st.floats(0.0, 4.0))
def test_the_corridor_voice_moves_no_other_class_against_another(
    fitted_with_topology, weight
):
    # What the topology adds to a room is the same for every class but the
    # corridors, and it grows linearly with its weight.
    from sklearn.base import clone

    fitted, layered = fitted_with_topology
    fuser = clone(fitted).set_params(room_topology=1.0)
    fuser.__dict__.update({k: v for k, v in fitted.__dict__.items() if k.endswith("_")})
    unit = fuser._room_topology_evidence(layered, layered.rooms)
    fuser.set_params(room_topology=weight)
    scaled = fuser._room_topology_evidence(layered, layered.rooms)
    np.testing.assert_allclose(scaled, weight * unit, atol=1e-12)
    others = fuser.classes_ != CORRIDOR
    assert np.ptp(unit[:, others], axis=1).max() == 0
    # A row in no room gets nothing.
    assert not unit[layered.rooms < 0].any()


def test_room_topology_errors_say_what_to_do(buildings):
    X = NodeTable.from_graphs(buildings)
    fitted = pipeline(0.0).fit(X, X.labels)
    fitted.set_params(fuse__room_topology=1.0)
    with pytest.raises(ValueError, match="fitted with room_topology=0.*refit"):
        fitted.predict(X)
    without = pipeline(1.0).set_params(gvg__room_topology=False)
    with pytest.raises(ValueError, match=r"room_topology=True\), or set"):
        without.fit(X, X.labels)
    # A hand-made LayeredGraph with too few rows of topology.
    fitted = pipeline(1.0).fit(X, X.labels)
    layered = fitted[0].transform(X)
    partial = LayeredGraph(
        layered.layers,
        layered.map_ids,
        rooms=layered.rooms,
        room_topology=layered.room_topology[:1],
    )
    with pytest.raises(ValueError, match="needs the topology of every room"):
        fitted[-1].predict(partial)
    # No corridor among the classes: a warning, and the vote without it.
    no_corridor = np.where(X.labels == CORRIDOR, 1, X.labels)
    with pytest.warns(UserWarning, match="corridor_class=3 is not among"):
        blind = pipeline(1.0).fit(X, no_corridor)
    assert blind[-1].room_topology_classifier_ is None
    np.testing.assert_allclose(
        blind.predict_proba(X), pipeline(0.0).fit(X, no_corridor).predict_proba(X)
    )
    # Every room a corridor: a warning too. One row of another class, in
    # the largest room, whose majority it does not change.
    all_corridor = np.where(X.labels >= 0, 1, -1)
    all_corridor[
        np.flatnonzero(
            layered.rooms == np.bincount(layered.rooms[layered.rooms >= 0]).argmax()
        )[0]
    ] = 2
    with pytest.warns(UserWarning, match="all corridors or none"):
        pipeline(1.0, fuse__corridor_class=1).fit(X, all_corridor)


def test_the_topology_classifier_survives_saving(buildings, tmp_path):
    X = NodeTable.from_graphs(buildings)
    fitted = pipeline(1.0, shape=0.5).fit(X, X.labels)
    save_model(fitted, tmp_path / "m.safetensors")
    loaded = load_model(tmp_path / "m.safetensors")
    assert loaded.get_params()["fuse__room_topology"] == 1.0
    assert loaded.get_params()["gvg__room_topology"] is True
    np.testing.assert_allclose(loaded.predict_proba(X), fitted.predict_proba(X))


def test_make_gvg_pipeline_turns_the_topology_on_in_both_steps():
    on = make_gvg_pipeline(room_topology=1.0).get_params()
    assert on["gvg__room_topology"] is True and on["fuse__room_topology"] == 1.0
    default = make_gvg_pipeline().get_params()
    assert default["gvg__room_topology"] is True
    assert default["fuse__room_topology"] == 0.5
    assert default["gvg__room_topology_min_area"] == 4.0
    off = make_gvg_pipeline(room_topology=0.0).get_params()
    assert off["gvg__room_topology"] is False and off["fuse__room_topology"] == 0.0
    no_vote = make_gvg_pipeline(room_topology=1.0, room_vote=0).get_params()
    assert no_vote["gvg__room_topology"] is False
    assert no_vote["fuse__room_topology"] == 0.0
