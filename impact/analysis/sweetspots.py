"""Sweet spots of a racket face (docs/equations.rst §12).

* node of mode 1 on the long axis: where the lowest-frequency mode shape,
  interpolated from the face points along y = 0 (the engine's interpolation,
  :mod:`impact.vibration`), changes sign; a rigid model (no /modal) has none;
* centre of percussion about the grip axis,
  x_P = x_grip + I_GR / (M (x_G - x_grip)), with I_GR from the model file or, when
  absent, from the parallel-axis rule I_GR = I_GY + M (x_G - x_grip)^2;
* the points of maximum e_r, maximum e and maximum V_B on the face (to the map's
  grid step);
* the dead spot, e = 0, along the centreline: the first zero of e from the
  centreline's maximum of e toward the tip, and toward the throat.

References
----------
Y. Kawazoe, "Computer aided performance prediction and estimation system for a
tennis racket in terms of power and stability" (the seed), "sweet areas".
R. Cross, "The sweet spots of a tennis racquet", Sports Engineering 1 (1998):
node, centre of percussion, dead spot.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CENTRELINE_POINTS = 701


@dataclass(frozen=True)
class SweetSpot:
    """One sweet spot.

    Attributes
    ----------
    key : str      machine name (``mode1_node``, ``centre_of_percussion``, ``max_cor``,
                   ``max_rebound_power``, ``max_ball_exit_speed``, ``dead_spot_tip``,
                   ``dead_spot_throat``)
    name : str     words for people
    x_m, y_m : float   location [m]; NaN when the spot does not exist
    value : float  the relevant quantity there (NaN when none), in ``unit``
    unit : str
    note : str     how it was found, or why there is none
    """

    key: str
    name: str
    x_m: float
    y_m: float
    value: float = math.nan
    unit: str = ""
    note: str = ""

    @property
    def found(self) -> bool:
        return math.isfinite(self.x_m) and math.isfinite(self.y_m)

    def describe(self) -> str:
        """One line: name, coordinates (m and cm from the butt) and note."""
        if not self.found:
            return f"{self.name}: none ({self.note})"
        val = f", {self.value:.4g} {self.unit}".rstrip() if math.isfinite(self.value) else ""
        txt = f"{self.name}: x = {self.x_m:.4f} m, y = {self.y_m:.4f} m ({self.x_m * 100:.1f} cm from the butt)"
        return txt + val + (f"; {self.note}" if self.note else "")


def _none(key, name, note):
    return SweetSpot(key, name, math.nan, math.nan, note=note)


def centreline_points(props, n=CENTRELINE_POINTS) -> np.ndarray:
    """n points (x, 0) [m] along the long axis across the head ellipse, ends on the rim."""
    from impact.points import centerline
    return centerline(props, n=n)


def centre_of_percussion(props) -> SweetSpot:
    """Centre of percussion about the grip axis (for an impact there the grip feels no jolt).

    Notes
    -----
    x_P = x_grip + I_GR / (M (x_G - x_grip)); when the model file has no I_GR it is
    I_GY + M (x_G - x_grip)^2 (the parallel-axis rule).
    """
    xg, xgrip, M = props.cg_from_butt_m, props.grip_axis_from_butt_m, props.mass_kg
    if props.inertia_grip_kg_m2 is not None:
        igr = props.inertia_grip_kg_m2
        how = f"I_GR = {igr:.5g} kg m^2 from the model file"
    else:
        igr = props.parallel_axis_grip_inertia_kg_m2()
        how = (f"I_GR not in the model file: I_GY + M (x_G - x_grip)^2 = {igr:.5g} kg m^2 "
               f"(parallel-axis rule)")
    x = xgrip + igr / (M * (xg - xgrip))
    if not props.on_face(x, 0.0):
        how += "; it lies off the head ellipse"
    return SweetSpot("centre_of_percussion", "centre of percussion about the grip axis", float(x), 0.0,
                     note=f"{how}, grip axis at {xgrip:.3f} m")


def grid_maxima(prediction):
    """Points of maximum e_r, e and V_B among the predicted points (on the face)."""
    out = []
    for key, col, name, unit in (("max_cor", "cor", "maximum e_r", ""),
                                 ("max_rebound_power", "rebound_power", "maximum e", ""),
                                 ("max_ball_exit_speed", "ball_exit_speed_m_per_s", "maximum V_B", "m/s")):
        q = np.asarray(prediction[col], dtype=float)
        ok = np.isfinite(q)
        if not ok.any():
            out.append(_none(key, name, "no predicted point has a value"))
            continue
        i = int(np.flatnonzero(ok)[np.argmax(q[ok])])
        spread = float(np.max(q[ok]) - np.min(q[ok]))
        if spread <= 1e-12 * max(abs(float(q[i])), 1e-300):
            out.append(SweetSpot(key, name, math.nan, math.nan, float(q[i]), unit,
                                 f"{name.split()[-1]} is {float(q[i]):.6g} {unit}".rstrip() + " everywhere on the face: "
                                 "no single maximum"))
            continue
        out.append(SweetSpot(key, name, float(prediction["x_m"][i]), float(prediction["y_m"][i]),
                             float(q[i]), unit, "to the map's grid step"))
    return tuple(out)


def mode1_node(model, points_m=None) -> tuple:
    """Node(s) of mode 1 (lowest frequency) on the long axis within the head.

    The shape is interpolated from the face points along y = 0 with the engine's
    interpolator (:func:`impact.vibration.shapes_at`), sampled at ``points_m``
    (default: 701 centreline points), and every sign change is refined with
    Brent's method on the interpolated shape.
    """
    from scipy.optimize import brentq

    from impact.vibration import shapes_at

    name = "node of mode 1 on the long axis"
    if model.modal is None:
        return (_none("mode1_node", name, "rigid model (no /modal group): no frame modes"),)
    props = model.properties
    k = int(np.argmin(model.modal.natural_frequency_hz))
    f1 = float(model.modal.natural_frequency_hz[k])
    pts = centreline_points(props) if points_m is None else np.asarray(points_m, dtype=float)
    phi = shapes_at(model.modal, props, pts)[:, k]

    def shape(x):
        return float(shapes_at(model.modal, props, np.array([[x, 0.0]]))[0, k])

    out = []
    x = pts[:, 0]
    for i in range(len(x) - 1):
        a, b = phi[i], phi[i + 1]
        if not (np.isfinite(a) and np.isfinite(b)):
            continue
        if a == 0.0:
            xz = float(x[i])
        elif a * b < 0:
            xz = float(brentq(shape, x[i], x[i + 1], xtol=1e-8))
        else:
            continue
        out.append(SweetSpot("mode1_node", name, xz, 0.0,
                             note=f"mode 1 at {f1:.1f} Hz, shape interpolated from the face points along y = 0"))
    if not out:
        return (_none("mode1_node", name, f"mode 1 ({f1:.1f} Hz) does not change sign along y = 0 on the face"),)
    return tuple(out)


def dead_spots(model, conditions, centreline_prediction, predict_at=None) -> tuple:
    """Dead spots (e = 0) along the centreline, toward the tip and toward the throat.

    From the centreline's maximum of e, the first sign change toward each end is
    located by linear interpolation between samples and refined with Brent's
    method on single-point predictions.
    """
    from scipy.optimize import brentq

    x = np.asarray(centreline_prediction["x_m"], dtype=float)
    e = np.asarray(centreline_prediction["rebound_power"], dtype=float)
    ok = np.isfinite(e)
    if predict_at is None:
        def predict_at(xv):
            from impact.chain import predict
            return float(predict(model, np.array([[xv, 0.0]]), conditions)["rebound_power"][0])
    out = []
    if not ok.any():
        return (_none("dead_spot_tip", "dead spot toward the tip", "no value of e on the centreline"),
                _none("dead_spot_throat", "dead spot toward the throat", "no value of e on the centreline"))
    i0 = int(np.flatnonzero(ok)[np.argmax(e[ok])])
    for key, name, idx in (("dead_spot_tip", "dead spot toward the tip", range(i0, len(x) - 1)),
                           ("dead_spot_throat", "dead spot toward the throat", range(i0, 0, -1))):
        step = 1 if key.endswith("tip") else -1
        found = None
        for i in idx:
            a, b = e[i], e[i + step]
            if np.isfinite(a) and np.isfinite(b) and b <= 0.0 < a:
                found = (x[i], x[i + step], a, b)
                break
        if found is None:
            lo = float(np.nanmin(e[i0:] if step == 1 else e[:i0 + 1]))
            out.append(_none(key, name, f"e stays above 0 up to the rim (smallest e {lo:.3f})"))
            continue
        xa, xb, a, b = found
        if b == 0.0:
            xz = float(xb)
        else:
            try:
                xz = brentq(predict_at, min(xa, xb), max(xa, xb), xtol=1e-7)
            except ValueError:   # the single-point values do not bracket: keep the interpolation
                xz = float(xa - a * (xb - xa) / (b - a))
        out.append(SweetSpot(key, name, float(xz), 0.0, note="e = 0 on the centreline"))
    return tuple(out)


def sweet_spots(model, conditions, grid_prediction, centreline_prediction=None) -> tuple:
    """All sweet spots: node of mode 1, centre of percussion, maxima, dead spots.

    Parameters
    ----------
    model : modalid.data.RacketModel
    conditions : impact.conditions.Conditions
    grid_prediction : impact.result.Prediction   predictions over the face (for the maxima)
    centreline_prediction : impact.result.Prediction, optional
        Predictions along the centreline (computed when not given).
    """
    if centreline_prediction is None:
        from impact.chain import predict
        centreline_prediction = predict(model, centreline_points(model.properties), conditions)
    return (mode1_node(model)
            + (centre_of_percussion(model.properties),)
            + grid_maxima(grid_prediction)
            + dead_spots(model, conditions, centreline_prediction))
