"""Safe persistence: round trips, refusal of pickles, fuzzed and tampered files."""

import contextlib
import copy
import json
import os
import pickle
import warnings

import joblib
import numpy as np
import pytest
import safetensors.numpy
import scipy.sparse as sp
import torch
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sklearn.base import clone
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import Pipeline, make_pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler
from sklearn.svm import SVC

from sklearn_gvgplace import (
    ConfidenceTreeFuser,
    GraphRegularizedSAEClassifier,
    MultiLayerGVGTransformer,
    NodeTable,
    make_gvg_pipeline,
)
from sklearn_gvgplace.baselines import (
    LaserScanFeatures,
    make_adaboost_pipeline,
    make_spcogvg_pipeline,
    make_svm_pipeline,
)
from sklearn_gvgplace.datasets import make_buildings
from sklearn_gvgplace.persistence import load_model, read_metadata, save_model
from sklearn_gvgplace.persistence._container import (
    DIGEST_KEY,
    DOC_KEY,
    read_container,
    write_container,
)

FUZZ = settings(
    max_examples=80,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)

SMALL_SAE = dict(
    hidden_layer_sizes=(16, 4), pretrain_epochs=2, finetune_epochs=3, random_state=0
)


@pytest.fixture(autouse=True, scope="module")
def _one_thread():
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(previous)


@pytest.fixture(scope="module")
def buildings():
    X = NodeTable.from_graphs(make_buildings(2, scale=0.3, random_state=0))
    y = X.labels.copy()
    y[::3] = -1
    return X, y


@pytest.fixture(scope="module")
def scans():
    rng = np.random.RandomState(0)
    X = np.vstack([rng.uniform(1, 3, (30, 16)), rng.uniform(6, 9, (30, 16))])
    y = np.repeat([0, 1], 30)
    y[::4] = -1
    chain = sp.diags_array([np.ones(59), np.ones(59)], offsets=[1, -1])
    return X, y, chain


@pytest.fixture(scope="module")
def small_file(tmp_path_factory, scans):
    X, y, chain = scans
    clf = GraphRegularizedSAEClassifier(max_range=10.0, **SMALL_SAE).fit(
        X, y, graph=chain
    )
    path = tmp_path_factory.mktemp("small") / "sae.safetensors"
    save_model(clf, path, metadata={"rows": 60})
    return path, path.read_bytes(), clf


def _roundtrip(est, tmp_path, name="model.safetensors", **kwargs):
    path = tmp_path / name
    save_model(est, path, **kwargs)
    return load_model(path)


def _assert_same_predictions(a, b, X):
    np.testing.assert_array_equal(a.predict(X), b.predict(X))
    np.testing.assert_array_equal(a.predict_proba(X), b.predict_proba(X))


# ---------------------------------------------------------------------------
# round trips
# ---------------------------------------------------------------------------


def test_sae_roundtrip_identical(tmp_path, scans):
    X, y, chain = scans
    clf = GraphRegularizedSAEClassifier(max_range=10.0, **SMALL_SAE).fit(
        X, y, graph=chain
    )
    loaded = _roundtrip(clf, tmp_path)
    assert type(loaded) is GraphRegularizedSAEClassifier
    _assert_same_predictions(clf, loaded, X)
    np.testing.assert_array_equal(clf.transform(X), loaded.transform(X))
    np.testing.assert_array_equal(clf.transduction_, loaded.transduction_)
    assert loaded.history_ == clf.history_
    assert loaded.get_params() == clf.get_params()
    assert loaded.n_features_in_ == clf.n_features_in_
    assert loaded.get_feature_names_out().tolist() == (
        clf.get_feature_names_out().tolist()
    )
    assert loaded.net_.module_.output.weight.dtype == torch.float64
    assert list(loaded.net_.history) == list(clf.net_.history)
    # the rebuilt net trains again
    refit = loaded.fit(X, y, graph=chain)
    np.testing.assert_array_equal(refit.predict(X), clf.predict(X))


