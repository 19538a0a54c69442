"""The paper's protocol: train on one labelled map, test on the others."""

import numpy as np
from sklearn.model_selection import BaseCrossValidator
from sklearn.utils.validation import check_array

__all__ = ["LeaveManyOut"]


class LeaveManyOut(BaseCrossValidator):
    """Train on one group, test on all the others ("leave-many-out").

    The protocol of Liao et al. 2016: one map is used for training and every
    other map for testing, in turn. Groups are maps (``groups=X.map_ids``).

    Parameters
    ----------
    train_groups : array-like, default=None
        The groups to train on, one split each, in this order. ``None`` means
        every group in turn (sorted).

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace.model_selection import LeaveManyOut
    >>> groups = np.array([0, 0, 1, 2, 2])
    >>> for train, test in LeaveManyOut(train_groups=[2, 0]).split(groups=groups):
    ...     print(train.tolist(), test.tolist())
    [3, 4] [0, 1, 2]
    [0, 1] [2, 3, 4]
    """

    def __init__(self, train_groups=None):
        self.train_groups = train_groups

    def _groups(self, groups):
        if groups is None:
            raise ValueError("LeaveManyOut needs the 'groups' parameter (the maps).")
        groups = check_array(groups, input_name="groups", ensure_2d=False, dtype=None)
        unique = np.unique(groups)
        if self.train_groups is None:
            train = unique
        else:
            train = np.asarray(self.train_groups)
            missing = np.setdiff1d(train, unique)
            if missing.size:
                raise ValueError(
                    f"LeaveManyOut: train group(s) {missing.tolist()} do not occur in "
                    f"groups {unique.tolist()}."
                )
        if unique.size < 2:
            raise ValueError(
                f"LeaveManyOut needs at least two groups, got {unique.size}."
            )
        return groups, train

    def _iter_test_masks(self, X=None, y=None, groups=None):
        groups, train = self._groups(groups)
        for g in train:
            yield groups != g

    def get_n_splits(self, X=None, y=None, groups=None):
        """Number of splits: the number of training groups."""
        return len(self._groups(groups)[1])

    def split(self, X=None, y=None, groups=None):
        """Indices of the training map's rows and of all other rows, per split."""
        groups, _ = self._groups(groups)
        indices = np.arange(groups.shape[0])
        for test in self._iter_test_masks(X, y, groups):
            yield indices[~test], indices[test]
