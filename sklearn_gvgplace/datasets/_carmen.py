"""CARMEN laser logs (``FLASER`` and ``ROBOTLASER1`` lines) and real scans at nodes."""

from __future__ import annotations

import math
import numbers
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._graph import PlaceGraph, default_beam_angles
from . import _io

__all__ = ["CarmenLog", "read_carmen_log", "assign_nearest_scans"]

_LASER_MESSAGES = ("ROBOTLASER1", "FLASER")

# ROBOTLASER1: the fields after num_remissions and the remissions.
_ROBOTLASER_TAIL = (
    "laser_pose_x",
    "laser_pose_y",
    "laser_pose_theta",
    "robot_pose_x",
    "robot_pose_y",
    "robot_pose_theta",
    "laser_tv",
    "laser_rv",
    "forward_safety_dist",
    "side_safety_dist",
    "turn_axis",
    "timestamp",
    "hostname",
    "logger_timestamp",
)
_FLASER_TAIL = (
    "x",
    "y",
    "theta",
    "odom_x",
    "odom_y",
    "odom_theta",
    "ipc_timestamp",
    "ipc_hostname",
    "logger_timestamp",
)


@dataclass(frozen=True, eq=False)
class CarmenLog:
    """The laser scans of a CARMEN log, as arrays (see :func:`read_carmen_log`).

    Attributes
    ----------
    path : pathlib.Path
        The log file.
    ranges : ndarray of shape (n_scans, n_beams)
        Ranges in metres; ``inf`` where the sensor gave no return (a reading
        at or beyond the line's maximum range).
    angles : ndarray of shape (n_beams,)
        Beam angles relative to the laser's heading, radians, counter-clockwise.
    poses : ndarray of shape (n_scans, 3)
        Laser pose ``(x, y, theta)`` of each scan in the world frame (for
        ``FLASER``: ``x y theta``; for ``ROBOTLASER1``: ``laser_pose_*``).
    odometry : ndarray of shape (n_scans, 3)
        Robot pose of each scan (``FLASER``: ``odom_*``; ``ROBOTLASER1``:
        ``robot_pose_*``).
    timestamps : ndarray of shape (n_scans,)
        IPC timestamps (seconds).
    logger_timestamps : ndarray of shape (n_scans,)
        Logger timestamps (seconds since the start of the log).
    max_range : ndarray of shape (n_scans,)
        Maximum range of each line's sensor (``ROBOTLASER1``: its
        ``maximum_range`` field; ``FLASER``: ``flaser_max_range``).
    no_return_code : ndarray of shape (n_scans,)
        The reading the sensor wrote for "no return" on each line: the
        smallest reading at or beyond ``max_range`` (81.91 for a SICK LMS at
        80 m), ``inf`` when the line has none.
    message_types : ndarray of shape (n_scans,)
        ``"FLASER"`` or ``"ROBOTLASER1"``.
    line_numbers : ndarray of shape (n_scans,)
        1-based line of each scan in the file.
    hostnames : ndarray of shape (n_scans,)
        The IPC hostname of each line.
    skipped : dict of str to int
        Lines of other message types, counted by type (comments counted as
        ``"#"``).
    """

    path: Path
    ranges: np.ndarray = field(repr=False)
    angles: np.ndarray = field(repr=False)
    poses: np.ndarray = field(repr=False)
    odometry: np.ndarray = field(repr=False)
    timestamps: np.ndarray = field(repr=False)
    logger_timestamps: np.ndarray = field(repr=False)
    max_range: np.ndarray = field(repr=False)
    no_return_code: np.ndarray = field(repr=False)
    message_types: np.ndarray = field(repr=False)
    line_numbers: np.ndarray = field(repr=False)
    hostnames: np.ndarray = field(repr=False)
    skipped: dict = field(default_factory=dict)

    @property
    def n_scans(self):
        return self.ranges.shape[0]

    @property
    def n_beams(self):
        return self.ranges.shape[1]

    def __len__(self):
        return self.n_scans

    def __repr__(self):
        return (
            f"CarmenLog(path={str(self.path)!r}, n_scans={self.n_scans}, "
            f"n_beams={self.n_beams}, skipped={self.skipped})"
        )


