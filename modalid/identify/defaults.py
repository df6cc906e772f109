"""Defaults of the identification that the command line shows (importable without numpy or scipy).

``modalid fit --help`` prints them, so they live here, below :mod:`modalid.identify.pipeline`
(which re-exports them): the help imports no numerical stage (tests/test_startup_imports.py).
"""
from __future__ import annotations

from modalid.settings.fit import DEFAULT_EDGE_MARGIN, DEFAULT_MAX_ORDER  # noqa: F401  (declared with the fit settings)
