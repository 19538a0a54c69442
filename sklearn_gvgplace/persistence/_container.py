"""The file container: one safetensors file, the model description in its header."""

import hashlib
import json
import re
import struct

import safetensors
import safetensors.numpy

from ..utils._files import atomic_write_bytes
from ._grammar import CorruptModelError

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "read_container", "write_container"]

FORMAT_NAME = "sklearn-gvgplace-model"
FORMAT_VERSION = (1, 0)
DOC_KEY = "sklearn_gvgplace"
DIGEST_KEY = "sklearn_gvgplace.sha256"

_REFUSED_PICKLE = (
    "Pickles are refused: unpickling can run arbitrary code. Save models with "
    "sklearn_gvgplace.persistence.save_model and load them with load_model"
)
# (magic prefix, description) of formats a user may hand over by mistake.
_FOREIGN = [
    (b"\x89PNG\r\n\x1a\n", "a PNG image"),
    (b"\xff\xd8\xff", "a JPEG image"),
    (b"\x93NUMPY", "a NumPy .npy file"),
    (
        b"PK\x03\x04",
        "a zip archive (torch.save and numpy.savez write these; a torch.save file "
        "holds a pickle)",
    ),
    (b"\x1f\x8b", "a gzip-compressed file (joblib.dump(..., compress=...) writes "),
    (b"BZh", "a bzip2-compressed file (joblib.dump(..., compress=...) writes "),
    (b"\xfd7zXZ\x00", "an xz-compressed file (joblib.dump(..., compress=...) writes "),
    (
        b"\x5d\x00\x00",
        "an lzma-compressed file (joblib.dump(..., compress=...) writes ",
    ),
]
_VERSION = re.compile(r"^([0-9]{1,4})\.([0-9]{1,4})$")


def _fail(message):
    raise CorruptModelError(message)


def _digest(doc_text, tensors):
    """SHA-256 of the model description and of every tensor (name, type, bytes)."""
    h = hashlib.sha256()
    h.update(doc_text.encode("utf-8"))
    for key in sorted(tensors):
        arr = tensors[key]
        h.update(f"\0{key}\0{arr.dtype.name}\0{list(arr.shape)}\0".encode())
        h.update(arr.tobytes(order="C"))
    return h.hexdigest()


def _canonical_header(data):
    """The same safetensors bytes with the header's keys in sorted order.

    safetensors writes the metadata entries in hash-map order, which changes
    from one process to the next; sorting them makes a file a function of its
    content, so that a rebuilt model is the same file bit for bit.
    """
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8 : 8 + n])
    text = json.dumps(header, sort_keys=True, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)  # the body stays 8-byte aligned
    return struct.pack("<Q", len(text)) + text + data[8 + n :]


def write_container(path, doc, tensors):
    """Write ``doc`` (JSON-able) and ``tensors`` to ``path``, atomically."""
    text = json.dumps(doc, ensure_ascii=True, allow_nan=False, separators=(",", ":"))
    metadata = {DOC_KEY: text, DIGEST_KEY: _digest(text, tensors)}
    data = _canonical_header(safetensors.numpy.save(tensors, metadata=metadata))
    atomic_write_bytes(path, data)
    return len(data)


def _no_duplicates(pairs):
    out = {}
    for key, value in pairs:
        if key in out:
            _fail(f"duplicate JSON key {key!r:.100}")
        out[key] = value
    return out


def _no_constants(name):
    _fail(f"invalid JSON constant {name}")


def _framed_like_safetensors(data):
    """Whether ``data`` opens as a safetensors container does: an 8-byte
    header length that fits the file, then a JSON object."""
    if len(data) < 10:
        return False
    n = int.from_bytes(data[:8], "little")
    return 2 <= n <= len(data) - 8 and data[8:9] == b"{"


