"""Python objects <-> (JSON tree, named arrays): the value grammar of a model file.

The grammar is described in the docstring of :mod:`sklearn_gvgplace.persistence`.
:class:`Encoder` raises :class:`TypeError` (naming the attribute path) for
anything it cannot represent; :class:`Decoder` raises :class:`CorruptModelError`
(a :class:`ValueError`) for anything that does not follow the grammar.
"""

import functools
import math
import re
import types
from numbers import Integral

import numpy as np
import scipy.sparse as sp
import torch
from sklearn.base import BaseEstimator
from skorch import NeuralNet
from skorch.history import History

__all__ = ["CorruptModelError", "Decoder", "Encoder"]

# dtypes safetensors stores natively (little-endian).
_NATIVE = {
    np.dtype(t)
    for t in (
        np.bool_,
        np.uint8,
        np.int8,
        np.uint16,
        np.int16,
        np.uint32,
        np.int32,
        np.uint64,
        np.int64,
        np.float16,
        np.float32,
        np.float64,
    )
}
_SIMPLE_DTYPE = re.compile(r"^[<>|]([biufc][0-9]{1,2})$")
_TEXT_DTYPE = re.compile(r"^[<>|]([US][0-9]{1,9})$")
_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_TORCH_DTYPES = {
    str(d).removeprefix("torch."): d
    for d in (
        torch.bool,
        torch.uint8,
        torch.int8,
        torch.int16,
        torch.int32,
        torch.int64,
        torch.float16,
        torch.float32,
        torch.float64,
        torch.complex64,
        torch.complex128,
    )
}
_MAX_DEPTH = 200
_MAX_NDIM = 32


class CorruptModelError(ValueError):
    """A model file that does not follow the format (message without file name)."""


def _fail(message):
    raise CorruptModelError(message)


def _c_order(arr):
    """``arr`` as a C-contiguous array of the same shape (0-d stays 0-d)."""
    return arr if arr.flags.c_contiguous else arr.copy(order="C")


def _module_internals():
    return set(torch.nn.Module().__dict__) - {"training"}


_SKORCH_INTERNALS = []


def _skorch_internals():
    """Attributes every initialized skorch net has (rebuilt by ``initialize``)."""
    if not _SKORCH_INTERNALS:
        net = NeuralNet(
            module=torch.nn.Linear,
            criterion=torch.nn.MSELoss,
            module__in_features=1,
            module__out_features=1,
        ).initialize()
        _SKORCH_INTERNALS.append(frozenset(k for k in net.__dict__ if "__" not in k))
    return _SKORCH_INTERNALS[0]


def _libsvm_class():
    from sklearn.svm._base import BaseLibSVM

    return BaseLibSVM


def _tree_class():
    from sklearn.tree._tree import Tree

    return Tree


def _dtype_descr(dtype):
    """JSON description of a plain or structured fixed-size dtype, or None."""
    if dtype.fields is not None:
        if dtype.subdtype is not None:
            return None
        names = list(dtype.names)
        formats, offsets = [], []
        for name in names:
            sub, offset = dtype.fields[name][:2]
            if sub.fields is not None or sub.subdtype is not None:
                return None
            if not _SIMPLE_DTYPE.match(sub.str):
                return None
            formats.append(sub.str)
            offsets.append(int(offset))
        return {
            "names": names,
            "formats": formats,
            "offsets": offsets,
            "itemsize": int(dtype.itemsize),
        }
    if _SIMPLE_DTYPE.match(dtype.str):
        return dtype.str
    return None


