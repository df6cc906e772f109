"""Plots of the method comparison and of time-domain impact histories.

Every function draws on ``ax`` (a new figure when None) and returns it; values
are SI in, display units out (cm, ms, kN).  The computations live in
:mod:`impact.analysis.compare_methods` and :mod:`impact.analysis.histories`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from impact.timedomain.quantities import QUANTITIES, quantity
from impact.views.plotting import axes, finish
from modalid.outputs import FAST_PNG

CM = 100.0
STYLE = {"approximate": dict(color="tab:blue", ls="--", label="approximate (Kawazoe)"),
         "timedomain": dict(color="tab:red", ls="-", label="time domain (integrated)")}


def _axes(ax, figsize=(6.4, 4.2)):
    return axes(ax, figsize)   # the time-domain figures' default size


def _meta(symbol):
    for sym, label, unit, scale in QUANTITIES:
        if sym == symbol:
            return label, unit, scale
    raise KeyError(symbol)


def plot_centreline_methods(comparison, symbol, ax=None, title=None):
    """A quantity along the centreline by both methods.

    Parameters
    ----------
    comparison : impact.analysis.compare_methods.MethodComparison
    symbol : "Tc", "E1/E0", "e_r", "e" or "V_B"
    """
    ax = _axes(ax)
    label, unit, scale = _meta(symbol)
    preds = comparison.sets["centreline"]
    for method, p in preds.items():
        ax.plot(CM * np.asarray(p["x_m"]), scale * quantity(p, symbol), lw=1.8, **STYLE[method])
    ax.set_xlabel("impact location x from the butt along the centreline [cm]")
    ax.set_ylabel(label + (f" [{unit}]" if unit else ""))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or f"{comparison.racket}: {label}", fontsize=10)
    return ax


def difference_scale(d, cmap="RdBu_r"):
    """Levels, norm and colour map of a difference map that use the whole colour scale.

    Zero is always white.  Differences of both signs get the diverging map with zero at its
    centre and each half stretched to its own extreme (:class:`~matplotlib.colors.TwoSlopeNorm`);
    differences of one sign get only the half of the map of that sign, from 0 to the extreme.
    Levels fall at round numbers.
    """
    import matplotlib as mpl
    from matplotlib.colors import ListedColormap, TwoSlopeNorm
    from matplotlib.ticker import MaxNLocator
    d = np.asarray(d, dtype=float)
    lo = float(np.min(d)) if d.size else -1.0
    hi = float(np.max(d)) if d.size else 1.0
    lo, hi = min(lo, 0.0), max(hi, 0.0)
    if hi - lo <= 0:
        lo, hi = -1.0, 1.0
    levels = MaxNLocator(nbins=14, steps=[1, 2, 2.5, 5, 10], symmetric=False).tick_values(lo, hi)
    levels = levels[(levels >= lo - 1e-12 * (hi - lo)) | (np.arange(levels.size) == 0)]
    if levels[0] > lo:
        levels = np.r_[lo, levels]
    if levels[-1] < hi:
        levels = np.r_[levels, hi]
    base = mpl.colormaps[cmap] if isinstance(cmap, str) else cmap
    if lo < 0 < hi:
        return levels, TwoSlopeNorm(vmin=lo, vcenter=0.0, vmax=hi), base
    half = np.linspace(0.5, 1.0, 128) if hi > 0 else np.linspace(0.0, 0.5, 128)
    return levels, mpl.colors.Normalize(vmin=lo, vmax=hi), ListedColormap(base(half))


def plot_difference_map(comparison, symbol, ax=None, title=None, cmap="RdBu_r"):
    """Time domain minus approximate of a quantity over the face (grid points), with the racket outline."""
    import matplotlib.pyplot as plt

    from impact.views.plotting import draw_racket_outline

    ax = _axes(ax, figsize=(5.0, 6.0))
    label, unit, scale = _meta(symbol)
    preds = comparison.sets["grid"]
    a, t = preds["approximate"], preds["timedomain"]
    d = scale * (quantity(t, symbol) - quantity(a, symbol))
    ok = np.isfinite(d)
    x, y = np.asarray(a["x_m"])[ok], np.asarray(a["y_m"])[ok]
    levels, norm, cmap = difference_scale(d[ok], cmap)
    if ok.sum() >= 3 and len(np.unique(x)) > 1 and len(np.unique(y)) > 1:
        cs = ax.tricontourf(CM * y, CM * x, d[ok], levels=levels, cmap=cmap, norm=norm)
    else:
        cs = ax.scatter(CM * y, CM * x, c=d[ok], cmap=cmap, norm=norm)
    plt.colorbar(cs, ax=ax, shrink=0.8, label=f"{symbol}: time domain - approximate" + (f" [{unit}]" if unit else ""))
    draw_racket_outline(comparison.properties, ax=ax)
    ax.set_xlabel("y [cm]")
    ax.set_ylabel("x from the butt [cm]")
    xc, a_ = comparison.properties.head_center_from_butt_m, comparison.properties.head_semi_axis_long_m
    ax.set_ylim(CM * (xc - 1.25 * a_), CM * (xc + 1.1 * a_))
    ax.set_title(title or f"{comparison.racket}: difference in {label}", fontsize=10)
    return ax


def plot_clamped_check(clamped, ax=None, quantity="contact_time", title=None):
    """The ball on the clamped string bed vs speed: both methods and the measured COR tests.

    Parameters
    ----------
    clamped : dict
        :func:`impact.analysis.compare_methods.clamped_check`.
    quantity : "contact_time" or "peak_force"
    """
    ax = _axes(ax)
    key, scale, label = {"contact_time": ("contact_time_s", 1e3, "contact time on the clamped bed [ms]"),
                         "peak_force": ("peak_force_n", 1e-3, "peak force on the clamped bed [kN]")}[quantity]
    U = clamped["speed_m_per_s"]
    for method in ("approximate", "timedomain"):
        ax.plot(U, scale * clamped[f"{method}_{key}"], lw=1.8, **STYLE[method])
    tv = clamped.get(f"test_{key}")
    if tv is not None and np.any(np.isfinite(tv)):
        ax.plot(clamped["test_speed_m_per_s"], scale * tv, "ko", ms=4, label="COR tests (measured)")
    return finish(ax, "ball speed onto the clamped string bed [m/s]", label, title)


def pulse_end_s(history):
    """The longer of the two pulses [s]: the integrated contact and the approximate half-sine."""
    t = np.asarray(history["time_s"])
    contact = np.asarray(history["in_contact"], bool)
    ends = [float(t[contact].max())] if contact.any() else []
    if history.get("contact_time_s") is not None and np.isfinite(history["contact_time_s"]):
        ends.append(float(history["contact_time_s"]))
    if "approximate_force_n" in history:
        Fa = np.asarray(history["approximate_force_n"])
        if np.any(Fa > 0):
            ends.append(float(t[Fa > 0].max()))
    return max(ends) if ends else float(t.max())


def plot_force_history(history, ax=None, title=None):
    """Contact force vs time, integrated, with the approximate half-sine pulse (seed Fig. 4, integrated).

    The time axis spans the pulses: 0 to 1.3 x the longer of the two contact times.
    """
    ax = _axes(ax)
    t = np.asarray(history["time_s"])
    F = np.asarray(history["force_n"])
    contact = np.asarray(history["in_contact"], bool)
    ax.plot(1e3 * t[contact], 1e-3 * F[contact], **STYLE["timedomain"])
    if "approximate_force_n" in history:
        ax.plot(1e3 * t, 1e-3 * np.asarray(history["approximate_force_n"]), **STYLE["approximate"])
    ax.set_xlim(0.0, 1.3e3 * pulse_end_s(history))
    return finish(ax, "time [ms]", "contact force [kN]", title)


def plot_deformation_history(history, ax=None, title=None):
    """Deformation of ball + strings vs time during contact [mm]."""
    ax = _axes(ax)
    t = np.asarray(history["time_s"])
    contact = np.asarray(history["in_contact"], bool)
    ax.plot(1e3 * t[contact], 1e3 * np.asarray(history["deformation_m"])[contact], color="tab:red")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("deformation of ball + strings [mm]")
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def plot_frame_velocity_history(history, ax=None, title=None):
    """Velocity of the frame at the impact point: total (rigid + modes) and the modes' part (seed Fig. 5)."""
    ax = _axes(ax)
    t = 1e3 * np.asarray(history["time_s"])
    ax.plot(t, np.asarray(history["frame_velocity_m_per_s"]), color="0.3", lw=1.2, label="frame at impact point")
    ax.plot(t, np.asarray(history["vibration_velocity_m_per_s"]), color="tab:red", lw=1.2,
            label="vibration part (modes)")
    tsep = history.get("contact_time_s")
    if tsep is not None and np.isfinite(tsep):
        ax.axvline(1e3 * tsep, color="k", lw=0.8, ls=":", label="separation")
    return finish(ax, "time [ms]", "velocity along z [m/s]", title)


