"""The file parsers: format semantics, and fuzzing with corrupted files.

Every corruption used with ``must_fail=True`` makes the file invalid by
construction (a numeric field that is no number or NaN, a token too many or
too few in a fixed-length line, a required entry gone, a truncated JSON or
PNG, ...): the parser must raise a ValueError naming the file. The other
corruptions (arbitrary edits) may leave a valid file; there the parser must
either return or raise a ValueError, and never anything else. A deadline
catches hangs.
"""

import json
import math
import string
import struct
import zlib

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from PIL import Image

from sklearn_gvgplace.datasets import (
    COLD_CATEGORIES,
    load_cold,
    load_labeled_grid,
    read_carmen_log,
    read_cold_room_outlines,
    read_cold_topo_nodes,
    read_ros_map,
)

FUZZ = settings(
    max_examples=60,
    deadline=5000,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


def expect_error(call, path, must_fail=True):
    """Run a parser on a corrupted file: a ValueError naming it, or (if allowed)
    a result. Any other exception propagates and fails the test."""
    try:
        result = call()
    except ValueError as exc:
        assert path.name in str(exc), f"the error does not name the file: {exc}"
        return None
    assert not must_fail, f"{path.name}: a corrupted file parsed without error"
    return result


# ----------------------------------------------------------------- strategies
GARBAGE = st.text(
    alphabet=string.ascii_letters + "!?$%&*@#", min_size=0, max_size=6
).map(lambda s: "x" + s)
NAN = st.sampled_from(["nan", "NaN", "-nan", "NAN", "+nan"])


def _not_a_value(token):
    try:
        float(token)
    except ValueError:
        pass
    else:
        return False
    try:
        int(token)
    except ValueError:
        return True
    return False


@st.composite
def random_token(draw):
    """Random bytes that form one token which is no number (maybe not UTF-8)."""
    raw = draw(st.binary(min_size=1, max_size=8))
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        return raw
    assume(text and not any(ch.isspace() for ch in text))
    assume(_not_a_value(text) and text not in COLD_CATEGORIES)
    return raw


BAD_TOKEN = st.one_of(GARBAGE.map(str.encode), NAN.map(str.encode), random_token())


def write_lines(path, lines, *, line_no=None, tokens=None):
    """Write lines of tokens, with line ``line_no`` replaced by ``tokens``
    (bytes allowed)."""
    out = []
    for k, line in enumerate(lines):
        toks = tokens if k == line_no else line
        out.append(b" ".join(t if isinstance(t, bytes) else t.encode() for t in toks))
    path.write_bytes(b"\n".join(out) + b"\n")


# ----------------------------------------------------------------- CARMEN logs
@st.composite
def carmen_lines(draw, kind):
    n_scans = draw(st.integers(1, 3))
    n = draw(st.integers(2, 7))
    m = draw(st.integers(0, 2))
    lines = []
    for s in range(n_scans):
        ranges = [
            draw(st.sampled_from(["81.91", f"{draw(st.floats(0.1, 50.0)):.3f}"]))
            for _ in range(n)
        ]
        pose = [f"{draw(st.floats(-10, 10)):.4f}" for _ in range(6)]
        stamp = [f"{1134864642.5 + s:.6f}", "host", f"{0.25 + s:.6f}"]
        if kind == "ROBOTLASER1":
            inc = math.pi / (n - 1)
            head = ["ROBOTLASER1", "0", "-1.570796", f"{math.pi:.6f}", f"{inc:.6f}"]
            head += ["80.000000", "0.010000", "0", str(n)]
            rem = [str(m)] + [f"{0.5 + k:.2f}" for k in range(m)]
            tail = pose + ["0.0000"] * 5
            lines.append(head + ranges + rem + tail + stamp)
        else:
            lines.append(["FLASER", str(n)] + ranges + pose + stamp[:1] + stamp[1:])
    # Other messages and comments, skipped by the reader.
    lines.insert(draw(st.integers(0, len(lines))), ["ODOM", "0", "0", "0", "1.5"])
    lines.insert(0, ["#", "a", "comment"])
    return lines


def _laser_line_numbers(lines):
    return [k for k, t in enumerate(lines) if t[0] in ("ROBOTLASER1", "FLASER")]


@pytest.mark.parametrize("kind", ["ROBOTLASER1", "FLASER"])
@FUZZ
@given(data=st.data())
def test_carmen_valid_files_parse(tmp_path, kind, data):
    lines = data.draw(carmen_lines(kind))
    path = tmp_path / "valid.log"
    write_lines(path, lines)
    log = read_carmen_log(path)
    lasers = [lines[k] for k in _laser_line_numbers(lines)]
    n = int(lasers[0][8] if kind == "ROBOTLASER1" else lasers[0][1])
    assert log.ranges.shape == (len(lasers), n)
    assert log.line_numbers.tolist() == [k + 1 for k in _laser_line_numbers(lines)]
    first = 9 if kind == "ROBOTLASER1" else 2
    raw = np.array([[float(v) for v in t[first : first + n]] for t in lasers])
    assert np.array_equal(np.isinf(log.ranges), raw >= 80.0)
    assert np.array_equal(log.ranges[raw < 80], raw[raw < 80])
    assert log.skipped == {"#": 1, "ODOM": 1}


@pytest.mark.parametrize("kind", ["ROBOTLASER1", "FLASER"])
@FUZZ
@given(data=st.data())
def test_carmen_corrupted_lines(tmp_path, kind, data):
    lines = data.draw(carmen_lines(kind))
    line_no = data.draw(st.sampled_from(_laser_line_numbers(lines)))
    tokens = list(lines[line_no])
    how = data.draw(st.sampled_from(["replace", "delete", "insert", "truncate"]))
    hostname = len(tokens) - 2
    if how == "replace":  # any numeric field
        pos = data.draw(
            st.sampled_from([p for p in range(1, len(tokens)) if p != hostname])
        )
        tokens[pos] = data.draw(BAD_TOKEN)
    elif how == "delete":
        del tokens[data.draw(st.integers(1, len(tokens) - 1))]
    elif how == "insert":
        tokens.insert(data.draw(st.integers(1, len(tokens))), data.draw(NAN))
    else:
        tokens = tokens[: data.draw(st.integers(1, len(tokens) - 1))]
    path = tmp_path / "corrupt.log"
    write_lines(path, lines, line_no=line_no, tokens=tokens)
    expect_error(lambda: read_carmen_log(path), path)


@FUZZ
@given(data=st.data(), junk=st.binary(max_size=200))
def test_carmen_random_bytes(tmp_path, data, junk):
    path = tmp_path / "junk.log"
    path.write_bytes(junk)
    expect_error(lambda: read_carmen_log(path), path)
    # Random bytes spliced into a valid log: any outcome but a crash.
    lines = data.draw(carmen_lines("ROBOTLASER1"))
    write_lines(path, lines)
    text = path.read_bytes()
    at = data.draw(st.integers(0, len(text)))
    path.write_bytes(text[:at] + junk + text[at:])
    expect_error(lambda: read_carmen_log(path), path, must_fail=False)


def test_carmen_error_names_line_and_field(tmp_path):
    line = (
        "ROBOTLASER1 0 -1.5708 3.1416 1.5708 80.0 0.01 0 3 1.5 oops 2.0 0 "
        "1.0 2.0 0.5 1.0 2.0 0.5 0 0 0 0 0 1134864642.9 host 0.43"
    )
    path = tmp_path / "bad.log"
    path.write_text("# header\n" + line + "\n")
    with pytest.raises(ValueError, match=r"bad\.log.*line 2.*range_readings\[1\]"):
        read_carmen_log(path)
    path.write_text(line.replace("oops", "nan") + "\n")
    with pytest.raises(ValueError, match="not a finite number"):
        read_carmen_log(path)
    path.write_text(line.replace("oops", "2.5").rsplit(" ", 1)[0] + "\n")
    with pytest.raises(ValueError, match="truncated"):
        read_carmen_log(path)
    path.write_text("ODOM 0 0 0\n")
    with pytest.raises(ValueError, match="holds no"):
        read_carmen_log(path)


def test_carmen_flaser_layout_and_mixed_logs(tmp_path):
    ranges = " ".join(["1.5"] * 180 + ["81.91"])
    flaser = f"FLASER 181 {ranges} 1.0 2.0 0.5 1.1 2.1 0.4 100.0 host 0.1"
    path = tmp_path / "f.log"
    path.write_text(flaser + "\n")
    log = read_carmen_log(path)
    assert np.allclose(log.angles, np.deg2rad(np.arange(181) - 90.0))
    assert np.isinf(log.ranges[0, -1]) and log.no_return_code[0] == 81.91
    assert log.poses.tolist() == [[1.0, 2.0, 0.5]]
    assert log.odometry.tolist() == [[1.1, 2.1, 0.4]]
    robot = (
        "ROBOTLASER1 0 -1.5708 3.1416 1.5708 80.0 0.01 0 3 1.5 1.5 2.0 0 "
        "1.0 2.0 0.5 1.0 2.0 0.5 0 0 0 0 0 1134864642.9 host 0.43"
    )
    path.write_text(flaser + "\n" + robot + "\n")
    with pytest.raises(ValueError, match=r"line 2.*message_types"):
        read_carmen_log(path)
    assert read_carmen_log(path, message_types=["ROBOTLASER1"]).n_beams == 3
    assert read_carmen_log(path, message_types="FLASER").skipped == {"ROBOTLASER1": 1}


# ------------------------------------------------------------ COLD topo nodes
@st.composite
def topo_lines(draw):
    n = draw(st.integers(2, 6))
    ids = [10 + 3 * k for k in range(n)]
    lines = []
    for k, nid in enumerate(ids):
        coords = [f"{draw(st.floats(-5, 5)):.4f}" for _ in range(6)]
        cat = draw(st.sampled_from(COLD_CATEGORIES))
        line = [str(nid), "0", *coords, cat, f"{1152886490.5 + k:.3f}"]
        for _ in range(draw(st.integers(0, 4))):
            other = draw(st.sampled_from([-1] + [i for i in ids if i != nid]))
            dist = "-1.0" if other == -1 else f"{draw(st.floats(0.1, 1)):.4f}"
            line += [str(other), dist, str(draw(st.integers(0, 7)))]
        lines.append(line)
    return lines


@FUZZ
@given(lines=topo_lines())
def test_topo_nodes_valid_files_parse(tmp_path, lines):
    path = tmp_path / "topo_nodes.dat"
    write_lines(path, lines)
    nodes = read_cold_topo_nodes(path)
    assert nodes["node_id"].tolist() == [int(t[0]) for t in lines]
    assert nodes["category"].tolist() == [t[8] for t in lines]
    index = {int(t[0]): k for k, t in enumerate(lines)}
    expected = {
        frozenset((index[int(t[0])], index[int(t[k])]))
        for t in lines
        for k in range(10, len(t), 3)
        if t[k] != "-1"
    }
    assert {frozenset(e) for e in nodes["edges"].tolist()} == expected
    assert len(expected) == len(nodes["edges"])


@FUZZ
@given(data=st.data())
def test_topo_nodes_corrupted_lines(tmp_path, data):
    lines = data.draw(topo_lines())
    line_no = data.draw(st.integers(0, len(lines) - 1))
    tokens = list(lines[line_no])
    how = data.draw(
        st.sampled_from(["replace", "delete", "insert", "truncate", "id", "dup"])
    )
    if how == "replace":
        tokens[data.draw(st.integers(0, len(tokens) - 1))] = data.draw(BAD_TOKEN)
    elif how == "delete":
        del tokens[data.draw(st.integers(0, len(tokens) - 1))]
    elif how == "insert":
        tokens.insert(data.draw(st.integers(0, len(tokens))), data.draw(NAN))
    elif how == "truncate":  # a cut that cannot leave whole triples
        keep = data.draw(
            st.integers(1, len(tokens) - 1).filter(
                lambda k: k < 10 or (k - 10) % 3 != 0
            )
        )
        tokens = tokens[:keep]
    elif how == "id":  # a neighbour that is no node
        tokens += ["999", "0.5", "1"]
    else:  # a node id given twice
        tokens[0] = lines[(line_no + 1) % len(lines)][0]
    path = tmp_path / "topo_nodes.dat"
    write_lines(path, lines, line_no=line_no, tokens=tokens)
    expect_error(lambda: read_cold_topo_nodes(path), path)


@FUZZ
@given(data=st.data(), junk=st.binary(max_size=200))
def test_topo_nodes_random_bytes(tmp_path, data, junk):
    path = tmp_path / "topo_nodes.dat"
    path.write_bytes(junk)
    expect_error(lambda: read_cold_topo_nodes(path), path)
    write_lines(path, data.draw(topo_lines()))
    text = path.read_bytes()
    at = data.draw(st.integers(0, len(text)))
    path.write_bytes(text[:at] + junk + text[at:])
    expect_error(lambda: read_cold_topo_nodes(path), path, must_fail=False)


def test_topo_nodes_error_messages(tmp_path):
    path = tmp_path / "topo_nodes.dat"
    good = "0 0 0.0 0.0 0 0 0 0 CR 1.0 1 0.4 2\n1 0 0.4 0.0 0 0 0 0 1PO 2.0\n"
    path.write_text(good.replace("1 0.4 2", "7 0.4 2"))
    with pytest.raises(ValueError, match=r"line 1, field 'neighbour_id\[0\]'.*7"):
        read_cold_topo_nodes(path)
    path.write_text(good.replace("1PO", "XYZ"))
    with pytest.raises(ValueError, match=r"line 2, field 'label'.*COLD place"):
        read_cold_topo_nodes(path)
    path.write_text(good.replace("1 0 0.4", "0 0 0.4"))
    with pytest.raises(ValueError, match=r"line 2.*given twice.*line 1"):
        read_cold_topo_nodes(path)
    path.write_text(good.replace("0.4 0.0", "nan 0.0"))
    with pytest.raises(ValueError, match=r"line 2, field 'x'"):
        read_cold_topo_nodes(path)


# ----------------------------------------------- COLD folder (topo_rooms.dat)
def _cold_folder(root):
    seq = root / "B" / "seq1"
    seq.mkdir(parents=True, exist_ok=True)
    pixels = np.full((60, 80), 205, dtype=np.uint8)
    pixels[15:45, 15:65] = 0
    pixels[17:43, 17:63] = 254
    Image.fromarray(pixels).save(seq / "map.png")
    (seq / "map.yaml").write_text(
        "image: map.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    (seq / "topo_nodes.dat").write_text(
        "0 0 1.0 1.0 0 0 0 0 CR 1.0 1 0.5 0\n1 0 1.5 1.0 0 0 0 0 1PO 2.0 0 0.5 4\n"
    )
    rooms = [["0", "1-CR-1"], ["1", "1-1PO-1"]]
    return seq, rooms


@FUZZ
@given(data=st.data())
def test_topo_rooms_corrupted_lines(tmp_path, data):
    seq, rooms = _cold_folder(tmp_path)
    line_no = data.draw(st.integers(0, 1))
    tokens = list(rooms[line_no])
    how = data.draw(st.sampled_from(["replace", "delete", "insert", "id", "dup"]))
    if how == "replace":
        tokens[0] = data.draw(BAD_TOKEN)
    elif how == "delete":
        del tokens[data.draw(st.integers(0, 1))]
    elif how == "insert":
        tokens.insert(data.draw(st.integers(0, 2)), data.draw(NAN))
    elif how == "id":
        tokens[0] = "5"
    else:
        tokens[0] = rooms[1 - line_no][0]
    path = seq / "topo_rooms.dat"
    write_lines(path, rooms, line_no=line_no, tokens=tokens)
    expect_error(lambda: load_cold(seq, random_state=0), path)


def test_load_cold_tiny_folder(tmp_path):
    seq, rooms = _cold_folder(tmp_path)
    write_lines(seq / "topo_rooms.dat", rooms)
    g = load_cold(seq, random_state=0)
    assert g.name == "B/seq1" and g.labels.tolist() == [3, 1]
    assert g.node_attrs["room"].tolist() == ["1-CR-1", "1-1PO-1"]
    raw = load_cold(seq, classes="raw", random_state=0)
    assert [raw.class_names[c] for c in raw.labels] == ["CR", "1PO"]
    # The crop keeps world coordinates: the nodes sit on the same free cells.
    full = load_cold(seq, crop=False, random_state=0)
    assert full.grid.shape == (60, 80) and g.grid.shape == (40, 60)
    np.testing.assert_allclose(g.scans, full.scans)
    (seq / "map.png").unlink()
    with pytest.raises(ValueError, match=r"map\.yaml.*image.*does not exist"):
        load_cold(seq)


# --------------------------------------------------------- COLD labels.json
@st.composite
def room_doc(draw):
    rooms = {}
    for k in range(draw(st.integers(1, 3))):
        cat = draw(st.sampled_from(COLD_CATEGORIES))
        n = draw(st.integers(3, 5))
        angles = np.sort(draw(st.lists(st.floats(0, 6.2), min_size=n, max_size=n)))
        pts = [
            [round(math.cos(a) + 3 * k, 3), round(math.sin(a), 3), 0] for a in angles
        ]
        outline = [[pts[i], pts[(i + 1) % n]] for i in range(n)]
        rooms[f"1-{cat}-{k + 1}"] = {"outline": outline}
    return {"rooms": rooms}


@FUZZ
@given(data=st.data())
def test_room_outlines_corrupted(tmp_path, data):
    doc = data.draw(room_doc())
    names = list(doc["rooms"])
    name = data.draw(st.sampled_from(names))
    outline = doc["rooms"][name]["outline"]
    seg = data.draw(st.integers(0, len(outline) - 1))
    how = data.draw(
        st.sampled_from(["value", "point", "outline", "name", "rooms", "truncate"])
    )
    bad_value = st.sampled_from(
        ["x", None, True, [], {}, float("nan"), float("inf"), [1, 2]]
    )
    if how == "value":
        outline[seg][data.draw(st.integers(0, 1))][data.draw(st.integers(0, 1))] = (
            data.draw(bad_value)
        )
    elif how == "point":
        del outline[seg][data.draw(st.integers(0, 1))]
    elif how == "outline":
        del doc["rooms"][name]["outline"]
    elif how == "name":
        doc["rooms"][f"1-{data.draw(GARBAGE)}-1"] = doc["rooms"].pop(name)
    elif how == "rooms":
        doc["rooms"] = list(doc["rooms"].values())
    text = json.dumps(doc)
    if how == "truncate":
        text = text[: data.draw(st.integers(0, len(text) - 1))]
    path = tmp_path / "labels.json"
    path.write_text(text)
    expect_error(lambda: read_cold_room_outlines(path), path)


@FUZZ
@given(data=st.data(), junk=st.binary(max_size=100))
def test_room_outlines_random_bytes(tmp_path, data, junk):
    path = tmp_path / "labels.json"
    path.write_bytes(junk)
    expect_error(lambda: read_cold_room_outlines(path), path)
    text = json.dumps(data.draw(room_doc())).encode()
    at = data.draw(st.integers(0, len(text)))
    path.write_bytes(text[:at] + junk + text[at:])
    expect_error(lambda: read_cold_room_outlines(path), path, must_fail=False)


def test_room_outlines_deep_nesting(tmp_path):
    path = tmp_path / "labels.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(ValueError, match="labels.json"):
        read_cold_room_outlines(path)


# ------------------------------------------------------------ ROS map YAML
YAML_KEYS = [
    "image",
    "resolution",
    "origin",
    "negate",
    "occupied_thresh",
    "free_thresh",
]


def _ros_folder(root):
    pixels = np.array([[0, 0, 0, 0], [254, 254, 205, 254], [254, 100, 254, 254]])
    Image.fromarray(pixels.astype(np.uint8)).save(root / "map.png")
    return {
        "image": "map.png",
        "resolution": "0.25",
        "origin": "[-1.5, 2.5, 0.0]",
        "negate": "0",
        "occupied_thresh": "0.65",
        "free_thresh": "0.196",
        "mode": "trinary",
    }


def _write_yaml(path, entries):
    path.write_text("".join(f"{k}: {v}\n" for k, v in entries.items()))


@FUZZ
@given(data=st.data())
def test_ros_yaml_corrupted(tmp_path, data):
    entries = _ros_folder(tmp_path)
    how = data.draw(st.sampled_from(["delete", "garbage", "nan", "origin", "range"]))
    if how == "delete":
        del entries[data.draw(st.sampled_from(["image", "resolution", "origin"]))]
    elif how == "garbage":
        entries[data.draw(st.sampled_from([*YAML_KEYS, "mode"]))] = data.draw(GARBAGE)
    elif how == "nan":
        key = data.draw(
            st.sampled_from(["resolution", "occupied_thresh", "free_thresh"])
        )
        entries[key] = data.draw(st.sampled_from([".nan", ".NaN", ".inf", "-.inf"]))
    elif how == "origin":
        entries["origin"] = data.draw(
            st.sampled_from(
                ["[1.0, 2.0]", "[1.0, .nan, 0.0]", "[x, 1, 0]", "1.0", "{}"]
            )
        )
    else:
        key = data.draw(
            st.sampled_from(["resolution", "occupied_thresh", "free_thresh"])
        )
        bad = {
            "resolution": ["0", "-0.5", "true", "[0.05]"],
            "occupied_thresh": ["0", "-0.5", "1.5", "true"],
            "free_thresh": ["0.7", "-0.5", "1.5", "true"],
        }
        entries[key] = data.draw(st.sampled_from(bad[key]))
    path = tmp_path / "map.yaml"
    _write_yaml(path, entries)
    expect_error(lambda: read_ros_map(path), path)


@FUZZ
@given(data=st.data(), junk=st.binary(max_size=100))
def test_ros_yaml_random_bytes_and_edits(tmp_path, data, junk):
    entries = _ros_folder(tmp_path)
    path = tmp_path / "map.yaml"
    path.write_bytes(junk)
    expect_error(lambda: read_ros_map(path), path)
    _write_yaml(path, entries)
    text = path.read_bytes()
    at = data.draw(st.integers(0, len(text)))
    cut = data.draw(st.integers(at, len(text)))
    path.write_bytes(text[:at] + junk + text[cut:])
    result = expect_error(lambda: read_ros_map(path), path, must_fail=False)
    if result is not None:
        assert set(np.unique(result.grid.data)) <= {-1, 0, 100}


def test_ros_map_semantics(tmp_path):
    entries = _ros_folder(tmp_path)
    path = tmp_path / "map.yaml"
    _write_yaml(path, entries)
    m = read_ros_map(path)
    assert m.grid.data.tolist() == [[100] * 4, [0, 0, -1, 0], [0, -1, 0, 0]]
    assert m.grid.origin == (-1.5, 2.5, 0.0) and m.grid.resolution == 0.25
    # Grey 100: p = 155 / 255 = 0.61 is unknown at 0.65, occupied at 0.6.
    entries["occupied_thresh"] = "0.6"
    _write_yaml(path, entries)
    assert read_ros_map(path).grid.data[2, 1] == 100
    entries["occupied_thresh"] = "0.65"
    entries["mode"] = "scale"
    _write_yaml(path, entries)
    assert read_ros_map(path).grid.data[2, 1] == int(
        99 * (155 / 255 - 0.196) / (0.65 - 0.196)
    )
    entries["negate"] = "1"
    entries["mode"] = "trinary"
    _write_yaml(path, entries)
    negated = read_ros_map(path).grid.data.tolist()
    assert negated == [[0] * 4, [100, 100, 100, 100], [100, -1, 100, 100]]
    raw = np.array([[0, 50, 100, 255]], dtype=np.uint8)
    Image.fromarray(raw).save(tmp_path / "raw.pgm")
    _write_yaml(
        path,
        {"image": "raw.pgm", "resolution": 1, "origin": "[0, 0, 0]", "mode": "raw"},
    )
    assert read_ros_map(path).grid.data.tolist() == [[0, 50, 100, -1]]
    Image.fromarray(np.array([[0, 200]], dtype=np.uint8)).save(tmp_path / "raw.pgm")
    with pytest.raises(ValueError, match=r"raw\.pgm.*'raw' map"):
        read_ros_map(path)


def test_ros_image_checks(tmp_path):
    entries = _ros_folder(tmp_path)
    path = tmp_path / "map.yaml"
    _write_yaml(path, entries)
    with pytest.raises(ValueError, match="max_pixels"):
        read_ros_map(path, max_pixels=11)
    Image.fromarray(np.zeros((3, 4), dtype=np.uint16)).save(tmp_path / "map.png")
    with pytest.raises(ValueError, match=r"map\.png.*mode"):
        read_ros_map(path)
    (tmp_path / "map.png").unlink()
    with pytest.raises(ValueError, match="does not exist"):
        read_ros_map(path)
    # The header is read first: a huge declared size is refused undecoded.
    huge = _png_bytes(np.zeros((2, 2), dtype=np.uint8))
    ihdr = struct.pack(">II", 12_000, 9_000) + huge[24:29]
    huge = huge[:16] + ihdr + struct.pack(">I", zlib.crc32(b"IHDR" + ihdr)) + huge[33:]
    (tmp_path / "map.png").write_bytes(huge)
    with pytest.raises(ValueError, match="more than max_pixels"):
        read_ros_map(path)


# ------------------------------------------------------------ images (PNG)
def _png_bytes(pixels):
    import io

    buf = io.BytesIO()
    Image.fromarray(pixels).save(buf, format="PNG")
    return buf.getvalue()


def _idat_span(png):
    """Offsets of the first and the end of the last IDAT chunk's data."""
    pos, first, last = 8, None, None
    while pos + 8 <= len(png):
        length, kind = struct.unpack(">I4s", png[pos : pos + 8])
        if kind == b"IDAT":
            first = pos + 8 if first is None else first
            last = pos + 8 + length
        pos += 12 + length
    return first, last


def _labelled_pixels():
    img = np.zeros((70, 120), dtype=np.uint8)
    img[5:25, 5:115] = 115  # a corridor
    img[35:65, 30:90] = 77  # a 4.5 m^2 room
    img[25:35, 55:65] = 179  # its door
    return img


@FUZZ
@given(data=st.data(), junk=st.binary(max_size=300))
def test_labelled_grid_corrupted_images(tmp_path, data, junk):
    path = tmp_path / "floor.png"
    path.write_bytes(junk)
    expect_error(lambda: load_labeled_grid(path), path)
    png = _png_bytes(_labelled_pixels())
    first, last = _idat_span(png)
    # Cut before the middle of the pixel data: the pixels cannot all decode.
    at = data.draw(st.integers(0, first + (last - first) // 2))
    path.write_bytes(png[:at])
    expect_error(lambda: load_labeled_grid(path), path)
    # Junk in the middle of the file: any outcome but a crash.
    at = data.draw(st.integers(0, len(png)))
    path.write_bytes(png[:at] + junk + png[at:])
    expect_error(lambda: load_labeled_grid(path, random_state=0), path, must_fail=False)


@FUZZ
@given(data=st.data())
def test_ros_map_truncated_image(tmp_path, data):
    entries = _ros_folder(tmp_path)
    path = tmp_path / "map.yaml"
    _write_yaml(path, entries)
    png = (tmp_path / "map.png").read_bytes()
    first, last = _idat_span(png)
    image = tmp_path / "map.png"
    image.write_bytes(png[: data.draw(st.integers(0, first + (last - first) // 2))])
    expect_error(lambda: read_ros_map(path), image)


def test_labelled_grid_checks(tmp_path):
    img = _labelled_pixels()
    img[40, 40] = 82  # a stray value: occupied
    path = tmp_path / "floor.png"
    Image.fromarray(img).save(path)
    g = load_labeled_grid(path, random_state=0)
    assert g.grid.occupied[40, 40] and g.grid.free[41, 40]
    assert sorted(g.class_counts()) == [1, 3, 4]
    paper = load_labeled_grid(path, classes="paper", room_area_threshold=1.0)
    assert set(paper.class_counts()) <= {-1, 2, 3} and 2 in paper.class_counts()
    paper = load_labeled_grid(path, classes="paper", room_area_threshold=100.0)
    assert set(paper.class_counts()) <= {-1, 1, 3} and 1 in paper.class_counts()
    with pytest.raises(ValueError, match="unknown label 'kitchen'"):
        load_labeled_grid(path, codes={"room": 77, "kitchen": 90})
    with pytest.raises(ValueError, match="share a grey value"):
        load_labeled_grid(path, codes={"room": 77, "corridor": 77})
    with pytest.raises(ValueError, match="holds none of the grey values"):
        load_labeled_grid(path, codes={"room": 12})
    Image.fromarray(np.stack([img] * 3, axis=2)).save(path)
    with pytest.raises(ValueError, match=r"floor\.png.*mode 'RGB'"):
        load_labeled_grid(path)


def test_write_ros_map_makes_its_folder_and_round_trips(tmp_path):
    from sklearn_gvgplace.datasets import (
        make_office_building,
        read_ros_map,
        write_ros_map,
    )

    grid = make_office_building(scale=0.3, random_state=0).grid
    path = write_ros_map(grid, tmp_path / "new" / "deeper" / "floor.yaml")
    back = read_ros_map(path).grid
    np.testing.assert_array_equal(back.occupied, grid.occupied)
    (tmp_path / "afile").write_text("x")
    with pytest.raises(ValueError, match="is a file, not a folder"):
        write_ros_map(grid, tmp_path / "afile" / "floor.yaml")
