"""Map a quantity over the face with the sweet area and the sweet spots -> MAP.png + MAP.csv.

``impact map RACKET.h5 [--quantity V_B|e|e_r|twist|vibration] [--threshold V |
--threshold-fraction F] [--grid-step-m S] [conditions] [--confidence 0.95] -o MAP.png``

With ``--confidence C`` (a model with bootstrap replicas) the map hatches the
uncertain sweet area -- where the quantity reaches the threshold in some
replicas but not all -- prints the sweet area's interval, and MAP.csv gains
``<column>_lo``, ``<column>_hi`` and ``sweet_fraction_of_replicas``
(:mod:`impact.views.uncertainty`, docs/uncertainty.rst).

Writes MAP.png (filled contours over the head ellipse, the racket outline, the
sweet area's contour, the sweet spots) and MAP.csv beside it (``x_m,y_m`` and
the quantity's predictions-CSV column at every evaluated point), and prints the
sweet area and the sweet spots.
"""
from __future__ import annotations

from pathlib import Path

from impact.commands.options import add_condition_arguments, conditions_from_args

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def configure(p):
    from impact.defaults import DEFAULT_MAP_STEP_M as DEFAULT_STEP_M, MAP_QUANTITIES
    p.add_argument("racket", metavar="RACKET.h5", help="racket model file (with /properties and /stringbed)")
    p.add_argument("--quantity", choices=MAP_QUANTITIES, default="V_B",
                   help="quantity to map (default V_B); twist and vibration: the sweet area is where they stay "
                        "at or below the threshold")
    th = p.add_mutually_exclusive_group()
    th.add_argument("--threshold", type=float, metavar="V",
                    help="absolute threshold in the quantity's SI unit (m/s for V_B, rad for twist, J for vibration)")
    th.add_argument("--threshold-fraction", type=float, metavar="F",
                    help="threshold as a fraction of the face's best value (default 0.9 for V_B, e, e_r; "
                         "0.5 of the largest for twist and vibration)")
    p.add_argument("--grid-step-m", type=float, default=DEFAULT_STEP_M, metavar="S",
                   help=f"grid step of the map (default {DEFAULT_STEP_M:g} m)")
    add_condition_arguments(p)
    from impact.commands.options import add_confidence_argument
    add_confidence_argument(p)
    p.add_argument("-o", "--output", required=True, metavar="MAP.png",
                   help="the figure (.png, .svg or .pdf); MAP.csv is written beside it")


def map_summary(fmap) -> list[str]:
    """The lines printed by ``impact map``: the sweet area with its threshold, and the spots."""
    from impact.views import html
    from impact.views.plotting import LABELS

    label, unit, scale = LABELS[fmap.quantity]
    rel = ">=" if fmap.sense == "above" else "|.| <="
    shown = {"V_B": html.speed(fmap.threshold), "twist": html.angle(fmap.threshold)}.get(
        fmap.quantity, f"{fmap.threshold:.6g}" + (f" {unit}" if unit else ""))
    lines = [
        f"{fmap.racket}: {label} ({fmap.column}) over the face; "
        f"{html.conditions_text(fmap.conditions, fmap.properties.grip_axis_from_butt_m)}",
        f"sweet area: {fmap.sweet_area_m2 * 1e4:.1f} cm^2 ({fmap.sweet_area_m2:.6g} m^2), "
        f"{100 * fmap.sweet_fraction:.1f} % of the face ({fmap.face_area_m2 * 1e4:.1f} cm^2), "
        f"where {fmap.quantity} {rel} {shown} ({fmap.threshold_rule})",
        "sweet spots:",
    ]
    lines += [f"  {s.describe()}" for s in fmap.spots]
    return lines


def run(args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from impact.racket import load_racket
    from impact.analysis.maps import face_map
    from impact.views.plotting import plot_face_map
    import warnings

    import numpy as np

    from modalid.errors import InputError, PhysicsWarning
    from modalid.io.table import write_table
    from modalid.outputs import OutputSet

    out = Path(args.output)
    if out.suffix.lower() not in FIGURE_SUFFIXES:
        raise InputError(f"the map figure must end in {', '.join(FIGURE_SUFFIXES)} (MAP.csv goes beside it)",
                         file=out, place="option -o")
    from modalid.outputs import check_outputs
    check_outputs([out.with_suffix(".csv")])     # a file beside the named one: refused now, not after the work
    cond = conditions_from_args(args)
    model = load_racket(args.racket)
    if args.confidence is not None:
        from impact.analysis.uncertainty import require_replicas
        from modalid.data.replicas import check_confidence
        check_confidence(args.confidence)
        require_replicas(model, file=args.racket)
    fmap = face_map(model, args.quantity, cond, threshold=args.threshold, threshold_fraction=args.threshold_fraction,
                    step_m=args.grid_step_m)
    if args.threshold is not None:
        q = np.asarray(fmap.values, dtype=float)
        q = q[np.isfinite(q)]
        what = fmap.quantity
        if fmap.sense == "below":        # twist, vibration: the sweet area is where |q| <= T
            q, what = np.abs(q), f"|{fmap.quantity}|"
        if q.size and not q.min() <= fmap.threshold <= q.max():
            side = "above" if fmap.threshold > q.max() else "below"
            empty = (side == "above") == (fmap.sense == "above")
            warnings.warn(f"threshold {fmap.threshold:g} lies {side} every value of {what} on the face "
                          f"({q.min():.6g} to {q.max():.6g}): the sweet area is "
                          f"{'empty' if empty else 'the whole face'}", PhysicsWarning, stacklevel=1)
    csv_path = out.with_suffix(".csv")
    mu = None
    table = fmap.table()
    if args.confidence is not None:
        from impact.views.uncertainty import map_uncertainty
        mu = map_uncertainty(fmap, model, cond, args.confidence)
        table = {**table, **mu.table(fmap.column)}
    fig, ax = plt.subplots(figsize=(5.6, 6.4))
    try:
        plot_face_map(fmap, ax=ax)
        if mu is not None:
            from impact.views.uncertainty import draw_uncertain_area
            draw_uncertain_area(ax, fmap, mu)
        with OutputSet() as outs:
            fig.savefig(outs.add(out), dpi=130, bbox_inches="tight", format=out.suffix[1:].lower())
            write_table(outs.add(csv_path), table)
    finally:
        plt.close(fig)
    for line in map_summary(fmap):
        print(line)
    if mu is not None:
        print(mu.summary_line())
        for n in mu.notes:
            print(f"  note: {n}")
    flagged = {w: int(fmap.prediction.has_flag(w).sum()) for w in ("cor_clamped", "speed_outside_tested_range")}
    notes = [f"{w} at {n} point(s)" for w, n in flagged.items() if n]
    if fmap.prediction.has_flag("rigid").any():
        notes.append("rigid frame (no /modal group)")
    print(f"wrote {out} and {csv_path} ({len(fmap.prediction)} points)" + (f"; {'; '.join(notes)}" if notes else ""))
