"""Outputs of ``impact compare-methods``: the self-contained index.html, the
CSV tables and the printed summary of a :class:`impact.analysis.compare_methods.MethodComparison`."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from impact.timedomain.quantities import QUANTITIES
from impact.points import LOCATIONS
from impact.views import html
from impact.views.timedomain_plots import plot_centreline_methods, plot_clamped_check, plot_difference_map, plot_force_history, plot_mode_amplitudes
from modalid.outputs import OutputSet

SUMMARY_COLUMNS = ("quantity", "where", "approximate", "timedomain", "difference", "ratio", "unit")


def _conditions(cmp) -> str:
    """The conditions in words, without the method (both are run)."""
    text = html.conditions_text(cmp.conditions, cmp.properties.grip_axis_from_butt_m)
    return text.replace(f"; {cmp.conditions.method} method", "").replace(f"{cmp.conditions.method} method", "")


def _fmt(v, scale=1.0, digits=4):
    return "" if v is None or not np.isfinite(v) else f"{scale * v:.{digits}g}"


def summary_lines(cmp) -> list[str]:
    """Printed summary: each quantity at centre, top, throat by both methods."""
    lines = [f"{cmp.racket}: approximate vs time-domain; {_conditions(cmp)}"
             + (" (no modes: rigid frame)" if cmp.rigid else "")]
    for r in cmp.summary():
        if r["where"] in ("centre", "top", "throat"):
            u = f" {r['unit']}" if r["unit"] else ""
            ratio = _fmt(r["ratio"])
            ratio = f"ratio {ratio}" if ratio else "no ratio: both zero" if r["approximate"] == 0 == r["timedomain"] \
                else "no ratio"
            lines.append(f"  {r['quantity']:>6} at {r['where']:<7} approximate {_fmt(r['approximate'], r['scale'])}{u}"
                         f", time domain {_fmt(r['timedomain'], r['scale'])}{u} ({ratio})")
    return lines


def clamped_text(cl) -> str:
    """Words on the clamped-bed check: e_BG and contact times of the integrated law against the tests."""
    dynamic = bool(cl.get("dynamic_law", False))
    if dynamic:
        text = ("The string bed's own test (frame clamped, M_r infinite). The time domain runs on the string bed's "
                "dynamic law, fitted so that its integration reproduces the COR tests. ")
    else:
        dev = float(np.nanmax(np.abs(cl["timedomain_cor"] / cl["e_bg"] - 1.0)))
        text = ("The string bed's own test (frame clamped, M_r infinite). The model has no dynamic law: the time "
                "domain runs on Kawazoe's law with damping calibrated to e_BG, which it returns by construction "
                f"(largest relative deviation {dev:.1e}). ")
    tc = cl.get("test_contact_time_s")
    if tc is not None and np.any(np.isfinite(tc)):
        v = cl["test_speed_m_per_s"]
        ok = np.isfinite(tc)
        ra = np.interp(v[ok], cl["speed_m_per_s"], cl["approximate_contact_time_s"]) / tc[ok]
        rt = cl["test_timedomain_contact_time_s"][ok] / tc[ok]
        de = np.abs(cl["test_timedomain_cor"] - cl["test_cor"])
        text += (f"Against the {int(ok.sum())} measured contact times of the COR tests, the approximate method's "
                 f"Tc is {np.mean(ra):.3f} of the measured on average and the time domain's {np.mean(rt):.3f} "
                 f"(largest |Tc / Tc measured - 1| {np.max(np.abs(rt - 1)):.3f}; largest |e_BG - e_BG measured| "
                 f"{np.nanmax(de):.4f}). ")
        if not dynamic:
            text += ("A law fitted through the approximate relations (K = pi^2 m_B / Tc^2 at the mean force) is not "
                     "the law whose integration reproduces the measured contact times: fit the dynamic law with "
                     "'modalid stringbed'.")
    else:
        text += "The model file holds no measured contact times to compare with."
    return text


def summary_table(cmp):
    """The summary rows as a DataFrame (SI values)."""
    import pandas as pd
    si_unit = {"ms": "s"}     # the display unit of a quantity -> the SI unit of the stored values
    rows = [{k: (si_unit.get(r[k], r[k]) if k == "unit" else r[k]) for k in SUMMARY_COLUMNS} for r in cmp.summary()]
    return pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))


def page_html(cmp) -> str:
    """The comparison page: summary table, centreline plots, difference maps, notes."""
    import matplotlib.pyplot as plt

    rows = []
    for r in cmp.summary():
        u = r["unit"]
        rows.append({"quantity": r["quantity"] + (f" [{u}]" if u else ""), "where": r["where"],
                     "approximate": _fmt(r["approximate"], r["scale"]), "time domain": _fmt(r["timedomain"], r["scale"]),
                     "difference": _fmt(r["difference"], r["scale"], 3), "ratio": _fmt(r["ratio"], 1.0, 4)})
    cols = ("quantity", "where", "approximate", "time domain", "difference", "ratio")
    sections = [(None, html.paragraph(
        f"Racket {cmp.racket}; {_conditions(cmp)}. "
        "The approximate method is Kawazoe's (linear spring of the stiffness at the mean force, half-sine force "
        "on the rigid reduced mass, vibration energy from the pulse spectrum). The time-domain method integrates "
        "the ball on the string bed's dynamic law (restoring force + hysteresis term fitted by integrating the COR "
        "tests; without one, Kawazoe's law with damping calibrated to e_BG) against the racket's rigid body and "
        "modes until the force returns to zero."
        + (" This racket has no modes: the frame is rigid in both methods." if cmp.rigid else "")))]
    sections.append(("Summary", html.table(rows, cols, text_columns={"quantity", "where"})))
    figs = []
    for sym, label, unit, scale in QUANTITIES:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        plot_centreline_methods(cmp, sym, ax=ax)
        figs.append(html.figure(fig, caption=f"{label} along the centreline by both methods"))
    sections.append(("Along the centreline", "".join(figs)))
    if cmp.histories:
        figs = []
        for loc, h in zip(LOCATIONS, cmp.histories):
            fig, ax = plt.subplots(figsize=(6.4, 4.2))
            plot_force_history(h, ax=ax, title=f"{loc} (x = {100 * h['x_m']:.1f} cm)")
            figs.append(html.figure(fig, caption=f"Contact force at the {loc}: integrated, and the approximate "
                                                 "method's half-sine (Kawazoe, Fig. 4)"))
        for loc, h in zip(LOCATIONS, cmp.histories):
            if h.get("modes") is not None:
                fig, ax = plt.subplots(figsize=(6.4, 4.2))
                plot_mode_amplitudes(h["modes"], 0, ax=ax, title=f"impact at the {loc}")
                figs.append(html.figure(fig, caption=f"Mode 1 velocity amplitude at the model points after an "
                                                     f"impact at the {loc}, both methods (Kawazoe, Fig. 5)"))
        sections.append(("Force pulses and frame vibration at the centre, top and throat", "".join(figs)))
    cl = cmp.clamped
    if cl:
        figs = []
        for q, what in (("contact_time", "contact time"), ("peak_force", "peak force")):
            fig, ax = plt.subplots(figsize=(6.4, 4.2))
            plot_clamped_check(cl, ax=ax, quantity=q)
            figs.append(html.figure(fig, caption=f"The ball on the head-clamped string bed: {what} by both methods "
                                                 "over the tested speeds, with the COR tests stored in the model"))
        text = clamped_text(cl)
        sections.append(("String bed on the clamped frame", html.paragraph(text) + "".join(figs)))
    figs = []
    n_grid = int(np.isfinite(cmp.sets["grid"]["approximate"]["cor"]).sum())
    for sym, label, unit, scale in QUANTITIES:
        fig, ax = plt.subplots(figsize=(5.0, 6.0))
        plot_difference_map(cmp, sym, ax=ax)
        figs.append(html.figure(fig, caption=f"{label}: time domain minus approximate over the face "
                                             f"({n_grid} grid points, step {1e3 * cmp.grid_step_m:g} mm)"))
    sections.append(("Across the face", "".join(figs)))
    sections.append(("Notes", html.items([
        "E1/E0: the energy left in the modes at separation over E0 = mu U^2 / 2 (time domain); the pulse "
        "spectrum's (1/2) sum phi^2 S(f_k)^2 over E0 (approximate).",
        "e_r: relative separation speed of the ball and the rigid-body motion of the impact point over the "
        "approach speed (time domain); sqrt(e_BG^2 - E1/E0) (approximate).",
        "The time domain's energy balance E0 (1 - e_r^2) = E1 + E2 + D also counts D, the energy the modal "
        "damping dissipates during contact; its e_r can exceed e_BG where frame compliance lowers the "
        "deformation rate of ball and strings and so their loss.",
        "comparison.csv holds every point of the centreline, the grid and the named locations, both methods and "
        "their difference (time domain minus approximate), in SI units.",
    ])))
    return html.page(f"{cmp.racket}: approximate vs time-domain impact predictions", sections)


def write_outputs(cmp, directory) -> list[Path]:
    """Write index.html, comparison.csv and summary.csv into ``directory`` (all or none)."""

    d = Path(directory)
    text = page_html(cmp)
    with OutputSet() as outs:
        cmp.table().to_csv(outs.add(d / "comparison.csv"), index=False, float_format="%.9g")
        summary_table(cmp).to_csv(outs.add(d / "summary.csv"), index=False, float_format="%.9g")
        html.write_page(outs.add(d / "index.html"), text)
    return [d / "index.html", d / "comparison.csv", d / "summary.csv"]
