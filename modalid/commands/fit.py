"""Fit modes to FRFs: poles, stabilisation, automatic selection, mass-normalised shapes.

``modalid fit FRF.h5|FRF.uff [--points POINTS.csv] --band-hz FMIN FMAX [--max-order N]
[--modes auto|F1,F2,...] [--method plscf|lsce] [--plots DIR] [--bootstrap N [--bootstrap-seed S]
[--bootstrap-refit local|full]] -o MODES.h5``

``--bootstrap N`` refits N resamples of the accepted hits (or, without per-hit
spectra, N draws from the covariance of the fit) and stores the replicas in
/modal/replicas (:mod:`modalid.identify.bootstrap`, docs/uncertainty.rst).

Writes a partial racket model file with the ``/modal`` group only (join it
with ``modalid build --modes MODES.h5``) and prints the mode table (frequency,
damping, MPC, fit error).  Defaults: ``--max-order 100`` (pole pairs, as
sdypy-EMA's pol_order_high), ``--method plscf``, ``--modes auto``; stability
tolerances ``--tol-frequency 0.01`` (1 %), ``--tol-damping 0.05`` (5 %),
``--tol-vector 0.02`` (1 - MAC of the residue-shape vector); selection rule of
:mod:`modalid.identify.stabilization` and :func:`modalid.identify.pipeline.physical_modes`
(``--cluster-distance 0.02``, ``--min-orders 6``, ``--keep-fraction 0.1``,
``--max-damping 0.2``, ``--min-mpc 0.6``) and of its data check
:mod:`modalid.identify.evidence` (``--min-contribution 0.05``, ``--min-gain 3``,
``--min-coherence 0.5``); poles fitted on the band widened by ``--edge-margin 0.15``
(modes outside the band are fitted, not reported); one BLAS thread
(``--blas-threads 1``).  ``--flip-response-sign`` multiplies every FRF by -1
(hammer and accelerometer taken along opposite directions).
See docs/identification_selection.rst.  Every option but the files is a field of
:class:`modalid.settings.FitSettings` (``--bootstrap*``: :class:`modalid.settings.BootstrapSettings`),
hence a key of ``campaign.toml``'s ``[fit]`` (``[bootstrap]``).
"""
from __future__ import annotations

from pathlib import Path

from modalid.settings import BootstrapSettings, FitSettings, add_settings_arguments, as_option


def configure(p):
    p.add_argument("frf", metavar="FRF.h5|FRF.uff", help="FRF set (from 'modalid frf') or a UFF file of FRFs (58)")
    p.add_argument("--points", metavar="POINTS.csv", help="point table point,x_m,y_m,region (replaces the file's)")
    add_settings_arguments(p, FitSettings)          # every field of campaign.toml's [fit] (modalid.settings.fit)
    add_bootstrap_arguments(p)
    p.add_argument("--name", help="model name (default: the input file's stem)")
    p.add_argument("--plots", metavar="DIR", help="write the stabilisation diagram, FRF fits, auto-MAC, shapes")
    p.add_argument("-o", "--output", required=True, metavar="MODES.h5")


def add_bootstrap_arguments(p):
    """--bootstrap N, --bootstrap-seed S, --bootstrap-refit local|full (docs/uncertainty.rst)."""
    add_settings_arguments(p, BootstrapSettings, only=("replicas", "seed", "refit"),
                           title="bootstrap (confidence intervals, docs/uncertainty.rst)")


def run(args):
    from modalid.data import Provenance, RacketModel, Source
    from modalid.errors import ToolkitError
    from modalid.identify.pipeline import identify
    from modalid.io.lab import read_frf_input
    from modalid.model.file import write_model

    if args.bootstrap is not None and args.bootstrap < 2:    # the command line has no "0: none"
        from modalid.errors import InputError
        raise InputError(f"needs at least 2 replicas, got {args.bootstrap}", place="option --bootstrap")
    settings = FitSettings.from_args(args)
    boot_settings = BootstrapSettings.from_args(args)
    frf_set = read_frf_input(args.frf, args.points)
    try:
        ident = identify(frf_set, settings)
    except ToolkitError as exc:
        raise as_option(exc).at(file=args.frf) from None
    sources = [Source.of("frf", args.frf)] + ([Source.of("points", args.points)] if args.points else [])
    boot = None
    if boot_settings:
        from modalid.identify.bootstrap import bootstrap_modes
        try:
            boot = bootstrap_modes(ident, boot_settings)
        except ToolkitError as exc:
            raise as_option(exc).at(file=args.frf) from None
    prov_settings = dict(ident.settings)
    if boot is not None:
        prov_settings["bootstrap"] = {**boot_settings.to_dict(), "n_replicas": boot.replicas.n_replicas,
                                      "source": boot.replicas.source}
    model = RacketModel(name=args.name or Path(args.frf).stem,
                        modal=ident.modal_model() if boot is None else boot.modal,
                        provenance=Provenance(sources=tuple(sources), settings=prov_settings,
                                              fit_quality={"fit_error_mean": float(ident.fit_error.mean()),
                                                           "fit_error_max": float(ident.fit_error.max())}),
                        modal_replicas=None if boot is None else boot.replicas)
    if args.plots:
        from modalid.outputs import OutputSet
        from modalid.identify.plots import save_fit_plots
        with OutputSet() as outs:
            written = save_fit_plots(ident, args.plots, outs)
            write_model(outs.add(args.output), model)     # one set with the plots: all or none
    else:
        written = []
        write_model(args.output, model)
    print(ident.format_table())
    if boot is not None:
        from modalid.identify.bootstrap import format_replicas
        print(format_replicas(model.modal, boot))
    print(f"wrote {args.output}: /modal with {ident.n_modes} modes"
          + (f" and /modal/replicas ({boot.replicas.n_replicas})" if boot is not None else "")
          + (f"; plots: {', '.join(str(p) for p in written)}" if written else ""))
