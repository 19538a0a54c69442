"""The room vote: rooms from the transformer, the vote in the fuser."""

import numpy as np
import pytest
from _room_pipelines import room_pipeline, two_buildings
from hypothesis import given, settings
from hypothesis import strategies as st

from sklearn_gvgplace import (
    MultiLayerGVGTransformer,
    NodeTable,
    PlaceGraph,
    load_model,
    make_gvg_pipeline,
    save_model,
)
from sklearn_gvgplace.fusion import room_vote
from sklearn_gvgplace.gvg import node_rooms


@pytest.fixture(scope="module")
def buildings():
    return two_buildings()


def same_partition(a, b):
    """Room numbers ``a`` and ``b`` of the same rows (-1: no room) group the
    rows the same way."""
    if not np.array_equal(a < 0, b < 0):
        return False
    pairs = np.unique(np.stack([a[a >= 0], b[b >= 0]]), axis=1)
    return len(np.unique(pairs[0])) == len(np.unique(pairs[1])) == pairs.shape[1]


def pipeline(room_vote, door_width=0.9, fusion="mean"):
    return room_pipeline(door_width=door_width, fusion=fusion, room_vote=room_vote)


def test_rooms_follow_the_rows_and_are_numbered_across_maps(buildings):
    X = NodeTable.from_graphs(buildings)
    assert MultiLayerGVGTransformer(n_layers=2).fit_transform(X).rooms is None
    transformer = MultiLayerGVGTransformer(n_layers=2, room_door_width=0.9)
    rooms = transformer.fit_transform(X).rooms
    assert rooms.shape == (len(X),) and rooms.dtype == np.int64
    for k, g in enumerate(buildings):
        own = node_rooms(g, door_width=0.9)
        mine = rooms[X.map_ids == k]
        # The same rooms as the map's own segmentation, renumbered.
        assert same_partition(mine, own - 1)
    first, second = (set(rooms[(X.map_ids == k) & (rooms >= 0)]) for k in (0, 1))
    assert not first & second
    # Rows in another order carry their rooms with them (the numbers may
    # differ: they name the rooms, nothing else).
    perm = np.random.default_rng(0).permutation(len(X))
    assert same_partition(transformer.transform(X[perm]).rooms, rooms[perm])


def test_a_map_without_a_grid_has_no_rooms(buildings):
    g = buildings[0]
    bare = PlaceGraph(g.positions, g.edges, scans=g.scans, labels=g.labels, name="b")
    X = NodeTable.from_graphs([bare, buildings[1]])
    rooms = (
        MultiLayerGVGTransformer(n_layers=2, room_door_width=0.9).fit_transform(X).rooms
    )
    assert np.all(rooms[X.map_ids == 0] == -1)
    assert np.all(rooms[X.map_ids == 1] >= 0)


@pytest.mark.parametrize("fusion", ["mean", "confidence_tree"])
def test_the_vote_mixes_the_fused_probabilities_with_the_pooled_ones(buildings, fusion):
    X = NodeTable.from_graphs(buildings)
    off = pipeline(0.0, fusion=fusion).fit(X, X.labels)
    proba = off.predict_proba(X)
    rooms = off[0].transform(X).rooms
    on = pipeline(0.5, fusion=fusion).fit(X, X.labels)
    np.testing.assert_allclose(
        on.predict_proba(X), room_vote(proba, rooms, weight=0.5, evidence=2.0)
    )
    np.testing.assert_array_equal(
        on.predict(X), on.classes_[on.predict_proba(X).argmax(axis=1)]
    )
    # A full vote gives one label per room; the vote acts at prediction only.
    on.set_params(fuse__room_vote=1.0)
    labels = on.predict(X)
    for r in np.unique(rooms[rooms >= 0]):
        assert np.unique(labels[rooms == r]).size == 1
    for a, b in zip(on[-1].estimators_, off[-1].estimators_):
        np.testing.assert_array_equal(a.estimator_.coef_, b.estimator_.coef_)


def test_a_vote_without_rooms_says_what_to_set(buildings):
    X = NodeTable.from_graphs(buildings)
    fitted = pipeline(0.5, door_width=None).fit(X, X.labels)
    with pytest.raises(ValueError, match=r"room_vote=0.5 needs the rooms.*room_door"):
        fitted.predict(X)
    with pytest.raises(ValueError, match="room_vote"):
        pipeline(1.5).fit(X, X.labels)


