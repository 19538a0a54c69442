"""save_model, load_model and read_metadata."""

import os
import platform
from pathlib import Path

from ._allowlist import get_allowlist
from ._container import FORMAT_NAME, FORMAT_VERSION, read_container, write_container
from ._decoder import Decoder
from ._encoder import Encoder
from ._grammar import CorruptModelError

__all__ = ["load_model", "read_metadata", "save_model"]


def _library_versions():
    import numpy
    import safetensors
    import scipy
    import sklearn
    import skorch
    import torch

    return {
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "scikit-learn": sklearn.__version__,
        "torch": torch.__version__,
        "skorch": skorch.__version__,
        "safetensors": safetensors.__version__,
    }


def _package_version():
    import sklearn_gvgplace

    return str(getattr(sklearn_gvgplace, "__version__", "unknown"))


def save_model(estimator, path, *, metadata=None):
    """Save a (fitted or unfitted) estimator to one safetensors file, without pickle.

    Arrays and tensors go to the safetensors body; classes, parameters and
    every other attribute are described as JSON in the file's header (see
    :mod:`sklearn_gvgplace.persistence` for the format). Only allowlisted
    classes are saved.

    Parameters
    ----------
    estimator : estimator
        An estimator of sklearn_gvgplace, a scikit-learn estimator of the
        allowlist (Pipeline, StandardScaler, SVC, CalibratedClassifierCV,
        LogisticRegression, AdaBoostClassifier, DecisionTreeClassifier, ...),
        or any composition of them, fitted or not.
    path : str or os.PathLike
        File to write (replaced atomically). The suffix ``.safetensors`` is
        recommended; none is added.
    metadata : dict, default=None
        Anything you want stored with the model (a training-data summary, a
        comment, ...), made of the values the format supports (str, numbers,
        lists, dicts, arrays, ...). :func:`read_metadata` returns it.

    Returns
    -------
    path : pathlib.Path
        The file written.

    Raises
    ------
    TypeError
        If something in ``estimator`` (or ``metadata``) cannot be saved
        without pickle: a class outside the allowlist (for instance
        :class:`~sklearn.preprocessing.FunctionTransformer`), a function or
        lambda, an attribute of an unsupported type. The message names the
        attribute path, e.g. ``'fuse.estimators_[2].net_'``.

    See Also
    --------
    load_model : Load the file back.
    read_metadata : The file's metadata without building the estimator.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from sklearn.linear_model import LogisticRegression
    >>> from sklearn.pipeline import make_pipeline
    >>> from sklearn.preprocessing import StandardScaler
    >>> from sklearn_gvgplace.persistence import load_model, save_model
    >>> X = np.array([[0.0, 1.0], [1.0, 0.5], [2.0, 0.0], [3.0, 1.5]])
    >>> y = np.array([0, 0, 1, 1])
    >>> model = make_pipeline(StandardScaler(), LogisticRegression()).fit(X, y)
    >>> path = os.path.join(tempfile.mkdtemp(), "model.safetensors")
    >>> save_model(model, path, metadata={"n_rows": 4}).name
    'model.safetensors'
    >>> loaded = load_model(path)
    >>> np.array_equal(loaded.predict_proba(X), model.predict_proba(X))
    True
    """
    allowlist = get_allowlist()
    encoder = Encoder(allowlist)
    root = encoder.encode(estimator, "")
    meta = None if metadata is None else encoder.encode(metadata, "metadata")
    doc = {
        "format": FORMAT_NAME,
        "format_version": f"{FORMAT_VERSION[0]}.{FORMAT_VERSION[1]}",
        "package_version": _package_version(),
        "libraries": _library_versions(),
        "estimator_class": allowlist.name_of(type(estimator)),
        "estimator": root,
        "metadata": meta,
    }
    write_container(path, doc, encoder.tensors)
    return Path(path)


