"""The classes a model file may name, and nothing else.

Two kinds of entries:

- *object classes*, which the loader rebuilds (``cls.__new__`` plus the
  stored state, or a dedicated codec): the classes defined in
  ``sklearn_gvgplace`` (estimators, torch modules, skorch nets, and plain
  classes such as :class:`~sklearn_gvgplace.multilayer.LayeredGraph`, all
  but exceptions) and the third-party classes listed in
  ``_EXTERNAL_OBJECTS``;
- *class references*, which the loader only hands over as values (for
  instance the ``optimizer=torch.optim.LBFGS`` parameter of a skorch net):
  every class defined in ``sklearn_gvgplace`` plus ``_EXTERNAL_REFERENCES``.

A name from a file is only ever looked up in these tables. The one import
the loader may do on a file's behalf is that of a ``sklearn_gvgplace``
submodule not imported yet (never ``__main__``), found on disk inside the
installed package.
"""

import importlib
import importlib.util
import inspect
import re
import sys
from pathlib import Path

__all__ = ["Allowlist", "get_allowlist"]

_PACKAGE = "sklearn_gvgplace"

# name in the file -> (module to import, attribute path)
_EXTERNAL_OBJECTS = {
    # scikit-learn
    "sklearn.pipeline.Pipeline": ("sklearn.pipeline", "Pipeline"),
    "sklearn.preprocessing.StandardScaler": ("sklearn.preprocessing", "StandardScaler"),
    "sklearn.preprocessing.MinMaxScaler": ("sklearn.preprocessing", "MinMaxScaler"),
    "sklearn.preprocessing.MaxAbsScaler": ("sklearn.preprocessing", "MaxAbsScaler"),
    "sklearn.preprocessing.RobustScaler": ("sklearn.preprocessing", "RobustScaler"),
    "sklearn.preprocessing.QuantileTransformer": (
        "sklearn.preprocessing",
        "QuantileTransformer",
    ),
    "sklearn.decomposition.PCA": ("sklearn.decomposition", "PCA"),
    "sklearn.svm.SVC": ("sklearn.svm", "SVC"),
    "sklearn.linear_model.LogisticRegression": (
        "sklearn.linear_model",
        "LogisticRegression",
    ),
    "sklearn.calibration.CalibratedClassifierCV": (
        "sklearn.calibration",
        "CalibratedClassifierCV",
    ),
    "sklearn.calibration._CalibratedClassifier": (
        "sklearn.calibration",
        "_CalibratedClassifier",
    ),
    "sklearn.calibration._SigmoidCalibration": (
        "sklearn.calibration",
        "_SigmoidCalibration",
    ),
    "sklearn.calibration._TemperatureScaling": (
        "sklearn.calibration",
        "_TemperatureScaling",
    ),
    "sklearn.isotonic.IsotonicRegression": ("sklearn.isotonic", "IsotonicRegression"),
    "sklearn.ensemble.AdaBoostClassifier": ("sklearn.ensemble", "AdaBoostClassifier"),
    "sklearn.ensemble.RandomForestClassifier": (
        "sklearn.ensemble",
        "RandomForestClassifier",
    ),
    "sklearn.tree.DecisionTreeClassifier": ("sklearn.tree", "DecisionTreeClassifier"),
    "sklearn.tree._tree.Tree": ("sklearn.tree._tree", "Tree"),
    # torch building blocks
    "torch.nn.Linear": ("torch.nn", "Linear"),
    "torch.nn.ModuleList": ("torch.nn", "ModuleList"),
    "torch.nn.ModuleDict": ("torch.nn", "ModuleDict"),
    "torch.nn.Sequential": ("torch.nn", "Sequential"),
    "torch.nn.Identity": ("torch.nn", "Identity"),
    "torch.nn.Sigmoid": ("torch.nn", "Sigmoid"),
    "torch.nn.Tanh": ("torch.nn", "Tanh"),
    "torch.nn.ReLU": ("torch.nn", "ReLU"),
    "torch.nn.Softmax": ("torch.nn", "Softmax"),
    "torch.nn.LogSoftmax": ("torch.nn", "LogSoftmax"),
    "torch.nn.Dropout": ("torch.nn", "Dropout"),
    "torch.nn.CrossEntropyLoss": ("torch.nn", "CrossEntropyLoss"),
    "torch.nn.NLLLoss": ("torch.nn", "NLLLoss"),
    "torch.nn.MSELoss": ("torch.nn", "MSELoss"),
    # skorch
    "skorch.NeuralNet": ("skorch", "NeuralNet"),
}

