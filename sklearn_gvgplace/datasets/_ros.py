"""ROS ``map_server`` maps: a YAML file and a PGM / PNG image."""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._graph import OccupancyGrid
from . import _io

__all__ = ["RosMap", "read_ros_map", "write_ros_map"]

_MODES = ("trinary", "scale", "raw")


@dataclass(frozen=True, eq=False)
class RosMap:
    """A ROS ``map_server`` map: the occupancy grid and where it came from.

    Returned by :func:`read_ros_map`.

    Attributes
    ----------
    grid : OccupancyGrid
        The map, cell values -1 (unknown), 0 (free) .. 100 (occupied); row 0
        is the top of the image, the largest y.
    metadata : dict
        The YAML document as read (``resolution``, ``origin``, ``image``, ...).
    yaml_path : pathlib.Path
        The YAML file.
    image_path : pathlib.Path
        The image actually read; it differs from the YAML's ``image`` entry
        when that file is missing and a sibling with another extension was
        used (see :func:`read_ros_map`).
    """

    grid: OccupancyGrid
    metadata: dict = field(repr=False)
    yaml_path: Path
    image_path: Path

    @property
    def resolution(self):
        """Size of a cell in metres."""
        return self.grid.resolution

    @property
    def origin(self):
        """``(x, y, yaw)`` of the lower-left corner of the map."""
        return self.grid.origin


def _number(meta, key, path, default=None, *, low=None, high=None, positive=False):
    if key not in meta:
        if default is None:
            raise _io.fail(path, f"the map YAML has no {key!r} entry.", field=key)
        return default
    value = meta[key]
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise _io.fail(
            path, f"must be a number, got {_io.safe_repr(value)}.", field=key
        )
    value = float(value)
    if not np.isfinite(value):
        raise _io.fail(path, f"must be finite, got {value}.", field=key)
    if positive and value <= 0:
        raise _io.fail(path, f"must be positive, got {value}.", field=key)
    if (low is not None and value < low) or (high is not None and value > high):
        raise _io.fail(path, f"must lie in [{low}, {high}], got {value}.", field=key)
    return value


def _resolve_image(meta, yaml_path):
    image = meta.get("image")
    if not isinstance(image, str) or not image.strip():
        raise _io.fail(
            yaml_path,
            f"must name the map image, got {_io.safe_repr(image)}.",
            field="image",
        )
    candidate = Path(image)
    if not candidate.is_absolute():
        candidate = yaml_path.parent / candidate
    if candidate.is_file():
        return candidate
    # Maps are often shipped as PNG although the YAML names the PGM (or the
    # other way round): same stem, other extension, same folder.
    for ext in (".png", ".pgm", ".PNG", ".PGM"):
        sibling = candidate.with_suffix(ext)
        if sibling != candidate and sibling.is_file():
            return sibling
    raise _io.fail(
        yaml_path,
        f"the map image {str(candidate)!r} does not exist (nor a .png / .pgm "
        "file of the same name).",
        field="image",
    )


