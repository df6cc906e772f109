"""The mode table of an :class:`~modalid.identify.pipeline.Identification`, as dicts and as printed text."""
from __future__ import annotations

import numpy as np

from modalid.identify.scaling import sign_diagnosis

FLAG_TEXT = {"E": "peak cut by a band edge (damping and residues rest on part of the peak)",
             "R": "weak at the reference: kept on its own shape and long column (see the notes); add a reference "
                  "or move it to scale it reliably",
             "S": "no driving point scales it reliably (near a node, or its residue poorly determined)",
             "W": "driving-point residue of the wrong sign: not mass-normalised",
             "U": "shape undetermined at some points, set to 0 (several runs: those points were measured only "
                  "against references near the mode's node; /modal extras mode_point_undetermined)"}


def mode_table(ident) -> list[dict]:
    """One dict a mode: frequency_hz, damping_ratio, mpc, fit_error (near the mode), cluster_orders, flags."""
    fe = ident.mode_fit_error
    flags = ident.mode_flags()
    return [dict(mode=k + 1, frequency_hz=float(ident.natural_frequency_hz[k]),
                 damping_ratio=float(ident.damping_ratio[k]), mpc=float(ident.mpc[k]),
                 fit_error=float(fe[k]), cluster_orders=int(ident.selection.sizes[k]), flags=flags[k])
            for k in range(ident.n_modes)]


def format_table(ident) -> str:
    """The mode table as printed by ``modalid fit`` (a flags column only when a mode has a flag)."""
    fe = ident.fit_error
    rows = mode_table(ident)
    any_flag = any(r["flags"] for r in rows)
    lines = [f"{'mode':>4}  {'frequency_hz':>12}  {'damping_ratio':>13}  {'mpc':>6}  {'fit_error':>9}  "
             f"{'orders':>6}" + ("  flags" if any_flag else "")]
    for row in rows:
        lines.append(f"{row['mode']:>4}  {row['frequency_hz']:12.4f}  {row['damping_ratio']:13.5f}  "
                     f"{row['mpc']:6.3f}  {row['fit_error']:9.2e}  {row['cluster_orders']:>6}"
                     + (f"  {row['flags'] or '-':>5}" if any_flag else ""))
    lines.append("(fit_error near a mode: all FRFs, lines within f +- max(3 zeta f, 2 df); orders: model orders "
                 "in the mode's cluster)")
    for code, text in FLAG_TEXT.items():
        if any(code in r["flags"] for r in rows):
            lines.append(f"(flag {code}: {text})")
    worst = int(np.nanargmax(fe))           # nan: an FRF no run measured (several runs combined)
    lines.append(f"fit error per FRF (|H - H_fit|^2 / |H|^2): mean {np.nanmean(fe):.2e}, worst {np.nanmax(fe):.2e} "
                 f"({ident.frf_set.output_point_id[worst // fe.shape[1]]} / "
                 f"{ident.frf_set.input_point_id[worst % fe.shape[1]]})")
    rm = ident.real_modes
    diag = sign_diagnosis(rm)
    if diag:
        scale = "NOT mass-normalised: " + diag
    elif rm.mass_normalised:
        used = sorted({p for s in rm.scale_points for p in s.split("+") if p})
        scale = "mass-normalised [1/sqrt(kg)] from driving point(s) " + ", ".join(used or rm.driving_points)
    elif rm.driving_points:
        bad = [str(k + 1) for k in range(ident.n_modes) if not rm.mode_scaled[k]]
        scale = (f"NOT mass-normalised: the driving-point residue of mode(s) {', '.join(bad)} has the wrong sign "
                 f"(driving point(s) {', '.join(rm.driving_points)}); the other modes are mass-normalised")
    else:
        scale = "NOT mass-normalised (no point is both hit and measured): unscaled, largest component 1"
    lines.append(f"shapes at {len(rm.point_id)} points, {scale}")
    if ident.out_of_band_poles is not None and np.size(ident.out_of_band_poles):
        fo = np.abs(ident.out_of_band_poles) / (2 * np.pi)
        lines.append(f"fitted outside the band and not reported: {', '.join(f'{x:.2f}' for x in fo)} Hz")
    if ident.rejected:
        lines.append("rejected by the data check: " + "; ".join(f"{x:.2f} Hz ({r})" for x, r in ident.rejected))
    lines += list(getattr(ident, "notes", ()))
    if ident.measured_direction in ("x", "y"):
        lines.append(f"measured along {ident.measured_direction}: a racket model takes it as its z (normal to the "
                     f"string plane)")
    return "\n".join(lines)
