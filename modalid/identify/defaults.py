"""Defaults of the identification that the command line shows (importable without numpy or scipy).

``modalid fit --help`` prints them, so they live here, below :mod:`modalid.identify.pipeline`
(which re-exports them): the help imports no numerical stage (tests/test_startup_imports.py).
"""
from __future__ import annotations

#: highest model order in pole pairs (as sdypy-EMA's pol_order_high)
DEFAULT_MAX_ORDER = 100
#: fraction by which the pole fit widens the band each side (modes just outside are fitted, not reported)
DEFAULT_EDGE_MARGIN = 0.15
