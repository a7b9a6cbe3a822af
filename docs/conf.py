"""Sphinx configuration of the sea-impedance reference site (``make docs``).

The API pages are written at build time from the package's public modules
(``_ext/api_pages.py``), the front page's data-flow diagram is drawn at build time
(``_ext/dataflow.py``), and sphinx-gallery runs every script of ``examples/gallery``.
No network: no intersphinx, no remote images.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

from sea_impedance.version import __version__  # noqa: E402

project = "sea-impedance"
author = "the sea-impedance authors"
copyright = "2026, the sea-impedance authors"  # noqa: A001 - Sphinx's name
release = __version__
version = __version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "api_pages",
    "dataflow",
]

exclude_patterns = ["_build", "figures", "**.ipynb_checkpoints", "auto_examples/*.py",
                    "auto_examples/*.ipynb", "auto_examples/*.zip", "auto_examples/*.json"]
templates_path: list[str] = []
default_role = "py:obj"
nitpicky = False

# autodoc + numpydoc: the docstrings are numpydoc; the class members come from autodoc
# (numpydoc's own member tables would list each of them twice).
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_default_options = {"show-inheritance": False}
autosummary_generate = False
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_attributes_as_param_list = True
numpydoc_xref_param_type = False

# The gallery: every examples/gallery/plot_*.py runs; an error fails the build.
sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples" / "gallery"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "within_subsection_order": "gallery_order.WorkflowOrder",
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "download_all_examples": False,
    "remove_config_comments": True,
    "show_memory": False,
    "capture_repr": ("_repr_html_",),
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
}

html_theme = "pydata_sphinx_theme"
html_title = f"sea-impedance {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
    "secondary_sidebar_items": ["page-toc"],
}
html_static_path: list[str] = []
html_show_sourcelink = False
