"""Uncertainty in the maps, comparisons and reports (``--confidence`` of impact map / compare / report).

Every function evaluates the bootstrap replicas of the models through the
whole chain (:func:`impact.analysis.uncertainty.predict_replicas`) and summarises them
with percentile intervals:

* :func:`map_uncertainty` -- the sweet area of every replica at the map's fixed
  threshold; the region where the quantity reaches the threshold in some
  replicas but not all ("uncertain sweet area", hatched by
  :func:`draw_uncertain_area`);
* :func:`compare_uncertainty` -- for every racket, location and quantity of a
  comparison, the interval of the difference from the reference racket, replica
  against replica, and whether it excludes 0 (the difference exceeds its
  uncertainty);
* :func:`report_uncertainty` -- the interval of the predicted e at every rebound
  test and along the centreline (error bars of ``impact report``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from impact.analysis.uncertainty import DEFAULT_CONFIDENCE, has_replicas, predict_replicas
from modalid.errors import InputError
from modalid.data.replicas import check_confidence, percentile_interval


# --------------------------------------------------------------------------- maps


@dataclass(frozen=True, eq=False)
class MapUncertainty:
    """The sweet area of a face map over the replicas.

    Attributes
    ----------
    confidence : float
    n_replicas : int
    areas_m2 : ndarray (R,)           sweet area of every replica at the map's threshold [m^2]
    area_interval_m2 : (float, float) percentile interval of the sweet area [m^2]
    certain_area_m2 : float           where every replica reaches the threshold [m^2]
    possible_area_m2 : float          where at least one replica does [m^2]
    fraction : ndarray (ny, nx)       share of the replicas reaching the threshold at each node
    uncertain : ndarray of bool (ny, nx)  some replicas but not all (0 < fraction < 1)
    lo, hi : ndarray (n_points,)      interval of the quantity at the map's points
    fraction_at_points : ndarray (n_points,)  share of the replicas reaching the threshold there
    notes : tuple of str
    """

    confidence: float
    n_replicas: int
    areas_m2: Any
    area_interval_m2: tuple
    certain_area_m2: float
    possible_area_m2: float
    fraction: Any
    uncertain: Any
    lo: Any
    hi: Any
    fraction_at_points: Any
    notes: tuple = ()

    def table(self, column) -> dict:
        """Extra MAP.csv columns: ``<column>_lo``, ``<column>_hi``, ``sweet_fraction_of_replicas``."""
        return {f"{column}_lo": self.lo, f"{column}_hi": self.hi,
                "sweet_fraction_of_replicas": self.fraction_at_points}

    def summary_line(self) -> str:
        a, b = self.area_interval_m2
        return (f"sweet area {100 * self.confidence:g} % interval over {self.n_replicas} bootstrap replicas: "
                f"{a * 1e4:.1f}-{b * 1e4:.1f} cm^2; reached in every replica {self.certain_area_m2 * 1e4:.1f} cm^2, "
                f"in some {self.possible_area_m2 * 1e4:.1f} cm^2 (the uncertain band between them is hatched)")


def map_uncertainty(fmap, model, conditions, confidence=DEFAULT_CONFIDENCE) -> MapUncertainty:
    """Replicas of ``fmap`` (an :class:`impact.analysis.maps.FaceMap`) at its own threshold."""
    from impact.analysis.maps import reaches, sweet_area_m2, values_on_grid

    c = check_confidence(confidence)
    g = fmap.grid
    rp = predict_replicas(model, g.points(), conditions)
    q = rp.columns[fmap.column]                                   # (R, n_points)
    sense, T = fmap.sense, fmap.threshold
    areas = _replica_areas(g, q, T, sense)
    lo_a, hi_a = percentile_interval(areas, c)
    mag = np.abs(q) if sense == "below" else q
    reach = reaches(q, T, sense)                                  # (R, n_points)
    frac_pts = reach.mean(axis=0)
    if sense == "above":
        all_field, some_field = np.nanmin(q, axis=0), np.nanmax(q, axis=0)
    else:
        all_field, some_field = np.nanmax(mag, axis=0), np.nanmin(mag, axis=0)
    certain = sweet_area_m2(g, values_on_grid(g, all_field), T, sense)
    possible = sweet_area_m2(g, values_on_grid(g, some_field), T, sense)
    frac = values_on_grid(g, frac_pts)
    uncertain = np.isfinite(frac) & (frac > 0) & (frac < 1)
    lo, hi = percentile_interval(q, c)
    return MapUncertainty(c, rp.n_replicas, areas, (float(lo_a), float(hi_a)), float(certain), float(possible),
                          frac, uncertain, lo, hi, frac_pts, rp.notes)


def _replica_areas(grid, q, threshold, sense):
    """Sweet area [m^2] of every replica (rows of ``q`` at ``grid.points()``), the sub-cells computed once.

    The same sum as :func:`impact.analysis.maps.sweet_area_m2` (sub-cells of DEFAULT_REFINE per step, the exact
    cell areas inside the ellipse, bilinear values at their centres), for all replicas at once.
    """
    import math

    from impact.analysis.maps import DEFAULT_REFINE, _subdivide, bilinear, ellipse_cell_areas, reaches, values_on_grid
    xs, ys = _subdivide(grid.x_m, DEFAULT_REFINE), _subdivide(grid.y_m, DEFAULT_REFINE)
    w = ellipse_cell_areas(xs, ys, grid.center_x_m, grid.semi_axis_long_m, grid.semi_axis_cross_m)
    jj, ii = np.nonzero(w > 0)
    xm, ym = 0.5 * (xs[ii] + xs[ii + 1]), 0.5 * (ys[jj] + ys[jj + 1])
    cell = w[jj, ii]
    out = np.empty(q.shape[0])
    for r in range(q.shape[0]):
        hit = reaches(bilinear(grid, values_on_grid(grid, q[r]), xm, ym), threshold, sense)
        out[r] = math.fsum(cell[hit])
    return out


def draw_uncertain_area(ax, fmap, mu: MapUncertainty) -> None:
    """Hatch the uncertain sweet area on a map drawn by :func:`impact.views.plotting.plot_face_map`."""
    import matplotlib.patches as mpatches
    from matplotlib.patches import Patch

    from impact.views.plotting import CM
    g = fmap.grid
    Y, X = np.meshgrid(g.y_m, g.x_m, indexing="xy")
    ellipse = mpatches.Ellipse((0.0, CM * g.center_x_m), 2 * CM * g.semi_axis_cross_m, 2 * CM * g.semi_axis_long_m,
                               transform=ax.transData, facecolor="none", edgecolor="none")
    ax.add_patch(ellipse)
    field = np.where(np.isfinite(mu.fraction), mu.fraction, 0.0).T
    if mu.uncertain.any():
        cs = ax.contourf(CM * Y, CM * X, field, levels=[1e-9, 1 - 1e-9], colors="none", hatches=["////"])
        cs.set_clip_path(ellipse)
        for edge in (1e-9, 1 - 1e-9):
            line = ax.contour(CM * Y, CM * X, field, levels=[edge], colors="white", linewidths=0.9,
                              linestyles="dashed")
            line.set_clip_path(ellipse)
    handles, labels = ax.get_legend_handles_labels()         # keep the map's own entries (the spots)
    handles.append(Patch(facecolor="none", edgecolor="black", hatch="////"))
    labels.append(f"uncertain sweet area ({mu.n_replicas} replicas)")
    ax.legend(handles, labels, loc="lower left", fontsize=7, framealpha=0.8)


# --------------------------------------------------------------------------- comparisons


def compare_uncertainty(comp, confidence=DEFAULT_CONFIDENCE, step_m=None) -> tuple:
    """Rows (racket, location, quantity, difference, difference_lo, difference_hi, ratio_lo, ratio_hi,
    exceeds_uncertainty) of a :class:`impact.analysis.compare.Comparison`, from the replicas of every racket.

    The difference of racket A from the reference B in replica r is A_r - B_r
    (A and B are independent rackets, so pairing replica r with replica r is a
    joint sample); it exceeds its uncertainty when its percentile interval
    excludes 0.  A racket without replicas is held at its nominal values.
    """
    from impact.analysis.compare import COMPARED, LOCATIONS, location_points
    from impact.analysis.maps import DEFAULT_STEP_M, grid_for, sweet_area_m2, values_on_grid

    c = check_confidence(confidence)
    with_reps = [n for n in comp.names if has_replicas(comp.models[n])]
    if not with_reps:
        raise InputError("none of the rackets has bootstrap replicas to compare within their uncertainty "
                         "(build them with --bootstrap)", place="option --confidence")
    step = DEFAULT_STEP_M if step_m is None else step_m
    reps = {}
    for n in comp.names:
        m = comp.models[n]
        pts = np.array([location_points(m.properties)[k] for k in LOCATIONS])
        fm = comp.maps[n]
        if has_replicas(m):
            g = grid_for(m.properties, step)
            allpts = np.vstack([pts, g.points()])
            rp = predict_replicas(m, allpts, comp.conditions)
            loc = {col: rp.columns[col][:, :len(pts)] for _, col in COMPARED}
            vb = rp.columns["ball_exit_speed_m_per_s"][:, len(pts):]
            area = np.array([sweet_area_m2(g, values_on_grid(g, vb[r]), comp.threshold_m_per_s, "above")
                             for r in range(rp.n_replicas)])
        else:
            loc = {col: comp.locations[n][col][None, :] for _, col in COMPARED}
            area = np.array([fm.sweet_area_m2])
        reps[n] = (loc, area)
    ref = comp.reference
    rows = []
    for n in comp.names:
        for li, lname in enumerate(LOCATIONS):
            for _, col in COMPARED:
                rows.append(_difference_row(n, lname, col, reps[n][0][col][:, li], reps[ref][0][col][:, li],
                                            n == ref, c))
        rows.append(_difference_row(n, "face", "sweet_area_m2", reps[n][1], reps[ref][1], n == ref, c))
    return tuple(rows), tuple(with_reps)


def _difference_row(name, location, quantity, a, b, is_ref, c):
    R = max(a.size, b.size)
    ar, br = a[np.arange(R) % a.size], b[np.arange(R) % b.size]
    d = ar - br
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = ar / br
    lo, hi = percentile_interval(d, c)
    rlo, rhi = percentile_interval(ratio, c)
    exceeds = "" if is_ref else ("yes" if (lo > 0 or hi < 0) else "no")
    return {"racket": name, "location": location, "quantity": quantity, "difference_lo": float(lo),
            "difference_hi": float(hi), "ratio_lo": float(rlo), "ratio_hi": float(rhi),
            "exceeds_uncertainty": exceeds}


# --------------------------------------------------------------------------- rebound reports


@dataclass(frozen=True, eq=False)
class ReportUncertainty:
    """Intervals of the predicted e of a rebound report.

    Attributes
    ----------
    confidence : float
    lo, hi : ndarray (n_tests,)          interval of the predicted e at every test
    centreline : tuple of (lo, hi)       intervals along each centreline curve of the report
    inside : ndarray of bool (n_tests,)  the measured e lies in its interval
    n_replicas : int
    notes : tuple of str
    """

    confidence: float
    lo: Any
    hi: Any
    centreline: tuple
    inside: Any
    n_replicas: int
    notes: tuple = ()


def report_uncertainty(rep, confidence=DEFAULT_CONFIDENCE, method="approximate") -> ReportUncertainty:
    """Percentile intervals of the predicted e of an :class:`impact.analysis.report.ReboundReport` (one method)."""
    from impact.analysis.report import rest_conditions

    c = check_confidence(confidence)
    model, t = rep.model, rep.tests
    lo = np.full(len(t), np.nan)
    hi = lo.copy()
    speeds = t.inbound_speed_m_per_s
    n_rep, notes = 0, ()
    def cond(s):
        import dataclasses
        return dataclasses.replace(rest_conditions(s), method=method)
    for s in np.unique(speeds):
        idx = np.flatnonzero(speeds == s)
        rp = predict_replicas(model, t.points[idx], cond(s))
        lo[idx], hi[idx] = rp.interval("rebound_power", c)
        n_rep, notes = rp.n_replicas, rp.notes
    lines = []
    for s, p in _centreline(rep, method):
        rp = predict_replicas(model, np.column_stack([p["x_m"], p["y_m"]]), cond(s))
        lines.append(rp.interval("rebound_power", c))
    inside = (rep.measured >= lo) & (rep.measured <= hi)
    return ReportUncertainty(c, lo, hi, tuple(lines), inside, n_rep, notes)


def _centreline(rep, method):
    c = rep.centreline
    return c[method] if isinstance(c, dict) else c


def _predicted(rep, method):
    p = rep.predicted
    return p[method] if isinstance(p, dict) else p


def draw_report_intervals(figs, rep, ru: ReportUncertainty, method="approximate") -> None:
    """Error bars on the report's scatter plot and bands on its centreline plot."""
    from impact.views.plotting import CM
    ax = figs["scatter.png"].axes[0]
    p = _predicted(rep, method)
    ax.errorbar(rep.measured, p, yerr=np.vstack([p - ru.lo, ru.hi - p]), fmt="none", ecolor="C0", elinewidth=1,
                capsize=2, label=f"{100 * ru.confidence:g} % interval ({ru.n_replicas} replicas)")
    ax.legend(fontsize=8)
    ax2 = figs["centreline.png"].axes[0]
    for k, ((s, pred), (lo, hi)) in enumerate(zip(_centreline(rep, method), ru.centreline)):
        ax2.fill_between(CM * np.asarray(pred["x_m"]), lo, hi, color=f"C{k % 10}", alpha=0.2, linewidth=0,
                         label=f"{100 * ru.confidence:g} % interval" if k == 0 else None)
    ax2.legend(fontsize=8)