def plot_mode_amplitudes(modes, mode=0, ax=None, title=None, region=None):
    """Velocity amplitude of one mode at the model points after impact, both methods (seed Fig. 5).

    Parameters
    ----------
    modes : dict
        ``history["modes"]`` of :func:`impact.analysis.histories.impact_histories`.
    mode : int
        0-based mode index.
    region : "frame", "face" or None
        Only the points of that region, or (None) both: frame points with open markers
        joined along x, face points filled (several face points share an x).
    """
    ax = _axes(ax)
    xy = modes["point_xy_m"]
    reg = np.asarray(modes.get("point_region", ["face"] * len(xy)))
    order = np.lexsort((xy[:, 1], xy[:, 0]))
    for method, key, mk in (("approximate", "approximate_m_per_s", "s"), ("timedomain", "timedomain_m_per_s", "o")):
        st = dict(STYLE[method])
        for r in ("frame", "face"):
            if region not in (None, r):
                continue
            sel = order[reg[order] == r]
            if sel.size == 0:
                continue
            style = dict(marker=mk, ms=5, color=st["color"], label=f"{st['label']}, {r} points")
            if r == "frame":
                ax.plot(CM * xy[sel, 0], modes[key][sel, mode], ls=st["ls"], lw=0.8, mfc="none", **style)
            else:
                ax.plot(CM * xy[sel, 0], modes[key][sel, mode], ls="none", **style)
    ax.axhline(0, color="0.6", lw=0.6)
    return finish(ax, "model point x from the butt [cm]",
                  f"mode {mode + 1} ({modes['frequency_hz'][mode]:.0f} Hz)\nvelocity amplitude [m/s]", title)


