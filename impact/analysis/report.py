"""Measured vs predicted rebound power coefficients (the fitted-vs-predicted report).

The lab's rebound test on a free racket at rest (docs/formats.rst): a ball
hits the racket at (x, y) with the inbound speed v and leaves with the rebound
speed V_B.  With the racket at rest (V_R = 0) seed eq. 5 reduces to
V_B = e v, so the measured rebound power coefficient is

    e_measured = rebound_speed / inbound_speed.

Both methods predict e at the same point and ball speed with racket speed 0
and a free racket: the approximate method (:func:`impact.chain.predict`, the
seed's string-bed law) and the time domain
(:func:`impact.timedomain.predict.predict_timedomain`, the string bed's dynamic
law).  The report gives, per test and method, ``difference = predicted -
measured``, and over all tests and by region of the face (:func:`regions`) the
RMS difference sqrt(mean(difference^2)), the bias mean(difference) and the
largest |difference|.

Regions (head-ellipse coordinates u = (x - x_c) / a, w = y / b): ``off-axis``
where |w| > 0.25; on the axis ``throat`` u < -1/3, ``tip`` u > 1/3, ``centre``
between.

Rebound-test CSV: ``x_m,y_m,inbound_speed_m_per_s,rebound_speed_m_per_s`` (one
row a shot; speeds are magnitudes).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from impact.conditions import METHODS  # noqa: F401  (the methods compared, in this order; re-exported)
from impact.io import ReboundTests
from modalid.errors import InputError

REPORT_COLUMNS = ("x_m", "y_m", "inbound_speed_m_per_s", "measured_rebound_power",
                  "predicted_rebound_power_approximate", "predicted_rebound_power_timedomain",
                  "difference_approximate", "difference_timedomain")
REGIONS = ("throat", "centre", "tip", "off-axis")
#: |y| / b beyond which a test is off-axis; |x - x_c| / a beyond which on-axis tests are throat or tip
OFF_AXIS_FRACTION = 0.25
AXIAL_FRACTION = 1.0 / 3.0
MAX_LINES = 4          # centreline curves: one per distinct ball speed up to this many


def rest_conditions(ball_speed_m_per_s):
    """Conditions of the rebound test: free racket at rest, the given ball speed."""
    from impact.conditions import Conditions
    return Conditions(ball_speed_m_per_s=float(ball_speed_m_per_s), racket_speed_m_per_s=0.0, grip="free")


def regions(props, x_m, y_m) -> tuple:
    """Region of each point: "throat", "centre", "tip" (on the long axis) or "off-axis" (see the module docstring)."""
    u = (np.asarray(x_m, float) - props.head_center_from_butt_m) / props.head_semi_axis_long_m
    w = np.asarray(y_m, float) / props.head_semi_axis_cross_m
    out = np.where(np.abs(w) > OFF_AXIS_FRACTION, "off-axis",
                   np.where(u < -AXIAL_FRACTION, "throat", np.where(u > AXIAL_FRACTION, "tip", "centre")))
    return tuple(str(r) for r in out)


def statistics(difference) -> dict:
    """``n``, ``rms``, ``bias`` and the largest |difference| (``largest``, signed, at ``index``) of finite values."""
    d = np.asarray(difference, float)
    ok = np.flatnonzero(np.isfinite(d))
    if ok.size == 0:
        return {"n": 0, "rms": math.nan, "bias": math.nan, "largest": math.nan, "index": -1}
    j = int(ok[np.argmax(np.abs(d[ok]))])
    return {"n": int(ok.size), "rms": math.sqrt(float(np.mean(d[ok] ** 2))), "bias": float(np.mean(d[ok])),
            "largest": float(d[j]), "index": j}


@dataclass(frozen=True, eq=False)
class ReboundReport:
    """Measured vs predicted rebound power coefficients, by both methods.

    Attributes
    ----------
    racket : str
    tests : ReboundTests
    measured : ndarray (n,)             e measured [-]
    predicted : dict method -> ndarray (n,)   e predicted at the same point and speed [-]
    flags : dict method -> tuple of tuple of str   the prediction flags of each test
    region : tuple of str (n,)          :func:`regions` of the tests
    centreline : dict method -> tuple of (ball_speed_m_per_s, Prediction)   e along the centreline
    model : the racket model
    """

    racket: str
    tests: ReboundTests
    measured: np.ndarray
    predicted: dict
    flags: dict
    region: tuple
    centreline: dict
    model: Any = None

    def difference(self, method) -> np.ndarray:
        """predicted - measured [-] of one method."""
        return self.predicted[method] - self.measured

    def stats(self, method, region=None) -> dict:
        """:func:`statistics` of one method over every test, or over one region."""
        d = self.difference(method)
        if region is not None:
            d = np.where(np.array(self.region) == region, d, np.nan)
        return statistics(d)

    def table(self) -> dict:
        """Columns of the report CSV (:data:`REPORT_COLUMNS`)."""
        t = self.tests
        cols = {"x_m": t.x_m, "y_m": t.y_m, "inbound_speed_m_per_s": t.inbound_speed_m_per_s,
                "measured_rebound_power": self.measured}
        for m in METHODS:
            cols[f"predicted_rebound_power_{m}"] = self.predicted[m]
        for m in METHODS:
            cols[f"difference_{m}"] = self.difference(m)
        return cols

    def plot(self) -> dict:
        """The report's figures, {file name: Figure}: predicted vs measured, e along the centreline
        (:func:`impact.views.report_page.figures`; the caller closes them)."""
        from impact.views.report_page import figures
        return figures(self)


def line_speeds(speeds, rel_gap=0.05) -> tuple:
    """Ball speeds of the centreline curves.

    The test speeds are grouped (sorted speeds closer than ``rel_gap`` of each
    other belong to one group, as shots aimed at one nominal speed do); one curve
    per group at its mean speed, or at the smallest, median and largest speed
    when there are more than :data:`MAX_LINES` groups.
    """
    u = np.sort(np.asarray(speeds, dtype=float))
    groups = [[u[0]]]
    for s in u[1:]:
        if s - groups[-1][-1] <= rel_gap * groups[-1][-1]:
            groups[-1].append(s)
        else:
            groups.append([s])
    if len(groups) <= MAX_LINES:
        return tuple(float(np.mean(g)) for g in groups)
    return tuple(float(s) for s in np.unique([u[0], np.median(u), u[-1]]))


def rebound_report(model, tests: ReboundTests, n_centreline=101) -> ReboundReport:
    """Predict e at every rebound test and compare it with the measurement.

    Parameters
    ----------
    model : modalid.data.RacketModel (or a model-file path)
    tests : ReboundTests
    n_centreline : int
        Points of the predicted e along the centreline (for the plot).
    """
    from impact.chain import predict
    from impact.racket import load_racket
    from impact.analysis.sweetspots import centreline_points

    model = load_racket(model)
    props = model.properties
    pts = tests.points
    off = ~props.on_face(tests.x_m, tests.y_m)
    if off.any():
        i = int(np.flatnonzero(off)[0])
        raise InputError(f"({tests.x_m[i]:g}, {tests.y_m[i]:g}) m lies outside the head ellipse of {props.name}",
                         file=tests.path or None, place=f"line {int(tests.line[i])}")
    options = {"approximate": {}, "timedomain": {"progress": False}}       # each method's own options
    runners = {m: (lambda mdl, xy, c, m=m: predict(mdl, xy, c, method=m, **options[m])) for m in METHODS}
    predicted = {m: np.full(len(tests), np.nan) for m in METHODS}
    flags = {m: [()] * len(tests) for m in METHODS}
    speeds = tests.inbound_speed_m_per_s
    for s in np.unique(speeds):
        idx = np.flatnonzero(speeds == s)
        for m in METHODS:
            p = runners[m](model, pts[idx], rest_conditions(s))
            predicted[m][idx] = p["rebound_power"]
            for k, i in enumerate(idx):
                flags[m][i] = p.flags[k]
    cl = centreline_points(props, n_centreline)
    lines = {m: tuple((s, runners[m](model, cl, rest_conditions(s))) for s in line_speeds(speeds)) for m in METHODS}
    return ReboundReport(racket=model.name, tests=tests, measured=tests.measured_rebound_power, predicted=predicted,
                         flags={m: tuple(f) for m, f in flags.items()}, region=regions(props, tests.x_m, tests.y_m),
                         centreline=lines, model=model)
