"""The gvgplace command line: demo, classify, building; safe output writing."""

import json
from pathlib import Path

import joblib
import pytest
from PIL import Image

from sklearn_gvgplace import NodeTable, datasets, make_paper_pipeline, save_model
from sklearn_gvgplace._cli import main
from sklearn_gvgplace.datasets import make_office_building


def test_building_writes_a_png(tmp_path, capsys):
    out = tmp_path / "b.png"
    assert main(["building", "--scale", "0.3", "--out", str(out)]) == 0
    assert Image.open(out).format == "PNG"
    assert "GVG nodes" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="exists"):
        main(["building", "--scale", "0.3", "--out", str(out)])


@pytest.mark.slow
def test_demo_quick_end_to_end(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--quick", "--quiet", "--out", str(out)]) == 0
    tables = capsys.readouterr().out
    assert "Multi-layer results trained on" in tables and "SPCoGVG" in tables
    record = json.loads((out / "results.json").read_text())
    assert record["parameters"]["quick"] is True
    assert {"versions", "wall_time_s", "runs", "layer_sizes"} <= set(record)
    # Which CPU: the same seeds train other networks on another one.
    assert record["versions"]["cpu"] and record["versions"]["torch_cpu_capability"]
    run = record["runs"][0]
    for key in ("L1 lambda=0", "L3 lambda=1", "fused lambda=1", "SVM", "AdaBoost"):
        assert 0 <= run["average"][key] <= 1
    names = {p.name for p in out.iterdir()}
    assert {
        "results.json",
        "results.md",
        "fig3_layers.png",
        "fig4_fused_scan.png",
    } <= names
    assert any(n.startswith("fig7_") for n in names)
    assert any(n.startswith("confusion_") for n in names)
    assert not [n for n in names if n.endswith(".tmp")]
    # An existing output folder is never overwritten silently.
    with pytest.raises(SystemExit, match="--force"):
        main(["demo", "--quick", "--quiet", "--out", str(out)])


def write_ros_map(folder, grid):
    """A ROS map_server YAML + PGM of an OccupancyGrid."""
    return datasets.write_ros_map(grid, folder / "map.yaml")


def test_classify_a_ros_map_with_a_saved_model(tmp_path, capsys):
    g = make_office_building(scale=0.3, random_state=1)
    yaml_path = write_ros_map(tmp_path, g.grid)
    X = NodeTable.from_graphs([make_office_building(scale=0.3, random_state=2)])
    model = make_paper_pipeline(
        n_layers=2,
        random_state=0,
        hidden_layer_sizes=(16, 8),
        pretrain_epochs=1,
        finetune_epochs=3,
    ).fit(X, X.labels)
    save_model(model, tmp_path / "model.safetensors")
    out = tmp_path / "out"
    args = ["classify", str(yaml_path), "--model", str(tmp_path / "model.safetensors")]
    assert main([*args, "--out", str(out), "--quiet"]) == 0
    lines = (out / "labels.csv").read_text().splitlines()
    assert lines[0] == "node,x,y,label,class,confidence"
    rows = [line.split(",") for line in lines[1:]]
    labels = {int(r[3]) for r in rows}
    assert labels <= {1, 2, 3} and len(lines) > 20
    assert all(1 / 3 <= float(r[5]) <= 1 for r in rows)
    assert Image.open(out / "labels.png").format == "PNG"
    import yaml

    places = yaml.safe_load((out / "places.yaml").read_text())
    assert places["frame_id"] == "map" and len(places["places"]) == len(rows)
    first = places["places"][0]
    assert first["label"] == int(rows[0][3]) and first["x"] == float(rows[0][1])
    # The graph's edges come along, in both directions.
    some = next(p for p in places["places"] if p["neighbors"])
    assert some["id"] in places["places"][some["neighbors"][0]]["neighbors"]


def test_classify_uses_the_pretrained_model_by_default(tmp_path, capsys):
    g = make_office_building("loop", scale=0.3, random_state=3)
    yaml_path = write_ros_map(tmp_path, g.grid)
    out = tmp_path / "out"
    assert main(["classify", str(yaml_path), "--out", str(out), "--quiet"]) == 0
    rows = [r.split(",") for r in (out / "labels.csv").read_text().splitlines()[1:]]
    assert len(rows) > 20 and {int(r[3]) for r in rows} <= {1, 2, 3}
    assert {p.name for p in out.iterdir()} == {
        "labels.csv",
        "labels.png",
        "places.yaml",
    }
    printed = capsys.readouterr().out
    assert "class" in printed and " s" in printed


def test_classify_refuses_a_pickled_model(tmp_path):
    g = make_office_building(scale=0.3, random_state=1)
    yaml_path = write_ros_map(tmp_path, g.grid)
    joblib.dump({"not": "a model"}, tmp_path / "model.joblib")
    args = ["classify", str(yaml_path), "--model", str(tmp_path / "model.joblib")]
    with pytest.raises(SystemExit, match="pickle"):
        main([*args, "--out", str(tmp_path / "out"), "--quiet"])


def test_classify_rejects_unknown_inputs(tmp_path):
    bogus = tmp_path / "map.txt"
    bogus.write_text("hello")
    with pytest.raises(SystemExit, match="neither a ROS map YAML"):
        main(["classify", str(bogus), "--out", str(tmp_path / "o"), "--quiet"])


DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


@pytest.mark.skipif(not (DATA / "cold").is_dir(), reason="no ../shared/data")
@pytest.mark.slow
def test_benchmark_writes_tables_with_trivial_baselines(tmp_path):
    out = tmp_path / "bench"
    args = ["benchmark", "--data-dir", str(DATA), "--protocols", "cold-sa-fr"]
    args += ["--estimators", "SVM", "--synthetic", "1", "--out", str(out), "--quiet"]
    assert main([*args, "--calibrate", "2"]) == 0
    record = json.loads((out / "results.json").read_text())
    rows = record["protocols"][0]["rows"]
    assert {r["map"] for r in rows} == {f"Freiburg/seq{i}" for i in (1, 2, 3)}
    for r in rows:
        assert 0 <= r["accuracy"] <= 1 and 0 < r["majority"] <= 1
    assert record["summary"]["cold-sa-fr"]["SVM"]["n_maps"] == 3
    # Calibrated on held-out training maps; the ECE is over the test nodes.
    assert record["parameters"]["calibrate"] == 2
    assert 0 <= record["calibration"]["SVM"]["ece"] <= 1
    assert record["calibration"]["SVM"]["n"] == sum(r["n"] for r in rows)
    text = (out / "results.md").read_text()
    assert "majority" in text and "stratified" in text
    assert "expected calibration error" in text
    assert Image.open(out / "worst-cold-sa-fr.png").format == "PNG"


@pytest.mark.skipif(not (DATA / "ipa").is_dir(), reason="no ../shared/data")
def test_benchmark_unlabel_real_trains_on_no_real_label(tmp_path, monkeypatch):
    from sklearn_gvgplace import experiments

    class Stop(Exception):
        pass

    seen = {}

    def run_protocols(estimators, protocols, maps, **kwargs):
        seen["folds"] = [f for p in protocols for f in p.folds]
        seen["n_jobs"] = kwargs["n_jobs"]
        raise Stop

    monkeypatch.setattr(experiments, "run_protocols", run_protocols)
    monkeypatch.setattr(experiments, "make_synthetic_training_set", lambda *a, **k: [])
    args = ["benchmark", "--data-dir", str(DATA), "--protocols", "ipa-lobo"]
    args += ["--estimators", "SVM", "--quiet", "--n-jobs", "1"]
    with pytest.raises(Stop):
        main([*args, "--out", str(tmp_path / "a")])
    assert all(f.train for f in seen["folds"]) and seen["n_jobs"] == 1
    with pytest.raises(Stop):
        main([*args, "--out", str(tmp_path / "b"), "--unlabel-real"])
    assert len(seen["folds"]) == 3
    for fold in seen["folds"]:
        assert fold.train == [] and len(fold.unlabelled) == 2

    # The draw ensemble takes its number of draws from the command line.
    def run_draws(estimators, protocols, maps, **kwargs):
        seen["draws"] = estimators["draws"]
        raise Stop

    monkeypatch.setattr(experiments, "run_protocols", run_draws)
    draws = ["benchmark", "--data-dir", str(DATA), "--protocols", "ipa-lobo"]
    draws += ["--estimators", "draws", "--quiet", "--n-draws", "5"]
    with pytest.raises(Stop):
        main([*draws, "--out", str(tmp_path / "c")])
    assert seen["draws"].n_draws == 5 and seen["draws"].random_state == 0
    with pytest.raises(SystemExit, match="--n-draws must be >= 1"):
        main([*draws[:-1], "0", "--out", str(tmp_path / "d")])


def test_experiment_trains_on_the_paper_maps(tmp_path, monkeypatch, capsys):
    from sklearn_gvgplace import experiments

    class Stop(Exception):
        pass

    class Graph:
        n_nodes = 3

        def __init__(self, path, **kwargs):
            self.name = Path(path).stem

    seen = []

    def run_paper_protocol(graphs, *, train_maps, **kwargs):
        seen.append(train_maps)
        raise Stop

    monkeypatch.setattr(datasets, "load_labeled_grid", Graph)
    monkeypatch.setattr(experiments, "run_paper_protocol", run_paper_protocol)
    data = tmp_path / "ipa"
    data.mkdir()
    for name in ("training_Fr52", "training_intel"):
        (data / f"{name}.png").write_bytes(b"")
    args = ["experiment", "--dataset", "labelled-grid", "--data-dir", str(data)]
    with pytest.raises(Stop):
        main([*args, "--out", str(tmp_path / "a"), "--quiet"])
    assert seen[-1] == [["training_intel"]]
    # Without the Intel map: the first map, and a message that says so.
    (data / "training_intel.png").unlink()
    with pytest.raises(Stop):
        main([*args, "--out", str(tmp_path / "b")])
    assert seen[-1] == [["training_Fr52"]]
    assert "Intel lab" in capsys.readouterr().err
