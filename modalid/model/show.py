"""Human summaries of model files, in display units."""
from __future__ import annotations

import json

import numpy as np

from modalid import units
from modalid.data import RacketModel
from modalid.model.file import read_model
from modalid.model.properties import parallel_axis_warning
from modalid.hdf5 import open_hdf5, schema_of
from modalid.io.frf_set import describe_frf_file


def describe_properties(p) -> list[str]:
    rows = [
        ("total length", f"{p.length_m / units.MM:.0f} mm"),
        ("face area", f"{p.face_area_m2 / units.CM2:.0f} cm^2 ({p.face_area_m2 / units.SQ_IN:.0f} sq in); "
                      f"head ellipse {p.head_ellipse_area_m2 / units.CM2:.0f} cm^2"),
        ("mass", f"{p.mass_kg / units.G:.1f} g"),
        ("centre of gravity from butt", f"{p.cg_from_butt_m / units.MM:.1f} mm"),
        ("I_GY about the CG", f"{p.inertia_cg_kg_m2 / units.G_M2:.2f} g m^2"),
        ("I_GR about the grip axis", "not given" if p.inertia_grip_kg_m2 is None else
         f"{p.inertia_grip_kg_m2 / units.G_M2:.2f} g m^2 (parallel-axis rule: "
         f"{p.parallel_axis_grip_inertia_kg_m2() / units.G_M2:.2f} g m^2)"),
        ("grip axis from butt", f"{p.grip_axis_from_butt_m / units.MM:.0f} mm"),
        ("I_GX about the long axis", f"{p.inertia_long_axis_kg_m2 / units.G_M2:.3f} g m^2"),
        ("string tension", "not given" if p.string_tension_n is None else
         f"{p.string_tension_n:.0f} N ({p.string_tension_n / units.LBF:.0f} lb)"),
        ("head ellipse", f"centre {p.head_center_from_butt_m / units.MM:.0f} mm from butt, semi-axes "
                         f"{p.head_semi_axis_long_m / units.MM:.0f} x {p.head_semi_axis_cross_m / units.MM:.0f} mm"),
    ]
    w = max(len(r[0]) for r in rows)
    out = [f"  {k:<{w}}  {v}" for k, v in rows]
    warn = parallel_axis_warning(p)
    if warn:
        out.append(f"  warning: {warn}")
    return out


def describe_modal(m) -> list[str]:
    out = [f"  {m.n_modes} mode(s) at {len(m.point_id)} points ({int(m.face_mask.sum())} on the face); shapes "
           + ("mass-normalised [1/sqrt(kg)]" if m.mass_normalised else "NOT mass-normalised (no driving point)")]
    mpc = m.extras.get("mpc", (None,))[0]
    err = m.extras.get("fit_error", (None,))[0]
    out.append(f"  {'mode':>4}  {'f [Hz]':>9}  {'zeta [%]':>8}" + ("  MPC" if mpc is not None else ""))
    for k in range(m.n_modes):
        line = f"  {k + 1:>4}  {m.natural_frequency_hz[k]:9.2f}  {100 * m.damping_ratio[k]:8.3f}"
        if mpc is not None and np.ndim(mpc) == 1 and len(mpc) == m.n_modes:
            line += f"  {float(mpc[k]):.3f}"
        out.append(line)
    if err is not None and np.size(err):
        out.append(f"  FRF fit error: median {np.nanmedian(err):.3g}, worst {np.nanmax(err):.3g}")
    return out


