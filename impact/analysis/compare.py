"""Comparison of rackets against a reference racket (the seed's Figs. 9-11).

For every racket: e_r, e and V_B along the centreline; the values at three
named locations; the sweet area in terms of V_B with the reference racket's V_B
at its own head centre as the threshold (Fig. 11); a summary table with the
ratio of every value to the reference racket's value at the same location.

Locations (on the long axis, y = 0, each racket's own head ellipse)
-------------------------------------------------------------------
``centre``   the head centre, x = x_c;
``top``      toward the tip, x = x_c + 0.6 a (the seed's "top off-center");
``throat``   toward the throat, x = x_c - 0.6 a.

The default conditions are the seed's figure conditions: swing with constant
shoulder torque N_s = 56.9 N m, ball speed 10 m/s, free racket
(:class:`impact.conditions.Conditions` defaults).

References
----------
Y. Kawazoe (seed), Figs. 9-11: IS-10 gives a V_B 5 % above a 375 g wooden
racket at the centre and 14 % at the top.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from modalid.errors import InputError

from impact.points import LOCATION_FRACTION, LOCATIONS, location_points  # noqa: F401  (re-exported)

COMPARED = (("e_r", "cor"), ("e", "rebound_power"), ("V_B", "ball_exit_speed_m_per_s"))
SUMMARY_COLUMNS = ("racket", "location", "quantity", "value", "ratio_to_reference")
CENTRELINE_POINTS = 101


@dataclass(frozen=True, eq=False)
class Comparison:
    """Rackets compared with a reference.

    Attributes
    ----------
    names : tuple of str              the rackets (the reference among them)
    reference : str                   the reference racket's name
    centreline : dict name -> Prediction   along each racket's centreline
    locations : dict name -> Prediction    at (centre, top, throat), in that order
    maps : dict name -> impact.analysis.maps.FaceMap   V_B maps with the common threshold
    threshold_m_per_s : float         the reference's V_B at its head centre [m/s]
    summary : tuple of dict           rows of :data:`SUMMARY_COLUMNS`
    conditions : impact.conditions.Conditions
    models : dict name -> RacketModel
    """

    names: tuple
    reference: str
    centreline: dict
    locations: dict
    maps: dict
    threshold_m_per_s: float
    summary: tuple
    conditions: Any
    models: dict

    def value(self, name, location, column) -> float:
        return float(self.locations[name][column][LOCATIONS.index(location)])

    def plot(self) -> dict:
        """The comparison's figures, {file name: Figure}: centreline curves and sweet areas
        (:func:`impact.views.compare_page.figures`; the caller closes them)."""
        from impact.views.compare_page import figures
        return figures(self)


def _unique_names(models):
    names, seen = [], {}
    for m in models:
        n = m.name or "racket"
        if n in seen:
            seen[n] += 1
            n = f"{n} ({seen[n]})"
        else:
            seen[n] = 1
        names.append(n)
    return names


def compare_rackets(models, reference=0, conditions=None, step_m=None, n_centreline=CENTRELINE_POINTS,
                    progress=None) -> Comparison:
    """Compare rackets with a reference racket.

    Parameters
    ----------
    models : sequence of modalid.data.RacketModel
        The rackets (at least one).
    reference : int or RacketModel
        The index of the reference among ``models`` (default: the first), or a
        separate model, which is then added first.
    conditions : impact.conditions.Conditions, optional
        Default: the seed's figure conditions (N_s = 56.9 N m, ball 10 m/s).
    step_m : float, optional
        Grid step of the sweet-area maps [m] (default :data:`impact.analysis.maps.DEFAULT_STEP_M`).
    n_centreline : int
        Points along each centreline.

    Returns
    -------
    Comparison
    """
    from impact.chain import predict
    from impact.racket import load_racket
    from impact.conditions import Conditions
    from impact.analysis.maps import DEFAULT_STEP_M, face_map
    from impact.analysis.sweetspots import centreline_points

    models = list(models)
    if not models:
        raise InputError("needs at least one racket", place="rackets")
    if isinstance(reference, int):
        if not 0 <= reference < len(models):
            raise InputError(f"reference index {reference} out of range", place="reference")
        ref_index = reference
    else:
        models = [reference] + models
        ref_index = 0
    models = [load_racket(m) for m in models]
    conditions = Conditions() if conditions is None else conditions
    names = _unique_names(models)
    by_name = dict(zip(names, models))
    ref_name = names[ref_index]

    centre, locs = {}, {}
    for name, m in by_name.items():
        centre[name] = predict(m, centreline_points(m.properties, n_centreline), conditions)
        pts = np.array([location_points(m.properties)[k] for k in LOCATIONS])
        locs[name] = predict(m, pts, conditions)
    threshold = float(locs[ref_name]["ball_exit_speed_m_per_s"][0])
    if not np.isfinite(threshold):
        raise InputError("the reference racket has no V_B at its head centre", place=f"racket '{ref_name}'")
    rule = f"V_B of the reference racket {ref_name} at its head centre"
    maps = {name: face_map(m, "V_B", conditions, threshold=threshold, step_m=DEFAULT_STEP_M if step_m is None else step_m,
                           spots=False, progress=progress, threshold_rule=rule)
            for name, m in by_name.items()}

    rows = []
    for name in names:
        for loc in LOCATIONS:
            for _, col in COMPARED:
                v = float(locs[name][col][LOCATIONS.index(loc)])
                r = float(locs[ref_name][col][LOCATIONS.index(loc)])
                rows.append({"racket": name, "location": loc, "quantity": col, "value": v,
                             "ratio_to_reference": v / r if r != 0 else float("nan")})
        a, ar = maps[name].sweet_area_m2, maps[ref_name].sweet_area_m2
        rows.append({"racket": name, "location": "face", "quantity": "sweet_area_m2", "value": a,
                     "ratio_to_reference": a / ar if ar > 0 else float("nan")})
    return Comparison(names=tuple(names), reference=ref_name, centreline=centre, locations=locs, maps=maps,
                      threshold_m_per_s=threshold, summary=tuple(rows), conditions=conditions, models=by_name)
