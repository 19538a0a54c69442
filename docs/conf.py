"""Sphinx configuration of the sklearn-gvgplace documentation.

Build (offline, warnings are errors)::

    python -m sphinx -W --keep-going -b html docs docs/_build/html
"""

import os
import re
import shutil
import sys
import warnings
from datetime import date

import matplotlib

# The gallery and any plot in a docstring render off screen.
matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.abspath(os.path.join(HERE, "..")))
sys.path.insert(0, HERE)  # for _gallery_utils

from _api_generator import write_api_rst  # noqa: E402

import sklearn_gvgplace  # noqa: E402

# The API page lists every public name; regenerate it from the __all__ lists.
# Stub pages of names that no longer exist (or moved) must not linger: start
# from an empty folder, autosummary rewrites every stub in a second.
shutil.rmtree(os.path.join(HERE, "modules", "generated"), ignore_errors=True)
write_api_rst(os.path.join(HERE, "api.rst"))


def _read(path):
    with open(path) as fh:
        return fh.read()


def _write_cli_help():
    """``gvgplace <command> --help`` of every subcommand, for cli.rst to include.

    Calls the console script's entry point in-process, with a fixed terminal
    width so that the text does not depend on who builds.
    """
    import contextlib
    import io

    from sklearn_gvgplace._cli import main

    out_dir = os.path.join(HERE, "cli_help")
    os.makedirs(out_dir, exist_ok=True)
    columns = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "88"
    try:
        for command in ("", "demo", "experiment", "benchmark", "classify", "building"):
            buffer = io.StringIO()
            with contextlib.redirect_stdout(buffer), contextlib.suppress(SystemExit):
                main([*command.split(), "--help"])
            path = os.path.join(out_dir, f"{command or 'gvgplace'}.txt")
            text = buffer.getvalue()
            if not text.strip():
                raise RuntimeError(f"gvgplace {command} --help printed nothing")
            if not os.path.exists(path) or _read(path) != text:
                with open(path, "w") as fh:
                    fh.write(text)
    finally:
        if columns is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = columns


_write_cli_help()

# -- Project ------------------------------------------------------------------
project = "sklearn-gvgplace"
author = "sklearn-gvgplace developers"
copyright = f"{date.today().year}, {author}"
release = sklearn_gvgplace.__version__
version = ".".join(release.split(".")[:2])

# -- General ------------------------------------------------------------------
extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]

templates_path = ["_templates"]
exclude_patterns = ["_build", "**.ipynb_checkpoints", "Thumbs.db", ".DS_Store"]
source_suffix = {".rst": "restructuredtext"}
root_doc = "index"
default_role = "literal"
nitpicky = False
pygments_style = "sphinx"

# -- autodoc / autosummary / numpydoc -----------------------------------------
autosummary_generate = True
autosummary_imported_members = True
autodoc_default_options = {"members": True, "inherited-members": False}
autodoc_typehints = "none"
autoclass_content = "class"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_attributes_as_param_list = True
numpydoc_xref_param_type = False

# scikit-learn's generated ``set_<method>_request`` methods document metadata
# routing with references into scikit-learn's own documentation; they are
# the same on every estimator, so they are left out of the API pages.
_REQUEST_METHOD = re.compile(r"^set_\w+_request$")


def _skip_member(app, what, name, obj, skip, options):
    if _REQUEST_METHOD.match(name):
        return True
    return None


def _attribute_doc(name, obj):
    """The ``#:`` doc comment of a module-level constant, wherever it is defined.

    Constants re-exported by a package have their comment in the private
    module that defines them, where autodoc does not look.
    """
    from sphinx.pycode import ModuleAnalyzer

    for modname, module in list(sys.modules.items()):
        if not modname.startswith("sklearn_gvgplace") or module is None:
            continue
        if getattr(module, name, None) is not obj:
            continue
        try:
            docs = ModuleAnalyzer.for_module(modname).find_attr_docs()
        except Exception:  # a module without source
            continue
        if ("", name) in docs:
            return list(docs[("", name)])
    return []


def _data_docstring(app, what, name, obj, options, lines):
    # A constant without a doc comment would show the docstring of its type
    # ("dict() -> new empty dictionary"); use its ``#:`` comment, or nothing.
    if what != "data":
        return
    text = [line.strip() for line in lines if line.strip()]
    type_doc = [
        line.strip() for line in (type(obj).__doc__ or "").splitlines() if line.strip()
    ]
    if not text or text == type_doc[: len(text)]:
        lines[:] = _attribute_doc(name.rsplit(".", 1)[-1], obj)


def setup(app):
    app.connect("autodoc-skip-member", _skip_member)
    # Before numpydoc (priority 500) reformats the docstring.
    app.connect("autodoc-process-docstring", _data_docstring, priority=100)


# No intersphinx: the build must pass without network access.

# -- MathJax ------------------------------------------------------------------
# MathJax is loaded by the reader's browser; nothing is fetched at build time.

# -- sphinx-gallery -----------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "ignore_pattern": r"__init__\.py",
    "doc_module": ("sklearn_gvgplace",),
    "backreferences_dir": os.path.join("gen_modules", "backreferences"),
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "plot_gallery": "True",
    "abort_on_example_error": False,
    "only_warn_on_example_error": False,
    "show_memory": False,
    # Each example must run in seconds: an alarm fails any example that runs
    # longer than _gallery_utils.EXAMPLE_TIME_LIMIT (60 s).
    "reset_modules": ("_gallery_utils.reset_with_time_limit",),
    "reset_modules_order": "both",
}

# Examples must not pop windows or print matplotlib's Agg warning.
warnings.filterwarnings(
    "ignore",
    category=UserWarning,
    message="Matplotlib is currently using agg",
)

# -- HTML ---------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"sklearn-gvgplace {release}"
html_static_path = ["_static"]
html_css_files = ["custom.css"]
html_theme_options = {
    "navbar_end": ["navbar-icon-links"],
    "show_toc_level": 2,
    "navigation_with_keys": False,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_sidebars = {"index": [], "install": [], "quickstart": []}
html_show_sourcelink = False
html_copy_source = False
