"""COR and static tests -> string-bed model (a partial racket model file with /stringbed and /ball).

``modalid stringbed COR.csv [--static STATIC.csv] [--ball-mass-kg 0.057] [--law exponential|power]
[--e-bg-model constant|linear] [--law-source auto|dynamic|static|combined] [--exclude-outliers]
[--timedomain-elastic auto|exponential|power] [--timedomain-damping auto|hunt_crossley|kelvin_voigt|power|hunt_crossley_rate|hunt_crossley_force]
[--no-timedomain-law] [--plots DIR] [--name NAME] [--bootstrap N [--bootstrap-seed S]] -o SB.h5``

Besides the seed's law (for the approximate method) it fits the time domain's dynamic law
by integrating the ball against the clamped bed (docs/stringbed_dynamic.rst).
``--bootstrap N`` refits N resamples of the tests (:mod:`modalid.stringbed.bootstrap`) and stores
the replicas of both laws in /stringbed/replicas (docs/uncertainty.rst); the dynamic law's are drawn
from the covariance of its fit unless ``--bootstrap-timedomain-law`` refits it on every resample.

``modalid stringbed --default [--ball-mass-kg 0.057] -o SB.h5`` writes the documented default
(Kawazoe: e_BG 0.83, exponential law alpha 98 N, beta 57.7 1/m, tested 20-30 m/s).
"""
from __future__ import annotations


def configure(p):
    p.add_argument("cor", nargs="?", metavar="COR.csv",
                   help="COR tests: inbound_speed_m_per_s,rebound_speed_m_per_s[,contact_time_s][,peak_force_n]")
    p.add_argument("--default", action="store_true",
                   help="write the documented default string bed instead of fitting tests")
    p.add_argument("--static", metavar="STATIC.csv",
                   help="static tests: force_n,deflection_m,specimen (ball | ball_on_strings)")
    p.add_argument("--ball-mass-kg", type=float, default=0.057, metavar="M", help="ball mass [kg] (default 0.057)")
    p.add_argument("--law", choices=("exponential", "power"), default=None,
                   help="restoring-force law (default exponential)")
    p.add_argument("--e-bg-model", choices=("constant", "linear"), default=None,
                   help="e_BG against speed (default constant)")
    p.add_argument("--law-source", choices=("auto", "dynamic", "static", "combined"), default=None,
                   help="which fit of the law to store (default auto: combined when both kinds of test are given)")
    p.add_argument("--exclude-outliers", action="store_true", help="refit once without the flagged tests")
    p.add_argument("--timedomain-elastic", choices=("auto", "exponential", "power"), default=None,
                   help="restoring force of the time domain's dynamic law (default auto: chosen by BIC)")
    p.add_argument("--timedomain-damping", choices=("auto", "hunt_crossley", "kelvin_voigt", "power", "hunt_crossley_rate",
                                                    "hunt_crossley_force"), default=None,
                   help="hysteresis term of the time domain's dynamic law (default auto: chosen by BIC)")
    p.add_argument("--no-timedomain-law", action="store_true",
                   help="do not fit the time domain's dynamic law (the time domain then runs on the law above)")
    p.add_argument("--bootstrap", type=int, metavar="N", default=None,
                   help="also refit N resamples of the tests and store the replicas in /stringbed/replicas "
                        "(docs/uncertainty.rst)")
    p.add_argument("--bootstrap-seed", type=int, metavar="S", default=0, help="seed of the resampling (default 0)")
    p.add_argument("--bootstrap-timedomain-law", action="store_true",
                   help="refit the time domain's dynamic law on every resample too (seconds a replica; by "
                        "default its replicas are drawn from the covariance of its fit)")
    p.add_argument("--plots", metavar="DIR", help="write PNG plots into DIR")
    p.add_argument("--name", help="model name (default: the COR file's stem, or 'default')")
    p.add_argument("-o", "--output", required=True, metavar="SB.h5")