def _parse_dtype(descr):
    """The numpy dtype of a JSON description (plain numeric or structured)."""
    if isinstance(descr, str):
        if not _SIMPLE_DTYPE.match(descr):
            _fail(f"unsupported array dtype {descr!r}")
        return np.dtype(descr)
    if not isinstance(descr, dict) or set(descr) != {
        "names",
        "formats",
        "offsets",
        "itemsize",
    }:
        _fail(f"invalid structured dtype description {descr!r:.200}")
    names, formats, offsets, itemsize = (
        descr["names"],
        descr["formats"],
        descr["offsets"],
        descr["itemsize"],
    )
    if not (
        isinstance(names, list)
        and isinstance(formats, list)
        and isinstance(offsets, list)
        and len(names) == len(formats) == len(offsets)
        and all(isinstance(n, str) and _IDENTIFIER.match(n) for n in names)
        and all(isinstance(f, str) and _SIMPLE_DTYPE.match(f) for f in formats)
        and all(type(o) is int and 0 <= o < 2**20 for o in offsets)
        and type(itemsize) is int
        and 0 < itemsize < 2**20
    ):
        _fail(f"invalid structured dtype description {descr!r:.200}")
    return np.dtype(
        {"names": names, "formats": formats, "offsets": offsets, "itemsize": itemsize}
    )


def _check_shape(shape):
    if not (
        isinstance(shape, list)
        and len(shape) <= _MAX_NDIM
        and all(type(s) is int and s >= 0 for s in shape)
    ):
        _fail(f"invalid array shape {shape!r:.200}")
    return tuple(shape)


def _check_identifier(name, what):
    if not (
        isinstance(name, str)
        and _IDENTIFIER.match(name)
        and not (name.startswith("__") and name.endswith("__"))
    ):
        _fail(f"invalid {what} name {name!r:.100}")
    return name


# ---------------------------------------------------------------------------
# encoding
# ---------------------------------------------------------------------------


