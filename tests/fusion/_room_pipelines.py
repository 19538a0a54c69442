"""Small pipelines with rooms, for the tests of the room vote, the rooms'
shapes and the doorway rule."""

import numpy as np
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import Pipeline, make_pipeline
from sklearn.preprocessing import StandardScaler

from sklearn_gvgplace import ConfidenceTreeFuser, MultiLayerGVGTransformer
from sklearn_gvgplace.baselines import LabeledOnlyClassifier
from sklearn_gvgplace.datasets import make_office_building


def two_buildings():
    """Two small synthetic buildings of different styles."""
    return [
        make_office_building("corridor", scale=0.3, random_state=0),
        make_office_building("loop", scale=0.3, random_state=1),
    ]


def room_pipeline(*, n_layers=2, door_width=0.9, fusion="mean", **fuser_params):
    """The transformer with rooms and a fuser of logistic regressions."""
    return Pipeline(
        [
            (
                "gvg",
                MultiLayerGVGTransformer(n_layers=n_layers, room_door_width=door_width),
            ),
            (
                "fuse",
                ConfidenceTreeFuser(
                    LabeledOnlyClassifier(LogisticRegression(max_iter=300)),
                    fusion=fusion,
                    **fuser_params,
                ),
            ),
        ]
    )


def training_rooms(y, rooms, classes):
    """The reference of what a room classifier trains on: the rooms of the
    labelled rows, each labelled by its rows' majority (a code into
    ``classes``), and how many labelled rows each holds."""
    train = (y != -1) & (rooms >= 0)
    ids = np.unique(rooms[train])
    codes = np.searchsorted(classes, y)
    label = np.array([np.bincount(codes[train & (rooms == r)]).argmax() for r in ids])
    size = np.array([np.sum(train & (rooms == r)) for r in ids], dtype=float)
    return ids, label, size


def reference_room_classifier():
    """The standardised logistic regression the room classifiers are."""
    return make_pipeline(StandardScaler(), LogisticRegression(max_iter=1000))
