"""(JSON tree, named arrays) -> Python objects: the reading side of a model file.

:class:`Decoder` rebuilds only allowlisted classes and raises
:class:`CorruptModelError` (a :class:`ValueError`) for anything that does not
follow the grammar described in :mod:`sklearn_gvgplace.persistence`.
"""

import inspect
import math
import re

import numpy as np
import scipy.sparse as sp
import torch
from sklearn.base import BaseEstimator
from skorch import NeuralNet
from skorch.history import History

from ._checks import _check_loaded, _check_tree_state
from ._grammar import (
    _IDENTIFIER,
    _MAX_DEPTH,
    _NATIVE,
    _TEXT_DTYPE,
    _TORCH_DTYPES,
    _c_order,
    _check_identifier,
    _check_shape,
    _fail,
    _parse_dtype,
    _skorch_internals,
    _tree_class,
)

__all__ = ["Decoder"]


def _parameter_defaults(cls):
    """``{name: default}`` of the ``__init__`` parameters of an estimator class."""
    try:
        parameters = inspect.signature(cls.__init__).parameters
    except (TypeError, ValueError):  # pragma: no cover - builtins
        return {}
    return {
        name: p.default
        for name, p in parameters.items()
        if name != "self"
        and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
        and p.default is not p.empty
    }


