"""Python objects -> (JSON tree, named arrays): the writing side of a model file.

:class:`Encoder` raises :class:`TypeError`, naming the attribute path, for
anything the grammar (see :mod:`sklearn_gvgplace.persistence`) cannot
represent.
"""

import functools
import math
import re
import types

import numpy as np
import scipy.sparse as sp
import torch
from sklearn.base import BaseEstimator
from skorch import NeuralNet

from ._grammar import (
    _IDENTIFIER,
    _MAX_DEPTH,
    _NATIVE,
    _SIMPLE_DTYPE,
    _TEXT_DTYPE,
    _TORCH_DTYPES,
    _c_order,
    _dtype_descr,
    _skorch_internals,
    _tree_class,
)

__all__ = ["Encoder"]


def _module_internals():
    return set(torch.nn.Module().__dict__) - {"training"}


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
        # Sorted: the file describes the object, not the order in which its
        # attributes were set (a copy from a joblib worker, unpickled by
        # skorch, sets its net's in another order).
        for key, v in sorted(state.items(), key=lambda item: str(item[0])):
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
