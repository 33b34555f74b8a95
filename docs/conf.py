"""Sphinx configuration of the robustctl documentation (``make docs``)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))  # robustctl from this checkout (robustctl_plants: the install)
sys.path.insert(0, str(DOCS / "_ext"))
os.environ.setdefault("MPLBACKEND", "Agg")

import gallery_scraper  # noqa: E402

import robustctl  # noqa: E402

project = "robustctl"
author = "the robustctl authors"
copyright = "the robustctl authors, BSD-3-Clause"
release = robustctl.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "gallery/*.ipynb", "gallery/*.py", "gallery/*.zip",
                    "gallery/*.md5", "gallery/*.json"]
myst_heading_anchors = 3

autosummary_generate = True
autodoc_default_options = {"members": True, "inherited-members": False}
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

intersphinx_mapping = {}  # no network at build time

html_theme = "furo"
html_title = f"robustctl {release}"
html_static_path: list[str] = []

# The gallery is the design scripts of reports/; `make docs` runs them in quick mode (the
# full report is `make report`), the docs test builds with plot_gallery=False.
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "reports"),
    "gallery_dirs": "gallery",
    "filename_pattern": r".*\.py$",
    "ignore_pattern": r"__init__\.py",
    "reset_argv": "gallery_scraper.script_argv",
    "image_scrapers": ("matplotlib", "gallery_scraper.report_figures"),
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "plot_gallery": "True",
}


def setup(app):
    # sphinx-gallery runs the scripts in its builder-inited handler (priority 500)
    app.connect("builder-inited", gallery_scraper.swallow_exit_zero, priority=400)
    app.connect("builder-inited", gallery_scraper.restore_exit, priority=600)
    app.connect("source-read", gallery_scraper.plain_docstring_as_rst)
