"""Compare the approximate method with the time-domain simulation on one racket -> DIR/index.html.

``impact compare-methods RACKET.h5 [conditions] [--centerline N] [--grid-step-m S]
[--beam-modes-hz F1] -o DIR``

Both methods along the centreline, across the face and at the centre, top and
throat: contact time, E1/E0, e_r, e and V_B side by side.  Writes
``DIR/index.html`` (self-contained: the plots are embedded as base64 PNG),
``DIR/comparison.csv`` (every point, both methods and their difference) and
``DIR/summary.csv``, and prints the summary at the named locations.
"""
from __future__ import annotations

from impact.commands.options import add_condition_arguments, conditions_from_args, output_folder


def configure(p):
    from impact.defaults import DEFAULT_CENTERLINE_POINTS as DEFAULT_CENTRELINE_POINTS
    from impact.defaults import DEFAULT_METHODS_GRID_STEP_M as DEFAULT_GRID_STEP_M
    p.add_argument("racket", metavar="RACKET.h5", help="racket model file (with /properties and /stringbed)")
    p.add_argument("--centerline", type=int, default=DEFAULT_CENTRELINE_POINTS, metavar="N",
                   help=f"points along the long axis, rim to rim (default {DEFAULT_CENTRELINE_POINTS})")
    p.add_argument("--grid-step-m", type=float, default=DEFAULT_GRID_STEP_M, metavar="S",
                   help=f"grid step across the face (default {DEFAULT_GRID_STEP_M:g} m)")
    p.add_argument("--beam-modes-hz", type=float, default=None, metavar="F1",
                   help="replace the racket's modes by beam-like ones (uniform free-free beam of the racket's "
                        "mass and length, first bending frequency F1, 3 modes, 0.5 %% damping)")
    add_condition_arguments(p)
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")


def run(args):
    from impact.racket import load_racket
    from impact.analysis.compare_methods import compare_methods, with_beam_modes
    from impact.views.methods_page import summary_lines, write_outputs
    from modalid.errors import InputError

    if args.method != "approximate":
        raise InputError("compare-methods runs both methods; drop --method", place="option --method")
    cond = conditions_from_args(args)
    if args.centerline < 2:
        raise InputError(f"needs at least 2 points, got {args.centerline}", place="option --centerline")
    if not args.grid_step_m > 0:
        raise InputError(f"must be > 0, got {args.grid_step_m}", place="option --grid-step-m")
    if args.beam_modes_hz is not None:
        from modalid.ranges import check
        check("natural_frequency_hz", args.beam_modes_hz, place="option --beam-modes-hz")
    out = output_folder(args.output, ("index.html", "comparison.csv", "summary.csv"))
    model = load_racket(args.racket)
    if args.beam_modes_hz is not None:
        model = with_beam_modes(model, args.beam_modes_hz)
    cmp = compare_methods(model, cond, n_centreline=args.centerline, grid_step_m=args.grid_step_m)
    written = write_outputs(cmp, out)
    if args.beam_modes_hz is not None:
        print(f"note: the racket's modes replaced by a uniform free-free beam's (--beam-modes-hz "
              f"{args.beam_modes_hz:g}: 3 modes from {args.beam_modes_hz:g} Hz, 0.5 % damping)")
    for line in summary_lines(cmp):
        print(line)
    print(f"wrote {', '.join(str(w) for w in written)}")
