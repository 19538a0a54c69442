"""The doorway rule: doorways from the rooms, in the fuser and in the pipeline."""

import numpy as np
import pytest
from _room_pipelines import room_pipeline
from hypothesis import given, settings
from hypothesis import strategies as st

from sklearn_gvgplace import (
    MultiLayerGVGTransformer,
    NodeTable,
    load_model,
    save_model,
)
from sklearn_gvgplace.datasets import make_office_building
from sklearn_gvgplace.experiments import to_label_space
from sklearn_gvgplace.fusion import doorway_rule, room_vote
from sklearn_gvgplace.gvg import node_doorways, node_rooms, segment_rooms


def reference_rule(proba, rooms, door_rooms, doorway, confidence):
    """The rule as its docstring says it, one row at a time."""
    label = {
        r: int(np.argmax(proba[rooms == r].mean(axis=0)))
        for r in set(rooms.tolist())
        if r >= 0
    }
    out = proba.copy()
    for i, meeting in enumerate(door_rooms):
        labels = {label[r] for r in meeting.tolist() if r >= 0 and r in label}
        if len(labels) >= 2:
            out[i] = (1 - confidence) * proba[i]
            out[i, doorway] += confidence
    return out


rule_inputs = st.integers(1, 25).flatmap(
    lambda n: st.tuples(
        st.lists(
            st.lists(st.floats(0.001, 1.0), min_size=3, max_size=3),
            min_size=n,
            max_size=n,
        ),
        st.lists(st.integers(-1, 5), min_size=n, max_size=n),
        st.lists(
            st.lists(st.integers(-1, 7), min_size=3, max_size=3),
            min_size=n,
            max_size=n,
        ),
        st.integers(0, 2),
        st.floats(0.51, 1.0),
    )
)


@settings(max_examples=200, deadline=None)
@given(rule_inputs)
def test_the_rule_follows_its_definition(args):
    raw, rooms, door_rooms, doorway, confidence = args
    proba = np.asarray(raw)
    proba /= proba.sum(axis=1, keepdims=True)
    rooms, door_rooms = np.asarray(rooms), np.asarray(door_rooms)
    out = doorway_rule(proba, rooms, door_rooms, doorway=doorway, confidence=confidence)
    expected = reference_rule(proba, rooms, door_rooms, doorway, confidence)
    np.testing.assert_allclose(out, expected, atol=1e-12)
    np.testing.assert_allclose(out.sum(axis=1), 1.0)
    changed = np.any(out != proba, axis=1)
    # A doorway row's most probable class is the doorway.
    assert np.all(out[changed].argmax(axis=1) == doorway)
    # Rooms are names: adding 100 to every number changes nothing; nor does
    # the order of the rows.
    shift = lambda a: np.where(a >= 0, a + 100, a)  # noqa: E731
    np.testing.assert_allclose(
        doorway_rule(
            proba,
            shift(rooms),
            shift(door_rooms),
            doorway=doorway,
            confidence=confidence,
        ),
        out,
    )
    perm = np.random.default_rng(len(rooms)).permutation(len(rooms))
    np.testing.assert_allclose(
        doorway_rule(
            proba[perm],
            rooms[perm],
            door_rooms[perm],
            doorway=doorway,
            confidence=confidence,
        ),
        out[perm],
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"doorway": 3}, "doorway must be a column of proba"),
        ({"doorway": True}, "doorway must be a column"),
        (
            {"doorway": 0, "confidence": 0.5},
            r"confidence must be a number in \(0.5, 1\]",
        ),
        ({"doorway": 0, "confidence": 1.2}, "confidence"),
    ],
)
def test_the_rule_names_bad_arguments(kwargs, message):
    proba = np.full((2, 3), 1 / 3)
    with pytest.raises(ValueError, match=message):
        doorway_rule(proba, [0, 1], [[0, 1], [-1, -1]], **kwargs)
    with pytest.raises(ValueError, match="door_rooms"):
        doorway_rule(proba, [0, 1], [0, 1], doorway=0)


@pytest.fixture(scope="module")
def mozos_buildings():
    """Two buildings in the room / corridor / doorway space, doorways about
    1 m deep (as the ipa label maps draw them)."""
    return [
        to_label_space(
            make_office_building(style, scale=0.3, random_state=k, doorway_depth=1.0),
            "mozos",
        )
        for k, style in enumerate(["corridor", "loop"])
    ]


def pipeline(doorway_class, fusion="mean", room_vote=0.5):
    return room_pipeline(
        fusion=fusion, room_vote=room_vote, doorway_class=doorway_class
    )