class Decoder:
    """Rebuild objects from nodes and the file's arrays, validating everything."""

    def __init__(self, allowlist, tensors):
        self.allow = allowlist
        self.tensors = tensors
        self.used = set()
        self._memo = {}

    def _register(self, node, obj):
        node_id = node.get("id")
        if type(node_id) is not int or node_id in self._memo:
            _fail(f"invalid or duplicate object id {node_id!r}")
        self._memo[node_id] = obj
        return obj

    @staticmethod
    def _keys(node, required, optional=()):
        keys = set(node)
        missing = set(required) - keys
        extra = keys - set(required) - set(optional) - {"$"}
        if missing or extra:
            _fail(
                f"{node.get('$')!r} node: missing keys {sorted(missing)}, "
                f"unexpected keys {sorted(extra)}"
            )

    def decode(self, node, depth=0):
        if depth > _MAX_DEPTH:
            _fail("the object tree is nested too deeply")
        t = type(node)
        if node is None or t is bool or t is int or t is str:
            return node
        if t is float:
            if not math.isfinite(node):
                _fail("non-finite number outside a float node")
            return node
        if t is list:
            return [self.decode(v, depth + 1) for v in node]
        if t is not dict:
            _fail(f"unexpected JSON value of type {t.__name__}")
        tag = node.get("$")
        method = getattr(self, f"_d_{tag}", None) if isinstance(tag, str) else None
        if method is None or not _IDENTIFIER.match(tag):
            _fail(f"unknown node type {tag!r:.100}")
        return method(node, depth + 1)

    # ------------------------------------------------------------- scalars
    def _d_float(self, node, depth):
        self._keys(node, ["v"])
        if node["v"] not in ("nan", "inf", "-inf"):
            _fail(f"invalid float value {node['v']!r:.50}")
        return float(node["v"])

    def _d_npscalar(self, node, depth):
        if "hex" in node:
            self._keys(node, ["dtype", "hex"])
            dtype = _parse_dtype(node["dtype"])
            raw = node["hex"]
            if not isinstance(raw, str) or len(raw) != 2 * dtype.itemsize:
                _fail("invalid numpy scalar bytes")
            return np.frombuffer(bytes.fromhex(raw), dtype=dtype)[0]
        self._keys(node, ["dtype", "v"])
        descr, v = node["dtype"], node["v"]
        if isinstance(descr, str) and _TEXT_DTYPE.match(descr):
            if type(v) is not str:
                _fail("invalid numpy string scalar")
            dtype = np.dtype(descr)
            return np.array(
                v.encode("latin-1") if dtype.kind == "S" else v, dtype=dtype
            )[()]
        dtype = _parse_dtype(descr)
        if isinstance(v, dict):
            v = self._d_float(v, depth) if v.get("$") == "float" else _fail("bad")
        if dtype.kind == "b":
            if type(v) is not bool:
                _fail("invalid numpy bool scalar")
        elif dtype.kind in "iu":
            if type(v) is not int:
                _fail("invalid numpy integer scalar")
            info = np.iinfo(dtype)
            if not info.min <= v <= info.max:
                _fail("numpy integer scalar out of range")
        elif dtype.kind == "f":
            if type(v) not in (int, float):
                _fail("invalid numpy float scalar")
        else:
            _fail(f"numpy scalar of dtype {descr!r} needs its bytes")
        return dtype.type(v)

    def _d_dtype(self, node, depth):
        self._keys(node, ["dtype"])
        descr = node["dtype"]
        if isinstance(descr, str) and _TEXT_DTYPE.match(descr):
            return np.dtype(descr)
        return _parse_dtype(descr)

    def _d_torch_device(self, node, depth):
        self._keys(node, ["v"])
        if not isinstance(node["v"], str) or len(node["v"]) > 64:
            _fail("invalid torch device")
        return torch.device(node["v"])

    def _d_torch_dtype(self, node, depth):
        self._keys(node, ["v"])
        if node["v"] not in _TORCH_DTYPES:
            _fail(f"unsupported torch dtype {node['v']!r:.50}")
        return _TORCH_DTYPES[node["v"]]

    def _d_ref(self, node, depth):
        self._keys(node, ["id"])
        node_id = node["id"]
        if type(node_id) is not int or node_id not in self._memo:
            _fail(f"reference to an undefined object {node_id!r:.50}")
        return self._memo[node_id]

    def _d_class(self, node, depth):
        self._keys(node, ["name"])
        cls = self.allow.lookup(node["name"], reference=True)
        if cls is None:
            _fail(
                f"class {node['name']!r:.200} is not in the allowlist of classes a "
                "model file may reference; it is refused"
            )
        return cls

    # ---------------------------------------------------------- containers
    def _items(self, node, depth):
        self._keys(node, ["items"])
        if type(node["items"]) is not list:
            _fail(f"{node['$']} items must be a list")
        return [self.decode(v, depth) for v in node["items"]]

    def _d_tuple(self, node, depth):
        return tuple(self._items(node, depth))

    def _d_set(self, node, depth):
        try:
            return set(self._items(node, depth))
        except TypeError:
            _fail("unhashable set item")

    def _d_frozenset(self, node, depth):
        try:
            return frozenset(self._items(node, depth))
        except TypeError:
            _fail("unhashable frozenset item")

    def _d_dict(self, node, depth):
        self._keys(node, ["items"])
        items = node["items"]
        if type(items) is not list:
            _fail("dict items must be a list")
        out = {}
        for pair in items:
            if type(pair) is not list or len(pair) != 2:
                _fail("dict items must be [key, value] pairs")
            key = self.decode(pair[0], depth)
            try:
                out[key] = self.decode(pair[1], depth)
            except TypeError:
                _fail("unhashable dict key")
        return out

    def _attributes(self, mapping, depth, what="attribute"):
        if type(mapping) is not dict:
            _fail(f"{what}s must be a JSON object")
        return {
            _check_identifier(k, what): self.decode(v, depth)
            for k, v in mapping.items()
        }

    # -------------------------------------------------------------- arrays
    def _tensor_data(self, key, dtype, shape):
        if not isinstance(key, str) or key not in self.tensors:
            _fail(f"tensor {key!r:.50} is missing from the file")
        if key in self.used:
            _fail(f"tensor {key!r} is used twice")
        self.used.add(key)
        data = self.tensors[key]
        if data.dtype != dtype or data.shape != shape:
            _fail(
                f"tensor {key!r} has dtype {data.dtype} and shape {data.shape}; the "
                f"model description says {dtype} and {shape}"
            )
        return data

    def _order(self, node, arr):
        order = node.get("order", "C")
        if order not in ("C", "F"):
            _fail(f"invalid array order {order!r:.20}")
        if order == "F":
            return np.asfortranarray(arr)
        return arr

    def _d_ndarray(self, node, depth):
        self._keys(node, ["tensor", "dtype", "shape", "order", "encoding"], ["id"])
        dtype = _parse_dtype(node["dtype"])
        shape = _check_shape(node["shape"])
        size = math.prod(shape)
        if node["encoding"] == "native":
            if dtype not in _NATIVE or not dtype.isnative:
                _fail(f"dtype {dtype} cannot be stored natively")
            arr = self._tensor_data(node["tensor"], dtype, shape)
        elif node["encoding"] == "bytes":
            raw = self._tensor_data(
                node["tensor"], np.dtype(np.uint8), (size * dtype.itemsize,)
            )
            arr = np.frombuffer(raw.tobytes(), dtype=dtype).reshape(shape)
        else:
            _fail(f"unknown array encoding {node['encoding']!r:.20}")
        arr = self._order(node, arr)
        if not arr.flags.writeable:
            arr = arr.copy(order="K")
        if "id" in node:
            self._register(node, arr)
        return arr

    def _d_ndarray_text(self, node, depth):
        self._keys(node, ["dtype", "shape", "order", "v"], ["id"])
        if not isinstance(node["dtype"], str) or not _TEXT_DTYPE.match(node["dtype"]):
            _fail(f"invalid text array dtype {node['dtype']!r:.50}")
        dtype = np.dtype(node["dtype"])
        shape = _check_shape(node["shape"])
        v = node["v"]
        if type(v) is not list or len(v) != math.prod(shape):
            _fail("text array values do not match its shape")
        limit = dtype.itemsize // (4 if dtype.kind == "U" else 1)
        if not all(type(s) is str and len(s) <= limit for s in v):
            _fail("invalid text array value")
        if dtype.kind == "S":
            v = [s.encode("latin-1") for s in v]
        arr = np.array(v, dtype=dtype).reshape(shape)
        arr = self._order(node, arr)
        if "id" in node:
            self._register(node, arr)
        return arr

    def _d_ndarray_object(self, node, depth):
        self._keys(node, ["shape", "v"], ["id"])
        shape = _check_shape(node["shape"])
        v = node["v"]
        if type(v) is not list or len(v) != math.prod(shape):
            _fail("object array values do not match its shape")
        arr = np.empty(len(v), dtype=object)
        for i, item in enumerate(v):
            arr[i] = self.decode(item, depth)
        arr = arr.reshape(shape)
        if "id" in node:
            self._register(node, arr)
        return arr

    def _array_child(self, node, depth):
        if type(node) is not dict or node.get("$") != "ndarray" or "id" in node:
            _fail("expected an array node")
        return self._d_ndarray(node, depth)

    def _d_tensor(self, node, depth):
        self._keys(node, ["id", "torch_dtype", "requires_grad", "array"])
        arr = self._array_child(node["array"], depth)
        name = node["torch_dtype"]
        if name not in _TORCH_DTYPES or type(node["requires_grad"]) is not bool:
            _fail("invalid tensor description")
        tensor = torch.from_numpy(_c_order(arr))
        if tensor.dtype != _TORCH_DTYPES[name]:
            _fail(f"tensor dtype {tensor.dtype} does not match {name}")
        if node["$"] == "parameter":
            tensor = torch.nn.Parameter(tensor, requires_grad=node["requires_grad"])
        else:
            tensor.requires_grad_(node["requires_grad"])
        return self._register(node, tensor)

    _d_parameter = _d_tensor

    def _d_torch_generator(self, node, depth):
        self._keys(node, ["id", "device", "state"])
        if node["device"] != "cpu":
            _fail("only CPU torch generators are supported")
        state = self._array_child(node["state"], depth)
        if state.dtype != np.uint8 or state.ndim != 1:
            _fail("invalid torch generator state")
        gen = torch.Generator(device="cpu")
        ref = torch.Generator(device="cpu").get_state()
        if state.shape != tuple(ref.shape):
            _fail("invalid torch generator state size")
        gen.set_state(torch.from_numpy(state.copy()))
        return self._register(node, gen)

    def _d_random_state(self, node, depth):
        self._keys(node, ["id", "state"])
        rs = np.random.RandomState()
        self._register(node, rs)
        state = self.decode(node["state"], depth)
        if not (
            type(state) is tuple
            and len(state) == 5
            and state[0] == "MT19937"
            and isinstance(state[1], np.ndarray)
            and state[1].dtype == np.uint32
            and state[1].shape == (624,)
            and type(state[2]) is int
            and 0 <= state[2] <= 624
            and type(state[3]) is int
            and type(state[4]) is float
        ):
            _fail("invalid RandomState state")
        rs.set_state(state)
        return rs

    def _d_sparse(self, node, depth):
        fmt = node.get("format")
        members = ["row", "col"] if fmt == "coo" else ["indices", "indptr"]
        self._keys(node, ["id", "format", "container", "shape", "data", *members])
        if fmt not in ("csr", "csc", "coo") or node["container"] not in (
            "array",
            "matrix",
        ):
            _fail("invalid sparse matrix description")
        shape = _check_shape(node["shape"])
        if len(shape) != 2:
            _fail("sparse matrices are 2-D")
        data = self._array_child(node["data"], depth)
        a, b = (self._array_child(node[m], depth) for m in members)
        if data.ndim != 1 or a.ndim != 1 or b.ndim != 1 or a.dtype.kind not in "iu":
            _fail("invalid sparse matrix arrays")
        cls = getattr(sp, f"{fmt}_{node['container']}")
        if fmt == "coo":
            if not (len(a) == len(b) == len(data)) or b.dtype.kind not in "iu":
                _fail("invalid sparse matrix arrays")
            if len(a) and (
                a.min() < 0 or b.min() < 0 or a.max() >= shape[0] or b.max() >= shape[1]
            ):
                _fail("sparse matrix index out of range")
            out = cls((data, (a, b)), shape=shape)
        else:
            out = cls((data, a, b), shape=shape)
            try:
                out.check_format(full_check=True)
            except ValueError as exc:
                _fail(f"invalid sparse matrix: {exc}")
        return self._register(node, out)

    # ------------------------------------------------------------- objects
    def _class_of(self, node, *, kind):
        cls = self.allow.lookup(node.get("class"))
        if cls is None:
            _fail(
                f"class {node.get('class')!r:.200} is not in the allowlist of "
                "classes a model file may hold; it is refused"
            )
        ok = {
            "estimator": issubclass(cls, BaseEstimator)
            and not issubclass(cls, (NeuralNet, torch.nn.Module)),
            "object": not issubclass(cls, (BaseEstimator, NeuralNet, torch.nn.Module))
            and cls is not _tree_class(),
            "torch_module": issubclass(cls, torch.nn.Module),
            "skorch_net": issubclass(cls, NeuralNet),
            "sklearn_tree": cls is _tree_class(),
        }[kind]
        if not ok:
            _fail(f"class {node['class']!r} cannot be stored as a {kind!r} node")
        return cls

    def _d_estimator(self, node, depth):
        self._keys(node, ["id", "class", "params", "state"])
        return self._d_object(node, depth, kind="estimator")

    def _d_object(self, node, depth, kind="object"):
        if kind == "object":
            self._keys(node, ["id", "class", "state"])
        cls = self._class_of(node, kind=kind)
        obj = self._register(node, cls.__new__(cls))
        state = self._attributes(node.get("params", {}), depth, "parameter")
        overlap = set(state) & set(node["state"] if type(node["state"]) is dict else ())
        if overlap:
            _fail(f"attributes {sorted(overlap)} given twice")
        state.update(self._attributes(node["state"], depth))
        if kind == "estimator":
            # A file written before a parameter was added: it takes the
            # parameter's default, as a new estimator would.
            for name, value in _parameter_defaults(cls).items():
                state.setdefault(name, value)
        if getattr(cls, "__setstate__", None) is not None:
            obj.__setstate__(state)
        else:
            obj.__dict__.update(state)
        _check_loaded(obj)
        return obj

    # Alike in shape on purpose: every _d_<kind> decoder checks its keys first
    # and its loaded object last (the grammar in persistence/__init__).
    def _d_torch_module(self, node, depth):
        self._keys(
            node,
            [
                "id",
                "class",
                "attrs",
                "parameters",
                "buffers",
                "non_persistent_buffers",
                "modules",
            ],
        )
        cls = self._class_of(node, kind="torch_module")
        module = self._register(node, cls.__new__(cls))
        torch.nn.Module.__init__(module)
        module.__dict__.update(self._attributes(node["attrs"], depth))
        if type(module.__dict__.get("training")) is not bool:
            _fail("torch module without a boolean 'training' flag")
        for group, expected in (
            ("parameters", torch.nn.Parameter),
            ("buffers", torch.Tensor),
            ("modules", torch.nn.Module),
        ):
            members = node[group]
            if type(members) is not dict:
                _fail(f"torch module {group} must be a JSON object")
            target = getattr(module, f"_{group}")
            for key, sub in members.items():
                if not isinstance(key, str) or not re.match(r"^[A-Za-z0-9_]+$", key):
                    _fail(f"invalid torch member name {key!r:.50}")
                value = None if sub is None else self.decode(sub, depth)
                if value is not None and not isinstance(value, expected):
                    _fail(f"torch module {group[:-1]} {key!r} has the wrong type")
                target[key] = value
        non_persistent = node["non_persistent_buffers"]
        if type(non_persistent) is not list or not set(non_persistent) <= set(
            module._buffers
        ):
            _fail("invalid non-persistent buffer list")
        module._non_persistent_buffers_set.update(non_persistent)
        _check_loaded(module)
        return module

    def _d_skorch_net(self, node, depth):
        self._keys(
            node,
            ["id", "class", "params", "initialized"],
            ["members", "history", "extra"],
        )
        cls = self._class_of(node, kind="skorch_net")
        params = self._attributes(node["params"], depth, "parameter")
        if type(node["initialized"]) is not bool:
            _fail("invalid skorch 'initialized' flag")
        net = self._register(node, cls(**params))
        if not node["initialized"]:
            return net
        if "members" not in node or "history" not in node:
            _fail("an initialized skorch net needs its members and history")
        members = self._attributes(node["members"], depth, "skorch member")
        extra = self._attributes(node.get("extra", {}), depth)
        history = self.decode(node["history"], depth)
        if type(history) is not list or not all(type(r) is dict for r in history):
            _fail("invalid skorch history")
        net.initialize()
        built = {key: getattr(net, key, None) for key in members}
        expected = {f"{n}_" for n in (*net._modules, *net._criteria)}
        if set(members) != expected:
            _fail(f"skorch members {sorted(members)} instead of {sorted(expected)}")
        for key, value in members.items():
            if not isinstance(value, torch.nn.Module):
                _fail(f"skorch member {key!r} is not a torch module")
            setattr(net, key, value)
        net.history_ = History(history)
        clash = set(extra) & (_skorch_internals() | set(params) | set(members))
        if clash:
            _fail(f"skorch attributes {sorted(clash)} cannot be set from the file")
        net.__dict__.update(extra)
        if any(built[key] is not value for key, value in members.items()):
            net.initialize_optimizer()
        return net

    def _d_sklearn_tree(self, node, depth):
        self._keys(node, ["id", "class", "args", "state"])
        cls = self._class_of(node, kind="sklearn_tree")
        args = node["args"]
        if type(args) is not list or len(args) != 3:
            _fail("invalid tree arguments")
        n_features, n_classes, n_outputs = (self.decode(a, depth) for a in args)
        if not (
            type(n_features) is int
            and type(n_outputs) is int
            and 0 < n_features < 2**31
            and 0 < n_outputs < 2**16
            and isinstance(n_classes, np.ndarray)
            and n_classes.dtype.kind in "iu"
            and n_classes.shape == (n_outputs,)
            and np.all(n_classes >= 1)
            and np.all(n_classes < 2**31)
        ):
            _fail("invalid tree arguments")
        state = self._attributes(node["state"], depth, "tree state")
        _check_tree_state(state, n_features, n_classes, n_outputs)
        tree = cls(n_features, n_classes.astype(np.intp), n_outputs)
        tree.__setstate__(state)
        return self._register(node, tree)