def test_default_pipeline_votes_in_rooms_and_can_switch_it_off():
    params = make_gvg_pipeline().get_params()
    assert params["fuse__room_vote"] == 0.5 and params["gvg__room_door_width"] == 0.9
    off = make_gvg_pipeline(room_vote=0, doorway_class=None).get_params()
    assert off["fuse__room_vote"] == 0 and off["gvg__room_door_width"] is None
    # The doorway rule needs the rooms even without the vote.
    rule_only = make_gvg_pipeline(room_vote=0).get_params()
    assert rule_only["fuse__doorway_class"] == 4
    assert rule_only["gvg__room_door_width"] == 0.9


def test_the_room_parameters_survive_saving(buildings, tmp_path):
    X = NodeTable.from_graphs(buildings)
    fitted = pipeline(0.7, door_width=0.8).fit(X, X.labels)
    save_model(fitted, tmp_path / "m.safetensors")
    loaded = load_model(tmp_path / "m.safetensors")
    assert loaded.get_params()["fuse__room_vote"] == 0.7
    assert loaded.get_params()["gvg__room_door_width"] == 0.8
    np.testing.assert_allclose(loaded.predict_proba(X), fitted.predict_proba(X))


proba_and_rooms = st.integers(1, 30).flatmap(
    lambda n: st.tuples(
        st.lists(
            st.lists(st.floats(0.001, 1.0), min_size=3, max_size=3),
            min_size=n,
            max_size=n,
        ),
        st.lists(st.integers(-1, 4), min_size=n, max_size=n),
        st.floats(0.0, 1.0),
        st.floats(0.0, 5.0),
        st.randoms(use_true_random=False),
    )
)


def pooled(p):
    """A room's probabilities for ``k`` looks, directly from the definition."""
    return lambda k: (
        np.prod(p ** (k / len(p)), axis=0) / np.prod(p ** (k / len(p)), axis=0).sum()
    )


@settings(max_examples=60, deadline=None)
@given(proba_and_rooms)
def test_room_vote_properties(case):
    values, rooms, weight, evidence, rnd = case
    p = np.array(values)
    p /= p.sum(axis=1, keepdims=True)
    rooms = np.array(rooms)
    voted = room_vote(p, rooms, weight=weight, evidence=evidence)
    np.testing.assert_allclose(voted.sum(axis=1), 1.0)
    np.testing.assert_array_equal(voted[rooms < 0], p[rooms < 0])
    np.testing.assert_allclose(room_vote(p, rooms, weight=0.0), p)
    full = room_vote(p, rooms, weight=1.0, evidence=evidence)
    for r in np.unique(rooms[rooms >= 0]):
        in_room = rooms == r
        k = min(evidence, in_room.sum())
        expected = pooled(np.clip(p[in_room], 1e-6, 1))(k)
        np.testing.assert_allclose(
            full[in_room], np.broadcast_to(expected, full[in_room].shape), atol=1e-12
        )
    # The vote is the mix of a row's own and its room's probabilities.
    np.testing.assert_allclose(voted, (1 - weight) * p + weight * full)
    # With evidence >= 1, a room of one node keeps its node's probabilities
    # (k = min(evidence, n) = 1).
    lone = np.flatnonzero(
        (rooms >= 0) & (np.bincount(rooms + 1, minlength=6)[rooms + 1] == 1)
    )
    if evidence >= 1:
        np.testing.assert_allclose(full[lone], p[lone])
    # The order of the rows does not matter.
    perm = np.array(rnd.sample(range(len(p)), len(p)))
    np.testing.assert_allclose(
        room_vote(p[perm], rooms[perm], weight=weight, evidence=evidence), voted[perm]
    )


def test_agreeing_nodes_make_a_surer_room():
    p = np.array([[0.7, 0.3]] * 5)
    one, two = (room_vote(p, np.zeros(5), weight=1.0, evidence=k) for k in (1, 2))
    np.testing.assert_allclose(one, p)  # the geometric mean of equal rows
    assert np.all(two[:, 0] > 0.7)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"weight": 1.5}, r"weight must be a number in \[0, 1\]"),
        ({"weight": -0.1}, "weight"),
        ({"evidence": -1.0}, "evidence must be a number >= 0"),
        ({"evidence": float("nan")}, "evidence"),
    ],
)
def test_room_vote_rejects_bad_parameters(kwargs, message):
    with pytest.raises(ValueError, match=message):
        room_vote(np.full((2, 2), 0.5), np.zeros(2), **kwargs)


def test_room_vote_checks_the_shapes():
    with pytest.raises(ValueError, match=r"got shapes \(3, 2\) and \(2,\)"):
        room_vote(np.full((3, 2), 0.5), np.array([0, 1]))
