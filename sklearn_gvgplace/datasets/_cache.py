"""A folder of made buildings, one ``.npz`` file per building, found by its key.

A key is a JSON-able dict of everything that makes the building (the
generator's version and every argument); the file's name holds a hash of it
and the file's header the key itself, so a file is served only for the key
it was made for. Files are written through a temporary file and a rename in
the same folder, so processes sharing a folder never read half a file: two
that make the same building at once both write a complete file of it, and
the last rename wins.
"""

import hashlib
import json
import re
import warnings
from pathlib import Path

from ..utils._files import atomic_write_bytes
from ._graph_npz import graph_from_npz, graph_to_npz_bytes

__all__ = ["BuildingCache", "json_key"]


def json_key(value, what):
    """``value`` as plain JSON types (bool, int, float, str, None, list, dict).

    Integers and floats stay apart (``1`` and ``1.0`` are different keys: at
    worst a building is made twice, never served for the wrong argument).
    """
    if value is None or isinstance(value, (bool, str)):
        return value
    if hasattr(value, "dtype") and getattr(value, "ndim", None) == 0:
        value = value.item()  # numpy scalars
        if isinstance(value, bool):
            return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        if value != value or value in (float("inf"), float("-inf")):
            raise ValueError(f"cache_dir: {what} is {value!r}; a cache key is finite.")
        return float(value)
    if isinstance(value, dict):
        return {str(k): json_key(v, f"{what}[{k!r}]") for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_key(v, f"{what}[{i}]") for i, v in enumerate(value)]
    raise ValueError(
        f"cache_dir: {what} is {value!r} ({type(value).__name__}); the cache keys "
        "buildings on numbers, strings, lists and dicts only."
    )


def _text(key):
    return json.dumps(key, sort_keys=True, separators=(",", ":"), allow_nan=False)


class BuildingCache:
    """The buildings stored in the folder ``path``.

    ``load`` serves a stored building or None (a missing file silently, an
    unreadable, corrupt or foreign one with a warning naming it); ``store``
    writes one, and warns, once, if the folder cannot be written (a
    read-only cache still serves what it holds).
    """

    def __init__(self, path):
        self.path = Path(path).expanduser()
        if self.path.exists() and not self.path.is_dir():
            raise ValueError(
                f"cache_dir {str(self.path)!r} is a file, not a folder; pass a "
                "folder (it is created if missing)."
            )
        self._cannot_write = False

    def file_for(self, key):
        """The file of the building of ``key``: its name, then a hash of the key."""
        name = re.sub(r"[^A-Za-z0-9._-]+", "_", str(key.get("name", "building")))
        digest = hashlib.sha256(_text(key).encode("utf-8")).hexdigest()[:24]
        return self.path / f"{name[:80]}-{digest}.npz"

    def load(self, key):
        """The stored building of ``key``, or None if there is none to serve."""
        file = self.file_for(key)
        try:
            graph, extra = graph_from_npz(file)
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as exc:
            self._warn(f"cannot read {str(file)!r} ({exc}); making the building again")
            return None
        stored = extra.get("cache_key") if isinstance(extra, dict) else None
        if stored is None or _text(stored) != _text(key):
            self._warn(
                f"{str(file)!r} holds another building than its name says (its "
                "key differs); making the building again"
            )
            return None
        return graph

    def store(self, key, graph):
        """Write ``graph`` as the building of ``key``; the file, or None if not."""
        file = self.file_for(key)
        data = graph_to_npz_bytes(graph, extra={"cache_key": key})
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            atomic_write_bytes(file, data)
        except OSError as exc:
            if not self._cannot_write:
                self._cannot_write = True
                self._warn(
                    f"cannot write to the cache folder {str(self.path)!r} ({exc}); "
                    "the buildings are made but not stored"
                )
            return None
        return file

    def load_all(self, keys):
        """``load`` of every key (None where the building is to be made)."""
        return [self.load(key) for key in keys]

    def store_missing(self, keys, cached, made):
        """Store the ``made`` buildings where ``cached`` is None; all, in order."""
        made = iter(made)
        graphs = []
        for key, graph in zip(keys, cached):
            if graph is None:
                graph = next(made)
                self.store(key, graph)
            graphs.append(graph)
        return graphs

    @staticmethod
    def _warn(message):
        warnings.warn(f"Building cache: {message}.", UserWarning, stacklevel=4)
