"""Names renamed to one (American) spelling still work, with a FutureWarning."""

import importlib

import numpy as np
import pytest

RENAMED = [
    ("sklearn_gvgplace", "labelled_accuracy", "labeled_accuracy"),
    ("sklearn_gvgplace", "labelled_accuracy_score", "labeled_accuracy_score"),
    ("sklearn_gvgplace.metrics", "labelled_accuracy", "labeled_accuracy"),
    ("sklearn_gvgplace.metrics", "labelled_accuracy_score", "labeled_accuracy_score"),
    (
        "sklearn_gvgplace.metrics",
        "labelled_confusion_matrix",
        "labeled_confusion_matrix",
    ),
    ("sklearn_gvgplace.datasets", "load_labelled_grid", "load_labeled_grid"),
    ("sklearn_gvgplace.datasets", "LABELLED_GRID_CODES", "LABELED_GRID_CODES"),
    ("sklearn_gvgplace.baselines", "LabelledOnlyClassifier", "LabeledOnlyClassifier"),
    ("sklearn_gvgplace.multilayer", "neighbour_lists", "neighbor_lists"),
]


@pytest.mark.parametrize("module, old, new", RENAMED)
def test_old_name_warns_and_is_the_new_object(module, old, new):
    mod = importlib.import_module(module)
    with pytest.warns(FutureWarning, match=f"{old} was renamed {new}"):
        obj = getattr(mod, old)
    assert obj is getattr(mod, new)
    assert old not in mod.__all__ and new in mod.__all__


def test_unknown_names_still_raise():
    import sklearn_gvgplace.metrics

    with pytest.raises(AttributeError, match="no attribute 'labelled_nothing'"):
        sklearn_gvgplace.metrics.labelled_nothing  # noqa: B018


def test_renamed_keyword_of_fuse_virtual_scans():
    from sklearn_gvgplace.multilayer import fuse_virtual_scans, neighbor_lists

    positions = np.array([[0.0, 0.0], [1.0, 0.0]])
    ranges = np.full((2, 8), 3.0)
    angles = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    indptr, indices = neighbor_lists(2, [[0, 1]])
    args = (positions, ranges, angles)
    kwargs = dict(indptr=indptr, indices=indices, free_on_no_return=True)
    new = fuse_virtual_scans(*args, centers=[0, 1], **kwargs)
    with pytest.warns(FutureWarning, match=r"centres=\.\.\.\) was renamed centers"):
        old = fuse_virtual_scans(*args, centres=[0, 1], **kwargs)
    np.testing.assert_array_equal(old, new)
    with pytest.raises(TypeError, match="both 'centres' and its new name"):
        fuse_virtual_scans(*args, centres=[0], centers=[0], **kwargs)
