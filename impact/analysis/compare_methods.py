"""The approximate method against the time-domain simulation on one racket.

Both methods (``"approximate"`` and ``"timedomain"`` of :data:`impact.chain.PREDICTORS`, through
:func:`impact.chain.predict` with each method's own options) at the same points and under the
same conditions: along the centreline, over a grid across the face, and at the
named locations (centre, top, throat of :func:`impact.points.location_points`).
Compared quantities: contact time Tc, the vibration energy ratio E1/E0, e_r, e
and V_B.

References
----------
Y. Kawazoe (seed) for the approximate method; docs/equations.rst §13 for the
cross-check.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from impact.timedomain.quantities import QUANTITIES, SYMBOLS, quantity  # noqa: F401  (re-exported)
from modalid.errors import InputError

from impact.defaults import DEFAULT_CENTERLINE_POINTS as DEFAULT_CENTRELINE_POINTS
from impact.defaults import DEFAULT_METHODS_GRID_STEP_M as DEFAULT_GRID_STEP_M


@dataclass(frozen=True, eq=False)
class MethodComparison:
    """Both methods on one racket.

    Attributes
    ----------
    racket : str
    conditions : impact.conditions.Conditions
    sets : dict name -> dict method -> Prediction
        ``"centreline"``, ``"grid"`` and ``"locations"`` (centre, top, throat).
    grid_step_m : float
    rigid : bool        the racket has no modes (frame taken as rigid)
    properties : modalid.data.Properties
    clamped : dict of ndarray
        The ball on the clamped string bed (see :func:`clamped_check`).
    histories : list of dict
        Time histories of the impacts at the named locations
        (:func:`impact.analysis.histories.impact_histories`).
    """

    racket: str
    conditions: Any
    sets: dict
    grid_step_m: float
    rigid: bool
    properties: Any
    clamped: dict = dataclasses.field(default_factory=dict)
    histories: list = dataclasses.field(default_factory=list)

    def values(self, set_name, symbol, method) -> np.ndarray:
        return quantity(self.sets[set_name][method], symbol)

    def plot(self, symbol="V_B", what="centreline", ax=None):
        """Draw one quantity by both methods: ``what`` = "centreline" (both curves) or "difference"
        (the map of time domain - approximate); the Axes (:mod:`impact.views.timedomain_plots`)."""
        from impact.views.timedomain_plots import plot_centreline_methods, plot_difference_map
        if what not in ("centreline", "difference"):
            raise ValueError(f"what must be 'centreline' or 'difference', got {what!r}")
        draw = plot_centreline_methods if what == "centreline" else plot_difference_map
        return draw(self, symbol, ax=ax)

    def table(self):
        """Every point of every set: x, y, and each quantity by both methods and their difference.

        Columns ``set, location, x_m, y_m`` then, per quantity with SI name q
        (``contact_time_s``, ``e1_over_e0``, ``cor``, ``rebound_power``,
        ``ball_exit_speed_m_per_s``): ``q_approximate``, ``q_timedomain``,
        ``q_difference`` (time domain minus approximate).
        """
        import pandas as pd

        from impact.points import LOCATIONS
        frames = []
        for set_name, preds in self.sets.items():
            a = preds["approximate"]
            d = {"set": set_name,
                 "location": list(LOCATIONS) if set_name == "locations" else [""] * len(a),
                 "x_m": a["x_m"], "y_m": a["y_m"]}
            for sym in SYMBOLS:
                name = SI_NAMES[sym]
                va, vt = quantity(a, sym), quantity(preds["timedomain"], sym)
                d[f"{name}_approximate"], d[f"{name}_timedomain"], d[f"{name}_difference"] = va, vt, vt - va
            frames.append(pd.DataFrame(d))
        return pd.concat(frames, ignore_index=True)

    def summary(self) -> list[dict]:
        """Rows: at each named location and over the face grid (mean and largest |difference|)."""
        from impact.points import LOCATIONS
        rows = []
        for sym, label, unit, scale in QUANTITIES:
            a, t = self.values("locations", sym, "approximate"), self.values("locations", sym, "timedomain")
            for i, loc in enumerate(LOCATIONS):
                rows.append({"quantity": sym, "where": loc, "approximate": a[i], "timedomain": t[i],
                             "difference": t[i] - a[i], "ratio": t[i] / a[i] if a[i] else np.nan, "unit": unit,
                             "scale": scale})
            ga, gt = self.values("grid", sym, "approximate"), self.values("grid", sym, "timedomain")
            ok = np.isfinite(ga) & np.isfinite(gt)
            if np.any(ok):
                diff = gt[ok] - ga[ok]
                j = int(np.argmax(np.abs(diff)))
                rows.append({"quantity": sym, "where": "face mean", "approximate": float(np.mean(ga[ok])),
                             "timedomain": float(np.mean(gt[ok])), "difference": float(np.mean(diff)),
                             "ratio": float(np.mean(gt[ok]) / np.mean(ga[ok])) if np.mean(ga[ok]) else np.nan,
                             "unit": unit, "scale": scale})
                rows.append({"quantity": sym, "where": "face, largest |difference|",
                             "approximate": float(ga[ok][j]), "timedomain": float(gt[ok][j]),
                             "difference": float(diff[j]),
                             "ratio": float(gt[ok][j] / ga[ok][j]) if ga[ok][j] else np.nan, "unit": unit,
                             "scale": scale})
        return rows


SI_NAMES = {"Tc": "contact_time_s", "E1/E0": "e1_over_e0", "e_r": "cor", "e": "rebound_power",
            "V_B": "ball_exit_speed_m_per_s"}


def clamped_check(model, n_speeds=25) -> dict:
    """Both methods for the ball on the head-clamped string bed (M_r -> infinity), with the COR tests.

    The string bed's own test: the approximate method's contact time
    Tc = pi sqrt(m_B / K_GB(U)) (seed eqs. 1-2 with M_r -> infinity) and the
    time domain's contact law integrated (the dynamic law, or the fallback of
    :func:`impact.timedomain.contact.contact_law`), over the tested speed range,
    next to the measured contact times and peak forces of the COR tests stored
    in the model file (when there are any), and the time domain integrated at
    each test's own speed (``test_timedomain_contact_time_s``, ``test_timedomain_cor``).

    Returns
    -------
    dict of ndarray
        ``speed_m_per_s``, ``approximate_contact_time_s``,
        ``timedomain_contact_time_s``, ``approximate_peak_force_n``,
        ``timedomain_peak_force_n``, ``timedomain_cor``, ``e_bg``; with tests
        ``test_speed_m_per_s``, ``test_contact_time_s``, ``test_peak_force_n``
        (NaN where not measured), ``test_cor``.
    """
    from impact import contact
    from impact.timedomain.contact import clamped_impacts_of

    sb, m_b = model.stringbed, float(model.ball.mass_kg)
    lo, hi = sb.speed_min_m_per_s, sb.speed_max_m_per_s
    lo = lo if lo > 0 else 0.5 * hi
    U = np.linspace(lo, hi, n_speeds) if hi > lo else np.array([hi])
    e = np.clip(sb.e_bg(U), 1e-6, 1.0)
    C = contact.contact_constant(U, e, m_b, np.inf)
    K = contact.contact_stiffness(C, sb)
    tc_a = contact.contact_time(K, m_b, np.inf)
    f_a = contact.peak_force(contact.mean_force(C, K))
    td = clamped_impacts_of(model, U)
    out = {"speed_m_per_s": U, "approximate_contact_time_s": tc_a, "timedomain_contact_time_s": td["contact_time_s"],
           "approximate_peak_force_n": f_a, "timedomain_peak_force_n": td["peak_force_n"],
           "timedomain_cor": td["cor"], "e_bg": e}
    t = sb.tests
    if "inbound_speed_m_per_s" in t and len(t["inbound_speed_m_per_s"]):
        v = np.asarray(t["inbound_speed_m_per_s"], dtype=float)
        nan = np.full(v.shape, np.nan)
        out["test_speed_m_per_s"] = v
        out["test_contact_time_s"] = np.asarray(t.get("contact_time_s", nan), dtype=float)
        out["test_peak_force_n"] = np.asarray(t.get("peak_force_n", nan), dtype=float)
        if "rebound_speed_m_per_s" in t:
            out["test_cor"] = np.asarray(t["rebound_speed_m_per_s"], dtype=float) / v
        at = clamped_impacts_of(model, v)
        out["test_timedomain_contact_time_s"], out["test_timedomain_cor"] = at["contact_time_s"], at["cor"]
    out["dynamic_law"] = np.array(sb.dynamic is not None)
    return out


def with_beam_modes(model, first_frequency_hz, n_modes=3, damping_ratio=0.005):
    """The model with beam-like modes (:mod:`impact.timedomain.beam`) in place of its /modal group."""
    from impact.timedomain.beam import beam_modal_model
    if not (np.isfinite(first_frequency_hz) and first_frequency_hz > 0):
        raise InputError(f"must be > 0, got {first_frequency_hz!r}", place="option --beam-modes-hz")
    modal = beam_modal_model(model.properties, first_frequency_hz, n_modes=n_modes, damping_ratio=damping_ratio)
    return dataclasses.replace(model, modal=modal)


def compare_methods(racket, conditions=None, n_centreline=DEFAULT_CENTRELINE_POINTS,
                    grid_step_m=DEFAULT_GRID_STEP_M, progress=None, workers=None) -> MethodComparison:
    """Predict with both methods along the centreline, across the face and at the named locations.

    Parameters
    ----------
    racket : RacketModel or path
    conditions : impact.conditions.Conditions, optional
        Default: the seed's figure conditions.  Its ``method`` is ignored.
    n_centreline : int
        Points along the long axis, rim to rim.
    grid_step_m : float
        Grid step across the face [m].
    progress, workers
        Of the time-domain integration (:func:`impact.timedomain.predict.integrate_all`).
    """
    from impact.analysis.histories import impact_histories
    from impact.chain import predict
    from impact.conditions import Conditions
    from impact.points import LOCATIONS, centerline, face_grid, location_points
    from impact.racket import load_racket

    model = load_racket(racket)
    cond = Conditions() if conditions is None else conditions
    cond = dataclasses.replace(cond, method="approximate")
    props = model.properties
    pts = {"centreline": centerline(props, n_centreline), "grid": face_grid(props, grid_step_m),
           "locations": np.array([location_points(props)[k] for k in LOCATIONS])}
    sets = {}
    for name, xy in pts.items():
        sets[name] = {"approximate": predict(model, xy, cond, method="approximate"),
                      "timedomain": predict(model, xy, cond, method="timedomain", progress=progress, workers=workers)}
    rigid = model.modal is None or model.modal.n_modes == 0
    return MethodComparison(racket=model.name, conditions=cond, sets=sets, grid_step_m=float(grid_step_m),
                            rigid=rigid, properties=props, clamped=clamped_check(model),
                            histories=impact_histories(model, pts["locations"], cond))
