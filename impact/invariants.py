"""Physics invariants of a prediction, and the work a prediction may take: checked, not assumed.

:func:`check_prediction` runs on every :class:`~impact.result.Prediction`
a command makes, before anything is written (``impact.chain.predict`` and the
time domain call :func:`check_before_writing`).  At every
point that has values (not ``outside_face``, not ``no_separation``):

* every column is finite (the ball / string split may be NaN, as documented,
  when the ball's own law is unknown);
* energy is never created: the vibration energy E1 and the energy left in the
  string bed E2 are at most the impact energy E0 = (1/2) mu U^2, and
  0 <= e_r <= 1;
* deformations are non-negative, the ball's at most its diameter, and the
  contact time positive.

A violation is refused in one line naming the racket, how many points break it,
the first of them and the likely cause (a corrupted model, a string-bed law
that is not physical, conditions far beyond what the method holds for).

:func:`check_integration_work` bounds the time-domain integration before it
starts: impacts x RK4 steps, refused with the figure when above
:data:`MAX_STEP_IMPACTS`.  Grid sizes are bounded by :func:`impact.points.grid_axes`.
"""
from __future__ import annotations

import numpy as np

from modalid.errors import InputError
from modalid.inputs import current

#: tolerance of the energy inequalities (rounding of the sums)
ENERGY_RTOL = 1e-9
#: the most RK4 impact-steps one time-domain prediction may take (about a minute on 2 cores: a 1 mm grid
#: of 74 000 impacts takes about 1.5e7)
MAX_STEP_IMPACTS = 1e8
#: documented NaN columns when the string bed has no ball law (the ball / string split is unknown)
SPLIT_COLUMNS = ("ball_deformation_m", "string_deformation_m")


def _where(pred, mask) -> str:
    i = int(np.argmax(mask))
    x, y = pred.columns["x_m"][i], pred.columns["y_m"][i]
    return f"{int(mask.sum())} of {len(mask)} point(s), the first at ({x:.4g}, {y:.4g}) m"


def check_prediction(pred, model, file=None) -> None:
    """Refuse a prediction that breaks a physical law (see the module docstring).

    Parameters
    ----------
    pred : impact.result.Prediction
    model : modalid.data.RacketModel   the racket it was made for
    file : str, optional                 the model file (named in the message)

    Raises
    ------
    InputError
    """
    n = len(pred)
    if n == 0:
        return
    rows = ~(pred.has_flag("outside_face") | pred.has_flag("no_separation"))
    place = f"racket '{model.name}'"
    sb = model.stringbed
    law = "" if sb is None else ", ".join(f"{k} = {v:g}" for k, v in sb.params.items())
    cols = pred.columns
    for name, v in cols.items():
        bad = rows & ~np.isfinite(v)
        if name in SPLIT_COLUMNS and sb is not None and sb.ball_law is None:
            bad &= ~np.isnan(v)
        if bad.any():
            raise InputError(f"the prediction of {name} is not finite (inf or NaN) at {_where(pred, bad)}: a "
                             f"corrupted model or a string-bed law that is not physical ({sb.law}: {law})?",
                             file=file, place=place)
    e0 = np.asarray(pred.intermediate.get("e0_j", np.full(n, np.nan)), dtype=float)
    U = cols["approach_speed_m_per_s"]
    hint = ""
    if sb is not None and rows.any() and np.nanmax(np.where(rows, U, np.nan)) > sb.speed_max_m_per_s * 1.5:
        hint = (f"approach speeds up to {np.nanmax(np.where(rows, U, np.nan)):.4g} m/s, far beyond the string "
                f"bed's tested {sb.speed_min_m_per_s:.3g}-{sb.speed_max_m_per_s:.3g} m/s, where the method does "
                f"not hold: lower the speeds")
    for name, words in (("vibration_energy_j", "vibration energy E1"), ("string_bed_energy_j", "string-bed energy E2")):
        bad = rows & np.isfinite(e0) & (cols[name] > e0 * (1 + ENERGY_RTOL))
        if bad.any():
            i = int(np.argmax(bad))
            cause = hint or "a corrupted /modal group: mode shapes too large for the racket"
            raise InputError(f"energy created: the {words} = {cols[name][i]:.4g} J exceeds the impact energy E0 = "
                             f"{e0[i]:.4g} J at {_where(pred, bad)} ({cause})", file=file, place=place)
    e_r = cols["cor"]
    bad = rows & ((e_r < -ENERGY_RTOL) | (e_r > 1 + ENERGY_RTOL))
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"e_r = {e_r[i]:.4g} lies outside [0, 1] at {_where(pred, bad)}: energy created or a "
                         f"string-bed law that is not physical ({sb.law}: {law})", file=file, place=place)
    for name in ("deformation_m",) + SPLIT_COLUMNS:
        v = cols[name]
        bad = rows & (v < -1e-12)
        if bad.any():
            raise InputError(f"negative {name.replace('_m', '').replace('_', ' ')} {v[int(np.argmax(bad))]:.4g} m "
                             f"at {_where(pred, bad)}: the string-bed law ({sb.law}: {law}) and the ball's law "
                             f"do not fit together", file=file, place=place)
    d = cols["ball_deformation_m"]
    bad = rows & (d > model.ball.diameter_m)
    if bad.any():
        raise InputError(f"the ball deforms {d[int(np.argmax(bad))]:.4g} m, more than its diameter "
                         f"{model.ball.diameter_m:g} m, at {_where(pred, bad)}: a string-bed law that is not "
                         f"physical ({sb.law}: {law}){'; ' + hint if hint else ''}", file=file, place=place)
    tc = cols["contact_time_s"]
    bad = rows & ~(tc > 0)
    if bad.any():
        raise InputError(f"a contact time of {tc[int(np.argmax(bad))]:.4g} s at {_where(pred, bad)}",
                         file=file, place=place)


