"""Hammer-test records -> checked hits -> averaged FRFs with coherence (an FRF set).

``modalid frf TEST.uff|TEST.csv [--points POINTS.csv] [--estimator H1|H2|Hv]
[--force-window-s W] [--exp-window-s TAU] [--plots DIR] [--no-hit-spectra] -o FRF.h5``

The FRF set keeps the windowed spectra of every accepted hit (schema v2,
``hits/spectra``) unless ``--no-hit-spectra``: ``modalid fit --bootstrap``
resamples them (docs/uncertainty.rst).

Prints, per point, how many hits it had and how many were used, and every
rejected hit with its reason (all of them are kept in the FRF set's hit log).
Every option but the files is a field of ``campaign.toml``'s ``[frf]``
(:class:`modalid.settings.FrfSettings`).
"""
from __future__ import annotations

from modalid.settings import FrfSettings, add_settings_arguments, as_option


def configure(p):
    p.add_argument("test", metavar="TEST.uff|TEST.csv", help="time records (UFF 58/58b or the CSV layout) or UFF FRFs")
    p.add_argument("--points", metavar="POINTS.csv", help="points table point,x_m,y_m,region (else UFF nodes)")
    add_settings_arguments(p, FrfSettings)          # every field of campaign.toml's [frf] (modalid.settings.frf)
    p.add_argument("--plots", metavar="DIR", help="write magnitude/phase/coherence plots here")
    p.add_argument("-o", "--output", required=True, metavar="FRF.h5")


def run(args):
    from pathlib import Path

    from modalid.frf.estimate import frf_set_from_hits
    from modalid.io.lab import read_hammer_test
    from modalid.data import FrfSet
    from modalid.io.frf_set import describe_frf_file, write_frf_set
    from modalid.frf.hits import summary_lines
    from modalid.outputs import OutputSet

    settings = FrfSettings.from_args(args)
    records, points = read_hammer_test(args.test, args.points, racket=False)     # any structure
    if args.points is None and points is not None and all(r == "face" for r in points.point_region):
        import warnings
        warnings.warn(f"no --points table: the file's {len(points.point_id)} nodes are all taken as face points "
                      f"(impact interpolates the mode shapes over the face points); give --points POINTS.csv "
                      f"with a region column to mark the frame points", UserWarning, stacklevel=1)
    hits = None
    if isinstance(records, FrfSet):
        frf_set = records
        print(f"{args.test}: FRFs imported ({frf_set.frf.shape[1]} output(s) x {frf_set.frf.shape[2]} input(s))")
    else:
        for line in records.skipped:
            print(f"skipped: {line}")
        hits = records.hits
        from modalid.errors import ToolkitError
        try:
            result = frf_set_from_hits(hits, points, **settings.keywords())
        except ToolkitError as exc:
            raise as_option(exc) from None
        frf_set = result.frf_set
        print("\n".join(summary_lines(frf_set.hits)))
        tau = frf_set.exponential_window_tau_s
        print(f"force window {result.force_window_s:.4g} s, "
              + (f"exponential window tau {tau:g} s" if tau > 0 else "no exponential window"))
    with OutputSet() as outs:
        if args.plots:
            from modalid.frf.plots import write_frf_plots
            write_frf_plots(frf_set, args.plots, outs, hits=hits)
        write_frf_set(outs.add(args.output), frf_set)
    print(describe_frf_file(Path(args.output)))