def read_ros_map(yaml_path, *, mode=None, max_pixels=_io.DEFAULT_MAX_PIXELS):
    """Read a ROS ``map_server`` map (a YAML file and its PGM / PNG image).

    The YAML is read with ``yaml.safe_load``; its entries follow ROS
    ``map_server``:

    * ``image``: the image file, relative to the YAML's folder. When it does
      not exist, a file of the same stem with extension ``.png`` or ``.pgm``
      in the same folder is read instead (the COLD maps name ``map.pgm`` but
      ship ``map.png`` with the same pixels); :attr:`RosMap.image_path` says
      which file was read.
    * ``resolution`` (required): metres per pixel.
    * ``origin`` (required): ``[x, y, yaw]`` of the lower-left pixel.
    * ``negate`` (default 0), ``occupied_thresh`` (default 0.65),
      ``free_thresh`` (default 0.196), ``mode`` (default ``"trinary"``).

    With ``p = (255 - v) / 255`` the occupancy probability of a pixel of grey
    value ``v`` (``p = v / 255`` when ``negate``), a cell is occupied (100)
    when ``p > occupied_thresh``, free (0) when ``p < free_thresh`` and unknown
    (-1) otherwise (``"trinary"``). In ``"scale"`` mode the cells in between
    take ``int(99 * (p - free_thresh) / (occupied_thresh - free_thresh))``
    and fully transparent pixels are unknown; in ``"raw"`` mode the grey
    value is the cell value (0..100, 255 = unknown). Colour images are
    averaged over their colour channels, as ``map_server`` does.

    Parameters
    ----------
    yaml_path : str or path-like
        The map's YAML file.
    mode : {"trinary", "scale", "raw"}, default=None
        Overrides the YAML's ``mode``.
    max_pixels : int, default=100_000_000
        Images with more pixels are refused; the size is read from the image
        header before anything is decoded.

    Returns
    -------
    RosMap
        ``.grid`` is the :class:`~sklearn_gvgplace.OccupancyGrid`,
        ``.metadata`` the YAML dict, ``.image_path`` the image read.

    Raises
    ------
    ValueError
        Naming the file and the entry: a missing or non-numeric
        ``resolution`` or ``origin``, thresholds outside [0, 1], a missing,
        unreadable, too large or non-8-bit image, values a ``raw`` map
        cannot hold.

    Examples
    --------
    A 3 x 4 map image, written next to its YAML description:

    >>> import numpy as np
    >>> pixels = np.full((3, 4), 254, dtype=np.uint8)   # free
    >>> pixels[0] = 0                                     # occupied top row
    >>> pixels[2, 3] = 205                                # unknown
    >>> import pathlib, tempfile
    >>> from PIL import Image
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> Image.fromarray(pixels).save(folder / "map.png")
    >>> from sklearn_gvgplace.datasets import read_ros_map
    >>> _ = (folder / "map.yaml").write_text(
    ...     "image: map.pgm\\nresolution: 0.5\\norigin: [-1.0, -1.0, 0.0]\\n"
    ...     "negate: 0\\noccupied_thresh: 0.65\\nfree_thresh: 0.196\\n")
    >>> m = read_ros_map(folder / "map.yaml")
    >>> m.image_path.name, m.grid.resolution, m.grid.origin
    ('map.png', 0.5, (-1.0, -1.0, 0.0))
    >>> m.grid.data.tolist()
    [[100, 100, 100, 100], [0, 0, 0, 0], [0, 0, 0, -1]]
    """
    yaml_path = _io.as_path(yaml_path, "read_ros_map: yaml_path")
    meta = _io.load_yaml(yaml_path)
    if not isinstance(meta, dict):
        raise _io.fail(
            yaml_path,
            f"a map YAML must be a mapping of entries, got {type(meta).__name__}.",
        )
    resolution = _number(meta, "resolution", yaml_path, positive=True)
    origin = meta.get("origin")
    if origin is None:
        raise _io.fail(yaml_path, "the map YAML has no 'origin' entry.", field="origin")
    if (
        not isinstance(origin, (list, tuple))
        or len(origin) != 3
        or not all(
            isinstance(v, numbers.Real) and not isinstance(v, bool) for v in origin
        )
        or not np.all(np.isfinite(np.asarray(origin, dtype=float)))
    ):
        raise _io.fail(
            yaml_path,
            f"must be [x, y, yaw] with finite numbers, got {_io.safe_repr(origin)}.",
            field="origin",
        )
    origin = tuple(float(v) for v in origin)
    occ_th = _number(meta, "occupied_thresh", yaml_path, 0.65, low=0.0, high=1.0)
    free_th = _number(meta, "free_thresh", yaml_path, 0.196, low=0.0, high=1.0)
    if free_th > occ_th:
        raise _io.fail(
            yaml_path,
            f"free_thresh ({free_th}) is larger than occupied_thresh ({occ_th}).",
            field="free_thresh",
        )
    negate = meta.get("negate", 0)
    if negate not in (0, 1) or isinstance(negate, float):
        raise _io.fail(
            yaml_path, f"must be 0 or 1, got {_io.safe_repr(negate)}.", field="negate"
        )
    if mode is None:
        mode = meta.get("mode", "trinary")
        if mode not in _MODES:
            raise _io.fail(
                yaml_path,
                f"must be one of {_MODES}, got {_io.safe_repr(mode)}.",
                field="mode",
            )
    elif mode not in _MODES:
        raise ValueError(f"read_ros_map: mode must be one of {_MODES}, got {mode!r}.")

    image_path = _resolve_image(meta, yaml_path)
    grey, alpha = _io.read_image(image_path, max_pixels=max_pixels, what="map image")
    data = pixels_to_occupancy(
        grey,
        alpha,
        negate=bool(negate),
        occupied_thresh=occ_th,
        free_thresh=free_th,
        mode=mode,
        path=image_path,
    )
    grid = OccupancyGrid(data, resolution, origin)
    return RosMap(grid=grid, metadata=meta, yaml_path=yaml_path, image_path=image_path)


