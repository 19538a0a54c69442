"""Importing the package costs no torch; the public names load on first use."""

import subprocess
import sys

import pytest

import sklearn_gvgplace

TORCH_FREE = [
    "sklearn_gvgplace",
    "sklearn_gvgplace.datasets",
    "sklearn_gvgplace.gvg",
    "sklearn_gvgplace.raycast",
    "sklearn_gvgplace.multilayer",
    "sklearn_gvgplace.baselines",
    "sklearn_gvgplace.fusion",
    "sklearn_gvgplace.metrics",
    "sklearn_gvgplace.model_selection",
    "sklearn_gvgplace.plotting",
    "sklearn_gvgplace.experiments",
    "sklearn_gvgplace.pretrained",
    "sklearn_gvgplace.utils",
    "sklearn_gvgplace._cli",
]


def _modules_after(code):
    out = subprocess.run(
        [sys.executable, "-c", f"{code}\nimport sys\nprint(' '.join(sys.modules))"],
        capture_output=True,
        text=True,
        check=True,
    )
    return set(out.stdout.split())


def test_modules_import_without_torch():
    # One interpreter for all of them: each fresh one costs seconds.
    loaded = _modules_after("\n".join(f"import {m}" for m in TORCH_FREE))
    assert set(TORCH_FREE) <= loaded
    assert "torch" not in loaded


def test_top_level_import_loads_no_submodule():
    loaded = _modules_after("import sklearn_gvgplace")
    assert not {m for m in loaded if m.startswith("sklearn_gvgplace.")}


def test_every_public_name_resolves_and_is_listed():
    names = set(sklearn_gvgplace.__all__) - {"__version__"}
    assert names == set(sklearn_gvgplace._LAZY)
    for name in sorted(names):
        assert getattr(sklearn_gvgplace, name) is not None
    assert names <= set(dir(sklearn_gvgplace))
    with pytest.raises(AttributeError, match="has no attribute 'nope'"):
        sklearn_gvgplace.nope  # noqa: B018


def test_torch_loads_with_the_network():
    loaded = _modules_after(
        "from sklearn_gvgplace import GraphRegularizedSAEClassifier"
    )
    assert "torch" in loaded