def plot_mode_amplitudes_on_face(modes, mode=0, properties=None, axs=None):
    """Velocity amplitude of one mode at the face points, drawn on the face: approximate and
    integrated side by side on one symmetric colour scale (the seed's Fig. 5 over the head)."""
    import matplotlib.pyplot as plt
    from impact.views.plotting import draw_racket_outline
    if axs is None:
        _, axs = plt.subplots(1, 2, figsize=(7.0, 4.5))
    xy = modes["point_xy_m"]
    face = np.asarray(modes.get("point_region", ["face"] * len(xy))) == "face"
    vals = {k: np.asarray(modes[k])[face, mode] for k in ("approximate_m_per_s", "timedomain_m_per_s")}
    lim = max(float(np.max(np.abs(v))) for v in vals.values()) if face.any() else 1.0
    lim = lim or 1.0
    sc = None
    for ax, (method, key) in zip(axs, (("approximate", "approximate_m_per_s"), ("timedomain", "timedomain_m_per_s"))):
        if properties is not None:
            draw_racket_outline(properties, ax=ax, lw=1.2)
            xc, a = properties.head_center_from_butt_m, properties.head_semi_axis_long_m
            ax.set_ylim(CM * (xc - 1.15 * a), CM * (xc + 1.1 * a))
        sc = ax.scatter(CM * xy[face, 1], CM * xy[face, 0], c=vals[key], cmap="RdBu_r", vmin=-lim, vmax=lim,
                        s=45, edgecolors="k", zorder=3)
        ax.set_aspect("equal")
        ax.set_xlabel("y [cm]")
        ax.set_title(f"face points, {method.replace('timedomain', 'time domain')}", fontsize=9)
    axs[0].set_ylabel("x from the butt [cm]")
    if sc is not None:
        axs[0].figure.colorbar(sc, ax=list(axs), shrink=0.85,
                               label=f"mode {mode + 1} velocity amplitude [m/s]")
    return axs