class Encoder:
    """Turn an object tree into JSON-able nodes plus a dict of named arrays."""

    def __init__(self, allowlist):
        self.allow = allowlist
        self.tensors = {}
        self._memo = {}
        self._keep = []
        self._active = set()
        self._internals = _module_internals()

    # ------------------------------------------------------------ helpers
    @staticmethod
    def _where(path):
        return f"'{path}'" if path else "the estimator passed to save_model"

    def _refuse(self, path, value, why):
        raise TypeError(
            f"Cannot save {self._where(path)} (a {type(value).__module__}."
            f"{type(value).__qualname__}): {why}"
        )

    @staticmethod
    def _join(path, name):
        return f"{path}.{name}" if path else str(name)

    def _new_id(self, obj):
        node_id = len(self._memo)
        self._memo[id(obj)] = node_id
        self._keep.append(obj)
        return node_id

    def _add_tensor(self, arr):
        key = f"t{len(self.tensors)}"
        self.tensors[key] = arr
        return key

    # ------------------------------------------------------------- values
    def encode(self, value, path="", depth=0):
        if depth > _MAX_DEPTH:
            self._refuse(path, value, "the object tree is nested too deeply.")
        t = type(value)
        if value is None or t is bool or t is int or t is str:
            return value
        if t is float:
            if math.isfinite(value):
                return value
            return {"$": "float", "v": repr(value)}
        if isinstance(value, np.generic):
            return self._numpy_scalar(value, path)
        if id(value) in self._memo:
            return {"$": "ref", "id": self._memo[id(value)]}
        if t in (list, tuple, set, frozenset, dict):
            return self._container(value, path, depth)
        if t is np.ndarray:
            return self._array(value, path, memo=True)
        if t is np.dtype or isinstance(value, np.dtype):
            descr = value.str if _TEXT_DTYPE.match(value.str) else _dtype_descr(value)
            if descr is None:
                self._refuse(path, value, f"unsupported dtype {value}.")
            return {"$": "dtype", "dtype": descr}
        if t is torch.device:
            return {"$": "torch_device", "v": str(value)}
        if t is torch.dtype:
            name = str(value).removeprefix("torch.")
            if name not in _TORCH_DTYPES:
                self._refuse(path, value, f"unsupported torch dtype {value}.")
            return {"$": "torch_dtype", "v": name}
        if t is torch.nn.Parameter or t is torch.Tensor:
            return self._tensor(value, path)
        if t is torch.Generator:
            node_id = self._new_id(value)
            return {
                "$": "torch_generator",
                "id": node_id,
                "device": str(value.device),
                "state": self._array(value.get_state().numpy(), path, memo=False),
            }
        if t is np.random.RandomState:
            node_id = self._new_id(value)
            state = value.get_state(legacy=True)
            return {
                "$": "random_state",
                "id": node_id,
                "state": self.encode(tuple(state), self._join(path, "state"), depth),
            }
        if sp.issparse(value):
            return self._sparse(value, path)
        if isinstance(value, type):
            name = self.allow.name_of(value, reference=True)
            if name is None:
                self._refuse(
                    path,
                    value,
                    f"the class {value.__module__}.{value.__qualname__} is not "
                    "in the allowlist of classes a model file may reference.",
                )
            return {"$": "class", "name": name}
        name = self.allow.name_of(t)
        if name is None:
            if _is_function(value):
                self._refuse(
                    path,
                    value,
                    "functions, lambdas and other callables cannot be saved "
                    "(they would have to be pickled, which this format refuses).",
                )
            self._refuse(
                path,
                value,
                "this class is not in the persistence allowlist (estimators, "
                "torch modules and skorch nets of sklearn_gvgplace, and a list "
                "of scikit-learn and torch classes). Estimators that hold "
                "arbitrary code, such as FunctionTransformer, are refused on "
                "purpose.",
            )
        if isinstance(value, NeuralNet):
            return self._skorch(value, name, path, depth)
        if isinstance(value, torch.nn.Module):
            return self._module(value, name, path, depth)
        if t is _tree_class():
            return self._tree(value, name, path, depth)
        return self._object(value, name, path, depth)

    def _numpy_scalar(self, value, path):
        dtype = value.dtype
        if dtype.kind in "biu" or (dtype.kind == "f" and dtype.itemsize <= 8):
            v = value.item()
            if isinstance(v, float) and not math.isfinite(v):
                v = {"$": "float", "v": repr(v)}
            return {"$": "npscalar", "dtype": dtype.str, "v": v}
        if dtype.kind in "US":
            v = value.item()
            v = v.decode("latin-1") if isinstance(v, bytes) else v
            return {"$": "npscalar", "dtype": dtype.str, "v": v}
        if _SIMPLE_DTYPE.match(dtype.str):
            return {"$": "npscalar", "dtype": dtype.str, "hex": value.tobytes().hex()}
        self._refuse(path, value, f"unsupported numpy scalar type {dtype}.")

    def _container(self, value, path, depth):
        if id(value) in self._active:
            self._refuse(path, value, "the container contains itself.")
        self._active.add(id(value))
        try:
            t = type(value)
            if t is list or t is tuple:
                items = [
                    self._item(v, f"{path}[{i}]", depth) for i, v in enumerate(value)
                ]
                return items if t is list else {"$": "tuple", "items": items}
            if t is dict:
                items = [
                    [
                        self.encode(k, f"{path}[{k!r}]", depth + 1),
                        self.encode(v, f"{path}[{k!r}]", depth + 1),
                    ]
                    for k, v in value.items()
                ]
                return {"$": "dict", "items": items}
            items = [self.encode(v, f"{path}[...]", depth + 1) for v in value]
            return {"$": "set" if t is set else "frozenset", "items": items}
        finally:
            self._active.discard(id(value))

    def _item(self, value, path, depth):
        return self.encode(value, path, depth + 1)

    def _steps(self, value, path, depth):
        """A Pipeline's ``steps``: paths named by the steps, as in get_params."""
        if not (
            type(value) is list
            and all(
                type(s) is tuple and len(s) >= 2 and type(s[0]) is str for s in value
            )
        ):
            return self.encode(value, self._join(path, "steps"), depth)
        out = []
        for step in value:
            items = [step[0], self.encode(step[1], self._join(path, step[0]), depth)]
            items += [
                self.encode(v, self._join(path, step[0]), depth) for v in step[2:]
            ]
            out.append({"$": "tuple", "items": items})
        return out

    def _attributes(self, state, path, depth):
        out = {}
        for key, v in state.items():
            if not (isinstance(key, str) and _IDENTIFIER.match(key)) or (
                key.startswith("__") and key.endswith("__")
            ):
                self._refuse(path, state, f"attribute name {key!r} is not supported.")
            if key in ("steps", "transformer_list"):
                out[key] = self._steps(v, path, depth + 1)
            else:
                out[key] = self.encode(v, self._join(path, key), depth + 1)
        return out

    # ------------------------------------------------------------- arrays
    def _array(self, arr, path, *, memo):
        dtype = arr.dtype
        node = {"$": "ndarray"}
        if memo:
            node["id"] = self._new_id(arr)
        shape = [int(s) for s in arr.shape]
        order = "F" if arr.ndim > 1 and arr.flags.f_contiguous else "C"
        if order == "F" and arr.flags.c_contiguous:
            order = "C"
        if dtype.kind in "US":
            flat = arr.ravel(order="C").tolist()
            if dtype.kind == "S":
                flat = [b.decode("latin-1") for b in flat]
            node.update(
                {"$": "ndarray_text", "dtype": dtype.str, "shape": shape, "v": flat}
            )
            node["order"] = order
            return node
        if dtype.kind == "O":
            flat = [
                self.encode(v, f"{path}[{i}]", 1)
                for i, v in enumerate(np.ravel(arr, order="C"))
            ]
            node.update({"$": "ndarray_object", "shape": shape, "v": flat})
            return node
        descr = _dtype_descr(dtype)
        if descr is None:
            self._refuse(path, arr, f"arrays of dtype {dtype} cannot be saved.")
        data = _c_order(arr)
        if dtype in _NATIVE and dtype.isnative:
            node["encoding"] = "native"
        else:
            data = np.frombuffer(data.tobytes(), dtype=np.uint8)
            node["encoding"] = "bytes"
        node.update(
            {
                "tensor": self._add_tensor(data),
                "dtype": descr,
                "shape": shape,
                "order": order,
            }
        )
        return node

    def _tensor(self, value, path):
        if value.layout != torch.strided:
            self._refuse(path, value, "only dense (strided) torch tensors are saved.")
        name = str(value.dtype).removeprefix("torch.")
        if name not in _TORCH_DTYPES:
            self._refuse(path, value, f"torch dtype {value.dtype} is not supported.")
        node_id = self._new_id(value)
        arr = value.detach().cpu().numpy()
        return {
            "$": "parameter" if type(value) is torch.nn.Parameter else "tensor",
            "id": node_id,
            "torch_dtype": name,
            "requires_grad": bool(value.requires_grad),
            "array": self._array(arr, path, memo=False),
        }

    def _sparse(self, value, path):
        fmt = value.format
        if fmt not in ("csr", "csc", "coo"):
            self._refuse(path, value, f"sparse format {fmt!r} is not supported.")
        node_id = self._new_id(value)
        node = {
            "$": "sparse",
            "id": node_id,
            "format": fmt,
            "container": "array" if isinstance(value, sp.sparray) else "matrix",
            "shape": [int(s) for s in value.shape],
            "data": self._array(np.asarray(value.data), path, memo=False),
        }
        if fmt == "coo":
            node["row"] = self._array(np.asarray(value.row), path, memo=False)
            node["col"] = self._array(np.asarray(value.col), path, memo=False)
        else:
            node["indices"] = self._array(np.asarray(value.indices), path, memo=False)
            node["indptr"] = self._array(np.asarray(value.indptr), path, memo=False)
        return node

    # ------------------------------------------------------------ objects
    def _state_dict_of(self, value, path):
        getstate = getattr(value, "__getstate__", None)
        state = getstate() if getstate is not None else value.__dict__
        if state is None:
            state = {}
        if type(state) is not dict:
            self._refuse(path, value, "its pickling state is not a dict.")
        return state

    def _object(self, value, name, path, depth):
        node_id = self._new_id(value)
        state = dict(self._state_dict_of(value, path))
        node = {"$": "object", "id": node_id, "class": name}
        if isinstance(value, BaseEstimator):
            node["$"] = "estimator"
            try:
                param_names = set(value.get_params(deep=False))
            except Exception:  # noqa: BLE001 - everything then counts as state
                param_names = set()
            params = {k: state.pop(k) for k in list(state) if k in param_names}
            node["params"] = self._attributes(params, path, depth)
        node["state"] = self._attributes(state, path, depth)
        return node

    def _tree(self, value, name, path, depth):
        node_id = self._new_id(value)
        _, args, state = value.__reduce__()
        return {
            "$": "sklearn_tree",
            "id": node_id,
            "class": name,
            "args": [
                self.encode(a, self._join(path, "tree_args"), depth + 1) for a in args
            ],
            "state": self._attributes(state, path, depth),
        }

    def _module(self, value, name, path, depth):
        d = value.__dict__
        for key in self._internals:
            if "hook" in key and d.get(key):
                self._refuse(path, value, f"torch module with hooks ({key}).")
        node_id = self._new_id(value)
        attrs = {k: v for k, v in d.items() if k not in self._internals}
        params = {}
        for key, p in value._parameters.items():
            sub = self._join(path, key)
            params[key] = None if p is None else self.encode(p, sub, depth + 1)
        buffers = {}
        for key, b in value._buffers.items():
            sub = self._join(path, key)
            buffers[key] = None if b is None else self.encode(b, sub, depth + 1)
        modules = {}
        for key, m in value._modules.items():
            sub = self._join(path, key)
            modules[key] = None if m is None else self.encode(m, sub, depth + 1)
        for group in (params, buffers, modules):
            for key in group:
                if not isinstance(key, str) or not re.match(r"^[A-Za-z0-9_]+$", key):
                    self._refuse(path, value, f"torch member name {key!r}.")
        return {
            "$": "torch_module",
            "id": node_id,
            "class": name,
            "attrs": self._attributes(attrs, path, depth),
            "parameters": params,
            "buffers": buffers,
            "non_persistent_buffers": sorted(value._non_persistent_buffers_set),
            "modules": modules,
        }

    def _skorch(self, net, name, path, depth):
        node_id = self._new_id(net)
        params = {
            k: v for k, v in net.get_params(deep=False).items() if not k.startswith("_")
        }
        node = {
            "$": "skorch_net",
            "id": node_id,
            "class": name,
            "params": self._attributes(params, path, depth),
            "initialized": bool(getattr(net, "initialized_", False)),
        }
        if node["initialized"]:
            names = [f"{n}_" for n in (*net._modules, *net._criteria)]
            node["members"] = self._attributes(
                {n: getattr(net, n) for n in names}, path, depth
            )
            node["history"] = self.encode(
                [dict(row) for row in net.history_], self._join(path, "history_"), 1
            )
            known = _skorch_internals() | set(params) | set(names)
            extra = {k: v for k, v in net.__dict__.items() if k not in known}
            node["extra"] = self._attributes(extra, path, depth)
        return node


