"""Sphinx configuration of the modalid + impact documentation (``make docs``)."""
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))
sys.path.insert(0, str(HERE.parent))
os.environ.setdefault("MPLBACKEND", "Agg")

from modalid import __version__  # noqa: E402

project = "modalid + impact"
author = "the modalid + impact developers"
copyright = "the modalid + impact developers"
version = release = __version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "cliref",
    "settingsref",
    "plaindoc",
]
templates_path = ["_templates"]
exclude_patterns = ["_build", "api/_generated_stamp"]
root_doc = "index"
default_role = "code"
nitpicky = False

autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"members": True, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks = set()

math_number_all = False
math_eqref_format = "({number})"

html_theme = "alabaster"
html_static_path = []
html_title = f"modalid + impact {release}"
html_theme_options = {"page_width": "1100px", "sidebar_width": "240px"}