def _refuse_default_mix(args):
    from modalid.errors import InputError
    given = [opt for opt, val in (("COR.csv", args.cor), ("--static", args.static), ("--law", args.law),
                                  ("--e-bg-model", args.e_bg_model), ("--law-source", args.law_source),
                                  ("--exclude-outliers", args.exclude_outliers), ("--plots", args.plots),
                                  ("--timedomain-elastic", args.timedomain_elastic),
                                  ("--timedomain-damping", args.timedomain_damping),
                                  ("--no-timedomain-law", args.no_timedomain_law),
                                  ("--bootstrap", args.bootstrap)) if val]
    if given:
        raise InputError(f"--default writes the documented default and takes no {', '.join(given)}",
                         place="arguments")


def run(args):
    import math

    from modalid import __version__
    from modalid.data import Ball, Provenance, RacketModel
    from modalid.errors import InputError
    from modalid.model.file import write_model
    from modalid.outputs import OutputSet

    if not (math.isfinite(args.ball_mass_kg) and args.ball_mass_kg > 0):
        raise InputError(f"must be a positive mass in kg, got {args.ball_mass_kg:g}", place="--ball-mass-kg")
    from modalid.ranges import check
    check("ball_mass_kg", args.ball_mass_kg, place="option --ball-mass-kg")     # 57: grams given as kg
    ball = Ball(mass_kg=args.ball_mass_kg)
    if args.default:
        _refuse_default_mix(args)
        from modalid.stringbed.default import default_stringbed
        sb = default_stringbed(args.ball_mass_kg)
        model = RacketModel(name=args.name or "default", stringbed=sb, ball=ball,
                            provenance=Provenance(settings={"default": True, "ball_mass_kg": args.ball_mass_kg},
                                                  package_version=__version__))
        write_model(args.output, model)
        print(f"default string bed: e_BG = {sb.e_bg_intercept:.2f} (constant), exponential law alpha_n = "
              f"{sb.params['alpha_n']:g} N, beta_per_m = {sb.params['beta_per_m']:g} 1/m, tested "
              f"{sb.speed_min_m_per_s:g}-{sb.speed_max_m_per_s:g} m/s")
        print(f"  source: {sb.source}")
        print(f"wrote {args.output}: /stringbed, /ball")
        return 0
    if not args.cor:
        raise InputError("give a COR.csv file of tests, or --default", place="arguments")

    from pathlib import Path

    from modalid.pipeline.build import stringbed_model
    from modalid.io.stringbed_tests import read_cor_tests, read_static_tests
    from modalid.stringbed.fit import identify_stringbed
    cor = read_cor_tests(args.cor)
    static = read_static_tests(args.static) if args.static else None
    fit = identify_stringbed(cor, static, ball_mass_kg=args.ball_mass_kg, law=args.law or "exponential",
                             e_bg_model=args.e_bg_model or "constant", law_source=args.law_source or "auto",
                             exclude_outliers=args.exclude_outliers, timedomain_law=not args.no_timedomain_law,
                             timedomain_elastic=args.timedomain_elastic or "auto",
                             timedomain_damping=args.timedomain_damping or "auto")
    model = stringbed_model(fit, args.name or Path(args.cor).stem, args.cor, args.static)
    boot = None
    if args.bootstrap is not None:
        from modalid.stringbed.bootstrap import bootstrap_stringbed
        boot = bootstrap_stringbed(fit.stringbed, cor, static, n_replicas=args.bootstrap, seed=args.bootstrap_seed,
                                   settings=fit.settings,
                                   dynamic="refit" if args.bootstrap_timedomain_law else "covariance")
        import dataclasses
        settings = {**model.provenance.settings,
                    "bootstrap": {"n_replicas": boot.replicas.n_replicas, "seed": boot.replicas.seed,
                                  "strata": boot.strata}}
        model = model.replace(stringbed_replicas=boot.replicas,
                              provenance=dataclasses.replace(model.provenance, settings=settings))
    plots = []
    with OutputSet() as outs:
        write_model(outs.add(args.output), model)
        if args.plots:
            from modalid.stringbed.plots import save_plots
            plots = save_plots(fit, args.plots, outs)
    print(fit.summary())
    if boot is not None:
        from modalid.stringbed.bootstrap import format_stringbed_replicas
        print(format_stringbed_replicas(fit.stringbed, boot))
    print(f"wrote {args.output}: /stringbed, /ball"
          + (f", /stringbed/replicas ({boot.replicas.n_replicas})" if boot is not None else "")
          + (f"; plots {', '.join(str(p) for p in plots)}" if plots else ""))
    return 0
