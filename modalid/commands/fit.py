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
See docs/identification_selection.rst.
"""
from __future__ import annotations

from pathlib import Path

from modalid.identify.pipeline import DEFAULT_EDGE_MARGIN, DEFAULT_MAX_ORDER
from modalid.identify.stabilization import AutoRule
from modalid.identify.threads import DEFAULT_BLAS_THREADS

_RULE = AutoRule()


def configure(p):
    p.add_argument("frf", metavar="FRF.h5|FRF.uff", help="FRF set (from 'modalid frf') or a UFF file of FRFs (58)")
    p.add_argument("--points", metavar="POINTS.csv", help="point table point,x_m,y_m,region (replaces the file's)")
    p.add_argument("--band-hz", nargs=2, type=float, required=True, metavar=("FMIN", "FMAX"), help="band to fit [Hz]")
    p.add_argument("--max-order", type=int, default=DEFAULT_MAX_ORDER, metavar="N",
                   help=f"highest model order in pole pairs (default {DEFAULT_MAX_ORDER})")
    p.add_argument("--modes", action="append", metavar="auto|F1,F2,...",
                   help="automatic selection (default) or approximate frequencies [Hz] (repeat to add more)")
    p.add_argument("--method", default="plscf", choices=["plscf", "lsce"], help="pole estimator (default plscf)")
    p.add_argument("--driving-point", action="append", metavar="POINT",
                   help="point to scale the shapes with (default: every point both hit and measured)")
    p.add_argument("--tol-frequency", type=float, metavar="TOL", default=0.01, help="frequency stability, relative (default 0.01)")
    p.add_argument("--tol-damping", type=float, metavar="TOL", default=0.05, help="damping stability, relative (default 0.05)")
    p.add_argument("--tol-vector", type=float, metavar="TOL", default=0.02, help="vector stability, 1 - MAC (default 0.02)")
    p.add_argument("--cluster-distance", type=float, default=_RULE.cluster_distance, metavar="D",
                   help=f"clustering cut of |df|/f + 1 - MAC (default {_RULE.cluster_distance})")
    p.add_argument("--min-orders", type=int, default=_RULE.min_orders, metavar="N",
                   help=f"fewest orders a physical mode spans (default {_RULE.min_orders})")
    p.add_argument("--keep-fraction", type=float, default=_RULE.keep_fraction, metavar="F",
                   help=f"a mode spans at least this fraction of the largest cluster's orders (default {_RULE.keep_fraction})")
    p.add_argument("--max-damping", type=float, default=_RULE.max_damping, metavar="ZETA",
                   help=f"largest damping ratio of a mode (default {_RULE.max_damping})")
    p.add_argument("--min-mpc", type=float, default=_RULE.min_mpc, metavar="MPC",
                   help=f"smallest modal phase collinearity of a mode's vectors (default {_RULE.min_mpc})")
    p.add_argument("--min-contribution", type=float, default=_RULE.min_contribution, metavar="F",
                   help="smallest share of the response near a mode that the mode explains, in the FRFs where "
                        f"it lives (weighted by its own shape; default {_RULE.min_contribution} for the longest "
                        "columns of the diagram, times longest / own length for shorter ones, at most 0.5)")
    p.add_argument("--min-gain", type=float, default=_RULE.min_gain, metavar="G",
                   help="smallest ratio of the fit error near a mode without it to the error with it, where it "
                        f"lives (a pole fitting noise gains ~1-2; default {_RULE.min_gain:g})")
    p.add_argument("--min-coherence", type=float, default=_RULE.min_coherence, metavar="C",
                   help=f"smallest mean coherence near a mode, where it lives (default {_RULE.min_coherence:g})")
    p.add_argument("--edge-margin", type=float, default=DEFAULT_EDGE_MARGIN, metavar="F",
                   help="fit the poles on the band widened by this fraction each side (within the data), so that "
                        "modes just outside the band are fitted and not reported "
                        f"(default {DEFAULT_EDGE_MARGIN:g}; 0: the band only)")
    p.add_argument("--no-refine", action="store_true",
                   help="keep the pLSCF poles as selected (by default the poles whose cluster's damping spreads "
                        "by more than 5 %% are refined by nonlinear least squares on the FRFs)")
    p.add_argument("--flip-response-sign", action="store_true",
                   help="multiply every FRF by -1: the hammer and the accelerometer were taken along opposite "
                        "directions (every driving-point residue negative)")
    p.add_argument("--blas-threads", type=int, default=DEFAULT_BLAS_THREADS, metavar="N",
                   help=f"BLAS threads while fitting (default {DEFAULT_BLAS_THREADS}: the matrices are small and "
                        "threads only add overhead; 0: the libraries' default)")
    add_bootstrap_arguments(p)
    p.add_argument("--name", help="model name (default: the input file's stem)")
    p.add_argument("--plots", metavar="DIR", help="write the stabilisation diagram, FRF fits, auto-MAC, shapes")
    p.add_argument("-o", "--output", required=True, metavar="MODES.h5")


def add_bootstrap_arguments(p):
    """--bootstrap N, --bootstrap-seed S, --bootstrap-refit local|full (docs/uncertainty.rst)."""
    g = p.add_argument_group("bootstrap (confidence intervals, docs/uncertainty.rst)")
    g.add_argument("--bootstrap", type=int, metavar="N", default=None,
                   help="also refit N resamples of the accepted hits and store the replicas in /modal/replicas "
                        "(from an FRF set without per-hit spectra: the covariance of the fit)")
    g.add_argument("--bootstrap-seed", type=int, metavar="S", default=0, help="seed of the resampling (default 0)")
    g.add_argument("--bootstrap-refit", choices=("local", "full"), default="local",
                   help="refine the selected poles on every replica (default, fast) or rerun the whole "
                        "identification on every replica")


def _parse_modes(text):
    from modalid.errors import InputError
    if text.strip().lower() == "auto":
        return "auto"
    if "auto" in text.lower():
        raise InputError(f"'auto' cannot be mixed with frequencies, got {text!r}", place="option --modes")
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"expected 'auto' or frequencies like 150,420, got {text!r}", place="option --modes") from None
    if not vals or any(v <= 0 for v in vals):
        raise InputError(f"frequencies must be positive, got {text!r}", place="option --modes")
    return vals


def run(args):
    from modalid.data import Provenance, RacketModel, Source
    from modalid.identify.pipeline import identify
    from modalid.io.lab import read_frf_input
    from modalid.model.file import write_model
    from modalid.identify.stabilization import AutoRule, Tolerances

    modes = _parse_modes(",".join(args.modes or ["auto"]))
    tol = Tolerances(args.tol_frequency, args.tol_damping, args.tol_vector)
    rule = AutoRule(max_damping=args.max_damping, cluster_distance=args.cluster_distance,
                    min_orders=args.min_orders, keep_fraction=args.keep_fraction, min_mpc=args.min_mpc,
                    min_contribution=args.min_contribution, min_gain=args.min_gain,
                    min_coherence=args.min_coherence)
    if args.blas_threads < 0:
        from modalid.errors import InputError
        raise InputError(f"must be >= 0, got {args.blas_threads}", place="option --blas-threads")
    frf_set = read_frf_input(args.frf, args.points)
    if args.flip_response_sign:          # the FRFs and the per-hit responses the bootstrap resamples
        import dataclasses
        spectra = frf_set.spectra
        if spectra is not None:
            spectra = dataclasses.replace(spectra, response=-spectra.response)
        frf_set = dataclasses.replace(frf_set, frf=-frf_set.frf, spectra=spectra)
    try:
        ident = identify(frf_set, args.band_hz, max_order=args.max_order, method=args.method, modes=modes,
                         tolerances=tol, rule=rule, driving_points=args.driving_point,
                         edge_margin=args.edge_margin, blas_threads_n=args.blas_threads or None,
                         refine=not args.no_refine)
    except Exception as exc:
        from modalid.errors import ToolkitError
        if isinstance(exc, ToolkitError):
            raise exc.at(file=args.frf) from None
        raise
    sources = [Source.of("frf", args.frf)] + ([Source.of("points", args.points)] if args.points else [])
    boot = None
    if args.bootstrap is not None:
        from modalid.identify.bootstrap import bootstrap_modes

        def again(s):       # the nominal fit's settings, on a resampled FRF set
            return identify(s, args.band_hz, max_order=args.max_order, method=args.method, modes=modes,
                            tolerances=tol, rule=rule, driving_points=args.driving_point,
                            edge_margin=args.edge_margin, blas_threads_n=args.blas_threads or None,
                            refine=not args.no_refine, progress=False)
        try:
            boot = bootstrap_modes(ident, args.bootstrap, seed=args.bootstrap_seed, refit=args.bootstrap_refit,
                                   identify_fn=again)
        except Exception as exc:
            from modalid.errors import ToolkitError
            if isinstance(exc, ToolkitError):
                raise exc.at(file=args.frf) from None
            raise
    settings = dict(ident.settings, flip_response_sign=bool(args.flip_response_sign))
    if boot is not None:
        settings["bootstrap"] = {"n_replicas": boot.replicas.n_replicas, "seed": boot.replicas.seed,
                                 "refit": boot.replicas.refit, "source": boot.replicas.source}
    model = RacketModel(name=args.name or Path(args.frf).stem,
                        modal=ident.modal_model() if boot is None else boot.modal,
                        provenance=Provenance(sources=tuple(sources), settings=settings,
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
