"""Defaults and names the command line shows (importable without numpy: ``impact CMD --help`` reads them).

The modules that use them re-export them (:mod:`impact.points`, :mod:`impact.analysis.maps`,
:mod:`impact.analysis.compare_methods`); tests/test_startup_imports.py holds the help
free of every numerical stage.
"""
from __future__ import annotations

#: points along the long axis of a centreline prediction (rim to rim)
DEFAULT_CENTERLINE_POINTS = 41
#: grid step of a face map [m]
DEFAULT_MAP_STEP_M = 0.0025
#: quantity (Kawazoe's symbol) -> "above" (power: bigger is better) or "below" (smaller is better)
SENSE = {"V_B": "above", "e": "above", "e_r": "above", "twist": "below", "vibration": "below"}
MAP_QUANTITIES = tuple(SENSE)
#: grid step of the comparison of the two methods across the face [m]
DEFAULT_METHODS_GRID_STEP_M = 0.01
#: grid step of the explorer's face maps [m]: twice the map's, so that four rackets at three ball speeds stay small
DEFAULT_EXPLORE_STEP_M = 0.005
#: most ball speeds the explorer precomputes (each adds its maps to the page)
MAX_SPEEDS = 6