def test_sae_adam_minibatch_roundtrip(tmp_path, scans):
    X, y, _ = scans
    clf = GraphRegularizedSAEClassifier(
        max_range=10.0, optimizer="adam", batch_size=16, **SMALL_SAE
    ).fit(X, y)
    loaded = _roundtrip(clf, tmp_path)
    _assert_same_predictions(clf, loaded, X)
    gen = loaded.net_.iterator_train__generator
    assert isinstance(gen, torch.Generator)
    assert torch.equal(gen.get_state(), clf.net_.iterator_train__generator.get_state())


def test_fuser_sae_roundtrip(tmp_path, buildings):
    X, y = buildings
    layered = MultiLayerGVGTransformer(n_layers=2).fit_transform(X)
    fuser = ConfidenceTreeFuser(GraphRegularizedSAEClassifier(**SMALL_SAE))
    fuser.fit(layered, y)
    loaded = _roundtrip(fuser, tmp_path)
    _assert_same_predictions(fuser, loaded, layered)
    np.testing.assert_array_equal(
        fuser.predict_layer(layered, 1), loaded.predict_layer(layered, 1)
    )


@pytest.fixture(scope="module")
def gvg_pipeline(buildings):
    X, y = buildings
    pipe = make_gvg_pipeline(**SMALL_SAE)
    return pipe.fit(X, y)


def test_gvg_pipeline_roundtrip(tmp_path, buildings, gvg_pipeline):
    X, _ = buildings
    loaded = _roundtrip(gvg_pipeline, tmp_path, metadata={"maps": 2})
    _assert_same_predictions(gvg_pipeline, loaded, X)
    fuse = loaded.named_steps["fuse"]
    assert len(fuse.estimators_) == 3
    # Each layer's vote holds its two fitted networks (ranges, hand).
    members = [m for vote in fuse.estimators_ for m in vote.estimators_]
    assert len(members) == 6
    assert all(
        type(m) is GraphRegularizedSAEClassifier and hasattr(m, "net_") for m in members
    )
    assert [m.hand_features for m in members] == [False, True] * 3


@pytest.mark.parametrize(
    "make",
    [
        make_svm_pipeline,
        lambda: make_adaboost_pipeline(n_estimators=20, random_state=0),
        make_spcogvg_pipeline,
    ],
    ids=["svm", "adaboost", "spcogvg"],
)
def test_baseline_pipelines_roundtrip(tmp_path, buildings, make):
    X, y = buildings
    pipe = make().fit(X, y)
    loaded = _roundtrip(pipe, tmp_path)
    _assert_same_predictions(pipe, loaded, X)
    assert repr(loaded.get_params()) == repr(pipe.get_params())


def test_scaler_sae_pipeline_roundtrip(tmp_path, scans):
    X, y, _ = scans
    pipe = Pipeline(
        [
            # without centring: the SAE takes non-negative ranges
            ("scale", StandardScaler(with_mean=False)),
            ("sae", GraphRegularizedSAEClassifier(sort_beams=False, **SMALL_SAE)),
        ]
    )
    pipe.fit(X, y)
    loaded = _roundtrip(pipe, tmp_path)
    _assert_same_predictions(pipe, loaded, X)
    np.testing.assert_array_equal(pipe.transform(X), loaded.transform(X))


def test_logistic_regression_and_shared_objects(tmp_path, buildings):
    X, y = buildings
    pipe = make_svm_pipeline().fit(X, y)
    loaded = _roundtrip(pipe, tmp_path)
    lab = loaded.named_steps["fuse"].estimators_[0]
    # LabeledOnlyClassifier.classes_ is its estimator's classes_: still shared
    assert lab.classes_ is lab.estimator_.classes_
    feats = LaserScanFeatures().fit_transform(X.scans)
    lr = make_pipeline(StandardScaler(), LogisticRegression()).fit(feats, X.labels)
    _assert_same_predictions(lr, _roundtrip(lr, tmp_path, "lr.st"), feats)


