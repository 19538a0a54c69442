"""What the rooms' shapes say, in the room vote (ConfidenceTreeFuser(room_shape))."""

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
from scipy.special import log_softmax
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline

from sklearn_gvgplace import (
    LayeredGraph,
    NodeTable,
    load_model,
    make_gvg_pipeline,
    save_model,
)
from sklearn_gvgplace.fusion import room_vote


@pytest.fixture(scope="module")
def buildings():
    return two_buildings()


def pipeline(room_shape, room_vote=0.5, n_layers=2):
    return room_pipeline(n_layers=n_layers, room_vote=room_vote, room_shape=room_shape)


vote_inputs = st.integers(1, 20).flatmap(
    lambda n: st.tuples(
        st.lists(
            st.lists(st.floats(0.001, 1.0), min_size=3, max_size=3),
            min_size=n,
            max_size=n,
        ),
        st.lists(st.integers(-1, 3), min_size=n, max_size=n),
        st.lists(
            st.lists(st.floats(-5, 5), min_size=3, max_size=3), min_size=4, max_size=4
        ),
        st.floats(0.0, 1.0),
    )
)


@settings(max_examples=100, deadline=None)
@given(vote_inputs)
def test_room_evidence_adds_to_the_pooled_log_probabilities(args):
    raw, rooms, per_room, weight = args
    proba = np.asarray(raw)
    proba /= proba.sum(axis=1, keepdims=True)
    rooms = np.asarray(rooms)
    per_room = np.asarray(per_room)
    extra = np.where(rooms[:, None] >= 0, per_room[np.maximum(rooms, 0)], 0.0)
    out = room_vote(proba, rooms, weight=weight, room_log_likelihood=extra)
    expected = proba.copy()
    for r in set(rooms[rooms >= 0].tolist()):
        rows = rooms == r
        k = min(2.0, rows.sum())
        logits = k * np.log(proba[rows]).mean(axis=0) + per_room[r]
        pooled = np.exp(log_softmax(logits))
        expected[rows] = (1 - weight) * proba[rows] + weight * pooled
    np.testing.assert_allclose(out, expected, atol=1e-9)
    # No evidence is the plain vote.
    np.testing.assert_allclose(
        room_vote(proba, rooms, weight=weight, room_log_likelihood=0 * extra),
        room_vote(proba, rooms, weight=weight),
    )


def test_room_evidence_of_the_wrong_shape_is_named():
    with pytest.raises(ValueError, match="room_log_likelihood must be finite"):
        room_vote(np.full((2, 2), 0.5), [0, 0], room_log_likelihood=np.zeros((2, 3)))
    with pytest.raises(ValueError, match="room_log_likelihood"):
        room_vote(
            np.full((2, 2), 0.5), [0, 0], room_log_likelihood=np.full((2, 2), np.nan)
        )


@pytest.mark.parametrize("weight", ["nodes", "rooms"])
def test_the_fuser_learns_the_rooms_shapes_and_adds_them_to_the_vote(buildings, weight):
    X = NodeTable.from_graphs(buildings)
    y = X.labels.copy()
    y[X.map_ids == 1] = -1  # the second map unlabelled: its rooms do not train
    on = pipeline(1.0).set_params(fuse__room_shape_weight=weight).fit(X, y)
    fuser = on[-1]
    layered = on[0].transform(X)
    rooms, shapes = layered.rooms, layered.room_shapes
    # The reference: each room of the labelled rows labelled by their
    # majority, a standardised logistic regression on its shape, each room
    # weighted by its labelled rows ("nodes") or equally ("rooms").
    ids, label, size = training_rooms(y, rooms, fuser.classes_)
    room_weight = size if weight == "nodes" else np.ones(ids.size)
    ref = reference_room_classifier()
    ref.fit(shapes[ids], label, logisticregression__sample_weight=room_weight)
    prior = np.bincount(label, weights=room_weight, minlength=fuser.classes_.size)
    prior /= room_weight.sum()
    np.testing.assert_allclose(fuser.room_shape_prior_, prior)
    np.testing.assert_allclose(
        fuser.room_shape_classifier_.predict_proba(shapes), ref.predict_proba(shapes)
    )
    ratio = np.zeros((shapes.shape[0], fuser.classes_.size))
    ratio[:, ref.classes_] = np.log(np.clip(ref.predict_proba(shapes), 1e-6, 1))
    ratio[:, ref.classes_] -= np.log(prior[ref.classes_])
    evidence = np.where(rooms[:, None] >= 0, ratio[np.maximum(rooms, 0)], 0.0)
    unvoted = pipeline(0.0, room_vote=0.0).fit(X, y).predict_proba(X)
    np.testing.assert_allclose(
        on.predict_proba(X),
        room_vote(unvoted, rooms, weight=0.5, room_log_likelihood=evidence),
    )
    # The weight scales the evidence at prediction; 0 is the plain vote.
    on.set_params(fuse__room_shape=0.0)
    np.testing.assert_allclose(on.predict_proba(X), room_vote(unvoted, rooms))