def test_the_transformer_gives_each_map_its_doorways(mozos_buildings):
    X = NodeTable.from_graphs(mozos_buildings)
    layered = MultiLayerGVGTransformer(n_layers=2, room_door_width=0.9).fit_transform(X)
    rooms, doors = layered.rooms, layered.door_rooms
    assert doors.shape == (len(X), 4) and doors.dtype == np.int64
    for k, g in enumerate(mozos_buildings):
        grid_rooms = segment_rooms(g.grid)
        own_room, own_doors = node_rooms(g, grid_rooms), node_doorways(g, grid_rooms)
        mine_room, mine_doors = rooms[X.map_ids == k], doors[X.map_ids == k]
        np.testing.assert_array_equal(mine_doors >= 0, own_doors > 0)
        # The same numbering as the rooms: one offset per map.
        offset = mine_room[own_room > 0] - own_room[own_room > 0]
        assert np.unique(offset).size == 1
        np.testing.assert_array_equal(
            mine_doors[own_doors > 0], own_doors[own_doors > 0] + offset[0]
        )
    assert (doors >= 0).any(axis=1).sum() > 0


@pytest.mark.parametrize("fusion", ["mean", "confidence_tree"])
def test_the_fuser_applies_the_rule_after_the_vote(mozos_buildings, fusion):
    X = NodeTable.from_graphs(mozos_buildings)
    off = pipeline(None, fusion=fusion).fit(X, X.labels)
    on = pipeline(4, fusion=fusion).fit(X, X.labels)
    layered = off[0].transform(X)
    doorway = int(np.flatnonzero(on.classes_ == 4)[0])
    expected = doorway_rule(
        off.predict_proba(X),
        layered.rooms,
        layered.door_rooms,
        doorway=doorway,
        confidence=0.6,
    )
    np.testing.assert_allclose(on.predict_proba(X), expected)
    labels = on.predict(X)
    np.testing.assert_array_equal(labels, on.classes_[expected.argmax(axis=1)])
    assert (labels == 4).sum() > (off.predict(X) == 4).sum()
    # The vote comes first: without it, the rule labels the rooms from the
    # fused probabilities alone.
    on.set_params(fuse__room_vote=0.0)
    unvoted = off.set_params(fuse__room_vote=0.0).predict_proba(X)
    np.testing.assert_allclose(
        on.predict_proba(X),
        doorway_rule(
            unvoted,
            layered.rooms,
            layered.door_rooms,
            doorway=doorway,
            confidence=0.6,
        ),
    )
    np.testing.assert_allclose(
        room_vote(unvoted, layered.rooms),
        pipeline(None, fusion=fusion).fit(X, X.labels).predict_proba(X),
    )


def test_a_model_without_the_doorway_class_is_left_alone(mozos_buildings):
    X = NodeTable.from_graphs(mozos_buildings)
    y = np.where(X.labels == 4, 1, X.labels)  # doorways relabelled as rooms
    on = pipeline(4).fit(X, y)
    off = pipeline(None).fit(X, y)
    np.testing.assert_array_equal(on.predict_proba(X), off.predict_proba(X))
    # A doorway label of another name works the same way.
    names = np.array(["none", "room", "group", "corridor", "door"])
    named = pipeline("door").fit(X, names[X.labels])
    assert (named.predict(X) == "door").any()


def test_the_rule_without_rooms_says_what_to_set(mozos_buildings):
    X = NodeTable.from_graphs(mozos_buildings)
    bare = room_pipeline(
        door_width=None, fusion="confidence_tree", doorway_class=4
    ).fit(X, X.labels)
    with pytest.raises(ValueError, match=r"doorway_class=4 needs the rooms.*room_door"):
        bare.predict(X)
    with pytest.raises(ValueError, match="doorway_confidence"):
        pipeline(4).set_params(fuse__doorway_confidence=0.4).fit(X, X.labels)


def test_the_doorway_parameters_survive_saving(mozos_buildings, tmp_path):
    X = NodeTable.from_graphs(mozos_buildings)
    fitted = (
        pipeline(4)
        .set_params(gvg__doorway_reach=0.6, fuse__doorway_confidence=0.7)
        .fit(X, X.labels)
    )
    save_model(fitted, tmp_path / "m.safetensors")
    loaded = load_model(tmp_path / "m.safetensors")
    params = loaded.get_params()
    assert params["fuse__doorway_class"] == 4
    assert params["fuse__doorway_confidence"] == 0.7
    assert params["gvg__doorway_reach"] == 0.6
    np.testing.assert_allclose(loaded.predict_proba(X), fitted.predict_proba(X))