def _flaser_layout(n):
    # CARMEN's guesses for the old FLASER lines (carmen_laser_guess_fov and
    # carmen_laser_guess_angle_increment in readlog.c): start at -90 degrees.
    if n in (180, 181):
        inc = math.pi / 180.0
    elif n in (360, 361):
        inc = math.pi / 360.0
    elif n in (400, 401):
        inc = math.pi / 720.0
    else:
        inc = math.pi / (n - 1) if n > 1 else math.pi
    return -math.pi / 2.0, inc


def _parse_line(tokens, path, line, flaser_max_range):
    """One laser line -> dict, or a ValueError naming the field."""
    kind = tokens[0]
    pos = 1

    def need(count, what):
        if len(tokens) < pos + count:
            raise _io.fail(
                path,
                f"{kind} line is truncated: it ends before {what} (has "
                f"{len(tokens)} fields).",
                line,
            )

    def number(name, allow_inf=False):
        nonlocal pos
        need(1, name)
        value = _io.to_float(tokens[pos], path, line, name, allow_inf=allow_inf)
        pos += 1
        return value

    def integer(name, low=None):
        nonlocal pos
        need(1, name)
        value = _io.to_int(tokens[pos], path, line, name)
        if low is not None and value < low:
            raise _io.fail(path, f"must be >= {low}, got {value}.", line, name)
        pos += 1
        return value

    def readings(count, name):
        nonlocal pos
        need(count, f"the {count} values of {name}")
        values = _io.floats(tokens[pos : pos + count], path, line, name, allow_inf=True)
        pos += count
        return values

    out = {"kind": kind}
    if kind == "ROBOTLASER1":
        integer("laser_type")
        start = number("start_angle")
        number("field_of_view")
        inc = number("angular_resolution")
        max_range = number("maximum_range")
        if max_range <= 0:
            raise _io.fail(
                path, f"must be positive, got {max_range}.", line, "maximum_range"
            )
        if not (inc > 0 and abs(start) <= 2 * math.pi):
            raise _io.fail(
                path,
                f"start_angle {start} and angular_resolution {inc} are not a beam "
                "layout (the resolution must be > 0, the start within 2 pi).",
                line,
                "angular_resolution",
            )
        number("accuracy")
        integer("remission_mode")
        n = integer("num_readings", low=1)
        if (n - 1) * inc > 2 * math.pi + 1e-6:
            raise _io.fail(
                path,
                f"{n} beams every {inc} rad span more than a full turn.",
                line,
                "num_readings",
            )
        ranges = readings(n, "range_readings")
        m = integer("num_remissions", low=0)
        readings(m, "remission_values")
        tail = _ROBOTLASER_TAIL
        pose_fields, odom_fields = tail[0:3], tail[3:6]
        numeric_tail = tail[:12]
    elif kind == "FLASER":
        n = integer("num_readings", low=1)
        ranges = readings(n, "range_readings")
        start, inc = _flaser_layout(n)
        max_range = flaser_max_range
        tail = _FLASER_TAIL
        pose_fields, odom_fields = tail[0:3], tail[3:6]
        numeric_tail = tail[:7]
    else:  # pragma: no cover - the caller filters the message types
        raise AssertionError(kind)

    values = {}
    for name in tail:
        if name in numeric_tail or name == "logger_timestamp":
            values[name] = number(name)
        else:
            need(1, name)
            values[name] = tokens[pos]
            pos += 1
    if pos != len(tokens):
        raise _io.fail(
            path,
            f"{kind} line has {len(tokens) - pos} field(s) after "
            f"logger_timestamp; expected {pos} fields in all for "
            f"num_readings={n}.",
            line,
        )
    if (ranges < 0).any():
        k = int(np.flatnonzero(ranges < 0)[0])
        raise _io.fail(
            path,
            f"range {k} is negative ({ranges[k]}).",
            line,
            f"range_readings[{k}]",
        )
    beyond = ranges >= max_range
    out.update(
        start=start,
        inc=inc,
        n=n,
        max_range=max_range,
        no_return=float(ranges[beyond].min()) if beyond.any() else math.inf,
        ranges=np.where(beyond, np.inf, ranges),
        pose=[values[f] for f in pose_fields],
        odom=[values[f] for f in odom_fields],
        timestamp=values[tail[-3]],
        hostname=values[tail[-2]],
        logger_timestamp=values[tail[-1]],
    )
    return out


