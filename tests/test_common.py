"""scikit-learn's estimator checks over every public estimator, in one place.

One ``parametrize_with_checks`` and one table of expected failures, each with
its reason. MultiLayerGVGTransformer takes a NodeTable (maps with their GVGs
and scans), not an array, so of scikit-learn's checks it runs the ones about
parameters and cloning, which need no data; so does SyntheticDrawEnsemble,
which stacks NodeTables with synthetic buildings.
"""

import numpy as np
import pytest
from sklearn.linear_model import LogisticRegression
from sklearn.utils.estimator_checks import (
    check_get_params_invariance,
    check_no_attributes_set_in_init,
    check_parameters_default_constructible,
    check_set_params,
    parametrize_with_checks,
)

from sklearn_gvgplace import (
    ConfidenceTreeFuser,
    GraphCRFClassifier,
    GraphRegularizedSAEClassifier,
    LaserScanFeatures,
    MultiLayerGVGTransformer,
    SyntheticDrawEnsemble,
)
from sklearn_gvgplace.baselines import LabeledOnlyClassifier
from sklearn_gvgplace.calibration import MapCalibratedClassifierCV
from sklearn_gvgplace.fusion import SemiSupervisedVotingClassifier
from sklearn_gvgplace.semi_supervised import ClassBalancedSelfTrainingClassifier

# Small and single-threaded: fast, and torch's OpenMP threads only slow tiny
# problems down on a shared 2-core machine. sort_beams=False: scikit-learn's
# generic data have 2 features, where sorting maps (a, b) and (b, a) to the
# same input and caps accuracy (the sorting default declares poor_score).
SAE_FOR_CHECKS = dict(
    hidden_layer_sizes=(16, 8),
    pretrain_epochs=2,
    finetune_epochs=5,
    max_range=10.0,
    random_state=0,
    torch_num_threads=1,
    sort_beams=False,
)

ESTIMATORS = [
    ConfidenceTreeFuser(LogisticRegression(max_iter=200)),
    GraphRegularizedSAEClassifier(**SAE_FOR_CHECKS),
    GraphRegularizedSAEClassifier(**SAE_FOR_CHECKS, hand_features=True),
    GraphCRFClassifier(LogisticRegression()),
    GraphCRFClassifier(LogisticRegression(), pairwise_weight=1.5, cv=None),
    LabeledOnlyClassifier(LogisticRegression()),
    MapCalibratedClassifierCV(LabeledOnlyClassifier(LogisticRegression())),
    ClassBalancedSelfTrainingClassifier(LabeledOnlyClassifier(LogisticRegression())),
    SemiSupervisedVotingClassifier(
        [
            ("lr", LabeledOnlyClassifier(LogisticRegression())),
            ("sae", GraphRegularizedSAEClassifier(**SAE_FOR_CHECKS)),
        ]
    ),
    LaserScanFeatures(),
    LaserScanFeatures(fov=2 * np.pi, gap_thresholds=(0.1,)),
]

SEMI_SUPERVISED = (
    "y == -1 marks unlabelled rows (the scikit-learn semi-supervised "
    "convention), so the labels [-1, 1] of this check cannot be classes."
)
NO_RETURN = (
    "inf in X is a laser beam without a return (as in a ROS LaserScan) and "
    "reads as max_range; NaN is still rejected."
)

# Every expected failure of the package, by class, with its reason.
EXPECTED_FAILED_CHECKS = {
    ConfidenceTreeFuser: {"check_classifiers_classes": SEMI_SUPERVISED},
    GraphRegularizedSAEClassifier: {
        "check_classifiers_classes": SEMI_SUPERVISED,
        "check_estimators_nan_inf": NO_RETURN,
        "check_class_weight_classifiers": (
            "the check's data hold negative values, which are no laser ranges "
            "(the positive_only tag is not read by this check); class_weight is "
            "tested on ranges in tests/neural_network/test_sae.py"
        ),
        "check_sample_weight_equivalence_on_dense_data": (
            "sample_weight weighs the label term only: pretraining, the graph "
            "term and the hand features' quantiles see every row once, so a row "
            "of weight 2 is not the row repeated (tested on the loss in "
            "tests/neural_network/test_graph_loss.py)"
        ),
    },
    GraphCRFClassifier: {
        "check_classifiers_classes": SEMI_SUPERVISED,
        "check_non_transformer_estimators_n_iter": (
            "max_iter bounds belief propagation at prediction time; fit runs no "
            "iterative solver, so there is no n_iter_."
        ),
    },
    LabeledOnlyClassifier: {"check_classifiers_classes": SEMI_SUPERVISED},
    MapCalibratedClassifierCV: {"check_classifiers_classes": SEMI_SUPERVISED},
    ClassBalancedSelfTrainingClassifier: {
        "check_classifiers_classes": SEMI_SUPERVISED,
        "check_non_transformer_estimators_n_iter": (
            "n_iter_ counts the pseudo-labelling rounds, and the check's data "
            "are fully labelled: there is nothing to pseudo-label, n_iter_ is 0 "
            "(rounds are tested in tests/semi_supervised)."
        ),
    },
    SemiSupervisedVotingClassifier: {"check_classifiers_classes": SEMI_SUPERVISED},
    LaserScanFeatures: {"check_estimators_nan_inf": NO_RETURN},
}


def _expected_failed_checks(estimator):
    return EXPECTED_FAILED_CHECKS.get(type(estimator), {})


@parametrize_with_checks(ESTIMATORS, expected_failed_checks=_expected_failed_checks)
def test_sklearn_compatible(estimator, check):
    check(estimator)


def test_every_public_estimator_is_checked():
    import sklearn_gvgplace
    from sklearn_gvgplace import (
        baselines,
        calibration,
        ensemble,
        fusion,
        semi_supervised,
    )

    public = {
        obj
        for module in (
            sklearn_gvgplace,
            baselines,
            calibration,
            ensemble,
            fusion,
            semi_supervised,
        )
        for obj in (getattr(module, name) for name in module.__all__)
        if isinstance(obj, type) and hasattr(obj, "get_params")
    }
    assert public == {type(est) for est in ESTIMATORS} | {
        MultiLayerGVGTransformer,
        SyntheticDrawEnsemble,
    }
    assert set(EXPECTED_FAILED_CHECKS) <= public


@pytest.mark.parametrize(
    "check",
    [
        check_parameters_default_constructible,
        check_no_attributes_set_in_init,
        check_get_params_invariance,
        check_set_params,
    ],
)
@pytest.mark.parametrize(
    "estimator",
    [
        MultiLayerGVGTransformer(n_layers=2, n_jobs=2),
        SyntheticDrawEnsemble(LogisticRegression(), n_draws=2, random_state=0),
    ],
    ids=lambda est: type(est).__name__,
)
def test_table_estimator_parameter_checks(estimator, check):
    check(type(estimator).__name__, estimator)