def history_figure(history, title="", properties=None):
    """The history panels in one figure: force, deformation, frame velocity and, with modes,
    mode 1 at the frame points (along x) and at the face points (on the face, both methods)."""
    import matplotlib.pyplot as plt
    modes = history.get("modes")
    n = 3 if modes is None else 5
    fig = plt.figure(figsize=(7.0, 3.0 * n), constrained_layout=True)
    grid = fig.add_gridspec(n, 2, height_ratios=[1, 1, 1] + ([1, 1.5] if modes is not None else []))
    axs = [fig.add_subplot(grid[k, :]) for k in range(3)]
    plot_force_history(history, ax=axs[0], title=title)
    plot_deformation_history(history, ax=axs[1])
    plot_frame_velocity_history(history, ax=axs[2])
    if modes is not None:
        ax = fig.add_subplot(grid[3, :])
        plot_mode_amplitudes(modes, 0, ax=ax, region="frame", title="mode 1 at the frame points (handle, throat, rim)")
        plot_mode_amplitudes_on_face(modes, 0, properties, axs=[fig.add_subplot(grid[4, 0]),
                                                                fig.add_subplot(grid[4, 1])])
    return fig


def write_histories(racket, points, conditions, directory, after_s=None, outs=None) -> list[Path]:
    """Write ``history_<k>.csv``, ``history_<k>.png`` (and ``history_<k>_modes.csv``) per point (all or none).

    k is the point's 1-based position in ``points`` (the order of ``--at``).
    ``outs``: an open :class:`modalid.outputs.OutputSet` to join (so that the
    histories and the caller's other outputs appear together or not at all);
    by default the histories are their own set.
    """
    import pandas as pd

    from impact.analysis.histories import DEFAULT_AFTER_S, HISTORY_COLUMNS, impact_histories, mode_table
    from modalid.outputs import OutputSet

    hs = impact_histories(racket, points, conditions, after_s=DEFAULT_AFTER_S if after_s is None else after_s)
    d = Path(directory)
    written = []
    import contextlib
    with (OutputSet() if outs is None else contextlib.nullcontext(outs)) as outs:
        for h in hs:
            k = h["index"] + 1
            csv = d / f"history_{k}.csv"
            df = pd.DataFrame({c: h[c] for c in HISTORY_COLUMNS})
            df.to_csv(outs.add(csv), index=False, float_format="%.9g")
            fig = history_figure(h, title=f"impact at x = {100 * h['x_m']:.1f} cm, y = {100 * h['y_m']:.1f} cm: "
                                          f"Tc {1e3 * h['contact_time_s']:.2f} ms integrated, "
                                          f"{1e3 * h['approximate_contact_time_s']:.2f} ms approximate")
            png = d / f"history_{k}.png"
            try:
                fig.savefig(outs.add(png), format="png", dpi=110, pil_kwargs=FAST_PNG)
            finally:
                import matplotlib.pyplot as plt
                plt.close(fig)
            written += [csv, png]
            if h["modes"] is not None:
                mcsv = d / f"history_{k}_modes.csv"
                mode_table(h["modes"]).to_csv(outs.add(mcsv), index=False, float_format="%.9g")
                written.append(mcsv)
    return written