def _is_function(value):
    """Functions, methods, builtins, partials: things only pickle could store."""
    return isinstance(
        value,
        (
            types.FunctionType,
            types.BuiltinFunctionType,
            types.MethodType,
            types.LambdaType,
            functools.partial,
        ),
    )


# ---------------------------------------------------------------------------
# decoding
# ---------------------------------------------------------------------------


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
        if getattr(cls, "__setstate__", None) is not None:
            obj.__setstate__(state)
        else:
            obj.__dict__.update(state)
        _check_loaded(obj)
        return obj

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


# ---------------------------------------------------------------------------
# semantic checks of what C code would otherwise trust
# ---------------------------------------------------------------------------


def _reference_node_dtype():
    Tree = _tree_class()
    return Tree(1, np.ones(1, dtype=np.intp), 1).__getstate__()["nodes"].dtype


def _check_tree_state(state, n_features, n_classes, n_outputs):
    if set(state) != {"max_depth", "node_count", "nodes", "values"}:
        _fail(f"tree state has keys {sorted(state)}")
    nodes, values, count = state["nodes"], state["values"], state["node_count"]
    if not (
        isinstance(nodes, np.ndarray)
        and nodes.dtype == _reference_node_dtype()
        and type(count) is int
        and nodes.shape == (count,)
        and type(state["max_depth"]) is int
        and 0 <= state["max_depth"] <= count
    ):
        _fail("tree nodes do not match this version of scikit-learn's tree layout")
    if not (
        isinstance(values, np.ndarray)
        and values.dtype == np.float64
        and values.shape == (count, n_outputs, int(n_classes.max()))
    ):
        _fail("tree values have the wrong shape or dtype")
    left, right, feature = nodes["left_child"], nodes["right_child"], nodes["feature"]
    index = np.arange(count)
    leaf = left == -1
    if not (
        np.all(leaf == (right == -1))
        and np.all((left > index) | leaf)
        and np.all((right > index) | leaf)
        and np.all(left < count)
        and np.all(right < count)
        and np.all((feature >= 0) & (feature < n_features) | leaf)
    ):
        _fail("tree node links or features out of range")


