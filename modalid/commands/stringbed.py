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

Every option but the files is a field of :class:`modalid.settings.StringBedSettings`
(``--bootstrap*``: :class:`modalid.settings.BootstrapSettings`), hence a key of
``campaign.toml``'s ``[stringbed]`` (``[bootstrap]``).

``modalid stringbed --default [--ball-mass-kg 0.057] -o SB.h5`` writes the documented default
(Kawazoe: e_BG 0.83, exponential law alpha 98 N, beta 57.7 1/m, tested 20-30 m/s).
"""
from __future__ import annotations

from modalid.settings import BootstrapSettings, StringBedSettings, add_settings_arguments, as_option


def configure(p):
    p.add_argument("cor", nargs="?", metavar="COR.csv",
                   help="COR tests: inbound_speed_m_per_s,rebound_speed_m_per_s[,contact_time_s][,peak_force_n]")
    p.add_argument("--default", action="store_true",
                   help="write the documented default string bed instead of fitting tests")
    p.add_argument("--static", metavar="STATIC.csv",
                   help="static tests: force_n,deflection_m,specimen (ball | ball_on_strings)")
    add_settings_arguments(p, StringBedSettings)    # every field of campaign.toml's [stringbed]
    add_settings_arguments(p, BootstrapSettings, only=("replicas", "seed", "timedomain_law"),
                           title="bootstrap (confidence intervals, docs/uncertainty.rst)")
    p.add_argument("--plots", metavar="DIR", help="write PNG plots into DIR")
    p.add_argument("--name", help="model name (default: the COR file's stem, or 'default')")
    p.add_argument("-o", "--output", required=True, metavar="SB.h5")


def _refuse_default_mix(args):
    from modalid.errors import InputError
    given = [opt for opt, val in (("COR.csv", args.cor), ("--static", args.static), ("--plots", args.plots))
             if val]
    given += [s.flag for t in (StringBedSettings, BootstrapSettings) for s in t.specs()
              if s.key != "ball_mass_kg" and getattr(args, s.dest, None) is not None]
    if given:
        raise InputError(f"--default writes the documented default and takes no {', '.join(given)}",
                         place="arguments")


def run(args):
    if not args.plots or args.default:
        return _run(args, None)
    import modalid.stringbed.fit  # noqa: F401  (first, so that the helper is forked with the fit's modules)
    import modalid.model.file  # noqa: F401
    from modalid.workers import Prepared
    with Prepared("modalid.stringbed.plots_helper:prepare", processes=2) as helper:   # matplotlib loads beside the fit
        return _run(args, helper)


def _run(args, helper):
    from modalid import __version__
    from modalid.data import Ball, Provenance, RacketModel
    from modalid.errors import InputError, ToolkitError
    from modalid.model.file import write_model
    from modalid.outputs import OutputSet

    boot_settings = BootstrapSettings.from_command_line(args)      # --bootstrap N: 2 or more
    settings = StringBedSettings.from_args(args)
    ball = Ball(mass_kg=settings.ball_mass_kg)
    if args.default:
        _refuse_default_mix(args)
        from modalid.stringbed.default import default_stringbed
        sb = default_stringbed(settings.ball_mass_kg)
        model = RacketModel(name=args.name or "default", stringbed=sb, ball=ball,
                            provenance=Provenance(settings={"default": True, "ball_mass_kg": settings.ball_mass_kg},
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
    try:
        fit = identify_stringbed(cor, static, **settings.keywords())
    except ToolkitError as exc:
        raise as_option(exc) from None
    model = stringbed_model(fit, args.name or Path(args.cor).stem, args.cor, args.static)
    boot = None
    if boot_settings:
        from modalid.stringbed.bootstrap import bootstrap_stringbed
        try:
            boot = bootstrap_stringbed(fit.stringbed, cor, static, n_replicas=boot_settings.replicas,
                                       seed=boot_settings.seed, settings=fit.settings,
                                       dynamic=boot_settings.timedomain_law)
        except ToolkitError as exc:
            raise as_option(exc) from None
        import dataclasses
        prov = {**model.provenance.settings,
                "bootstrap": {**boot_settings.to_dict(), "n_replicas": boot.replicas.n_replicas,
                              "strata": boot.strata}}
        model = model.replace(stringbed_replicas=boot.replicas,
                              provenance=dataclasses.replace(model.provenance, settings=prov))
    plots = []
    with OutputSet() as outs:
        if args.plots:                   # drawn by the helper while the model is written (one output set)
            from modalid.stringbed.plots import save_plots
            plots = save_plots(fit, args.plots, outs, helper, lambda: write_model(outs.add(args.output), model))
        else:
            write_model(outs.add(args.output), model)
    print(fit.summary())
    if boot is not None:
        from modalid.stringbed.bootstrap import format_stringbed_replicas
        print(format_stringbed_replicas(fit.stringbed, boot))
    print(f"wrote {args.output}: /stringbed, /ball"
          + (f", /stringbed/replicas ({boot.replicas.n_replicas})" if boot is not None else "")
          + (f"; plots {', '.join(str(p) for p in plots)}" if plots else ""))
    return 0