# Classes that may appear as parameter values (never instantiated by the
# loader itself; a skorch net instantiates its optimizer, iterators, ...).
_EXTERNAL_REFERENCES = {
    "torch.optim.LBFGS": ("torch.optim", "LBFGS"),
    "torch.optim.Adam": ("torch.optim", "Adam"),
    "torch.optim.AdamW": ("torch.optim", "AdamW"),
    "torch.optim.SGD": ("torch.optim", "SGD"),
    "torch.optim.RMSprop": ("torch.optim", "RMSprop"),
    "torch.optim.Adagrad": ("torch.optim", "Adagrad"),
    "torch.utils.data.DataLoader": ("torch.utils.data", "DataLoader"),
    "skorch.dataset.Dataset": ("skorch.dataset", "Dataset"),
    "skorch.dataset.ValidSplit": ("skorch.dataset", "ValidSplit"),
}
for _name in (
    "bool_",
    "int8",
    "int16",
    "int32",
    "int64",
    "uint8",
    "uint16",
    "uint32",
    "uint64",
    "float16",
    "float32",
    "float64",
):
    _EXTERNAL_REFERENCES[f"numpy.{_name}"] = ("numpy", _name)

_MODULE_NAME = re.compile(r"^sklearn_gvgplace(\.[A-Za-z_][A-Za-z0-9_]*)+$")


def _resolve(module, attr):
    try:
        obj = importlib.import_module(module)
    except ImportError:  # pragma: no cover - optional dependency missing
        return None
    for part in attr.split("."):
        obj = getattr(obj, part, None)
        if obj is None:
            return None
    return obj if inspect.isclass(obj) else None


class Allowlist:
    """Name <-> class tables of one save or load (see the module docstring)."""

    def __init__(self):
        self.objects = {}  # name -> class
        self.references = {}  # name -> class
        self._names = {}  # class -> name
        for table, entries in (
            (self.objects, _EXTERNAL_OBJECTS),
            (self.references, _EXTERNAL_REFERENCES),
        ):
            for name, (module, attr) in entries.items():
                cls = _resolve(module, attr)
                if cls is not None:
                    table[name] = cls
                    self._names.setdefault(cls, name)
        self.references.update(self.objects)
        importlib.import_module(_PACKAGE)
        for modname, module in list(sys.modules.items()):
            self._add_package_module(modname, module)

    def _add_package_module(self, modname, module):
        if module is None or not (
            modname == _PACKAGE or modname.startswith(_PACKAGE + ".")
        ):
            return
        if modname.startswith(_PACKAGE + ".persistence"):
            return
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if cls.__module__ != modname:
                continue
            name = f"{modname}.{cls.__qualname__}"
            self.references[name] = cls
            if not issubclass(cls, BaseException):
                self.objects[name] = cls
            self._names.setdefault(cls, name)

    # ---------------------------------------------------------------- save
    def name_of(self, cls, *, reference=False):
        """The file name of ``cls``, or None if it is not allowlisted."""
        name = self._names.get(cls)
        if name is None:
            return None
        table = self.references if reference else self.objects
        return name if table.get(name) is cls else None

    # ---------------------------------------------------------------- load
    def lookup(self, name, *, reference=False):
        """The class called ``name`` in a file, or None."""
        if not isinstance(name, str):
            return None
        table = self.references if reference else self.objects
        cls = table.get(name)
        if cls is not None:
            return cls
        if not name.startswith(_PACKAGE + "."):
            return None
        # A sklearn_gvgplace module not imported yet in this process.
        modname, _, qualname = name.rpartition(".")
        if self._import_package_module(modname):
            cls = table.get(name)
            if cls is not None:
                return cls
        # The class moved to another module of the package: unique name match.
        matches = {
            c
            for n, c in table.items()
            if n.startswith(_PACKAGE + ".") and n.rpartition(".")[2] == qualname
        }
        return matches.pop() if len(matches) == 1 else None

    def _import_package_module(self, modname):
        if not _MODULE_NAME.match(modname):
            return False
        if "__main__" in modname.split(".") or "_cli" in modname.split("."):
            return False
        if modname in sys.modules:
            # Imported since this allowlist was made (the package loads its
            # modules on first use, decoding an earlier class may import it).
            self._add_package_module(modname, sys.modules[modname])
            return True
        try:
            spec = importlib.util.find_spec(modname)
        except (ImportError, ValueError):
            return False
        package_dir = Path(importlib.import_module(_PACKAGE).__file__).parent
        origin = getattr(spec, "origin", None) if spec is not None else None
        if origin is None or not Path(origin).resolve().is_relative_to(
            package_dir.resolve()
        ):
            return False
        module = importlib.import_module(modname)
        self._add_package_module(modname, module)
        return True


def get_allowlist():
    """A fresh :class:`Allowlist` (cheap; picks up newly imported classes)."""
    return Allowlist()
