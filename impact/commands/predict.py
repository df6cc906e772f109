"""Predict impacts at points of the face -> predictions CSV.

``impact predict RACKET.h5 [--at X,Y ...|--points FILE.csv|--centerline|--grid-step-m S]
[conditions] [--confidence 0.95] -o PREDICTIONS.csv``

``--confidence C`` (a model built with bootstrap replicas) appends ``<column>_lo`` and
``<column>_hi`` after ``flags`` for the columns of :data:`impact.analysis.uncertainty.INTERVAL_COLUMNS`:
the percentile interval of the replicas, propagated jointly through the chain
(docs/uncertainty.rst).

The CSV has the predictions columns of docs/formats.rst in order, one row a point; points
outside the head ellipse are flagged ``outside_face`` and have no values.
"""
from __future__ import annotations

from impact.commands.options import add_condition_arguments, add_confidence_argument, conditions_from_args
from impact.defaults import DEFAULT_CENTERLINE_POINTS


def configure(p):
    p.add_argument("racket", metavar="RACKET.h5", help="racket model file (with /properties and /stringbed)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--at", nargs="+", action="extend", metavar="X,Y",
                       help="impact point(s) x,y in metres (repeat --at to add more)")
    where.add_argument("--points", action="append", metavar="FILE.csv",
                       help="points file with columns x_m,y_m (repeat to join several files)")
    where.add_argument("--centerline", "--centreline", nargs="?", type=int, const=DEFAULT_CENTERLINE_POINTS, default=None, metavar="N",
                       help="N points along the long axis across the face (default 41; the default "
                            "when no points are given)")
    where.add_argument("--grid-step-m", type=float, metavar="S", help="a grid of spacing S over the face")
    add_condition_arguments(p)
    p.add_argument("--history", metavar="DIR", default=None,
                   help="with --at: write the time-domain force, deformation and frame-velocity "
                        "histories of each point (CSV + PNG) into DIR")
    add_confidence_argument(p)
    p.add_argument("-o", "--output", required=True, metavar="PREDICTIONS.csv")


def points_from_args(args, props):
    """The impact points (n, 2) [m] chosen by --at / --points / --centerline / --grid-step-m."""
    import numpy as np

    from impact import points as pts
    from impact.io import read_impact_points
    if args.at:
        return np.array([pts.parse_point(a) for a in args.at], dtype=float)
    if args.points:
        return np.concatenate([read_impact_points(p) for p in args.points])
    if args.grid_step_m is not None:
        return pts.face_grid(props, args.grid_step_m)
    n = pts.DEFAULT_CENTERLINE_POINTS if args.centerline is None else args.centerline
    return pts.centerline(props, n)


def prediction_warnings(pred, model, cond) -> list[str]:
    """Warnings a user should see about a prediction: units mistaken, flags raised."""
    out = []            # speeds beyond any in tennis are refused by the conditions (docs/ranges.rst)
    n = len(pred)
    n_out = int(pred.has_flag("outside_face").sum())
    if n and n_out == n:
        p = model.properties
        out.append(f"every point lies outside the head ellipse (x {p.head_center_from_butt_m - p.head_semi_axis_long_m:.3f}"
                   f"..{p.head_center_from_butt_m + p.head_semi_axis_long_m:.3f} m, |y| <= "
                   f"{p.head_semi_axis_cross_m:.3f} m): coordinates are in metres from the butt")
    n_cl = int(pred.has_flag("cor_clamped").sum())
    if n_cl:
        out.append(f"cor_clamped at {n_cl} of {n} point(s): the vibration energy exceeds what the string bed returns "
                   f"(e_r set to 0)")
    n_sp = int(pred.has_flag("speed_outside_tested_range").sum())
    if n_sp and model.stringbed is not None:
        sb = model.stringbed
        out.append(f"speed_outside_tested_range at {n_sp} of {n} point(s): approach speeds beyond the string bed's "
                   f"tested {sb.speed_min_m_per_s:g}-{sb.speed_max_m_per_s:g} m/s (e_BG extrapolated)")
    return out


def run(args):
    from impact.chain import predict
    from impact.racket import load_racket
    import warnings

    from modalid.errors import InputError, PhysicsWarning
    from modalid.io.table import write_table
    from modalid.outputs import OutputSet

    from pathlib import Path
    if Path(args.output).suffix.lower() != ".csv":
        raise InputError("the predictions file must end in .csv", file=args.output, place="option -o")
    cond = conditions_from_args(args)
    if args.history is not None and not args.at:
        raise InputError("--history needs the impact points given with --at", place="arguments")
    model = load_racket(args.racket)
    rp = None
    if args.confidence is not None:
        from impact.analysis.uncertainty import require_replicas
        from modalid.data.replicas import check_confidence
        check_confidence(args.confidence)
        require_replicas(model, file=args.racket)
    xy = points_from_args(args, model.properties)
    pred = predict(model, xy, cond)
    table = pred.table()
    if args.confidence is not None:
        from impact.analysis.uncertainty import interval_columns, predict_replicas
        rp = predict_replicas(model, xy, cond)
        table.update(interval_columns(rp, args.confidence))       # <column>_lo / _hi after flags
    hist = []
    with OutputSet() as outs:
        write_table(outs.add(args.output), table)
        if args.history is not None:
            from impact.views.timedomain_plots import write_histories
            hist = write_histories(model, xy, cond, args.history, outs=outs)
    n_out = int(pred.has_flag("outside_face").sum())
    note = f" ({n_out} outside the face)" if n_out else ""
    for line in prediction_warnings(pred, model, cond):
        warnings.warn(line, PhysicsWarning, stacklevel=1)
    print(f"wrote {args.output}: {len(pred)} impact(s) on racket {model.name!r}{note}, method {pred.method}")
    if rp is not None:
        import numpy as np
        lo, hi = rp.interval("rebound_power", args.confidence)
        w = hi - lo
        med = float(np.nanmedian(w)) if np.isfinite(w).any() else float("nan")
        print(f"{100 * args.confidence:g} % intervals (<column>_lo, <column>_hi) from {rp.n_replicas} bootstrap "
              f"replicas propagated jointly; median width of e {med:.4f}")
        for n in rp.notes:
            print(f"  note: {n}")
    if hist:
        print(f"wrote {len(hist)} history file(s) (CSV + PNG) into {args.history}")
