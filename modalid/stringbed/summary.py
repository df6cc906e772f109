"""The words of a string-bed identification: the summary ``modalid stringbed`` prints."""
from __future__ import annotations

import numpy as np

from modalid.physics.laws import LAWS
from modalid.stringbed.core import OUTLIER_Z, LawFit

#: the most tests the summary's table of the time-domain law lists
TABLE_ROWS = 25


def _fmt_params(fit: LawFit) -> str:
    law = LAWS[fit.law]
    out = []
    for n, u in zip(law.params, law.units):
        out.append(f"{n} = {fit.params[n]:.5g} +- {fit.standard_errors[n]:.2g}" + ("" if u == "1" else f" {u}"))
    s = ", ".join(out)
    if len(fit.names) == 2:
        s += f" (correlation {fit.correlation[0, 1]:+.2f})"
    return s


def _range(a, b) -> str:
    """'a-b' to 4 decimals, one number when both read the same (a constant e_BG)."""
    return f"{a:.4f}" if f"{a:.4f}" == f"{b:.4f}" else f"{a:.4f}-{b:.4f}"


def summary_lines(r) -> list[str]:
    """Lines of the summary of a :class:`modalid.stringbed.fit.StringBedFit`: e_BG, law with standard errors, range,
    outliers, static vs dynamic."""
    sb, e = r.stringbed, r.e_bg_fit
    n_t = int(r.cor.has_contact_time.sum())
    head = f"string bed from {r.cor.path}: {len(r.cor)} COR test(s), {n_t} with a contact time"
    if r.static is not None:
        head += (f"; {int(r.static.mask('ball_on_strings').sum())} static ball_on_strings and "
                 f"{int(r.static.mask('ball').sum())} ball point(s) from {r.static.path}")
    lines = [head]
    if e.model == "constant":
        lines.append(f"  e_BG = {e.intercept:.4f} +- {e.standard_errors['e_bg_intercept']:.2g} (constant; "
                     f"scatter of the tests {e.rms:.3f})")
    else:
        lines.append(f"  e_BG = {e.intercept:.4f} +- {e.standard_errors['e_bg_intercept']:.2g} + "
                     f"({e.slope_s_per_m:.3e} +- {e.standard_errors['e_bg_slope_s_per_m']:.1e}) s/m * speed "
                     f"(linear; scatter {e.rms:.3f})")
    lines.append(f"  tested speeds {sb.speed_min_m_per_s:.2f}-{sb.speed_max_m_per_s:.2f} m/s "
                 f"(e_BG {_range(float(sb.e_bg(sb.speed_min_m_per_s)), float(sb.e_bg(sb.speed_max_m_per_s)))}); "
                 f"ball {sb.ball_mass_kg * 1e3:.1f} g")
    lines.append(f"  law {r.law_fit.law} from the {r.law_source} fit: {_fmt_params(r.law_fit)}")
    if r.dynamic_fit is not None and r.law_source != "dynamic":
        lines.append(f"    dynamic (contact times): {_fmt_params(r.dynamic_fit)}")
    if r.dynamic_fit is not None:
        lines.append(f"    contact-time residuals: {r.dynamic_fit.rms * 1e3:.3f} ms rms over {r.dynamic_fit.n} test(s)")
    if r.static_fit is not None:
        if r.law_source != "static":
            lines.append(f"    static (ball_on_strings): {_fmt_params(r.static_fit)}")
        lines.append(f"    static force residuals: {r.static_fit.rms:.3g} N rms over {r.static_fit.n} point(s)")
    if r.disagreement is not None:
        d = r.disagreement
        zs = ", ".join(f"{k} {v:+.1f}" for k, v in d.z.items())
        lines.append(f"  static vs dynamic: {d.sigma:.1f} sigma apart (chi2 {d.chi2:.3g}, {d.dof} dof, "
                     f"p {d.p_value:.3g}; "
                     f"z {zs}); contact time at {d.speed_m_per_s:.1f} m/s {d.contact_time_dynamic_s * 1e3:.3f} ms "
                     f"dynamic vs {d.contact_time_static_s * 1e3:.3f} ms static "
                     f"({100 * d.contact_time_relative:+.1f} %)")
    if r.ball_fit is not None:
        lines.append(f"  ball's own law ({r.ball_fit.law}): {_fmt_params(r.ball_fit)}; "
                     f"residuals {r.ball_fit.rms:.3g} N rms")
    ratio = r.peak_force_ratio()
    if ratio is not None:
        lines.append(f"  measured peak force / half-sine pi F_mean/2: median {ratio:.3f}")
    lines += timedomain_lines(r.timedomain_fit)
    if r.outliers:
        lines.append(f"  {len(r.outliers)} outlier(s) (studentised residual beyond the 5 % Bonferroni threshold "
                     f"of Student's t, at least {OUTLIER_Z}):")
        lines += [f"    {o.describe()}" for o in r.outliers]
    else:
        lines.append("  no outliers")
    return lines


def timedomain_lines(f) -> list[str]:
    """Summary of the time domain's law (a :class:`modalid.stringbed.dynamic.DynamicFit` or None): parameters +-
    standard errors, integrated vs measured per test."""
    if f is None:
        return ["  no dynamic law for the time domain (it needs contact times or static ball_on_strings points); "
                "the time domain will run on the law above"]
    d = f.law
    ps = ", ".join(f"{k} = {v:.5g} +- {d.standard_errors.get(k, float('nan')):.2g}" for k, v in d.params.items())
    q = d.quality
    out = [f"  time-domain law (fitted by integrating the tests): {d.describe()}: {ps}"]
    others = [c for c in f.candidates if not c["chosen"]]
    if others:
        chosen = next(c for c in f.candidates if c["chosen"])
        how = "BIC and the static tests" if "static_rms_n" in chosen and others[0]["bic"] < chosen["bic"] else "BIC"
        out.append(f"    chosen by {how} over {len(f.candidates)} families (next: {others[0]['family']}, "
                   f"dBIC {others[0]['bic'] - chosen['bic']:+.1f})")
    tline = (f"contact time rms {100 * q['contact_time_rms_relative']:.2f} %, max "
             f"{100 * q['contact_time_max_relative']:.2f} %; " if "contact_time_rms_relative" in q else "")
    out.extend(f"    {n}" for n in f.notes)
    out.append(f"    integrated vs measured: {tline}e_BG rms {q['e_bg_rms']:.4f}, max {q['e_bg_max_abs']:.4f}")
    rows = np.argsort(f.speed_m_per_s, kind="stable")
    if rows.size > TABLE_ROWS:
        rows = rows[np.unique(np.round(np.linspace(0, rows.size - 1, TABLE_ROWS)).astype(int))]
        out.append(f"    {rows.size} of the {f.speed_m_per_s.size} tests, evenly by speed:")
    out.append("    speed [m/s]  e_BG measured  integrated   Tc measured [ms]  integrated [ms]")
    for i in rows:
        tc = f.contact_time_s[i]
        tm = f"{tc * 1e3:16.3f}" if np.isfinite(tc) else f"{'-':>16}"
        out.append(f"    {f.speed_m_per_s[i]:11.2f}  {f.e_bg[i]:13.4f}  {f.integrated_e_bg[i]:10.4f}   {tm}  "
                   f"{f.integrated_contact_time_s[i] * 1e3:15.3f}")
    return out