def read_carmen_log(path, *, message_types=None, flaser_max_range=80.0):
    """Read the laser scans of a CARMEN log file.

    Two message types are read; every other line (``ODOM``, ``PARAM``,
    ``RAWLASER*``, comments starting with ``#``, ...) is skipped and counted
    in :attr:`CarmenLog.skipped`:

    * ``FLASER num_readings [range_readings] x y theta odom_x odom_y
      odom_theta ipc_timestamp ipc_hostname logger_timestamp``. The old
      format has no sensor configuration: as CARMEN does
      (``carmen_laser_guess_angle_increment``), the first beam is at -90
      degrees and the increment is 1 degree for 180 or 181 readings, 0.5
      degree for 360 or 361, 0.25 degree for 400 or 401 and 180 degrees /
      (n - 1) otherwise; the maximum range is ``flaser_max_range``.
    * ``ROBOTLASER1 laser_type start_angle field_of_view angular_resolution
      maximum_range accuracy remission_mode num_readings [range_readings]
      num_remissions [remission_values] laser_pose_x laser_pose_y
      laser_pose_theta robot_pose_x robot_pose_y robot_pose_theta laser_tv
      laser_rv forward_safety_dist side_safety_dist turn_axis timestamp
      hostname logger_timestamp``. Beam ``i`` is at ``start_angle + i *
      angular_resolution``.

    A reading at or beyond the line's maximum range is the sensor's
    "no return" code (81.91 for a SICK LMS at 80 m) and becomes ``inf``; the
    code itself is kept per line in :attr:`CarmenLog.no_return_code`.

    Parameters
    ----------
    path : str or path-like
        The log file (plain text).
    message_types : sequence of {"FLASER", "ROBOTLASER1"}, default=None
        The laser messages to read; None reads both. A log that holds both
        for the same laser (newer CARMEN loggers write both) needs one of
        them chosen.
    flaser_max_range : float, default=80.0
        Maximum range of the sensor of ``FLASER`` lines (CARMEN's guess).

    Returns
    -------
    CarmenLog
        Arrays of ranges, beam angles, laser and odometry poses and
        timestamps, one row per scan in file order.

    Raises
    ------
    ValueError
        Naming the file, the 1-based line and the field: a truncated line, a
        non-numeric, NaN or negative field, extra fields, a line whose beam
        layout differs from the first scan's, a log without laser lines.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from sklearn_gvgplace.datasets import read_carmen_log
    >>> log = pathlib.Path(tempfile.mkdtemp()) / "tiny.log"
    >>> line = ("ROBOTLASER1 0 -1.5708 3.1416 1.5708 80.0 0.01 0 3 "
    ...         "1.5 81.91 2.0 0 1.0 2.0 0.5 1.0 2.0 0.5 0 0 0 0 0 "
    ...         "1134864642.9 host 0.43")
    >>> _ = log.write_text("# a comment\\nODOM 0 0 0 0 0 0 1.0 host 0.1\\n"
    ...                    + line + "\\n")
    >>> scans = read_carmen_log(log)
    >>> scans.ranges
    array([[1.5, inf, 2. ]])
    >>> scans.angles.round(4), scans.poses, scans.no_return_code
    (array([-1.5708,  0.    ,  1.5708]), array([[1. , 2. , 0.5]]), array([81.91]))
    >>> scans.skipped
    {'#': 1, 'ODOM': 1}
    """
    if message_types is None:
        wanted = set(_LASER_MESSAGES)
    else:
        if isinstance(message_types, str):
            message_types = [message_types]
        wanted = set(message_types)
        unknown = wanted - set(_LASER_MESSAGES)
        if unknown or not wanted:
            raise ValueError(
                f"read_carmen_log: message_types must be a non-empty subset of "
                f"{_LASER_MESSAGES}, got {sorted(map(str, message_types))}."
            )
    if not (
        isinstance(flaser_max_range, (int, float))
        and math.isfinite(flaser_max_range)
        and flaser_max_range > 0
    ):
        raise ValueError(
            "read_carmen_log: flaser_max_range must be a positive number, got "
            f"{flaser_max_range!r}."
        )
    path = _io.as_path(path, "read_carmen_log: path")
    text = _io.read_text(path)

    scans, skipped = [], Counter()
    layout = None
    for line, tokens in _io.split_lines(text):
        kind = tokens[0]
        if kind.startswith("#"):
            skipped["#"] += 1
            continue
        if kind not in wanted:
            skipped[kind] += 1
            continue
        scan = _parse_line(tokens, path, line, float(flaser_max_range))
        this = (scan["n"], scan["start"], scan["inc"])
        if layout is None:
            layout = (*this, line)
        elif this[0] != layout[0] or not np.allclose(
            this[1:], layout[1:3], rtol=0, atol=1e-6
        ):
            raise _io.fail(
                path,
                f"{kind} scan has {this[0]} beams from {this[1]:.6f} rad every "
                f"{this[2]:.6f} rad, the first scan (line {layout[3]}) {layout[0]} "
                f"beams from {layout[1]:.6f} rad every {layout[2]:.6f} rad; read "
                "one laser at a time (message_types=...).",
                line,
            )
        scan["line"] = line
        scans.append(scan)
    if not scans:
        raise _io.fail(
            path,
            f"holds no {' or '.join(sorted(wanted))} line (skipped: "
            f"{dict(skipped) or 'nothing'}).",
        )
    n_beams, start, inc, _ = layout
    return CarmenLog(
        path=path,
        ranges=np.vstack([s["ranges"] for s in scans]),
        angles=start + inc * np.arange(n_beams),
        poses=np.array([s["pose"] for s in scans], dtype=float),
        odometry=np.array([s["odom"] for s in scans], dtype=float),
        timestamps=np.array([s["timestamp"] for s in scans], dtype=float),
        logger_timestamps=np.array([s["logger_timestamp"] for s in scans], dtype=float),
        max_range=np.array([s["max_range"] for s in scans], dtype=float),
        no_return_code=np.array([s["no_return"] for s in scans], dtype=float),
        message_types=np.array([s["kind"] for s in scans]),
        line_numbers=np.array([s["line"] for s in scans], dtype=np.int64),
        hostnames=np.array([s["hostname"] for s in scans]),
        skipped=dict(sorted(skipped.items())),
    )