def test_room_shape_errors_say_what_to_do(buildings, tmp_path):
    X = NodeTable.from_graphs(buildings)
    fitted = pipeline(0.0).fit(X, X.labels)
    fitted.set_params(fuse__room_shape=1.0)
    with pytest.raises(ValueError, match="fitted with room_shape=0.*refit"):
        fitted.predict(X)
    one_class = np.where(X.labels >= 0, 1, -1)
    one_class[0] = 2  # two classes of rows, but every room is class 1
    with pytest.warns(UserWarning, match="rooms of 1 class"):
        without = pipeline(1.0, n_layers=1).fit(X, one_class)
    assert without[-1].room_shape_classifier_ is None
    np.testing.assert_allclose(
        without.predict_proba(X),
        pipeline(0.0, n_layers=1).fit(X, one_class).predict_proba(X),
    )
    save_model(without, tmp_path / "without.safetensors")
    np.testing.assert_allclose(
        load_model(tmp_path / "without.safetensors").predict_proba(X),
        without.predict_proba(X),
    )
    bare = room_pipeline(door_width=None, fusion="confidence_tree", room_shape=1.0)
    with pytest.raises(ValueError, match=r"room_shape=1.0 needs the rooms"):
        bare.fit(X, X.labels)
    # A LayeredGraph made by hand with rooms but without their shapes, or
    # with too few of them.
    layered = fitted[0].transform(X)
    fuser = pipeline(1.0)[-1].fit(layered, X.labels)
    for shapes in (None, layered.room_shapes[:1]):
        partial = LayeredGraph(
            layered.layers, layered.map_ids, rooms=layered.rooms, room_shapes=shapes
        )
        with pytest.raises(ValueError, match="needs the shape of every room"):
            fuser.predict(partial)


def test_the_shape_classifier_survives_saving(buildings, tmp_path):
    X = NodeTable.from_graphs(buildings)
    fitted = pipeline(1.0).fit(X, X.labels)
    save_model(fitted, tmp_path / "m.safetensors")
    loaded = load_model(tmp_path / "m.safetensors")
    assert loaded.get_params()["fuse__room_shape"] == 1.0
    np.testing.assert_allclose(loaded.predict_proba(X), fitted.predict_proba(X))


def test_the_default_pipeline_counts_the_shape_as_half_a_look():
    params = make_gvg_pipeline().get_params()
    assert params["fuse__room_shape"] == 0.5
    assert params["fuse__room_shape_weight"] == "nodes"
    assert make_gvg_pipeline(room_vote=0).get_params()["fuse__room_shape"] == 0.0


def test_counting_rooms_by_their_nodes_lets_the_big_rooms_decide():
    from sklearn_gvgplace.fusion._room_shape import fit_room_shape_classifier

    # Nine one-node slivers of class 0 and one room of 30 nodes of class 1,
    # all of one shape: counted by rooms class 0 dominates, counted by nodes
    # class 1 does, in the prior and in the classifier alike (which can only
    # learn the classes' shares here).
    shapes = np.ones((10, 2))
    rooms = np.concatenate([np.arange(9), np.full(30, 9)])
    codes = np.concatenate([np.zeros(9, int), np.ones(30, int)])
    by_rooms, prior_rooms, _ = fit_room_shape_classifier(
        shapes, rooms, codes, 2, weight="rooms"
    )
    by_nodes, prior_nodes, _ = fit_room_shape_classifier(
        shapes, rooms, codes, 2, weight="nodes"
    )
    np.testing.assert_allclose(prior_rooms, [0.9, 0.1])
    np.testing.assert_allclose(prior_nodes, [9 / 39, 30 / 39])
    np.testing.assert_allclose(
        by_nodes.predict_proba(shapes), [prior_nodes] * 10, atol=1e-4
    )
    np.testing.assert_allclose(
        by_rooms.predict_proba(shapes), [prior_rooms] * 10, atol=1e-4
    )
    with pytest.raises(ValueError, match="weight must be 'rooms' or 'nodes'"):
        fit_room_shape_classifier(shapes, rooms, codes, 2, weight="cells")


@pytest.mark.parametrize("as_pipeline", [False, True])
def test_another_shape_model_gets_the_rooms_weights(as_pipeline):

    from sklearn_gvgplace.fusion._room_shape import fit_room_shape_classifier

    # The slivers of the test above: weighted by nodes, any model that sees
    # the weights learns class 1's share, whether it is bare or the last
    # step of a pipeline; the estimator passed in stays unfitted.
    shapes = np.ones((10, 2))
    rooms = np.concatenate([np.arange(9), np.full(30, 9)])
    codes = np.concatenate([np.zeros(9, int), np.ones(30, int)])
    model = LogisticRegression()
    if as_pipeline:
        model = make_pipeline(model)
    fitted, prior, _ = fit_room_shape_classifier(
        shapes, rooms, codes, 2, weight="nodes", estimator=model
    )
    assert fitted is not model and not hasattr(model, "classes_")
    np.testing.assert_allclose(fitted.predict_proba(shapes), [prior] * 10, atol=1e-3)
