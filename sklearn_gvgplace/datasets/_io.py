"""Shared parsing helpers of the file loaders: errors that name file and line.

Every loader in this package turns a malformed file into a :class:`ValueError`
that names the file and the line (1-based) or field at fault. These helpers do
the reading, the token conversion and the image decoding, so that no other
exception (``UnicodeDecodeError``, ``RecursionError``, PIL's ``OSError`` or
``DecompressionBombError``, ...) escapes and nothing is ever unpickled.
"""

from __future__ import annotations

import json
import math
import os
import reprlib
import warnings
from pathlib import Path

import numpy as np

#: Default pixel-count limit of the image readers (a 10,000 x 10,000 map).
DEFAULT_MAX_PIXELS = 100_000_000

#: Text files larger than this are refused (a map YAML or a topological map is
#: a few kB; a CARMEN log of a whole building a few hundred MB).
DEFAULT_MAX_TEXT_BYTES = 1 << 30

_repr = reprlib.Repr()
_repr.maxstring = 40
_repr.maxother = 40
_repr.maxlevel = 2
_repr.maxlist = 6
_repr.maxdict = 6


def safe_repr(value):
    """A short ``repr`` that stays short for huge or deeply nested values."""
    return _repr.repr(value)


def where(path, line=None, field=None):
    """``"file 'x', line 3, field 'y'"`` for error messages."""
    text = f"file {str(path)!r}"
    if line is not None:
        text += f", line {line}"
    if field is not None:
        text += f", field {field!r}"
    return text


class FileFormatError(ValueError):
    """A file that does not hold what its format says (a ValueError)."""


def fail(path, message, line=None, field=None):
    """A ValueError whose message starts with the file, line and field."""
    return FileFormatError(f"{where(path, line, field)}: {message}")


def _to_path(path, what):
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"{what} must be a path, got {safe_repr(path)}.")
    return Path(path)


def as_path(path, what):
    """``path`` as a :class:`~pathlib.Path` to an existing regular file."""
    path = _to_path(path, what)
    if not path.exists():
        raise ValueError(f"{what}: file {str(path)!r} does not exist.")
    if not path.is_file():
        raise ValueError(f"{what}: {str(path)!r} is not a regular file.")
    return path


def as_dir(path, what):
    """``path`` as a :class:`~pathlib.Path` to an existing directory."""
    path = _to_path(path, what)
    if not path.is_dir():
        raise ValueError(f"{what}: {str(path)!r} is not a directory.")
    return path


def read_text(path, *, max_bytes=DEFAULT_MAX_TEXT_BYTES):
    """The text of a UTF-8 (or ASCII) file; bad bytes give the line they are on."""
    try:
        size = path.stat().st_size
        if size > max_bytes:
            raise fail(path, f"is {size} bytes, more than the limit of {max_bytes}.")
        raw = path.read_bytes()
    except OSError as exc:
        raise fail(path, f"cannot be read ({exc.strerror or exc}).") from exc
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise fail(
            path, f"is not a text file (byte {exc.start} is not UTF-8).", line
        ) from None


def split_lines(text):
    """``(line_number, tokens)`` of the non-blank lines, 1-based line numbers."""
    for number, line in enumerate(text.splitlines(), start=1):
        tokens = line.split()
        if tokens:
            yield number, tokens


def to_float(token, path, line, field, *, allow_inf=False):
    """A float from a token; non-numeric, NaN (and inf unless allowed) fail."""
    try:
        value = float(token)
    except ValueError:
        raise fail(path, f"{safe_repr(token)} is not a number.", line, field) from None
    if math.isnan(value) or (math.isinf(value) and not allow_inf):
        raise fail(path, f"{token!r} is not a finite number.", line, field)
    return value


def to_int(token, path, line, field):
    """An int from a token (``"3"``; ``"3.0"`` is refused)."""
    try:
        return int(token)
    except ValueError:
        raise fail(
            path, f"{safe_repr(token)} is not an integer.", line, field
        ) from None


def floats(tokens, path, line, first_field, *, allow_inf=False):
    """A float64 array from many tokens at once, with the bad one named."""
    try:
        values = np.array(tokens, dtype=np.float64)
    except ValueError:
        values = None
    if (
        values is None
        or np.isnan(values).any()
        or (not allow_inf and np.isinf(values).any())
    ):
        # Slow path only to name the offending token.
        for k, token in enumerate(tokens):
            to_float(token, path, line, f"{first_field}[{k}]", allow_inf=allow_inf)
        raise fail(path, "holds a value that is not a number.", line, first_field)
    return values


