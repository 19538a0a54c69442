"""SyntheticDrawEnsemble: each member's training table, the soft vote, the
shared layers, persistence, the protocols and bad input."""

import numpy as np
import pytest
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import Pipeline
from sklearn.utils._param_validation import InvalidParameterError

from sklearn_gvgplace import (
    ConfidenceTreeFuser,
    MultiLayerGVGTransformer,
    NodeTable,
    SyntheticDrawEnsemble,
    make_gvg_pipeline,
)
from sklearn_gvgplace.baselines import LabeledOnlyClassifier
from sklearn_gvgplace.datasets import make_office_building
from sklearn_gvgplace.ensemble._draws import _stateless_head
from sklearn_gvgplace.experiments import (
    LABEL_SPACES,
    Fold,
    Protocol,
    make_synthetic_training_set,
    run_protocols,
)
from sklearn_gvgplace.persistence import load_model, save_model

# Two small buildings per draw, of the quick variety.
SMALL = {"scale": 0.3, "variety": "styles"}


class _TableSpy(ClassifierMixin, BaseEstimator):
    """Records the table it is fitted on; predicts class ``classes_[seed %
    n_classes]`` with probability 1 on every row."""

    __metadata_request__fit = {"sample_weight": True}

    def __init__(self, random_state=None):
        self.random_state = random_state

    def fit(self, X, y, sample_weight=None):
        self.seen_ = {
            "maps": [X.map_names[i] for i in X.map_ids],
            "positions": X.positions.copy(),
            "y": np.asarray(y).copy(),
            "w": None if sample_weight is None else np.asarray(sample_weight),
        }
        self.classes_ = np.unique(y[y != -1])
        return self

    def predict_proba(self, X):
        proba = np.zeros((len(X), self.classes_.size))
        proba[:, self.random_state % self.classes_.size] = 1.0
        return proba


@pytest.fixture(scope="module")
def two_maps():
    a = make_office_building("corridor", scale=0.3, random_state=0, name="A")
    b = make_office_building("loop", scale=0.3, random_state=1, name="B")
    return a, b


def _shuffled_table(a, b, seed=0):
    X = NodeTable.from_graphs([a, b])
    return X[np.random.default_rng(seed).permutation(len(X))]


def test_each_member_trains_on_its_draw_then_the_maps_rows_in_place(two_maps):
    a, b = two_maps
    X = _shuffled_table(a, b)
    y = X.labels.copy()
    y[::3] = -1
    w = np.random.default_rng(1).uniform(0.5, 2.0, len(X))
    ens = SyntheticDrawEnsemble(
        _TableSpy(), n_draws=2, n_buildings=2, building_params=SMALL, random_state=5
    ).fit(X, y, sample_weight=w)
    assert ens.draw_seeds_ == [5, 6]
    # A node is known by its map and its position (the stacked maps number
    # their nodes anew).
    where = {
        (X.map_names[m], *p.tolist()): (label, weight)
        for m, p, label, weight in zip(X.map_ids, X.positions, y, w)
    }
    assert len(where) == len(X)
    for k, (member, seed) in enumerate(zip(ens.estimators_, [5, 6])):
        assert member.random_state == seed
        buildings = make_synthetic_training_set(2, random_state=seed, **SMALL)
        assert ens.buildings_[k] == [g.name for g in buildings]
        seen = member.seen_
        n_built = sum(g.n_nodes for g in buildings)
        # The buildings first, whole and labelled, with weight 1.
        assert seen["maps"][:n_built] == [
            g.name for g in buildings for _ in range(g.n_nodes)
        ]
        np.testing.assert_array_equal(
            seen["y"][:n_built], np.concatenate([g.labels for g in buildings])
        )
        np.testing.assert_array_equal(seen["w"][:n_built], 1.0)
        # Then every row of X, with its own label and weight.
        rest = [
            (name, *p.tolist())
            for name, p in zip(seen["maps"][n_built:], seen["positions"][n_built:])
        ]
        assert sorted(rest) == sorted(where)
        assert [where[r][0] for r in rest] == seen["y"][n_built:].tolist()
        np.testing.assert_allclose(seen["w"][n_built:], [where[r][1] for r in rest])