def check_before_writing(pred, model, file=None):
    """:func:`check_prediction` when a command is running (its outputs come next); return ``pred``.

    The library (``impact.predict`` from Python) returns what the equations give, flags and all, so that
    the equations can be studied beyond their physical range; a command refuses to write it.
    """
    if current().protect:
        check_prediction(pred, model, file)
    return pred


def check_integration_work(n_impacts: int, tc_estimate_s, step_s, max_freq_hz: float, stringbed) -> None:
    """Refuse a time-domain integration whose contact-time estimate is not finite or whose work is too large.

    Parameters
    ----------
    n_impacts : int              impacts to integrate
    tc_estimate_s : ndarray      a-priori contact time of each impact [s]
    step_s : ndarray             RK4 step of each impact [s]
    max_freq_hz : float          the fastest mode (0 for a rigid frame) [Hz]
    stringbed : StringBed
    """
    tc = np.asarray(tc_estimate_s, dtype=float)
    h = np.asarray(step_s, dtype=float)
    law = ", ".join(f"{k} = {v:g}" for k, v in stringbed.params.items())
    if not (np.all(np.isfinite(tc)) and np.all(tc > 0) and np.all(np.isfinite(h)) and np.all(h > 0)):
        raise InputError(f"the string-bed law ({stringbed.law}: {law}) gives no finite contact time for a ball at "
                         f"these speeds: not a physical law", place="group /stringbed")
    steps = float(np.sum(tc / h)) * 1.2          # the impacts separate after about one contact time
    if steps > MAX_STEP_IMPACTS:
        why = (f"; the fastest mode, {max_freq_hz:.4g} Hz, sets the step to {float(np.min(h)):.3g} s"
               if max_freq_hz > 0 else "")
        raise InputError(f"the time-domain integration would take about {steps:.3g} RK4 steps ({n_impacts} "
                         f"impact(s) x {steps / max(n_impacts, 1):.3g} steps{why}), more than the "
                         f"{MAX_STEP_IMPACTS:.0e} this command takes on: use fewer points, a coarser grid, drop "
                         f"the modes above the band of interest, or --method approximate", place="work")
