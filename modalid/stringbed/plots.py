"""Plots of a string-bed identification (:class:`modalid.stringbed.fit.StringBedFit`).

Each function draws on an ``ax`` (a new figure when None) and returns it;
display units: m/s, kN/m, N, mm.  :func:`save_plots` writes the set of PNGs
through an :class:`modalid.outputs.OutputSet` (all or none).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from modalid.outputs import FAST_PNG
from modalid.physics.laws import LAWS
from modalid.physics.clamped import integrate_clamped
from modalid.stringbed.core import cor_quantities


def _ax(ax):
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=(6.4, 4.4))
    return ax


def plot_e_bg(fit, ax=None):
    """e_BG of every COR test against inbound speed, with the fit and its 95 % band.

    Outliers are circled in red; tests excluded from the fit are drawn hollow.
    """
    ax = _ax(ax)
    cor, ef = fit.cor, fit.e_bg_fit
    v, e = cor.inbound_speed_m_per_s, cor.e_bg
    t = fit.stringbed.tests
    excluded = np.asarray(t.get("excluded", np.zeros(len(v), bool)), bool)
    flagged = np.asarray(t.get("e_bg_outlier", np.zeros(len(v), bool)), bool)
    ax.plot(v[~excluded], e[~excluded], "o", color="C0", label="COR tests")
    if excluded.any():
        ax.plot(v[excluded], e[excluded], "o", mfc="none", color="C0", label="excluded")
    if flagged.any():
        ax.plot(v[flagged], e[flagged], "o", ms=12, mfc="none", color="C3", label="flagged outlier")
    vv = np.linspace(ef.speed_min_m_per_s, ef.speed_max_m_per_s, 100)
    se = ef.standard_error_at(vv)
    ax.plot(vv, ef(vv), "-", color="C1", label=f"fit ({ef.model})")
    ax.fill_between(vv, ef(vv) - 1.96 * se, ef(vv) + 1.96 * se, color="C1", alpha=0.25, label="95 % band of the fit")
    ax.fill_between(vv, ef(vv) - 1.96 * ef.rms, ef(vv) + 1.96 * ef.rms, color="C1", alpha=0.08,
                    label="95 % scatter of the tests")
    ax.set_xlabel("inbound speed [m/s]")
    ax.set_ylabel("e_BG (ball on clamped strings)")
    ax.set_title("coefficient of restitution on the clamped string bed")
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
    return ax


def plot_force_stiffness(fit, ax=None):
    """F_mean against K of the tests with a contact time, with the law F_GB = f(K_GB).

    The timing error of a test moves its point along dF/F = dK/(2K), not
    vertically: the law was fitted in the contact-time domain.
    """
    ax = _ax(ax)
    sb = fit.stringbed
    t = sb.tests
    if "stiffness_n_per_m" in t:
        K, F = np.asarray(t["stiffness_n_per_m"]), np.asarray(t["mean_force_n"])
        flagged = np.asarray(t["contact_time_outlier"], bool)
    else:  # pragma: no cover - keep_tests=False
        _, K, F = cor_quantities(fit.cor.inbound_speed_m_per_s, fit.cor.rebound_speed_m_per_s,
                                 fit.cor.contact_time_s, sb.ball_mass_kg)
        flagged = np.zeros(K.shape, bool)
    ok = np.isfinite(K)
    if ok.any():
        ax.plot(K[ok] / 1e3, F[ok], "o", color="C0", label="COR tests (from Tc)")
    if (flagged & ok).any():
        ax.plot(K[flagged] / 1e3, F[flagged], "o", ms=12, mfc="none", color="C3", label="flagged outlier")
    if ok.any():
        Kmin, Kmax = float(np.min(K[ok])), float(np.max(K[ok]))
    else:
        law = LAWS[sb.law]
        Kmin = float(law.stiffness(0.0, **sb.params)) or 1e3
        Kmax = float(law.stiffness(law.deflection(2000.0, **sb.params), **sb.params))
    K0 = float(LAWS[sb.law].stiffness(0.0, **sb.params))   # the law's stiffness at zero deflection (F = 0)
    KK = np.linspace(max(0.8 * Kmin, K0), 1.2 * Kmax, 200)
    fits = [(fit.law_fit, f"{fit.law_source} fit (stored)", "-", "C1")]
    if fit.law_source != "dynamic" and fit.dynamic_fit is not None:
        fits.append((fit.dynamic_fit, "dynamic fit", "--", "C2"))
    if fit.law_source != "static" and fit.static_fit is not None:
        fits.append((fit.static_fit, "static fit", ":", "C4"))
    for lf, label, style, color in fits:
        ax.plot(KK / 1e3, LAWS[lf.law].force_of_stiffness(KK, **lf.params), style, color=color, label=label)
    ax.set_xlabel("stiffness K_GB [kN/m]")
    ax.set_ylabel("mean force F_mean [N]")
    ax.set_title(f"restoring-force law ({sb.law}) of ball + strings")
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
    return ax


def plot_static(fit, ax=None):
    """Static load-deflection points with the fitted laws (ball + strings, ball alone)."""
    ax = _ax(ax)
    st = fit.static
    if st is None:
        raise ValueError("no static tests in this fit")
    flagged = np.asarray(fit.stringbed.tests.get("static_outlier", np.zeros(len(st), bool)), bool)
    for spec, color in (("ball_on_strings", "C0"), ("ball", "C2")):
        mk = st.mask(spec)
        if mk.any():
            ax.plot(st.deflection_m[mk] * 1e3, st.force_n[mk], "o", color=color, label=f"{spec} (static)")
    if flagged.any():
        ax.plot(st.deflection_m[flagged] * 1e3, st.force_n[flagged], "o", ms=12, mfc="none", color="C3",
                label="flagged outlier")
    xmax = float(np.max(st.deflection_m)) * 1.1 or 0.05
    xx = np.linspace(0.0, xmax, 200)
    curves = [(fit.law_fit, f"ball + strings, {fit.law_source} fit (stored)", "-", "C1")]
    if fit.static_fit is not None and fit.law_source != "static":
        curves.append((fit.static_fit, "ball + strings, static fit", ":", "C4"))
    if fit.ball_fit is not None:
        curves.append((fit.ball_fit, "ball alone", "--", "C2"))
    for lf, label, style, color in curves:
        ax.plot(xx * 1e3, LAWS[lf.law].force(xx, **lf.params), style, color=color, label=label)
    ax.set_xlabel("deflection [mm]")
    ax.set_ylabel("force [N]")
    ax.set_title("static load-deflection")
    ax.set_ylim(bottom=min(0.0, float(np.min(st.force_n))), top=float(np.max(st.force_n)) * 1.15)
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
    return ax


def plot_timedomain_law(fit, axes=None):
    """The time domain's dynamic law integrated on the clamped bed against the COR tests.

    Two panels over the inbound speed: e_BG and the contact time Tc, the tests
    (dots) and the integrated law (line over the tested range, crosses at the
    tests), with the 95 % band of the integrated curve propagated from the
    parameters' covariance (linearised, by finite differences).
    """
    if axes is None:
        import matplotlib.pyplot as plt
        _, axes = plt.subplots(1, 2, figsize=(10.0, 4.2))
    f = fit.timedomain_fit
    d = f.law
    vv = np.linspace(float(np.min(f.speed_m_per_s)), float(np.max(f.speed_m_per_s)), 40)
    names = d.names
    base = {**d.elastic_params, **d.damping_params}
    sets = [base]
    for k in names:      # one perturbed parameter set a parameter, all integrated in one batch
        p = dict(base)
        p[k] = base[k] + max(1e-6 * abs(base[k]), 1e-12)
        sets.append(p)
    rows = {k: np.repeat([s_[k] for s_ in sets], vv.size) for k in names}
    ne = len(d.elastic_params)
    r = integrate_clamped(d.elastic_law, {k: rows[k] for k in names[:ne]}, d.damping_law,
                          {k: rows[k] for k in names[ne:]}, np.tile(vv, len(sets)), d.ball_mass_kg)
    cor, tc = r["cor"].reshape(len(sets), -1), r["contact_time_s"].reshape(len(sets), -1)
    for ax, y, meas, integ, label, scale in ((axes[0], cor, f.e_bg, f.integrated_e_bg, "e_BG", 1.0),
                                              (axes[1], tc, f.contact_time_s, f.integrated_contact_time_s,
                                               "contact time [ms]", 1e3)):
        J = np.array([(y[j + 1] - y[0]) / max(1e-6 * abs(base[k]), 1e-12) for j, k in enumerate(names)]).T
        band = np.full(vv.shape, np.nan)
        if d.covariance is not None and len(d.covariance_names) == len(names):
            band = 1.96 * np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", J, np.asarray(d.covariance), J), 0.0))
        ax.fill_between(vv, (y[0] - band) * scale, (y[0] + band) * scale, color="C1", alpha=0.25,
                        label="95 % band")
        ax.plot(vv, y[0] * scale, "-", color="C1", label=f"integrated: {d.describe()}")
        ok = np.isfinite(meas)
        ax.plot(f.speed_m_per_s[ok], meas[ok] * scale, "o", color="C0", label="COR tests")
        ax.plot(f.speed_m_per_s[ok], integ[ok] * scale, "x", color="C3", label="integrated at the tests")
        ax.set_xlabel("inbound speed [m/s]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    q = d.quality
    axes[0].set_title(f"e_BG: rms {q['e_bg_rms']:.4f}, max {q['e_bg_max_abs']:.4f}")
    if "contact_time_rms_relative" in q:
        axes[1].set_title(f"Tc: rms {100 * q['contact_time_rms_relative']:.2f} %, "
                          f"max {100 * q['contact_time_max_relative']:.2f} %")
    axes[0].legend(fontsize=8)
    return axes


def plot_files(fit) -> list[tuple]:
    """(file name, draw(axes), subplots, figure size [in]) of every plot of ``fit``, in order (:func:`save_plots`)."""
    todo = [("stringbed_e_bg.png", lambda ax: plot_e_bg(fit, ax=ax), 1, (6.4, 4.4)),
            ("stringbed_force_stiffness.png", lambda ax: plot_force_stiffness(fit, ax=ax), 1, (6.4, 4.4))]
    if fit.static is not None:
        todo.append(("stringbed_static.png", lambda ax: plot_static(fit, ax=ax), 1, (6.4, 4.4)))
    if getattr(fit, "timedomain_fit", None) is not None:
        todo.append(("stringbed_timedomain_law.png", lambda axes: plot_timedomain_law(fit, axes=axes), 2,
                     (10.0, 4.2)))
    return todo


def render_plots(fit, names=None) -> list[tuple[str, bytes]]:
    """The PNG files ``names`` (default: every one of :func:`plot_files`) as (file name, bytes), drawn outside
    pyplot (no window whatever the backend)."""
    import io

    from matplotlib.figure import Figure
    out = []
    for name, draw, ncols, size in plot_files(fit):
        if names is not None and name not in names:
            continue
        fig = Figure(figsize=size)
        axes = fig.subplots(1, ncols)
        draw(axes)
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=110, pil_kwargs=FAST_PNG)
        out.append((name, buf.getvalue()))
    return out


def write_rendered(rendered, folder, outputs) -> list[Path]:
    """Write the (file name, bytes) of :func:`render_plots` into ``folder`` through ``outputs`` (an OutputSet)."""
    written = []
    for name, data in rendered:
        with open(outputs.add(Path(folder) / name), "wb") as fh:
            fh.write(data)
        written.append(Path(folder) / name)
    return written


def save_plots(fit, folder, outputs, helper=None, while_waiting=None) -> list[Path]:
    """Write the string-bed plots as PNGs into ``folder`` through ``outputs`` (an OutputSet).

    Files: ``stringbed_e_bg.png``, ``stringbed_force_stiffness.png`` (when contact
    times or static points gave a law), ``stringbed_static.png`` (with static
    tests) and ``stringbed_timedomain_law.png`` (the time domain's law integrated
    against the tests, :func:`plot_timedomain_law`).  ``helper``: a
    :class:`modalid.workers.Prepared` of two processes
    (:func:`modalid.stringbed.plots_helper.prepare`) that draws
    them, half each, while this process runs ``while_waiting()``.
    """
    names = [f[0] for f in plot_files(fit)]
    if helper is None:
        if while_waiting is not None:
            while_waiting()
        return write_rendered(render_plots(fit, names), folder, outputs)
    written = {}
    helper.run([(render_plots, (fit, names[0::2])), (render_plots, (fit, names[1::2]))],
               while_waiting=while_waiting,
               on_result=lambda k, files: written.setdefault(k, write_rendered(files, folder, outputs)))
    return sorted((p for w in written.values() for p in w), key=lambda p: names.index(p.name))
