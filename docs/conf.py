"""Sphinx configuration of flotsim's documentation site.

Build it with ``sphinx-build -W -b html docs docs/_build/html`` (warnings are errors) after
``pip install -e ".[docs]"``.  The case-file, output and validation references are generated
from the code at each build (``_ext/flotsim_docs.py``); the gallery scripts under
``examples/gallery/`` run during the build and give their pictures.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import flotsim  # noqa: E402

project = "flotsim"
author = "flotsim developers"
copyright = "2026, flotsim developers"
release = flotsim.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinx_copybutton",
    "sphinxarg.ext",
    "sphinx_gallery.gen_gallery",
    "flotsim_docs",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "**.ipynb_checkpoints", "validation/report/*.md",
                    "gallery/*.md5", "gallery/*.py", "gallery/*.ipynb", "gallery/*.zip",
                    "sg_execution_times.rst"]
root_doc = "index"

myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
#: sphinx-argparse's domain cannot resolve MyST's "any" cross-references; MyST says so once
#: per link, about a domain no link here targets
suppress_warnings = ["myst.domains"]

autodoc_member_order = "bysource"
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

html_theme = "pydata_sphinx_theme"
html_title = "flotsim"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}

#: the gallery runs at build time; the data examples read FLOTSIM_DATA (or ../shared/data)
#: and say so when it is absent
_data = Path(os.environ.get("FLOTSIM_DATA", HERE.parent.parent / "shared" / "data"))
if _data.is_dir():
    os.environ.setdefault("FLOTSIM_DATA", str(_data))

sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples" / "gallery"),
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",
    "abort_on_example_error": True,
    "download_all_examples": False,
    "min_reported_time": 1,
    "within_subsection_order": "FileNameSortKey",
    "show_signature": False,
}
