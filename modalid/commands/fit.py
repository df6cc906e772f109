"""Fit modes to FRFs: poles, stabilisation, automatic selection, mass-normalised shapes.

``modalid fit FRF.h5|FRF.uff [RUN2 ...] [--points POINTS.csv] --band-hz FMIN FMAX [--max-order N]
[--modes auto|F1,F2,...] [--method plscf|lsce] [--plots DIR] [--bootstrap N [--bootstrap-seed S]
[--bootstrap-refit local|full]] -o MODES.h5``

``--bootstrap N`` refits N resamples of the accepted hits (or, without per-hit
spectra, N draws from the covariance of the fit) and stores the replicas in
/modal/replicas (:mod:`modalid.identify.bootstrap`, docs/uncertainty.rst).

Several FRF files (runs: face and frame, two accelerometer positions, hammer
and shaker) are fitted together (:mod:`modalid.frf.combine`): one set of poles
for every FRF of every run, one set of shapes over the union of the points,
scaled from every driving point, and the runs' agreement at the points they
share is printed and stored (:mod:`modalid.identify.runs`,
docs/identification_runs.rst).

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
    p.add_argument("frf", metavar="FRF.h5|FRF.uff", nargs="+",
                   help="FRF set (from 'modalid frf') or a UFF file of FRFs (58); several: runs fitted together "
                        "(one set of poles and shapes)")
    p.add_argument("--points", metavar="POINTS.csv",
                   help="point table point,x_m,y_m,region (replaces the file's; every run's)")
    add_settings_arguments(p, FitSettings)          # every field of campaign.toml's [fit] (modalid.settings.fit)
    add_bootstrap_arguments(p)
    p.add_argument("--name", help="model name (default: the input file's stem)")
    p.add_argument("--plots", metavar="DIR", help="write the stabilisation diagram, FRF fits, auto-MAC, shapes")
    p.add_argument("-o", "--output", required=True, metavar="MODES.h5")


def add_bootstrap_arguments(p):
    """--bootstrap N, --bootstrap-seed S, --bootstrap-refit local|full (docs/uncertainty.rst)."""
    add_settings_arguments(p, BootstrapSettings, only=("replicas", "seed", "refit"),
                           title="bootstrap (confidence intervals, docs/uncertainty.rst)")


def load_runs(paths, points=None, flip_response_sign=False) -> list:
    """The FRF sets of the files ``paths`` (:func:`modalid.io.lab.read_frf_input`), every FRF times -1 with
    ``flip_response_sign``; a file given twice is refused."""
    import dataclasses
    from modalid.errors import InputError
    from modalid.io.lab import read_frf_input
    paths = [paths] if isinstance(paths, (str, Path)) else list(paths)
    sets, seen = [], {}
    for path in paths:
        key = Path(path).resolve()
        if key in seen:
            raise InputError(f"given twice (as {seen[key]} and {path}): a run counts once", file=path)
        seen[key] = path
        s = read_frf_input(path, points)
        if flip_response_sign:          # the FRFs and the per-hit responses the bootstrap resamples
            spectra = s.spectra
            if spectra is not None:
                spectra = dataclasses.replace(spectra, response=-spectra.response)
            s = dataclasses.replace(s, frf=-s.frf, spectra=spectra)
        sets.append(s)
    return sets


def run(args):
    if not args.plots:
        return _fit(args, None)
    from modalid.identify.threads import limit_at_start
    limit_at_start(FitSettings.from_args(args).blas_threads)     # the helper's core kept free (before numpy loads)
    import modalid.identify.runs  # noqa: F401  (first, so that the helper is forked with the fit's modules)
    import modalid.model.file  # noqa: F401
    from modalid.workers import Prepared
    with Prepared("modalid.identify.fit_plots:prepare", processes=2) as helper:     # imports matplotlib on the other core while the fit runs
        return _fit(args, helper)


def _fit(args, helper):
    import numpy as np

    from modalid.data import Provenance, RacketModel, Source
    from modalid.errors import ToolkitError
    from modalid.identify.bootstrap import bootstrap_modes
    from modalid.identify.runs import identify_runs
    from modalid.model.file import write_model

    boot_settings = BootstrapSettings.from_command_line(args)      # --bootstrap N: 2 or more
    settings = FitSettings.from_args(args)
    sets = load_runs(args.frf, args.points, settings.flip_response_sign)
    files = " + ".join(args.frf)
    unflipped = settings.replace(flip_response_sign=False)        # load_runs flipped the sets
    try:                # one file is fitted as it is; several are combined (docs/identification_runs.rst)
        fitted = identify_runs(sets, unflipped, names=[str(p) for p in args.frf])
    except ToolkitError as exc:
        raise as_option(exc).at(file=files) from None
    ident = fitted.ident
    sources = [Source.of("frf", p) for p in args.frf] + ([Source.of("points", args.points)] if args.points else [])
    boot = None
    if boot_settings:
        try:
            boot = bootstrap_modes(ident, boot_settings)
        except ToolkitError as exc:
            raise as_option(exc).at(file=files) from None
    prov_settings = dict(ident.settings, flip_response_sign=settings.flip_response_sign, **fitted.settings())
    if boot is not None:
        prov_settings["bootstrap"] = {**boot_settings.to_dict(), "n_replicas": boot.replicas.n_replicas,
                                      "source": boot.replicas.source}
    model = RacketModel(name=args.name or Path(args.frf[0]).stem,
                        modal=fitted.modal_model(None if boot is None else boot.modal),
                        provenance=Provenance(sources=tuple(sources), settings=prov_settings,
                                              fit_quality={"fit_error_mean": float(np.nanmean(ident.fit_error)),
                                                           "fit_error_max": float(np.nanmax(ident.fit_error))}),
                        modal_replicas=None if boot is None else boot.replicas)
    if args.plots:
        written = write_plots(ident, args.plots, model, args.output, helper)
    else:
        written = []
        write_model(args.output, model)
    print(fitted.format())
    if boot is not None:
        from modalid.identify.bootstrap import format_replicas
        print(format_replicas(model.modal, boot))
    print(f"wrote {args.output}: /modal with {ident.n_modes} modes"
          + (f" and /modal/replicas ({boot.replicas.n_replicas})" if boot is not None else "")
          + (f"; plots: {', '.join(str(p) for p in written)}" if written else ""))


def write_plots(ident, folder, model, output, helper) -> list:
    """The plots of ``--plots DIR`` and the model file, one output set (all or none): the figures and pages made
    by the ``helper`` (:class:`modalid.workers.Prepared`, two processes of about the same work) while this
    process writes the model (docs/identification_plots.rst).  Returns the paths of the plots."""
    import contextlib
    import dataclasses

    from modalid.identify.fit_plots import render_fit_plots, start_pages, write_rendered
    from modalid.identify.plots_html import plotly_available
    from modalid.model.file import write_model
    from modalid.outputs import OutputSet
    pages = ("stabilisation.html", "frf_fit.html") if plotly_available() else ()
    if not pages:                          # the interactive pages: with the explore extra
        print("note: stabilisation.html and frf_fit.html not written: they need the plotly package "
              "(pip install 'modalid-impact[explore]'); the PNG plots are written")
    calls = [(("frf_fit.png", "auto_mac.png"), ()), (("stabilization.png", "mode_shapes.png"), pages)]
    light = dataclasses.replace(     # what no plot draws stays here: the per-hit spectra, every order's vectors
        ident, frf_set=dataclasses.replace(ident.frf_set, spectra=None),
        pole_set=dataclasses.replace(ident.pole_set, vectors=(None,) * len(ident.pole_set.vectors)))
    written = {}
    with OutputSet() as outs, contextlib.ExitStack() as stack:      # each group written as soon as it is drawn

        def meanwhile():
            write_model(outs.add(output), model)
            started.update(start_pages(pages, folder, outs, stack))

        started = {}
        helper.run([(render_fit_plots, (light, *c)) for c in calls], while_waiting=meanwhile,
                   on_result=lambda k, files: written.setdefault(k, write_rendered(files, folder, outs, started)))
    return [p for k in sorted(written) for p in written[k]]