@pytest.mark.parametrize(
    "est",
    [
        GraphRegularizedSAEClassifier(hidden_layer_sizes=(7, 3), lambda_graph=0.25),
        ConfidenceTreeFuser(GraphRegularizedSAEClassifier(), use_completeness=False),
        make_gvg_pipeline(n_layers=2, lambda_graph=0.5, random_state=3),
        make_svm_pipeline(C=3.0),
        make_adaboost_pipeline(n_estimators=7),
        make_spcogvg_pipeline(pairwise_weight=0.3),
        GraphRegularizedSAEClassifier(random_state=np.random.RandomState(4)),
        GraphRegularizedSAEClassifier(device=torch.device("cpu")),
    ],
    ids=["sae", "fuser", "gvg", "svm", "adaboost", "spcogvg", "rng", "device"],
)
def test_unfitted_roundtrip(tmp_path, est):
    loaded = _roundtrip(est, tmp_path)
    assert type(loaded) is type(est)
    for key, value in est.get_params().items():
        if isinstance(value, np.random.RandomState):
            state = loaded.get_params()[key].get_state()
            assert all(np.array_equal(a, b) for a, b in zip(state, value.get_state()))
        if isinstance(value, (int, float, str, tuple, bool)) or value is None:
            other = loaded.get_params()[key]
            assert type(other) is type(value) and other == value, key
    assert loaded.get_params().keys() == est.get_params().keys()
    if not isinstance(est.get_params().get("random_state"), np.random.RandomState):
        assert repr(clone(loaded)) == repr(clone(est))


def test_values_roundtrip_exactly(tmp_path):
    meta = {
        "tuple": (1, 2.0, "a"),
        "f32": np.float32(1.5),
        "i64": np.int64(-3),
        "u8": np.uint8(7),
        "bool": np.bool_(True),
        "f16": np.float16(0.1),
        "complex": np.complex128(1 - 2j),
        "nan": float("nan"),
        "ninf": np.float64("-inf"),
        "fortran": np.asfortranarray(np.arange(6.0).reshape(2, 3)),
        "text": np.array(["a", "bc"]),
        "bytes": np.array([b"x", b"yz"]),
        "objects": np.array(["a", 1, None], dtype=object),
        "set": {1, 2},
        "frozenset": frozenset("ab"),
        "carr": np.array([1 + 2j]),
        "bigendian": np.arange(3, dtype=">i4"),
        1: "int key",
        (1, "a"): [],
        "csr": sp.csr_matrix(np.eye(3)),
        "coo": sp.coo_array(np.eye(2)),
        "dtype": np.dtype("float32"),
        "class": np.float64,
        "zero_d": np.array(5.0),
        "empty": np.zeros((0, 4), np.int32),
        "struct": np.zeros(2, dtype=[("a", "<i4"), ("b", "<f8")]),
        "npstr": np.str_("hi"),
        "torch": torch.arange(4, dtype=torch.float32),
    }
    path = tmp_path / "values.st"
    save_model(LogisticRegression(), path, metadata=meta)
    back = read_metadata(path)["metadata"]
    assert set(back) == set(meta)
    for key, value in meta.items():
        other = back[key]
        assert type(other) is type(value), key
        if isinstance(value, np.ndarray):
            assert other.dtype == value.dtype and other.shape == value.shape, key
            assert other.flags.f_contiguous == value.flags.f_contiguous, key
            assert list(other.ravel()) == list(value.ravel()) or key == "nan", key
        elif sp.issparse(value):
            assert (value != other).nnz == 0
        elif isinstance(value, torch.Tensor):
            assert torch.equal(value, other)
        elif key != "nan":
            assert other == value, key
    assert np.isnan(back["nan"])


def test_read_metadata(tmp_path, gvg_pipeline):
    path = tmp_path / "m.st"
    save_model(gvg_pipeline, path, metadata={"buildings": 2, "scale": 0.3})
    info = read_metadata(path)
    assert info["metadata"] == {"buildings": 2, "scale": 0.3}
    assert info["format_version"] == "1.0"
    assert info["estimator_class"] == "sklearn.pipeline.Pipeline"
    assert {"numpy", "torch", "scikit-learn"} <= set(info["libraries"])


def test_saved_size_of_small_pipeline(tmp_path, buildings, gvg_pipeline):
    path = tmp_path / "gvg.st"
    save_model(gvg_pipeline, path)
    doc, tensors = read_container(path.read_bytes())
    payload = sum(t.nbytes for t in tensors.values())
    size = path.stat().st_size
    # the weights in float64 plus a small description
    assert payload <= size <= payload + 100_000
    assert size < 3_000_000
    X, y = buildings
    svm = tmp_path / "svm.st"
    save_model(make_svm_pipeline().fit(X, y), svm)
    assert svm.stat().st_size < 200_000