def test_soft_vote_of_the_members_in_the_label_space(two_maps):
    a, b = two_maps
    X = _shuffled_table(a, b)
    unlabelled = np.full(len(X), -1)
    ens = SyntheticDrawEnsemble(
        _TableSpy(),
        n_draws=2,
        n_buildings=2,
        label_space="mozos",
        building_params=SMALL,
        random_state=5,
    ).fit(X, unlabelled)
    # The buildings are relabelled: room 1, corridor 3, doorway 4.
    np.testing.assert_array_equal(ens.classes_, [1, 3, 4])
    # Seed 5 votes class 4 (5 % 3 = 2), seed 6 class 1 (6 % 3 = 0).
    proba = ens.predict_proba(X)
    np.testing.assert_allclose(proba, np.tile([0.5, 0.0, 0.5], (len(X), 1)))
    np.testing.assert_array_equal(ens.predict(X), 1)
    assert set(LABEL_SPACES) == {"paper", "mozos"}
    # No labelled row at all is fine (the buildings are labelled), and no
    # sample_weight means none reaches the members.
    assert all(m.seen_["w"] is None for m in ens.estimators_)


def test_draw_seeds_from_a_random_state_instance(two_maps):
    a, b = two_maps
    X = NodeTable.from_graphs([a])
    kwargs = dict(n_draws=3, n_buildings=1, building_params=SMALL)
    first = SyntheticDrawEnsemble(
        _TableSpy(), random_state=np.random.RandomState(0), **kwargs
    ).fit(X, X.labels)
    again = SyntheticDrawEnsemble(
        _TableSpy(), random_state=np.random.RandomState(0), **kwargs
    ).fit(X, X.labels)
    assert first.draw_seeds_ == again.draw_seeds_
    s = first.draw_seeds_[0]
    assert first.draw_seeds_ == [s, s + 1, s + 2]


def test_equals_the_mean_of_the_recipes_fitted_one_by_one(two_maps, tmp_path):
    a, b = two_maps
    X = NodeTable.from_graphs([a, b])
    small = dict(
        n_layers=2, hidden_layer_sizes=(16,), pretrain_epochs=2, finetune_epochs=4
    )
    ens = SyntheticDrawEnsemble(
        make_gvg_pipeline(**small),
        n_draws=2,
        n_buildings=2,
        building_params=SMALL,
        random_state=3,
    ).fit(X, np.full(len(X), -1))
    expected = []
    for seed in (3, 4):
        buildings = make_synthetic_training_set(2, random_state=seed, **SMALL)
        maps = [g.with_labels(np.full(g.n_nodes, -1)) for g in (a, b)]
        table = NodeTable.from_graphs(buildings + maps)
        single = make_gvg_pipeline(random_state=seed, **small)
        single.fit(table, table.labels)
        expected.append(single.predict_proba(X))
    # The members share one build of the layers (the transformer learns
    # nothing and has the same parameters in each).
    assert _stateless_head(ens.estimators_) == 1
    calls = []
    transform = MultiLayerGVGTransformer.transform

    def counted(self, table):
        calls.append(len(table))
        return transform(self, table)

    MultiLayerGVGTransformer.transform = counted
    try:
        proba = ens.predict_proba(X)
    finally:
        MultiLayerGVGTransformer.transform = transform
    assert calls == [len(X)]
    np.testing.assert_allclose(proba, np.mean(expected, axis=0), atol=1e-6)
    # Saved without pickle and loaded, it predicts the same.
    save_model(ens, tmp_path / "draws.safetensors")
    loaded = load_model(tmp_path / "draws.safetensors")
    np.testing.assert_allclose(loaded.predict_proba(X), proba, atol=1e-7)
    assert loaded.draw_seeds_ == [3, 4] and loaded.buildings_ == ens.buildings_


def _pipeline(n_layers):
    return Pipeline(
        [
            ("gvg", MultiLayerGVGTransformer(n_layers=n_layers)),
            (
                "fuse",
                ConfidenceTreeFuser(
                    LabeledOnlyClassifier(LogisticRegression(max_iter=1000))
                ),
            ),
        ]
    )


def test_stateless_head_only_when_the_steps_are_the_same():
    assert _stateless_head([_pipeline(1), _pipeline(1)]) == 1
    assert _stateless_head([_pipeline(1), _pipeline(2)]) == 0
    assert _stateless_head([_pipeline(1), LogisticRegression()]) == 0
    # A step that learns (the fuser) is never shared, nor is the last step.
    assert _stateless_head([_pipeline(1)]) == 1