def pixels_to_occupancy(
    grey,
    alpha=None,
    *,
    negate=False,
    occupied_thresh=0.65,
    free_thresh=0.196,
    mode="trinary",
    path="<array>",
):
    """Cell values (int8, -1 / 0..100) of a map image, ROS ``map_server`` rules."""
    grey = np.asarray(grey)
    # One lookup table over the 256 grey values: a 25 M pixel map is one take.
    levels = np.arange(256)
    if mode == "raw":
        value = (255 - levels) if negate else levels
        lut = np.where(value == 255, -1, value)
        bad = (lut > 100) | (lut < -1)
        if bad[grey].any():
            r, c = np.argwhere(bad[grey])[0]
            raise _io.fail(
                path,
                f"a 'raw' map holds cell values 0..100 and 255 (unknown); pixel "
                f"(row {r}, col {c}) is {int(grey[r, c])} "
                f"({int(bad[grey].sum())} such pixels).",
            )
        return lut.astype(np.int8)[grey]
    p = levels / 255.0 if negate else (255.0 - levels) / 255.0
    lut = np.full(256, -1, dtype=np.int8)
    occupied = p > occupied_thresh
    free = p < free_thresh
    between = ~occupied & ~free
    if mode == "scale":
        span = occupied_thresh - free_thresh
        if span > 0:
            ratio = (p[between] - free_thresh) / span
            lut[between] = np.clip((99 * ratio).astype(np.int64), 0, 99)
    lut[occupied] = 100
    lut[free] = 0
    data = lut[grey]
    if mode == "scale" and alpha is not None:
        data[between[grey] & (np.asarray(alpha) == 0)] = -1
    return data


def write_ros_map(grid, yaml_path, *, image_name=None):
    """Write an occupancy grid as a ROS ``map_server`` map (YAML + PGM).

    Trinary grey values: 0 occupied, 254 free, 205 unknown, row 0 at the top,
    with ``negate: 0`` and the standard thresholds, so that
    :func:`read_ros_map` reads the same occupied / free / unknown cells back.

    Parameters
    ----------
    grid : OccupancyGrid
        The map (resolution and origin are written to the YAML).
    yaml_path : str or path-like
        The YAML file to write (its folder is created if missing); the image
        is written beside it.
    image_name : str, default=None
        File name of the image; None: the YAML's stem with ``.pgm``.

    Returns
    -------
    yaml_path : pathlib.Path

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from sklearn_gvgplace import OccupancyGrid
    >>> from sklearn_gvgplace.datasets import read_ros_map, write_ros_map
    >>> occupied = np.zeros((20, 30), dtype=bool)
    >>> occupied[0, :] = True
    >>> grid = OccupancyGrid.from_occupied(occupied, 0.05, (1.0, 2.0, 0.0))
    >>> path = write_ros_map(grid, pathlib.Path(tempfile.mkdtemp()) / "floor.yaml")
    >>> back = read_ros_map(path).grid
    >>> bool((back.occupied == grid.occupied).all()), back.origin[:2]
    (True, (1.0, 2.0))
    """
    from PIL import Image

    yaml_path = Path(yaml_path)
    image_name = f"{yaml_path.stem}.pgm" if image_name is None else str(image_name)
    if yaml_path.parent.exists() and not yaml_path.parent.is_dir():
        raise ValueError(
            f"write_ros_map: {str(yaml_path.parent)!r} is a file, not a folder."
        )
    yaml_path.parent.mkdir(parents=True, exist_ok=True)
    pixels = np.where(grid.occupied, 0, np.where(grid.unknown, 205, 254))
    Image.fromarray(pixels.astype(np.uint8)).save(yaml_path.parent / image_name)
    x, y, yaw = (float(v) for v in grid.origin)
    yaml_path.write_text(
        f"image: {image_name}\n"
        f"resolution: {float(grid.resolution)!r}\n"
        f"origin: [{x!r}, {y!r}, {yaw!r}]\n"
        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return yaml_path