def _copied_in_a_worker(model):
    return joblib.Parallel(n_jobs=2)(joblib.delayed(copy.copy)(model) for _ in [0])[0]


@pytest.mark.parametrize(
    "copy_model",
    [lambda m: pickle.loads(pickle.dumps(m)), copy.deepcopy, _copied_in_a_worker],
    ids=["pickle", "deepcopy", "joblib-worker"],
)
def test_a_copy_saves_the_same_bytes(tmp_path, buildings, gvg_pipeline, copy_model):
    # skorch pickles a fitted net's ``module`` apart from its ``module_``: a
    # copy that kept them apart would store every weight twice, and one whose
    # attributes came back in another order would write another file.
    X, _ = buildings
    original, copied = tmp_path / "original.st", tmp_path / "copy.st"
    save_model(gvg_pipeline, original)
    twin = copy_model(gvg_pipeline)
    save_model(twin, copied)
    assert copied.read_bytes() == original.read_bytes()
    _assert_same_predictions(gvg_pipeline, twin, X)
    nets = [
        m.net_
        for vote in twin.named_steps["fuse"].estimators_
        for m in vote.estimators_
    ]
    assert all(net.module is net.module_ for net in nets)


# ---------------------------------------------------------------------------
# what cannot be saved: TypeError naming the attribute
# ---------------------------------------------------------------------------


def test_save_refuses_function_transformer(tmp_path):
    pipe = Pipeline([("log", FunctionTransformer(np.log1p)), ("svm", SVC())])
    with pytest.raises(TypeError, match=r"'log'.*FunctionTransformer.*allowlist"):
        save_model(pipe, tmp_path / "x.st")
    assert not (tmp_path / "x.st").exists()


def test_save_refuses_callables(tmp_path):
    pipe = Pipeline([("scale", StandardScaler()), ("svm", SVC(kernel=lambda a, b: a))])
    with pytest.raises(TypeError, match=r"'svm\.kernel'.*callables"):
        save_model(pipe, tmp_path / "x.st")


def test_save_names_the_offending_attribute(tmp_path, gvg_pipeline):
    est = gvg_pipeline.named_steps["fuse"].estimators_[2].estimators_[1]
    where = r"'fuse\.estimators_\[2\]\.estimators_\[1\]"
    est.net_.extra_ = object()
    try:
        with pytest.raises(TypeError, match=where + r"\.net_\.extra_'"):
            save_model(gvg_pipeline, tmp_path / "x.st")
    finally:
        del est.net_.extra_
    est.note_ = object()
    try:
        with pytest.raises(TypeError, match=where + r"\.note_'"):
            save_model(gvg_pipeline, tmp_path / "x.st")
    finally:
        del est.note_


def test_save_refuses_modules_with_hooks(tmp_path, small_file):
    clf = small_file[2]
    handle = clf.net_.module_.register_forward_hook(lambda *a: None)
    try:
        with pytest.raises(TypeError, match=r"'net_\.module'.*hooks"):
            save_model(clf, tmp_path / "x.st")
    finally:
        handle.remove()


# ---------------------------------------------------------------------------
# foreign files: always ValueError, pickles refused and never run
# ---------------------------------------------------------------------------