def resample_scan(ranges, angles, target_angles):
    """Ranges at ``target_angles`` from beams at ``angles``: the nearest beam.

    Nearest-beam resampling keeps real returns (interpolating between a wall
    and a no-return beam would invent a range). A target angle farther than
    half a beam spacing outside the source field of view gets ``inf``.

    Parameters
    ----------
    ranges : ndarray of shape (n_scans, n_beams)
    angles : ndarray of shape (n_beams,), increasing
    target_angles : ndarray of shape (k,)

    Returns
    -------
    ndarray of shape (n_scans, k)
    """
    ranges = np.atleast_2d(np.asarray(ranges, dtype=float))
    angles = np.asarray(angles, dtype=float)
    target = np.asarray(target_angles, dtype=float)
    step = np.median(np.diff(angles)) if angles.size > 1 else np.pi
    pos = np.searchsorted(angles, target)
    left = np.clip(pos - 1, 0, angles.size - 1)
    right = np.clip(pos, 0, angles.size - 1)
    # Ties (a target exactly between two beams) go to the left beam.
    nearest = np.where(
        np.abs(angles[right] - target) < np.abs(target - angles[left]), right, left
    )
    out = ranges[:, nearest]
    outside = (target < angles[0] - step / 2 - 1e-9) | (
        target > angles[-1] + step / 2 + 1e-9
    )
    out[:, outside] = np.inf
    return out


