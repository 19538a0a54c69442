"""What the package's wrapping classifiers share: predict from predict_proba,
and the wrapped estimator's input and classifier tags."""

from sklearn.utils import get_tags


class _ProbaWrapperMixin:
    """For a meta-classifier whose ``predict_proba`` is the prediction: its
    ``predict`` is the most probable of ``classes_``, and its tags follow
    ``self.estimator``'s (what inputs it takes, multi-class, poor score).
    Put it first among the bases, so that its ``__sklearn_tags__`` wins."""

    def predict(self, X):
        """The most probable class.

        Parameters
        ----------
        X : NodeTable or array-like
            What the estimator takes.

        Returns
        -------
        y_pred : ndarray of shape (n_samples,)
        """
        proba = self.predict_proba(X)
        return self.classes_[proba.argmax(axis=1)]

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        base = get_tags(self.estimator)
        tags.input_tags = base.input_tags
        tags.classifier_tags.multi_class = base.classifier_tags.multi_class
        tags.classifier_tags.poor_score = base.classifier_tags.poor_score
        return tags