class _Trap:
    """Unpickling this creates a file: the proof that a pickle was loaded."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (open, (str(self.marker), "w"))


@pytest.mark.parametrize("compress", [0, 3])
def test_joblib_file_is_refused(tmp_path, compress):
    marker = tmp_path / "pwned"
    path = tmp_path / "model.joblib"
    joblib.dump({"model": _Trap(marker)}, path, compress=compress)
    with pytest.raises(ValueError, match="[Pp]ickles are refused") as info:
        load_model(path)
    assert "model.joblib" in str(info.value)
    assert not marker.exists()


@pytest.mark.parametrize("protocol", [2, 3, 4, 5])
def test_pickle_is_refused(tmp_path, protocol):
    marker = tmp_path / "pwned"
    path = tmp_path / "model.pkl"
    path.write_bytes(pickle.dumps(_Trap(marker), protocol=protocol))
    with pytest.raises(ValueError, match=f"pickle \\(protocol {protocol}\\)"):
        load_model(path)
    assert not marker.exists()


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "empty"),
        (b"\x89PNG\r\n\x1a\n" + bytes(100), "PNG"),
        (b"PK\x03\x04" + bytes(100), "zip"),
        (b"\x93NUMPY" + bytes(100), "npy"),
        (b"hello world, not a model", "truncated or not a model file"),
        (b"\x00" * 7, "truncated"),
        (b"(lp0\nI1\na.", "not a model file"),
    ],
    ids=["empty", "png", "zip", "npy", "text", "short", "pickle0"],
)
def test_foreign_files(tmp_path, content, message):
    path = tmp_path / "foreign"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=message):
        load_model(path)


@pytest.mark.parametrize(
    ("low_bytes", "looks_like"), [(0x0380, "pickle 3"), (0x9C78, "zlib")]
)
def test_a_header_length_that_looks_like_magic_bytes_still_loads(
    tmp_path, small_file, scans, low_bytes, looks_like
):
    # A container opens with its header's length (8 bytes, little endian):
    # some lengths begin with a pickle's or zlib's magic bytes. Pad the
    # metadata until the length is one of them; the model must still load.
    _, data, clf = small_file
    path = tmp_path / "padded.safetensors"
    n0 = int.from_bytes(data[:8], "little")
    delta = (low_bytes - n0) % 65536
    for pad in range(max(delta - 16, 0), delta + 16):
        save_model(clf, path, metadata={"rows": 60, "pad": "a" * pad})
        head = path.read_bytes()[:8]
        if int.from_bytes(head, "little") % 65536 == low_bytes:
            break
    else:
        pytest.fail(f"no padding gives a header length like {looks_like}")
    assert head[:2] == low_bytes.to_bytes(2, "little")
    _assert_same_predictions(clf, load_model(path), scans[0])


def test_safetensors_of_another_tool(tmp_path):
    path = tmp_path / "weights.safetensors"
    safetensors.numpy.save_file({"w": np.ones(3)}, path, metadata={"a": "b"})
    with pytest.raises(ValueError, match="not a sklearn-gvgplace model"):
        load_model(path)


def test_missing_file_is_an_oserror(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_model(tmp_path / "nothing.st")


def _load_fails_cleanly(path):
    try:
        load_model(path)
    except ValueError as exc:
        assert str(path) in str(exc)
    else:  # pragma: no cover - the assertion message is the failure
        raise AssertionError("a damaged file loaded")


@FUZZ
@given(cut=st.floats(0, 1, exclude_max=True))
def test_truncated_anywhere(tmp_path, small_file, cut):
    data = small_file[1]
    path = tmp_path / "cut.st"
    path.write_bytes(data[: int(cut * len(data))])
    _load_fails_cleanly(path)


@FUZZ
@given(
    flips=st.lists(
        st.tuples(st.floats(0, 1, exclude_max=True), st.integers(1, 255)),
        min_size=1,
        max_size=4,
    )
)
def test_flipped_bytes_anywhere(tmp_path, small_file, flips):
    data = bytearray(small_file[1])
    for where, xor in flips:
        data[int(where * len(data))] ^= xor
    if bytes(data) == small_file[1]:
        return
    path = tmp_path / "flip.st"
    path.write_bytes(bytes(data))
    _load_fails_cleanly(path)


@FUZZ
@given(flip=st.integers(0, 2**16))
def test_flipped_byte_in_header(tmp_path, small_file, flip):
    data = bytearray(small_file[1])
    n = int.from_bytes(data[:8], "little")
    data[8 + flip % n] ^= 1 + flip % 255
    path = tmp_path / "flip.st"
    path.write_bytes(bytes(data))
    _load_fails_cleanly(path)


# ---------------------------------------------------------------------------
# tampered descriptions (with a valid checksum): always ValueError
# ---------------------------------------------------------------------------


def _tampered(tmp_path, data, mutate, name="tampered.st"):
    doc, tensors = read_container(data)
    tensors = dict(tensors)
    mutate(doc, tensors)
    path = tmp_path / name
    write_container(path, doc, tensors)
    return path


def _nodes(value):
    """Every JSON object of a description, depth first."""
    if isinstance(value, dict):
        yield value
        for v in value.values():
            yield from _nodes(v)
    elif isinstance(value, list):
        for v in value:
            yield from _nodes(v)


def _first(doc, tag, **match):
    for node in _nodes(doc):
        if node.get("$") == tag and all(node.get(k) == v for k, v in match.items()):
            return node
    raise LookupError(tag)


@pytest.mark.parametrize(
    ("version", "message"),
    [("2.0", "newer"), ("17.3", "newer"), ("0.9", "not supported"), ("1", "invalid")],
)
def test_format_version(tmp_path, small_file, version, message):
    path = _tampered(
        tmp_path, small_file[1], lambda d, t: d.update(format_version=version)
    )
    with pytest.raises(ValueError, match=message):
        load_model(path)


def test_newer_minor_version_loads(tmp_path, small_file):
    path = _tampered(
        tmp_path, small_file[1], lambda d, t: d.update(format_version="1.7")
    )
    load_model(path)


def _set_shape(doc, tensors):
    node = _first(doc, "ndarray", encoding="native")
    node["shape"] = [*node["shape"], 1]


def _set_dtype(doc, tensors):
    node = _first(doc, "ndarray", encoding="native")
    node["dtype"] = "<f4" if node["dtype"] != "<f4" else "<f8"


def _drop_tensor(doc, tensors):
    del tensors[_first(doc, "ndarray")["tensor"]]


def _extra_tensor(doc, tensors):
    tensors["t999"] = np.zeros(3)


def _swap_tensor(doc, tensors):
    key = _first(doc, "ndarray")["tensor"]
    tensors[key] = tensors[key].astype(np.float32)


def _class(name):
    def mutate(doc, tensors):
        _first(doc, "estimator")["class"] = name

    return mutate


def _class_ref(name):
    def mutate(doc, tensors):
        _first(doc, "class")["name"] = name

    return mutate


def _module_class(name):
    def mutate(doc, tensors):
        _first(doc, "torch_module")["class"] = name

    return mutate


def _wrong_kind(doc, tensors):
    # a torch module class in an estimator node
    _first(doc, "estimator")["class"] = "torch.nn.Linear"


def _bad_linear(doc, tensors):
    node = _first(doc, "torch_module", **{"class": "torch.nn.Linear"})
    node["attrs"]["in_features"] += 1


def _undefined_ref(doc, tensors):
    doc["estimator"]["state"]["classes_"] = {"$": "ref", "id": 10**6}


def _unknown_tag(doc, tensors):
    doc["estimator"]["state"]["classes_"] = {"$": "pickle", "data": "gASV"}


def _dunder(doc, tensors):
    doc["estimator"]["state"]["__class__"] = None


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (_set_shape, "shape"),
        (_set_dtype, "dtype"),
        (_drop_tensor, "missing"),
        (_extra_tensor, "not part of the model"),
        (_swap_tensor, "dtype"),
        (_class("os.system"), "allowlist"),
        (_class("builtins.eval"), "allowlist"),
        (_class("subprocess.Popen"), "allowlist"),
        (_class("sklearn_gvgplace.__main__.main"), "allowlist"),
        (_class("sklearn.preprocessing.FunctionTransformer"), "allowlist"),
        (_class_ref("builtins.eval"), "allowlist"),
        (_class_ref("os.system"), "allowlist"),
        (_module_class("builtins.exec"), "allowlist"),
        (_wrong_kind, "cannot be stored"),
        (_bad_linear, "Linear"),
        (_undefined_ref, "undefined"),
        (_unknown_tag, "unknown node type"),
        (_dunder, "invalid"),
    ],
)
def test_tampered_description(tmp_path, small_file, mutate, message):
    path = _tampered(tmp_path, small_file[1], mutate)
    with pytest.raises(ValueError, match=message) as info:
        load_model(path)
    assert str(path) in str(info.value)


def test_tampered_checksum(tmp_path, small_file):
    doc, tensors = read_container(small_file[1])
    text = json.dumps(doc)
    path = tmp_path / "x.st"
    safetensors.numpy.save_file(
        dict(tensors), path, metadata={DOC_KEY: text, DIGEST_KEY: "0" * 64}
    )
    with pytest.raises(ValueError, match="checksum"):
        load_model(path)


def test_tampered_tree(tmp_path, buildings):
    X, y = buildings
    pipe = make_adaboost_pipeline(n_estimators=3, random_state=0).fit(X, y)
    path = tmp_path / "ada.st"
    save_model(pipe, path)

    def loop(doc, tensors):
        node = _first(doc, "sklearn_tree")["state"]["nodes"]
        raw = tensors[node["tensor"]]
        nodes = np.frombuffer(raw.tobytes(), dtype=np.dtype(_nodes_dtype(node)))
        nodes = nodes.copy()
        nodes["left_child"][0] = 0  # a cycle
        tensors[node["tensor"]] = np.frombuffer(nodes.tobytes(), dtype=np.uint8)

    with pytest.raises(ValueError, match="tree node links"):
        load_model(_tampered(tmp_path, path.read_bytes(), loop))


def _nodes_dtype(node):
    d = node["dtype"]
    return {k: d[k] for k in ("names", "formats", "offsets", "itemsize")}


def test_tampered_svm(tmp_path, buildings):
    X, y = buildings
    path = tmp_path / "svm.st"
    save_model(make_svm_pipeline().fit(X, y), path)

    def shrink(doc, tensors):
        svc = _first(doc, "estimator", **{"class": "sklearn.svm.SVC"})
        while "support_vectors_" not in svc["state"]:
            svc = next(
                n
                for n in _nodes(doc)
                if n.get("class") == "sklearn.svm.SVC"
                and "support_vectors_" in n.get("state", {})
            )
        node = svc["state"]["_n_support"]
        tensors[node["tensor"]] = tensors[node["tensor"]] + 1

    with pytest.raises(ValueError, match="SVM"):
        load_model(_tampered(tmp_path, path.read_bytes(), shrink))


_json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(2**70), 2**70)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.sampled_from(["", "t0", "t1", "<f8", "C", "F", "native", "bytes", "nan"])
    | st.sampled_from(
        [
            "builtins.eval",
            "os.system",
            "sklearn.pipeline.Pipeline",
            "torch.nn.Linear",
            "sklearn_gvgplace.neural_network._modules.SAENet",
        ]
    ),
    lambda children: (
        st.lists(children, max_size=4)
        | st.dictionaries(
            st.sampled_from(
                ["$", "id", "class", "state", "params", "items", "v", "shape", "tensor"]
                + ["dtype", "array", "attrs", "name", "encoding", "order"]
            ),
            children,
            max_size=5,
        )
        | st.builds(
            lambda tag, rest: {"$": tag, **rest},
            st.sampled_from(
                ["estimator", "object", "ndarray", "tuple", "dict", "ref", "class"]
                + ["torch_module", "skorch_net", "sklearn_tree", "tensor", "parameter"]
                + ["npscalar", "sparse", "random_state", "ndarray_object", "float"]
            ),
            st.dictionaries(st.sampled_from(["id", "class", "items", "v"]), children),
        )
    ),
    max_leaves=12,
)


@FUZZ
@given(where=st.integers(0, 10**6), value=_json_values)
def test_fuzzed_description_never_crashes(tmp_path, small_file, where, value):
    """Any subtree replaced by any JSON: a model or a ValueError, nothing else."""

    def mutate(doc, tensors):
        slots = []
        for node in _nodes(doc):
            slots.extend((node, k) for k in node)
        container, key = slots[where % len(slots)]
        container[key] = value

    path = _tampered(tmp_path, small_file[1], mutate)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with contextlib.suppress(ValueError):
            load_model(path)


def test_no_pickle_anywhere_in_the_loader():
    import sklearn_gvgplace.persistence as persistence

    folder = os.path.dirname(persistence.__file__)
    for name in os.listdir(folder):
        if name.endswith(".py"):
            with open(os.path.join(folder, name)) as f:
                source = f.read()
            for word in (
                "pickle.load",
                "joblib.load",
                "torch.load",
                "__import__",
                "eval(",
                "exec(",
            ):
                assert word not in source, (name, word)