def assign_nearest_scans(
    graph, log, *, n_beams=180, fov=np.pi, max_distance=None, max_range=None
):
    """Give every node of a place graph the real scan taken nearest to it.

    For each node, the scan of ``log`` whose laser pose is nearest (Euclidean,
    in the plane) to the node's position is taken; the node gets that scan's
    heading (the laser's theta), and its ranges are resampled to ``n_beams``
    beams spread evenly over ``fov`` and centred on the heading (the
    package's default 180-beam, 1-degree layout), by nearest beam. Beams
    outside the sensor's field of view get ``inf`` (no return). The scan is
    used as it is: it was taken at the scan's pose, not at the node.

    Parameters
    ----------
    graph : PlaceGraph
        The nodes; their positions must be in the log's world frame.
    log : CarmenLog
        Scans from :func:`read_carmen_log`.
    n_beams : int, default=180
        Number of beams of the resampled scans.
    fov : float, default=pi
        Field of view of the resampled scans, radians.
    max_distance : float, default=None
        When given, a node farther than this from every scan pose raises a
        ValueError instead of taking a far-away scan.
    max_range : float, default=None
        Maximum range of the returned graph; None keeps the graph's.

    Returns
    -------
    graph : PlaceGraph
        A copy with the scans, headings and two node attributes:
        ``"scan_index"`` (row of ``log``) and ``"scan_distance"``.
    distances : ndarray of shape (n_nodes,)
        Distance in metres from each node to the pose of its scan.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn_gvgplace import PlaceGraph
    >>> from sklearn_gvgplace.datasets import CarmenLog, assign_nearest_scans
    >>> angles = np.deg2rad(np.arange(361) * 0.5 - 90)
    >>> log = CarmenLog(path="mem", ranges=np.vstack([np.full(361, 2.0),
    ...                                               np.full(361, 5.0)]),
    ...                 angles=angles, poses=np.array([[0, 0, 0], [4, 0, 1.0]]),
    ...                 odometry=np.zeros((2, 3)), timestamps=np.zeros(2),
    ...                 logger_timestamps=np.zeros(2), max_range=np.full(2, 80.),
    ...                 no_return_code=np.full(2, np.inf),
    ...                 message_types=np.array(["ROBOTLASER1"] * 2),
    ...                 line_numbers=np.array([1, 2]), hostnames=np.array(["h"] * 2))
    >>> g = PlaceGraph([[0.5, 0], [3, 0.2]], [[0, 1]])
    >>> g2, d = assign_nearest_scans(g, log)
    >>> g2.scans.shape, g2.scans[:, 0].tolist(), g2.headings.tolist()
    ((2, 180), [2.0, 5.0], [0.0, 1.0])
    >>> d.round(3).tolist()
    [0.5, 1.02]
    """
    from scipy.spatial import cKDTree

    if not isinstance(graph, PlaceGraph):
        raise ValueError(
            f"assign_nearest_scans: graph must be a PlaceGraph, got "
            f"{type(graph).__name__}."
        )
    if not isinstance(log, CarmenLog):
        raise ValueError(
            f"assign_nearest_scans: log must be a CarmenLog, got {type(log).__name__}."
        )
    if not (isinstance(n_beams, (int, np.integer)) and n_beams >= 1):
        raise ValueError(
            f"assign_nearest_scans: n_beams must be a positive integer, got "
            f"{n_beams!r}."
        )
    if not (
        isinstance(fov, numbers.Real) and np.isfinite(fov) and 0 < fov <= 2 * np.pi
    ):
        raise ValueError(
            f"assign_nearest_scans: fov must lie in (0, 2 pi], got {fov!r}."
        )
    if log.n_scans == 0:
        raise ValueError("assign_nearest_scans: the log holds no scan.")
    where = f"map {graph.name!r}"
    if graph.n_nodes == 0:
        distances = np.empty(0)
        index = np.empty(0, dtype=np.int64)
    else:
        tree = cKDTree(np.asarray(log.poses, dtype=float)[:, :2])
        distances, index = tree.query(graph.positions, k=1)
        index = np.asarray(index, dtype=np.int64)
    if max_distance is not None and distances.size and distances.max() > max_distance:
        node = int(np.argmax(distances))
        raise ValueError(
            f"{where}: node {node} is {distances[node]:.2f} m from the nearest scan "
            f"pose of {str(log.path)!r}, more than max_distance={max_distance}."
        )
    beam_angles = default_beam_angles(int(n_beams), float(fov))
    scans = resample_scan(log.ranges[index], log.angles, beam_angles)
    headings = np.asarray(log.poses, dtype=float)[index, 2]
    headings = np.angle(np.exp(1j * headings))
    node_attrs = dict(graph.node_attrs)
    node_attrs["scan_index"] = index
    node_attrs["scan_distance"] = distances
    out = PlaceGraph(
        graph.positions,
        graph.edges,
        headings=headings,
        scans=scans,
        beam_angles=beam_angles,
        labels=graph.labels,
        class_names=graph.class_names,
        max_range=graph.max_range if max_range is None else max_range,
        grid=graph.grid,
        label_raster=graph.label_raster,
        name=graph.name,
        node_attrs=node_attrs,
    )
    return out, distances