def _sniff(data):
    """Name the foreign formats a user may pass by mistake (refusing pickles)."""
    if not data:
        _fail("the file is empty (0 bytes); it is not a model file")
    # A container's first bytes are its header's length, which may happen to
    # look like a pickle's or zlib's magic bytes (one length in a few
    # thousand): the container's own framing decides first.
    if _framed_like_safetensors(data):
        return
    if data[0] == 0x80 and len(data) > 1 and 2 <= data[1] <= 5:
        _fail(
            f"this is a Python pickle (protocol {data[1]}), as written by "
            f"pickle.dump or joblib.dump. {_REFUSED_PICKLE}"
        )
    if data[0] == 0x78 and len(data) > 1 and data[1] in (0x01, 0x5E, 0x9C, 0xDA):
        _fail(
            "this is a zlib-compressed file (joblib.dump(..., compress=...) writes "
            f"compressed pickles). {_REFUSED_PICKLE}"
        )
    for magic, what in _FOREIGN:
        if data.startswith(magic):
            if what.endswith("writes "):
                _fail(f"this is {what}compressed pickles). {_REFUSED_PICKLE}")
            _fail(f"this is {what}, not a sklearn-gvgplace model file")


def read_container(data):
    """Parse and check a model file's bytes; return ``(doc, tensors)``."""
    _sniff(data)
    if len(data) < 8:
        _fail(f"the file is truncated or not a model file ({len(data)} bytes)")
    n = int.from_bytes(data[:8], "little")
    if n < 2 or n > len(data) - 8:
        _fail(
            "the file is truncated or not a model file: not a safetensors "
            f"container (its header announces {n} bytes, {len(data) - 8} follow)"
        )
    header = data[8 : 8 + n]
    if header[:1] != b"{":
        _fail("not a safetensors container (the header is not a JSON object)")
    if any(c in header.rstrip(b" ") for c in b"\t\n\r"):
        _fail("the safetensors header is corrupted (unexpected whitespace)")
    try:
        parsed = json.loads(
            header.decode("utf-8"),
            object_pairs_hook=_no_duplicates,
            parse_constant=_no_constants,
        )
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        _fail(f"the safetensors header is corrupted ({exc})")
    if type(parsed) is not dict:
        _fail("the safetensors header is not a JSON object")
    try:
        tensors = safetensors.numpy.load(bytes(data))
    except Exception as exc:  # noqa: BLE001 - safetensors' own error types
        _fail(f"the file is truncated or corrupted (safetensors: {exc})")
    meta = parsed.get("__metadata__")
    if type(meta) is not dict or DOC_KEY not in meta:
        _fail(
            "a safetensors file, but not a sklearn-gvgplace model: its metadata "
            f"has no {DOC_KEY!r} entry (tensors saved by another tool?)"
        )
    text, digest = meta.get(DOC_KEY), meta.get(DIGEST_KEY)
    if type(text) is not str or type(digest) is not str:
        _fail("the model description or its checksum is missing")
    try:
        doc = json.loads(
            text, object_pairs_hook=_no_duplicates, parse_constant=_no_constants
        )
    except (json.JSONDecodeError, RecursionError) as exc:
        _fail(f"the model description is not valid JSON ({exc})")
    if type(doc) is not dict:
        _fail("the model description is not a JSON object")
    if doc.get("format") != FORMAT_NAME:
        _fail(f"unknown format {doc.get('format')!r:.100} (expected {FORMAT_NAME!r})")
    version = doc.get("format_version")
    match = _VERSION.match(version) if type(version) is str else None
    if match is None:
        _fail(f"invalid format version {version!r:.50}")
    major = int(match.group(1))
    if major > FORMAT_VERSION[0]:
        _fail(
            f"the file uses format version {version}, newer than the "
            f"{FORMAT_VERSION[0]}.x this version of sklearn-gvgplace reads; "
            "upgrade sklearn-gvgplace to load it"
        )
    if major < FORMAT_VERSION[0]:
        _fail(f"format version {version} is not supported")
    if digest != _digest(text, tensors):
        _fail(
            "checksum mismatch: the file is corrupted or was modified after it "
            "was written"
        )
    return doc, tensors