def _read(path, *, build):
    path = Path(os.fspath(path))
    data = path.read_bytes()
    try:
        doc, tensors = read_container(data)
        for key in ("estimator", "metadata", "package_version", "libraries"):
            if key not in doc:
                raise CorruptModelError(f"the model description has no {key!r}")
        decoder = Decoder(get_allowlist(), tensors)
        estimator = decoder.decode(doc["estimator"]) if build else None
        metadata = decoder.decode(doc["metadata"])
        if build and decoder.used != set(tensors):
            unused = sorted(set(tensors) - decoder.used)
            raise CorruptModelError(
                f"tensors {unused[:5]} are not part of the model description"
            )
    except CorruptModelError as exc:
        raise ValueError(f"Cannot load model file {str(path)!r}: {exc}.") from None
    except Exception as exc:  # noqa: BLE001 - every bad file is a ValueError
        raise ValueError(
            f"Cannot load model file {str(path)!r}: invalid model description "
            f"({type(exc).__name__}: {exc})."
        ) from exc
    info = {
        "format_version": doc["format_version"],
        "package_version": doc["package_version"],
        "libraries": doc["libraries"],
        "estimator_class": doc.get("estimator_class"),
        "metadata": metadata,
    }
    return estimator, info


def load_model(path):
    """Load an estimator saved by :func:`save_model`; never unpickles.

    The loader only rebuilds allowlisted classes. It checks the format
    version, a SHA-256 checksum of the description and of the tensors, the
    presence, dtype and shape of every tensor, and the consistency of the
    arrays compiled code relies on (tree node links, SVM support vectors,
    torch layer sizes).

    Parameters
    ----------
    path : str or os.PathLike
        A file written by :func:`save_model`.

    Returns
    -------
    estimator : estimator
        The estimator, with the same parameters and fitted attributes: its
        predictions equal those of the saved one.

    Raises
    ------
    ValueError
        For anything but a valid model file: a pickle or joblib file (refused:
        unpickling can run code), another format, an empty, truncated,
        corrupted or modified file, a newer major format version, a class
        outside the allowlist. The message names the file and the problem.
    OSError
        If the file cannot be read.

    See Also
    --------
    save_model : Write the file.
    read_metadata : The file's metadata without building the estimator.

    Notes
    -----
    The checksum detects accidental corruption, not a deliberate forgery: a
    file is only as trustworthy as its source. Even so, loading an untrusted
    file runs no code of the file's choosing: it can only name allowlisted
    classes, whose state is plain data.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from sklearn.tree import DecisionTreeClassifier
    >>> from sklearn_gvgplace.persistence import load_model, save_model
    >>> X, y = np.arange(8.0).reshape(-1, 1), np.array([0, 0, 0, 1, 1, 1, 0, 0])
    >>> tree = DecisionTreeClassifier(random_state=0).fit(X, y)
    >>> path = os.path.join(tempfile.mkdtemp(), "tree.safetensors")
    >>> _ = save_model(tree, path)
    >>> load_model(path).predict(X)
    array([0, 0, 0, 1, 1, 1, 0, 0])
    >>> import pickle
    >>> with open(path, "wb") as f:
    ...     pickle.dump(tree, f)
    >>> load_model(path)
    Traceback (most recent call last):
    ...
    ValueError: Cannot load model file '...': this is a Python pickle (protocol ...
    """
    return _read(path, build=True)[0]


# Duplicate on purpose: read_metadata repeats load_model's docstring entries
# for the same path argument and errors, so each documents itself.
def read_metadata(path):
    """The format information and user metadata of a model file.

    Validates the file like :func:`load_model` but does not build the
    estimator.

    Parameters
    ----------
    path : str or os.PathLike
        A file written by :func:`save_model`.

    Returns
    -------
    info : dict
        ``"format_version"``, ``"package_version"`` (of sklearn-gvgplace at
        save time), ``"libraries"`` (versions of Python, numpy, scipy,
        scikit-learn, torch, skorch, safetensors), ``"estimator_class"`` and
        ``"metadata"`` (what was passed to :func:`save_model`, or None).

    Raises
    ------
    ValueError
        As :func:`load_model`.

    Examples
    --------
    >>> import tempfile, os
    >>> from sklearn_gvgplace import GraphRegularizedSAEClassifier
    >>> from sklearn_gvgplace.persistence import read_metadata, save_model
    >>> path = os.path.join(tempfile.mkdtemp(), "sae.safetensors")
    >>> _ = save_model(GraphRegularizedSAEClassifier(), path,
    ...                metadata={"maps": ["fr079", "intel"], "n_rows": 1200})
    >>> info = read_metadata(path)
    >>> info["metadata"]
    {'maps': ['fr079', 'intel'], 'n_rows': 1200}
    >>> info["estimator_class"]
    'sklearn_gvgplace.neural_network._sae.GraphRegularizedSAEClassifier'
    """
    return _read(path, build=False)[1]
