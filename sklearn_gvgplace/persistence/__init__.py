"""Safe persistence of (fitted) models: one safetensors file, never pickle.

:func:`save_model` writes an estimator — a sklearn_gvgplace estimator, an
allowlisted scikit-learn estimator or any composition of them, fitted or not —
to a single `safetensors <https://github.com/huggingface/safetensors>`_ file;
:func:`load_model` reads it back without unpickling anything, rebuilding only
allowlisted classes; :func:`read_metadata` returns the file's information.

File format (version 1.0)
-------------------------
A model file is a standard safetensors file:

- 8 bytes: ``N``, the header length, unsigned little-endian;
- ``N`` bytes: the safetensors header, a JSON object with one entry per
  tensor (``dtype``, ``shape``, ``data_offsets``) and the string-to-string
  ``__metadata__``, padded with spaces;
- the tensor data.

``__metadata__`` holds two entries:

``"sklearn_gvgplace"``
    The *model description*, a JSON document (ASCII, compact) with keys

    ``"format"``
        Always ``"sklearn-gvgplace-model"``.
    ``"format_version"``
        ``"MAJOR.MINOR"``, here ``"1.0"``. A reader refuses a newer major
        version (``ValueError``); minor versions only add node types.
    ``"package_version"``, ``"libraries"``
        Versions of sklearn-gvgplace and of Python, numpy, scipy,
        scikit-learn, torch, skorch and safetensors at save time
        (informative).
    ``"estimator_class"``
        Allowlist name of the saved object's class (informative).
    ``"estimator"``
        The saved object, a *value* (below).
    ``"metadata"``
        The user's ``metadata`` argument as a value, or ``null``.

``"sklearn_gvgplace.sha256"``
    Hex SHA-256 of the model description's text followed, for every tensor
    in sorted name order, by ``"\\0{name}\\0{numpy dtype name}\\0{shape as a
    Python list}\\0"`` and the tensor's C-order bytes.

Every tensor of the file is named ``t0``, ``t1``, ... and used exactly once
by the description.

Values
~~~~~~
JSON ``null``, ``true``/``false``, numbers and strings are Python ``None``,
``bool``, ``int`` (JSON integers), ``float`` (JSON numbers with a fraction or
exponent, written with ``repr`` so that they round-trip exactly) and ``str``;
a JSON array is a Python ``list`` of values. Every other value is a JSON
object whose key ``"$"`` names its type:

=====================  ======================================================
``"$"``                other keys and meaning
=====================  ======================================================
``float``              ``v``: ``"nan"``, ``"inf"`` or ``"-inf"``
``tuple``              ``items``: list of values
``set``/``frozenset``  ``items``: list of values
``dict``               ``items``: list of ``[key, value]`` pairs (any
                       hashable key, not only strings)
``npscalar``           ``dtype`` (numpy ``dtype.str``, e.g. ``"<f4"``) and
                       ``v`` (the value) or ``hex`` (its bytes, for complex)
``dtype``              ``dtype``: a numpy dtype (description as for arrays)
``ndarray``            ``tensor`` (name), ``dtype``, ``shape`` (list of int),
                       ``order`` (``"C"``/``"F"``, the memory layout to
                       restore), ``encoding``: ``"native"`` (the tensor has
                       this dtype and shape) or ``"bytes"`` (a ``uint8``
                       tensor of the raw C-order bytes: big-endian, complex
                       and structured dtypes). ``dtype`` is a numpy
                       ``dtype.str`` such as ``"<f8"`` (kinds b, i, u, f, c)
                       or, for structured arrays, ``{"names", "formats",
                       "offsets", "itemsize"}``. Optional ``id``.
``ndarray_text``       string arrays: ``dtype`` (``"<U5"``, ``"|S3"``),
                       ``shape``, ``order``, ``v`` (the flat C-order strings;
                       bytes as latin-1). Optional ``id``.
``ndarray_object``     object arrays: ``shape``, ``v`` (flat list of
                       values). Optional ``id``.
``tensor``,            a torch tensor / ``torch.nn.Parameter``: ``id``,
``parameter``          ``torch_dtype`` (e.g. ``"float64"``),
                       ``requires_grad``, ``array`` (an ``ndarray`` node).
                       Loaded on the CPU.
``sparse``             scipy sparse ``csr``/``csc``/``coo``: ``id``,
                       ``format``, ``container`` (``"matrix"``/``"array"``),
                       ``shape``, ``data`` and ``indices``/``indptr`` or
                       ``row``/``col`` (``ndarray`` nodes).
``random_state``       ``numpy.random.RandomState``: ``id``, ``state`` (the
                       tuple of ``get_state(legacy=True)``).
``torch_generator``    CPU ``torch.Generator``: ``id``, ``device``,
                       ``state`` (``uint8`` ``ndarray`` node).
``torch_device``,      ``v``: ``"cpu"``, ``"float64"``, ...
``torch_dtype``
``class``              a class used as a value (e.g. the ``optimizer`` of a
                       skorch net): ``name``, from the *reference* allowlist.
``estimator``          a scikit-learn-style estimator: ``id``, ``class``
                       (allowlist name), ``params`` (an object: the
                       attributes named by ``get_params(deep=False)``),
                       ``state`` (an object: every other attribute of its
                       pickling state, e.g. the fitted ``coef_``). Rebuilt
                       by ``cls.__new__(cls)`` then ``__setstate__`` (or
                       ``__dict__.update``) with ``params`` and ``state``;
                       ``__init__`` is not called. Nested estimators are
                       values.
``object``             another allowlisted class (e.g. scikit-learn's
                       ``_CalibratedClassifier``): ``id``, ``class``,
                       ``state``, rebuilt the same way.
``torch_module``       a ``torch.nn.Module``: ``id``, ``class``, ``attrs``
                       (plain attributes such as ``in_features`` and
                       ``training``), ``parameters``, ``buffers``,
                       ``modules`` (objects: name -> node or ``null``),
                       ``non_persistent_buffers``. Rebuilt with
                       ``cls.__new__`` and ``torch.nn.Module.__init__``;
                       modules with hooks are refused.
``skorch_net``         a skorch ``NeuralNet``: ``id``, ``class``, ``params``
                       (``get_params(deep=False)``), ``initialized``, and if
                       initialized ``members`` (``module_``, ``criterion_``,
                       ... as ``torch_module`` nodes) and ``history`` (the
                       epochs as a list of dicts). Rebuilt with
                       ``cls(**params)``, ``initialize()`` and the saved
                       members; the optimizer is rebuilt, not restored (its
                       state is not saved).
``sklearn_tree``       scikit-learn's ``Tree``: ``id``, ``class``, ``args``
                       (``[n_features, n_classes, n_outputs]``), ``state``
                       (``max_depth``, ``node_count``, ``nodes``,
                       ``values``); node links and features are checked.
``ref``                ``id``: the object of that ``id`` seen earlier (shared
                       objects stay shared).
=====================  ======================================================

Keys of ``params``, ``state`` and ``attrs`` are Python identifiers (no
dunder names).

Allowlist
~~~~~~~~~
A file can only name these classes (anything else is a ``ValueError`` at
load and a ``TypeError`` at save):

- every class defined in sklearn_gvgplace (estimators, torch modules,
  skorch nets and plain classes such as
  :class:`~sklearn_gvgplace.multilayer.LayeredGraph`; not exceptions) — new
  ones included, without changes here, as long as their state is made of
  the values above;
- scikit-learn: ``Pipeline``, ``StandardScaler``, ``MinMaxScaler``,
  ``MaxAbsScaler``, ``RobustScaler``, ``QuantileTransformer``, ``PCA``, ``SVC``,
  ``LogisticRegression``, ``CalibratedClassifierCV`` and its internal
  ``_CalibratedClassifier``, ``_SigmoidCalibration``,
  ``_TemperatureScaling``, ``IsotonicRegression``, ``AdaBoostClassifier``,
  ``RandomForestClassifier``, ``DecisionTreeClassifier`` and its ``Tree``;
- torch: ``Linear``, ``ModuleList``, ``ModuleDict``, ``Sequential``,
  ``Identity``, ``Sigmoid``, ``Tanh``, ``ReLU``, ``Softmax``,
  ``LogSoftmax``, ``Dropout``, ``CrossEntropyLoss``, ``NLLLoss``,
  ``MSELoss``; ``skorch.NeuralNet``;
- as values only: every class of sklearn_gvgplace, the torch optimizers
  ``LBFGS``, ``Adam``, ``AdamW``, ``SGD``, ``RMSprop``, ``Adagrad``,
  ``torch.utils.data.DataLoader``, ``skorch.dataset.Dataset`` and
  ``ValidSplit``, and numpy's scalar types.

``FunctionTransformer`` and anything holding a function or a lambda are
refused: they can only be pickled. So are ``HistGradientBoostingClassifier``
(its loss objects are compiled code) and estimators fitted on sparse input
of a format other than CSR, CSC or COO.

Guarantees
~~~~~~~~~~
Loading never unpickles and never imports or builds a class outside the
allowlist (the only import it may do is of a sklearn_gvgplace submodule
not imported yet, never ``__main__``). Every malformed file — empty,
truncated, corrupted, a pickle or joblib file, another format, a newer
major version, unknown classes, tensors missing, of the wrong dtype or
shape, or left over — raises ``ValueError`` naming the file and the
problem. The checksum detects corruption, not forgery.

Examples
--------
>>> import numpy as np, os, tempfile
>>> from sklearn_gvgplace.neural_network import GraphRegularizedSAEClassifier
>>> from sklearn_gvgplace.persistence import load_model, save_model
>>> rng = np.random.RandomState(0)
>>> X = np.vstack([rng.uniform(1, 3, (20, 16)), rng.uniform(6, 9, (20, 16))])
>>> y = np.repeat([0, 1], 20)
>>> clf = GraphRegularizedSAEClassifier(
...     hidden_layer_sizes=(16, 4), pretrain_epochs=2, finetune_epochs=3,
...     max_range=10.0, random_state=0).fit(X, y)
>>> path = os.path.join(tempfile.mkdtemp(), "sae.safetensors")
>>> _ = save_model(clf, path)
>>> np.array_equal(load_model(path).predict_proba(X), clf.predict_proba(X))
True
"""

from ._api import load_model, read_metadata, save_model

__all__ = ["load_model", "read_metadata", "save_model"]
