"""The vocabulary of a model file's value grammar: dtypes, names, shapes, limits.

Shared by the encoder and the decoder; the grammar itself is
described in the docstring of :mod:`sklearn_gvgplace.persistence`. Anything
that does not follow it raises :class:`CorruptModelError` (a
:class:`ValueError`).
"""

import re

import numpy as np
import torch
from skorch import NeuralNet

__all__ = ["CorruptModelError"]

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
