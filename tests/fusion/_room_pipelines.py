"""Small pipelines with rooms, for the tests of the room vote, the rooms'
shapes and the doorway rule."""

from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import Pipeline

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