def describe_stringbed(s, ball) -> list[str]:
    law = s.law_obj
    if s.law == "exponential":
        eq = "F = alpha (exp(beta x) - 1)"
    else:
        eq = "F = k x^p"
    pars = ", ".join(f"{p} = {s.params[p]:.6g}" + (f" +- {s.standard_errors[p]:.2g}" if p in s.standard_errors else "")
                     + (f" {u}" if u != "1" else "") for p, u in zip(law.params, law.units))
    out = [f"  law: {s.law}, {eq}; {pars}"]
    if s.e_bg_model == "constant":
        se = s.standard_errors.get("e_bg_intercept")
        out.append(f"  e_BG = {s.e_bg_intercept:.4f}" + (f" +- {se:.2g}" if se else "") + " (constant)")
    else:
        out.append(f"  e_BG = {s.e_bg_intercept:.4f} + {s.e_bg_slope_s_per_m:.5f} s/m * speed (linear)")
    out.append(f"  tested speeds {s.speed_min_m_per_s:.1f}-{s.speed_max_m_per_s:.1f} m/s; ball {s.ball_mass_kg / units.G:.1f} g;"
               f" source: {s.source}")
    if s.ball_law:
        bp = ", ".join(f"{k} = {v:.6g}" for k, v in s.ball_params.items())
        out.append(f"  ball's own law: {s.ball_law}; {bp}")
    d = s.dynamic
    if d is None:
        out.append("  time-domain (dynamic) law: none (the time domain runs on the law above, with a warning)")
    else:
        dp = ", ".join(f"{k} = {v:.6g}" + (f" +- {d.standard_errors[k]:.2g}" if k in d.standard_errors else "")
                       for k, v in d.params.items())
        q = d.quality
        fit = (f"; integrated vs its tests: Tc max {100 * q['contact_time_max_relative']:.2f} %, e_BG max "
               f"{q['e_bg_max_abs']:.4f}" if "contact_time_max_relative" in q and "e_bg_max_abs" in q else "")
        out.append(f"  time-domain (dynamic) law: {d.describe()}; {dp}{fit}")
    return out


def describe(model: RacketModel) -> str:
    lines = [f"racket model {model.name!r}" + (f", created {model.created_utc}" if model.created_utc else "")
             + (f" by {model.created_by}" if model.created_by else "")]
    lines.append("properties:" if model.properties else "properties: none")
    if model.properties:
        lines += describe_properties(model.properties)
    lines.append("modal:" if model.modal else "modal: none (the frame is taken as rigid)")
    if model.modal:
        lines += describe_modal(model.modal)
        if model.modal_replicas is not None:
            lines.append(f"  bootstrap: {model.modal_replicas.describe()} (/modal/replicas)")
    lines.append("string bed:" if model.stringbed else "string bed: none")
    if model.stringbed:
        lines += describe_stringbed(model.stringbed, model.ball)
        if model.stringbed_replicas is not None:
            lines.append(f"  bootstrap: {model.stringbed_replicas.describe()} (/stringbed/replicas)")
    lines.append(f"ball: {model.ball.mass_kg / units.G:.1f} g, {model.ball.diameter_m / units.MM:.0f} mm")
    p = model.provenance
    lines.append(f"provenance: package {p.package_version or '?'}; {len(p.sources)} source file(s)")
    for s in p.sources:
        lines.append(f"  {s.role:<10} {s.path}  sha256 {s.sha256[:16]}...")
    if p.settings:
        lines.append("  settings: " + ", ".join(f"{k}={v}" for k, v in sorted(p.settings.items())))
    for i, e in enumerate(p.edits):
        lines.append(f"  edit {i + 1}: {_edit_words(e)}")
    return "\n".join(lines)


def _edit_words(edit) -> str:
    """One design edit of the provenance (impact whatif's record), in words; a record of another shape as it is."""
    try:
        return _edit_record_words(edit)
    except (TypeError, ValueError, IndexError, KeyError):
        return json.dumps(edit, default=str)


def _edit_record_words(edit) -> str:
    words = [str(edit.get("edit", "edit"))]
    masses = edit.get("add_mass_kg_m_m") or []
    if masses:
        masses = [[float(v) for v in m[:3]] for m in masses]
        if any(len(m) != 3 for m in masses):
            raise ValueError("a mass is (kg, x, y)")
        words.append(f"{len(masses)} point mass(es), {sum(m[0] for m in masses) / units.G:.2f} g: "
                     + ", ".join(f"{m[0] / units.G:g} g at ({m[1]:g}, {m[2]:g}) m" for m in masses))
    if edit.get("string_tension_n") is not None:
        words.append(f"string tension {float(edit['string_tension_n']):.1f} N")
    if edit.get("base_name"):
        words.append(f"of {edit['base_name']!r}" + (f" ({edit['base_file']})" if edit.get("base_file") else ""))
    return "; ".join(words)


def describe_file(path) -> str:
    """Describe a racket model file, a partial one, or an FRF set."""

    with open_hdf5(path) as f:
        schema = schema_of(f)
    if schema == "frf-set":
        return describe_frf_file(path)
    return describe(read_model(path, require=()))