def _check_loaded(obj):
    """Consistency checks of arrays that compiled code indexes without checks."""
    if isinstance(obj, torch.nn.Linear):
        w, b = obj._parameters.get("weight"), obj._parameters.get("bias")
        if not (
            isinstance(obj.__dict__.get("in_features"), Integral)
            and isinstance(obj.__dict__.get("out_features"), Integral)
            and w is not None
            and tuple(w.shape) == (obj.out_features, obj.in_features)
            and (b is None or tuple(b.shape) == (obj.out_features,))
        ):
            _fail("torch Linear layer whose weights do not match its sizes")
    if isinstance(obj, _libsvm_class()) and "support_vectors_" in obj.__dict__:
        _check_libsvm(obj)


def _check_libsvm(svm):
    d = svm.__dict__
    try:
        sv, n_support, support = d["support_vectors_"], d["_n_support"], d["support_"]
        dual, intercept = d["_dual_coef_"], d["_intercept_"]
        prob_a, prob_b = d["_probA"], d["_probB"]
    except KeyError as exc:
        _fail(f"fitted SVM without {exc}")
    arrays = (n_support, support, dual, intercept, prob_a, prob_b)
    if not all(isinstance(a, np.ndarray) for a in arrays):
        _fail("fitted SVM with non-array attributes")
    n_sv = sv.shape[0] if sv.ndim == 2 else -1
    n_class = n_support.shape[0] if n_support.ndim == 1 else 0
    ok = (
        n_sv >= 0
        and n_support.dtype.kind == "i"
        and int(n_support.sum()) == n_sv
        and support.shape == (n_sv,)
        and np.all((support >= 0) | (n_sv == 0))
    )
    if ok and svm._impl in ("c_svc", "nu_svc"):
        n_pairs = n_class * (n_class - 1) // 2
        ok = (
            n_class >= 2
            and dual.shape == (n_class - 1, n_sv)
            and intercept.shape == (n_pairs,)
            and prob_a.shape in ((0,), (n_pairs,))
            and prob_b.shape == prob_a.shape
        )
    elif ok:
        ok = dual.shape == (1, n_sv) and intercept.shape == (1,)
    if ok and not sp.issparse(sv) and svm.kernel != "precomputed":
        ok = sv.dtype == np.float64 and sv.shape[1] == d.get("n_features_in_")
    if not ok:
        _fail("fitted SVM whose support vectors and coefficients are inconsistent")
