"""A PlaceGraph as the bytes of an ``.npz`` file, and back, without pickle.

The arrays go in as they are (dtype, shape and bytes), the other fields
(name, class names, sensor range, grid resolution and origin, which optional
arrays are present, the node attributes' names) in a JSON header stored as a
``uint8`` array, so that ``np.load(..., allow_pickle=False)`` reads the whole
file. Object arrays cannot be stored that way and are refused.
"""

import io
import json
import zipfile
import zlib

import numpy as np

from .._graph import OccupancyGrid, PlaceGraph

__all__ = ["FORMAT_NAME", "graph_from_npz", "graph_to_npz_bytes"]

FORMAT_NAME = "sklearn-gvgplace-place-graph"
FORMAT_VERSION = 1
_HEADER = "header"
_OPTIONAL = ("scans", "beam_angles", "label_raster")
# What np.load and the header's parsing raise on a truncated or damaged file.
_DAMAGED = (EOFError, KeyError, TypeError, IndexError, AttributeError, zlib.error)


def graph_to_npz_bytes(graph, extra=None):
    """The ``.npz`` bytes of ``graph``; ``extra`` (JSON-able) goes in the header."""
    arrays = {
        "positions": graph.positions,
        "edges": graph.edges,
        "headings": graph.headings,
        "labels": graph.labels,
    }
    for key in _OPTIONAL:
        if getattr(graph, key) is not None:
            arrays[key] = getattr(graph, key)
    if graph.grid is not None:
        arrays["grid"] = graph.grid.data
    # Attributes by position: their names may be any string, npz member names not.
    attr_names = list(graph.node_attrs)
    for k, key in enumerate(attr_names):
        value = graph.node_attrs[key]
        if value.dtype.hasobject:
            raise ValueError(
                f"map {graph.name!r}: node attribute {key!r} is an object array, "
                "which cannot be stored without pickle; convert it to numbers or "
                "strings."
            )
        arrays[f"node_attr_{k}"] = value
    header = {
        "format": FORMAT_NAME,
        "format_version": FORMAT_VERSION,
        "name": graph.name,
        "class_names": [[int(c), str(n)] for c, n in graph.class_names.items()],
        "max_range": graph.max_range,
        "grid": None
        if graph.grid is None
        else {"resolution": graph.grid.resolution, "origin": list(graph.grid.origin)},
        "node_attrs": attr_names,
        "arrays": sorted(arrays),
        "extra": extra,
    }
    text = json.dumps(header, sort_keys=True, allow_nan=False)
    arrays[_HEADER] = np.frombuffer(text.encode("utf-8"), dtype=np.uint8)
    return _npz_bytes(arrays)


def _npz_bytes(arrays):
    """An npz file as ``np.savez`` writes it, compressed where that pays.

    The scans and the other float arrays (noisy ranges) shrink by a few per
    cent at most and would cost most of the time to compress and to load, so
    they are stored as they are; the rasters and the other integer, bool and
    string arrays are deflated (level 1: nearly the size of level 6, several
    times faster). A fixed time stamp makes the bytes a function of the
    arrays.
    """
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", allowZip64=True) as zf:
        for key, value in arrays.items():
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asarray(value), allow_pickle=False)
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            floats = value.dtype.kind in "fc"
            zf.writestr(
                info,
                member.getbuffer(),
                compress_type=zipfile.ZIP_STORED if floats else zipfile.ZIP_DEFLATED,
                compresslevel=None if floats else 1,
            )
    return buffer.getvalue()


def _fail(message):
    raise ValueError(message)


def graph_from_npz(file):
    """The PlaceGraph and the header's ``extra`` of an ``.npz`` file (path or file).

    Raises
    ------
    ValueError
        If the file is not a complete place-graph file of this format (the
        message says what is wrong); OSError if it cannot be read.
    """
    try:
        with np.load(file, allow_pickle=False) as npz:
            header, arrays = _read_members(npz)
        return _graph_of(header, arrays), header["extra"]
    except zipfile.BadZipFile as exc:
        raise ValueError(f"it is not a complete npz (zip) file ({exc})") from exc
    except _DAMAGED as exc:
        raise ValueError(f"it is truncated or corrupted ({exc!r})") from exc


def _read_members(npz):
    members = set(npz.files)
    if _HEADER not in members:
        _fail("it has no header; it is not a place-graph file")
    header = json.loads(npz[_HEADER].tobytes().decode("utf-8"))
    if not isinstance(header, dict) or header.get("format") != FORMAT_NAME:
        _fail("its header does not name the place-graph format")
    if header.get("format_version") != FORMAT_VERSION:
        _fail(
            f"it is of format version {header.get('format_version')!r}, this "
            f"version reads {FORMAT_VERSION}"
        )
    expected = set(header["arrays"]) | {_HEADER}
    if members != expected:
        _fail(
            f"its arrays {sorted(members)} are not those its header lists "
            f"{sorted(expected)}"
        )
    return header, {key: npz[key] for key in header["arrays"]}


def _graph_of(header, arrays):
    grid = header["grid"]
    if grid is not None:
        grid = OccupancyGrid(arrays["grid"], grid["resolution"], tuple(grid["origin"]))
    return PlaceGraph(
        arrays["positions"],
        arrays["edges"],
        headings=arrays["headings"],
        labels=arrays["labels"],
        class_names={int(c): str(n) for c, n in header["class_names"]},
        max_range=header["max_range"],
        grid=grid,
        name=header["name"],
        node_attrs={
            key: arrays[f"node_attr_{k}"] for k, key in enumerate(header["node_attrs"])
        },
        **{k: arrays.get(k) for k in _OPTIONAL},
    )