def load_json(path, *, max_bytes=64 << 20):
    """A JSON document; syntax errors name the line, deep nesting is refused."""
    text = read_text(path, max_bytes=max_bytes)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise fail(path, f"is not valid JSON ({exc.msg}).", exc.lineno) from None
    except RecursionError:
        raise fail(path, "is nested too deeply to be read.") from None


def load_yaml(path, *, max_bytes=1 << 20):
    """A YAML document through ``yaml.safe_load`` (never arbitrary objects)."""
    import yaml

    text = read_text(path, max_bytes=max_bytes)
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = None if mark is None else mark.line + 1
        problem = getattr(exc, "problem", None) or type(exc).__name__
        raise fail(path, f"is not valid YAML ({problem}).", line) from None
    except RecursionError:
        raise fail(path, "is nested too deeply to be read.") from None


#: PIL modes the image readers accept, and what they hold.
_ACCEPTED_MODES = {
    "1": "bilevel",
    "L": "grey",
    "LA": "grey + alpha",
    "P": "palette",
    "PA": "palette + alpha",
    "RGB": "colour",
    "RGBA": "colour + alpha",
}


def read_image(path, *, max_pixels=DEFAULT_MAX_PIXELS, what="image", modes=None):
    """Pixels of an 8-bit image as ``(grey, alpha)`` uint8 arrays of shape (H, W).

    The header is read first and the pixel count checked against
    ``max_pixels`` before anything is decoded. Colour images are averaged over
    their colour channels (as ROS ``map_server`` does); ``alpha`` is None when
    the image has no alpha channel. ``modes`` restricts the accepted PIL
    modes (default: 8-bit grey, palette and colour, with or without alpha).
    Any decoding problem is a ValueError naming the file.
    """
    from PIL import Image, UnidentifiedImageError

    if not (isinstance(max_pixels, (int, np.integer)) and max_pixels > 0):
        raise ValueError(
            f"max_pixels must be a positive integer, got {safe_repr(max_pixels)}."
        )
    with warnings.catch_warnings():
        # The size is checked below against our own limit.
        warnings.simplefilter("ignore", Image.DecompressionBombWarning)
        try:
            with Image.open(path) as image:
                width, height = image.size
                if width * height > max_pixels:
                    raise fail(
                        path,
                        f"{what} is {width} x {height} = {width * height} pixels, "
                        f"more than max_pixels={max_pixels}.",
                    )
                if width == 0 or height == 0:
                    raise fail(path, f"{what} is empty ({width} x {height}).")
                mode = image.mode
                accepted = _ACCEPTED_MODES if modes is None else modes
                if mode not in accepted:
                    kinds = ", ".join(
                        f"{m!r} ({_ACCEPTED_MODES.get(m, m)})" for m in accepted
                    )
                    raise fail(
                        path,
                        f"{what} has PIL mode {mode!r}; expected one of: {kinds}.",
                    )
                if mode in ("P", "PA"):
                    image = image.convert("RGBA")
                elif mode == "1":
                    image = image.convert("L")
                pixels = np.asarray(image)
        except FileFormatError:
            raise
        except FileNotFoundError:
            raise fail(path, f"{what} file does not exist.") from None
        except UnidentifiedImageError:
            raise fail(path, f"{what} is not an image PIL can read.") from None
        except Image.DecompressionBombError as exc:
            raise fail(
                path, f"{what} is too large for PIL's own pixel limit ({exc})."
            ) from None
        except Exception as exc:  # truncated or corrupt data: OSError, SyntaxError...
            raise fail(
                path, f"{what} is corrupt or truncated ({type(exc).__name__}: {exc})."
            ) from None
    if pixels.dtype != np.uint8 or pixels.ndim not in (2, 3):
        raise fail(path, f"{what} does not decode to 8-bit pixels.")
    if pixels.ndim == 2:
        return pixels, None
    has_alpha = pixels.shape[2] in (2, 4)
    colour = pixels[..., :-1] if has_alpha else pixels
    grey = colour[..., 0] if colour.shape[2] == 1 else colour.mean(axis=2)
    grey = np.asarray(np.rint(grey), dtype=np.uint8)
    alpha = pixels[..., -1] if has_alpha else None
    return grey, alpha


def index_ids(ids, path, lines, what="node"):
    """Index of each id; duplicate ids are an error naming both lines."""
    index = {}
    for k, (node_id, line) in enumerate(zip(ids, lines)):
        if node_id in index:
            raise fail(
                path,
                f"{what} id {node_id} is given twice (first on line "
                f"{lines[index[node_id]]}).",
                line,
            )
        index[node_id] = k
    return index