def test_members_with_other_layers_each_build_their_own(two_maps):
    a, b = two_maps
    X = NodeTable.from_graphs([a, b])
    ens = SyntheticDrawEnsemble(
        _pipeline(1), n_draws=2, n_buildings=1, building_params=SMALL, random_state=0
    ).fit(X, X.labels)
    # Differently configured members: each predicts through its own layers.
    ens.estimators_[1].set_params(gvg__n_layers=1, gvg__alpha=0.5)
    expected = np.mean([m.predict_proba(X) for m in ens.estimators_], axis=0)
    assert _stateless_head(ens.estimators_) == 0
    np.testing.assert_allclose(ens.predict_proba(X), expected)


def test_run_protocols_lets_a_draw_ensemble_draw_its_buildings(two_maps):
    a, b = two_maps
    maps = {"A": a, "B": b}
    ens = SyntheticDrawEnsemble(
        _TableSpy(), n_draws=1, n_buildings=1, building_params=SMALL, random_state=2
    )
    protocols = [Protocol("syn", "synthetic only", [Fold([], ["B"], "mozos", ["A"])])]
    # No synthetic building is passed: the ensemble brings its own.
    results = run_protocols({"draws": ens}, protocols, maps, transductive=False)
    (row,) = results["protocols"][0]["rows"]
    assert row["map"] == "B" and row["estimator"] == "draws"
    # Another estimator in the same run gets the run's buildings; the
    # ensemble does not (its table: its own building, then A unlabelled).
    syn = make_office_building("T", scale=0.3, random_state=9, name="S")
    seen = []

    class Spy(_TableSpy):
        def fit(self, X, y, sample_weight=None):
            super().fit(X, y, sample_weight)
            seen.append((self.seen_["maps"], set(self.classes_)))
            return self

    run_protocols(
        {"draws": clone(ens).set_params(estimator=Spy()), "one": Spy(random_state=0)},
        protocols,
        maps,
        synthetic=[syn],
        transductive=False,
    )
    (own_maps, own_classes), (one_maps, _) = seen
    built = make_synthetic_training_set(1, random_state=2, **SMALL)[0].name
    assert set(own_maps) == {built, "A"} and own_classes == {1, 3, 4}
    assert set(one_maps) == {"S", "A"}
    with pytest.raises(ValueError, match="no labelled map"):
        run_protocols({"one": Spy(random_state=0)}, protocols, maps)


def test_bad_input_gets_a_clear_error(two_maps):
    a, _ = two_maps
    X = NodeTable.from_graphs([a])
    ens = SyntheticDrawEnsemble(_TableSpy(), n_buildings=1, building_params=SMALL)
    with pytest.raises(TypeError, match="takes a NodeTable"):
        ens.fit(np.ones((5, 180)), np.ones(5))
    with pytest.raises(ValueError, match="y has 3 labels but X has"):
        ens.fit(X, [1, 2, 3])
    with pytest.raises(ValueError, match="requires y"):
        ens.fit(X, None)
    with pytest.raises(ValueError, match="sample_weight must be finite"):
        ens.fit(X, X.labels, sample_weight=np.full(len(X), -1.0))
    with pytest.raises(ValueError, match="sample_weight has 2 entries"):
        ens.fit(X, X.labels, sample_weight=[1.0, 1.0])
    for bad in ({"n_draws": 0}, {"label_space": "rooms"}, {"n_buildings": -1}):
        with pytest.raises(InvalidParameterError):
            clone(ens).set_params(**bad).fit(X, X.labels)
    with pytest.raises(TypeError, match="unexpected keyword|got an unexpected"):
        clone(ens).set_params(building_params={"colour": "red"}).fit(X, X.labels)


def test_adapting_a_draw_ensemble_to_a_map_lets_it_draw_its_buildings(two_maps):
    from sklearn_gvgplace.pretrained import adapt_to_map

    a, _ = two_maps
    ens = SyntheticDrawEnsemble(_TableSpy(), n_draws=2, random_state=0)
    (labels,), adapted = adapt_to_map(ens, [a], n_synthetic=1, random_state=4, **SMALL)
    assert adapted is not ens and adapted.draw_seeds_ == [4, 5]
    assert labels.shape == (a.n_nodes,)
    for member, seed in zip(adapted.estimators_, (4, 5)):
        (building,) = make_synthetic_training_set(1, random_state=seed, **SMALL)
        # Its own building, then the map, every label of it dropped.
        assert set(member.seen_["maps"]) == {building.name, a.name}
        assert (member.seen_["y"][building.n_nodes :] == -1).all()
