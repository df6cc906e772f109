"""An interactive explorer of rackets in the browser -> one self-contained HTML page.

``impact explore R1.h5 [R2.h5 ...] [--reference REF.h5] [--ball-speeds V1,V2,...] [--grid-step-m S]
[conditions] [--confidence C] -o explore.html``

The page (plotly.js inlined: it opens from the file, offline) shows the face map of
any quantity chosen from its menu (V_B, e, e_r, E1/E0, contact time, peak force,
twist angle) for every racket with one colour scale, the sweet area at a
threshold the user sets, the sweet spots, every quantity of every racket at the
point under the mouse (with its interval when a model carries bootstrap
replicas), a table of pinned points, the centreline curves (Kawazoe, Figs. 9-10)
and the sweet areas against the reference (Fig. 11), for each precomputed ball
speed.  Needs the ``explore`` extra (plotly); docs/explore.rst.
"""
from __future__ import annotations

from pathlib import Path

from impact.commands.options import add_condition_arguments, at_racket_file, conditions_from_args, rackets_and_reference


def _speeds(text):
    import argparse
    try:
        return [float(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of numbers: {text!r}") from None


def configure(p):
    from impact.defaults import DEFAULT_EXPLORE_STEP_M, MAX_SPEEDS
    p.add_argument("rackets", nargs="+", metavar="RACKET.h5", help="racket model files to explore")
    p.add_argument("--reference", metavar="REF.h5",
                   help="the reference racket of the sweet areas (default: the first racket); it may be one of "
                        "the rackets")
    p.add_argument("--ball-speeds", type=_speeds, default=None, metavar="V1,V2,...",
                   help=f"ball speeds [m/s] to precompute, chosen on the page (at most {MAX_SPEEDS}); they replace "
                        f"--ball-speed-m-per-s (default: that one alone)")
    p.add_argument("--grid-step-m", type=float, default=DEFAULT_EXPLORE_STEP_M, metavar="S",
                   help=f"grid step of the maps (default {DEFAULT_EXPLORE_STEP_M:g} m)")
    add_condition_arguments(p)
    p.add_argument("--confidence", type=float, default=0.95, metavar="C",
                   help="level of the intervals shown for models with bootstrap replicas (default 0.95)")
    p.add_argument("-o", "--output", required=True, metavar="EXPLORE.html", help="the page (.html)")


def checked_speeds(args) -> tuple:
    """The --ball-speeds, each checked as --ball-speed-m-per-s is (refusals and warnings name --ball-speeds)."""
    import argparse
    import warnings

    from impact.analysis.explore_data import check_speeds
    from modalid.errors import InputError

    speeds = check_speeds(args.ball_speeds)
    for v in speeds:
        one = argparse.Namespace(**{**vars(args), "ball_speed_m_per_s": v})
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            try:
                conditions_from_args(one)
            except InputError as exc:
                raise InputError(f"ball speed {v:g} m/s: {exc.problem}", place="option --ball-speeds") from None
        for w in seen:
            text = str(w.message).replace("option --ball-speed-m-per-s", f"option --ball-speeds ({v:g} m/s)")
            warnings.warn(text, w.category, stacklevel=2)
    return speeds


def run(args):
    from impact.analysis.explore_data import explore_data
    from impact.views.explore import require_plotly
    from modalid.errors import InputError, ToolkitError
    from modalid.outputs import OutputSet, check_outputs
    from modalid.data.replicas import check_confidence

    require_plotly()                      # before any work: one line naming the extra
    out = Path(args.output)
    if out.suffix.lower() not in (".html", ".htm"):
        raise InputError("the page must end in .html", file=out, place="option -o")
    check_outputs([out])
    cond = conditions_from_args(args)
    speeds = None if args.ball_speeds is None else checked_speeds(args)
    check_confidence(args.confidence)
    models, reference = rackets_and_reference(args)
    try:
        data = explore_data(models, cond, speeds, reference=reference, step_m=args.grid_step_m,
                            confidence=args.confidence)
    except ToolkitError as exc:      # a refusal about one racket names its file
        raise at_racket_file(exc, models, reference, args) from None
    text = data.plot()
    from impact.views import html
    with OutputSet() as outs:
        html.write_page(outs.add(out), text)
    size = out.stat().st_size
    from impact.views.explore import conditions_words
    print(f"explored {len(data.rackets)} racket(s) (reference {data.reference}) at ball speed(s) "
          f"{', '.join(f'{v:g}' for v in data.ball_speeds_m_per_s)} m/s; {conditions_words(data)}")
    for r in data.rackets:
        ci = f"; {100 * r.confidence:g} % intervals from {r.n_replicas} replicas" if r.confidence else ""
        print(f"  {r.name}: {int(r.grid.needed.sum())} grid nodes at {1000 * r.grid.step_m:g} mm{ci}")
    print(f"wrote {out} ({size / 1e6:.1f} MB)")
