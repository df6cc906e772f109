"""Plots of FRF sets: magnitude, phase and coherence per FRF, rejected hits marked.

Plot functions take axes (``ax=``) and return them; :func:`write_frf_plots`
writes one PNG per FRF through an :class:`modalid.outputs.OutputSet`.
"""
from __future__ import annotations

import numpy as np

from modalid.data import FRF_UNITS, FrfSet
from modalid.outputs import FAST_PNG
from modalid.frf.hits import find_pulse


def plot_frf(s: FrfSet, output_index: int = 0, input_index: int = 0, ax=None):
    """Magnitude (log), phase [deg] and coherence of one FRF on three axes.

    Parameters
    ----------
    s : FrfSet
    output_index, input_index : int
    ax : sequence of 3 matplotlib Axes, optional (created when absent)

    Returns
    -------
    the three axes
    """
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(3, 1, sharex=True, figsize=(7, 7))
    a_mag, a_ph, a_coh = ax
    f = s.frequency_hz
    h = s.frf[:, output_index, input_index]
    a_mag.semilogy(f, np.abs(h), lw=0.8)
    a_mag.set_ylabel(f"|H| [{FRF_UNITS[s.frf_kind]}]")
    a_mag.set_xlabel("frequency [Hz]")
    a_ph.plot(f, np.degrees(np.angle(h)), lw=0.8)
    a_ph.set_ylabel("phase [deg]")
    a_ph.set_ylim(-180, 180)
    a_ph.set_yticks([-180, -90, 0, 90, 180])
    a_ph.set_xlabel("frequency [Hz]")
    a_coh.plot(f, s.coherence[:, output_index, input_index], lw=0.8)
    a_coh.set_ylabel("coherence")
    a_coh.set_ylim(0, 1.05)
    a_coh.set_xlabel("frequency [Hz]")
    out, inp = s.output_point_id[output_index], s.input_point_id[input_index]
    a_mag.set_title(f"{s.frf_kind} {out}/{inp} ({s.estimator}, {int(s.n_averaged[output_index, input_index])} "
                    f"hit(s) averaged)")
    _mark_rejected(a_coh, s, inp)
    return ax


def _mark_rejected(ax, s: FrfSet, input_point: str):
    log = s.hits
    rej = [f"hit {int(log.hit[i])}: {log.reason[i].split(':')[0]}" for i in range(len(log.hit))
           if log.input_point_id[i] == input_point and not log.accepted[i]]
    if rej:
        ax.text(0.01, 0.04, "rejected: " + "; ".join(rej), transform=ax.transAxes, color="tab:red", fontsize=8)


def pulse_window_ms(hits, input_point: str, level: float = 0.05):
    """Time span [ms] that shows the force pulses of the hits at one point.

    From one pulse length before the earliest onset to three pulse lengths after the
    latest sample above ``level`` x its hit's peak (so a second pulse of a double hit is
    inside), at least 2 ms wide; None when the point has no hit.
    """
    spans = []
    for h in hits:
        if h.input_point_id != input_point:
            continue
        p = find_pulse(h.force_n, level)
        above = np.flatnonzero(np.abs(h.force_n) > level * p.peak_n)
        last = int(above.max()) if above.size else p.end
        dt = 1e3 / h.sample_rate_hz
        width = max((p.end - p.onset) * dt, dt)
        spans.append((p.onset * dt - width, last * dt + 3 * width))
    if not spans:
        return None
    lo, hi = max(min(s[0] for s in spans), 0.0), max(s[1] for s in spans)
    if hi - lo < 2.0:
        hi = lo + 2.0
    return lo, hi


def plot_hits(hits, log, input_point: str, ax=None):
    """Force records of the hits at one point, the time axis zoomed to the pulses
    (:func:`pulse_window_ms`); rejected hits in red, dashed, with their reason."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3))
    for h, ok, reason in zip(hits, log.accepted, log.reason):
        if h.input_point_id != input_point:
            continue
        t_ms = (h.time_s - h.start_time_s) * 1e3
        if ok:
            ax.plot(t_ms, h.force_n, lw=0.8, label=f"hit {h.hit}")
        else:
            ax.plot(t_ms, h.force_n, "--", color="tab:red", lw=0.8, label=f"hit {h.hit} rejected: {reason.split(':')[0]}")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("force [N]")
    window = pulse_window_ms(hits, input_point)
    if window is not None:
        ax.set_xlim(*window)
    ax.legend(fontsize=7)
    return ax


def write_frf_plots(s: FrfSet, folder, outputs, hits=None) -> list:
    """One PNG per FRF (``frf_<out>_<in>.png``) into ``folder`` via the OutputSet ``outputs``."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from pathlib import Path
    paths = []
    rows = 4 if hits is not None else 3
    # one figure reused for every FRF (creating and laying out a figure per FRF dominates the time)
    fig, ax = plt.subplots(rows, 1, figsize=(7, 2.4 * rows))
    fig.subplots_adjust(left=0.12, right=0.97, top=0.95, bottom=0.07, hspace=0.6)
    try:
        for j, inp in enumerate(s.input_point_id):
            for i, out in enumerate(s.output_point_id):
                for a in ax:
                    a.clear()
                plot_frf(s, i, j, ax=ax[:3])
                if hits is not None:
                    plot_hits(hits, s.hits, inp, ax=ax[3])
                target = Path(folder) / f"frf_{out}_{inp}.png"
                fig.savefig(outputs.add(target), format="png", dpi=80, pil_kwargs=FAST_PNG)
                paths.append(target)
    finally:
        plt.close(fig)
    return paths
