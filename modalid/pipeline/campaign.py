"""One racket's lab campaign -> racket model file (``modalid campaign DIR -o RACKET.h5``).

A campaign folder holds the lab files of one racket and a ``campaign.toml``
naming them and the settings of each stage::

    name = "IS-10"                     # optional; default: the properties' name
    properties = "properties.toml"
    points = "points.csv"              # optional when the UFF file has nodes
    rebound_tests = "rebound_tests.csv"   # optional; not used here (impact report)

    [frf]
    records = "hammer_test.uff"        # UFF 58/58b time records, the time CSV, or UFF FRFs
    estimator = "H1"                   # optional: H1 | H2 | Hv
    force_window_s = 0.02              # optional
    exp_window_s = 0.1                 # optional

    [fit]
    band_hz = [150.0, 700.0]
    max_order = 40                     # optional (default: that of modalid fit)
    method = "plscf"                   # optional: plscf | lsce
    modes = "auto"                     # optional: "auto" or [205.0, 400.0, ...]

    [stringbed]
    cor_tests = "cor_tests.csv"
    static_tests = "static_tests.csv"  # optional
    ball_mass_kg = 0.057               # optional
    law = "exponential"                # optional: exponential | power
    e_bg_model = "constant"            # optional: constant | linear

    [bootstrap]                        # optional: confidence intervals (docs/uncertainty.rst)
    replicas = 40                      # N replicas of the modes (resampled hits) and of the
                                       # string bed (resampled tests); 0 or absent: none
    seed = 0                           # optional: seed of the resampling
    refit = "local"                    # optional: local | full (modalid fit --bootstrap-refit)
    timedomain_law = "covariance"      # optional: covariance | refit (the dynamic law's replicas)

Paths are relative to the folder.  :func:`run_campaign` runs the library
stages -- hit checks and FRFs (:mod:`modalid.frf.estimate`), modal identification
(:mod:`modalid.identify.pipeline`), the string bed (:mod:`modalid.stringbed.fit`) and the
assembly with the physical properties -- in process, keeping every stage in a
:class:`CampaignResult`; the provenance lists every source file with its
SHA-256 and the settings of every stage.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import os

from modalid.errors import InputError, ToolkitError
from modalid.inputs import input_file
from modalid.io.tomlfile import load_toml

_TOP = {"name", "properties", "points", "rebound_tests", "frf", "fit", "stringbed", "bootstrap"}
_SECTIONS = {
    "frf": {"records", "estimator", "force_window_s", "exp_window_s"},
    "fit": {"band_hz", "max_order", "method", "modes"},
    "stringbed": {"cor_tests", "static_tests", "ball_mass_kg", "law", "e_bg_model", "law_source"},
    "bootstrap": {"replicas", "seed", "refit", "timedomain_law"},
}
_CHOICES = {("frf", "estimator"): ("H1", "H2", "Hv"), ("fit", "method"): ("plscf", "lsce"),
            ("stringbed", "law"): ("exponential", "power"), ("stringbed", "e_bg_model"): ("constant", "linear"),
            ("stringbed", "law_source"): ("auto", "dynamic", "static", "combined"),
            ("bootstrap", "refit"): ("local", "full"), ("bootstrap", "timedomain_law"): ("covariance", "refit")}


@dataclass(frozen=True)
class CampaignConfig:
    """The parsed ``campaign.toml`` (paths resolved against the folder).

    Attributes
    ----------
    folder, file : Path                 the campaign folder and its campaign.toml
    name : str or None
    properties, points, records, cor_tests, static_tests, rebound_tests : Path or None
    estimator : str; force_window_s, exp_window_s : float or None [s]
    band_hz : (float, float) [Hz]; max_order : int; method : str; modes : "auto" or tuple of float [Hz]
    ball_mass_kg : float [kg]; law, e_bg_model, law_source : str
    bootstrap_replicas : int (0: no bootstrap); bootstrap_seed : int; bootstrap_refit, bootstrap_timedomain_law : str
    """

    folder: Path
    file: Path
    name: str | None
    properties: Path
    points: Path | None
    records: Path
    band_hz: tuple
    cor_tests: Path
    static_tests: Path | None = None
    rebound_tests: Path | None = None
    estimator: str = "H1"
    force_window_s: float | None = None
    exp_window_s: float | None = None
    max_order: int | None = None
    method: str = "plscf"
    modes: Any = "auto"
    ball_mass_kg: float = 0.057
    law: str = "exponential"
    e_bg_model: str = "constant"
    law_source: str = "auto"
    bootstrap_replicas: int = 0
    bootstrap_seed: int = 0
    bootstrap_refit: str = "local"
    bootstrap_timedomain_law: str = "covariance"

    def settings(self) -> dict:
        """JSON-ready settings of every stage (for the provenance)."""
        return {"campaign": {
            "frf": {"estimator": self.estimator, "force_window_s": self.force_window_s,
                    "exp_window_s": self.exp_window_s},
            "fit": {"band_hz": list(self.band_hz), "max_order": self.max_order, "method": self.method,
                    "modes": self.modes if isinstance(self.modes, str) else list(self.modes)},
            "stringbed": {"ball_mass_kg": self.ball_mass_kg, "law": self.law, "e_bg_model": self.e_bg_model,
                          "law_source": self.law_source},
            "bootstrap": {"replicas": self.bootstrap_replicas, "seed": self.bootstrap_seed,
                          "refit": self.bootstrap_refit, "timedomain_law": self.bootstrap_timedomain_law}}}


def _ranged(file, key, value):
    """``value`` checked against its physical range (docs/ranges.rst), named as the campaign.toml field."""
    from modalid.ranges import check
    return check(key.split(".")[-1], value, file=file, place=f"field '{key}'")


def _refuse(file, key, problem):
    return InputError(problem, file=file, place=f"field '{key}'")


def read_campaign(folder) -> CampaignConfig:
    """Read and check ``DIR/campaign.toml``; every named file must exist.

    Raises
    ------
    InputError
        One line naming campaign.toml and the field: not a folder, no campaign.toml,
        bad TOML, an unknown or missing field, a wrong type, a file that does not exist.
    """
    folder = Path(folder)
    if not folder.exists():
        raise InputError("no such folder", file=folder)
    if not folder.is_dir():
        raise InputError("is not a folder: give the campaign folder (with campaign.toml)", file=folder)
    f = folder / "campaign.toml"
    if not f.exists():
        raise InputError("no campaign.toml in the folder (it names the lab files of the racket)", file=folder)
    data = load_toml(f)
    for k in data:
        if k not in _TOP:
            raise _refuse(f, k, f"unknown field; known: {', '.join(sorted(_TOP))}")
    sec = {}
    for s, allowed in _SECTIONS.items():
        v = data.get(s, {})
        if not isinstance(v, dict):
            raise _refuse(f, s, "must be a table ([" + s + "])")
        for k in v:
            if k not in allowed:
                raise _refuse(f, f"{s}.{k}", f"unknown field; known in [{s}]: {', '.join(sorted(allowed))}")
        sec[s] = v

    def path(key, value, required=True):
        if value is None:
            if required:
                raise _refuse(f, key, "missing required field (a file name relative to the folder)")
            return None
        if not isinstance(value, str) or not value.strip():
            raise _refuse(f, key, f"must be a file name, got {value!r}")
        p = folder / value
        if not os.path.lexists(p):
            raise _refuse(f, key, f"names {value!r}, which does not exist in {folder}")
        try:
            input_file(p)
        except InputError as exc:
            raise _refuse(f, key, f"names {value!r}, which {exc.problem}") from None
        return p

    def number(key, value, positive=True, integer=False):
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (integer and not isinstance(value, int)):
            raise _refuse(f, key, f"must be {'an integer' if integer else 'a number'}, got {value!r}")
        if not math.isfinite(value) or (positive and value <= 0):
            raise _refuse(f, key, f"must be positive, got {value!r}")
        return int(value) if integer else float(value)

    def choice(s, k, default):
        v = sec[s].get(k, default)
        allowed = _CHOICES[(s, k)]
        if v not in allowed:
            raise _refuse(f, f"{s}.{k}", f"must be one of {', '.join(allowed)}, got {v!r}")
        return v

    name = data.get("name")
    if name is not None and (not isinstance(name, str) or not name.strip()):
        raise _refuse(f, "name", "must be a non-empty string")
    band = sec["fit"].get("band_hz")
    if band is None:
        raise _refuse(f, "fit.band_hz", "missing required field: the band to fit, e.g. [150.0, 700.0] (Hz)")
    if (not isinstance(band, list) or len(band) != 2
            or any(isinstance(b, bool) or not isinstance(b, (int, float)) for b in band)):
        raise _refuse(f, "fit.band_hz", f"must be two numbers [FMIN, FMAX] in Hz, got {band!r}")
    if not (0 <= band[0] < band[1]):
        raise _refuse(f, "fit.band_hz", f"needs 0 <= FMIN < FMAX, got {band!r}")
    modes = sec["fit"].get("modes", "auto")
    if isinstance(modes, str):
        if modes != "auto":
            raise _refuse(f, "fit.modes", f"must be \"auto\" or a list of frequencies in Hz, got {modes!r}")
    elif isinstance(modes, list) and modes and all(isinstance(m, (int, float)) and not isinstance(m, bool)
                                                   and m > 0 for m in modes):
        modes = tuple(float(m) for m in modes)
    else:
        raise _refuse(f, "fit.modes", f"must be \"auto\" or a list of positive frequencies in Hz, got {modes!r}")
    boot = sec["bootstrap"]
    n_boot = boot.get("replicas", 0)
    if isinstance(n_boot, bool) or not isinstance(n_boot, int) or n_boot < 0 or n_boot == 1:
        raise _refuse(f, "bootstrap.replicas", f"must be a whole number of replicas, 0 (none) or at least 2, "
                                               f"got {n_boot!r}")
    b_seed = boot.get("seed", 0)
    if isinstance(b_seed, bool) or not isinstance(b_seed, int) or b_seed < 0:
        raise _refuse(f, "bootstrap.seed", f"must be a non-negative integer, got {b_seed!r}")
    return CampaignConfig(
        folder=folder, file=f, name=name,
        properties=path("properties", data.get("properties")),
        points=path("points", data.get("points"), required=False),
        rebound_tests=path("rebound_tests", data.get("rebound_tests"), required=False),
        records=path("frf.records", sec["frf"].get("records")),
        estimator=choice("frf", "estimator", "H1"),
        force_window_s=number("frf.force_window_s", sec["frf"].get("force_window_s")),
        exp_window_s=number("frf.exp_window_s", sec["frf"].get("exp_window_s")),
        band_hz=(float(band[0]), float(band[1])),
        max_order=number("fit.max_order", sec["fit"].get("max_order"), integer=True),
        method=choice("fit", "method", "plscf"), modes=modes,
        cor_tests=path("stringbed.cor_tests", sec["stringbed"].get("cor_tests")),
        static_tests=path("stringbed.static_tests", sec["stringbed"].get("static_tests"), required=False),
        ball_mass_kg=_ranged(f, "stringbed.ball_mass_kg",
                             number("stringbed.ball_mass_kg", sec["stringbed"].get("ball_mass_kg", 0.057))),
        law=choice("stringbed", "law", "exponential"), e_bg_model=choice("stringbed", "e_bg_model", "constant"),
        law_source=choice("stringbed", "law_source", "auto"),
        bootstrap_replicas=int(n_boot), bootstrap_seed=int(b_seed),
        bootstrap_refit=choice("bootstrap", "refit", "local"),
        bootstrap_timedomain_law=choice("bootstrap", "timedomain_law", "covariance"))


@dataclass(frozen=True, eq=False)
class CampaignResult:
    """Every stage of a campaign.

    Attributes
    ----------
    config : CampaignConfig
    model : RacketModel                 the racket model (properties + modal + stringbed + ball)
    frf : FrfResult or None             hits -> FRF set (None when the file held FRFs)
    frf_set : FrfSet
    identification : Identification
    stringbed : StringBedFit
    modal_bootstrap, stringbed_bootstrap : the bootstraps (None without [bootstrap] replicas)
    skipped : tuple of str              records the reader skipped
    warnings : tuple of str             warnings the stages raised (physics checks, dropped
                                        points, ...), reported in the summary
    """

    config: CampaignConfig
    model: Any
    frf: Any
    frf_set: Any
    identification: Any
    stringbed: Any
    skipped: tuple = ()
    warnings: tuple = field(default_factory=tuple)
    modal_bootstrap: Any = None
    stringbed_bootstrap: Any = None

    @property
    def rejected_hits(self) -> list[tuple[str, int, str]]:
        """(input point, hit number, reason) of every rejected hit."""
        log = self.frf_set.hits
        return [(p, int(h), r) for p, h, a, r in zip(log.input_point_id, log.hit, log.accepted, log.reason) if not a]

    def summary_lines(self) -> list[str]:
        """What was used and what was rejected, stage by stage."""
        c, m = self.config, self.model
        log = self.frf_set.hits
        n_hits = len(log.accepted)
        used = int(sum(bool(a) for a in log.accepted))
        lines = [f"campaign {c.folder} -> racket {m.name!r}"]
        lines.append(f"  frf: {c.records.name}: {n_hits} hit(s), {used} used, {n_hits - used} rejected; "
                     f"{self.frf_set.frf.shape[1]} output(s) x {self.frf_set.frf.shape[2]} input(s), "
                     f"{self.frf_set.frf_kind} ({self.frf_set.estimator})")
        for p, h, r in self.rejected_hits:
            lines.append(f"    rejected: point {p} hit {h}: {r}")
        if self.frf is not None and self.frf.dropped_inputs:
            lines.append(f"    no FRF at point(s) {', '.join(self.frf.dropped_inputs)} (no accepted hit)")
        for s in self.skipped:
            lines.append(f"    skipped: {s}")
        ident = self.identification
        lines.append(f"  fit: band {c.band_hz[0]:g}-{c.band_hz[1]:g} Hz, {ident.settings['method']}, max order "
                     f"{ident.settings['max_order']}, {ident.n_modes} mode(s)")
        lines += ["    " + ln for ln in ident.format_table().splitlines()]
        sb = self.stringbed
        text = sb.summary().splitlines()
        lines.append("  " + (text[0] if text else "string bed"))
        lines += ["  " + ln for ln in text[1:]]
        p = m.properties
        from modalid.physics.contact import reduced_mass
        mr = float(reduced_mass(p.head_center_from_butt_m, 0.0, p.mass_kg, p.cg_from_butt_m, p.inertia_cg_kg_m2,
                                p.inertia_long_axis_kg_m2))
        lines.append(f"  build: {c.properties.name}: M = {p.mass_kg * 1e3:.1f} g, x_G = {p.cg_from_butt_m * 1e3:.1f} mm, "
                     f"I_GY = {p.inertia_cg_kg_m2 * 1e3:.2f} g m^2, I_GX = {p.inertia_long_axis_kg_m2 * 1e3:.3f} g m^2; "
                     f"free-racket reduced mass at the head centre {mr * 1e3:.1f} g")
        if self.modal_bootstrap is not None:
            from modalid.identify.bootstrap import format_replicas
            from modalid.stringbed.bootstrap import format_stringbed_replicas
            lines += ["  " + ln for ln in format_replicas(m.modal, self.modal_bootstrap).splitlines()]
            lines += ["  " + ln for ln in format_stringbed_replicas(m.stringbed, self.stringbed_bootstrap).splitlines()]
        for w in self.warnings:
            lines.append(f"  warning: {w}")
        lines.append(f"  sources: {len(m.provenance.sources)} file(s) with SHA-256 in /provenance")
        return lines


# the command-line options of the stages and the campaign.toml fields that set them
_OPTION_FIELDS = {
    "option --force-window-s": "frf.force_window_s", "option --exp-window-s": "frf.exp_window_s",
    "option --estimator": "frf.estimator", "option --band-hz": "fit.band_hz", "option --max-order": "fit.max_order",
    "option --modes": "fit.modes", "option --method": "fit.method", "option --ball-mass-kg": "stringbed.ball_mass_kg",
    "option --law": "stringbed.law", "option --e-bg-model": "stringbed.e_bg_model",
}


def _stage(exc: ToolkitError, file, config_file=None) -> ToolkitError:
    """Name the file a library refusal came from when it did not; a refused setting is
    named as its campaign.toml field (a campaign has no command-line options)."""
    field = _OPTION_FIELDS.get(exc.place or "")
    if field is not None and config_file is not None:
        new = type(exc).__new__(type(exc))
        new.problem = f"{exc.problem} (while reading {exc.file or file})"
        new.file = str(config_file)
        new.place = f"field '{field}'"
        Exception.__init__(new, new.message)
        return new
    return exc if exc.file else exc.at(file=file)


def run_campaign(folder, progress: bool | None = None, echo: Callable[[str], None] | None = None,
                 bootstrap: int | None = None) -> CampaignResult:
    """frf -> fit -> stringbed -> build for the campaign in ``folder``.

    Parameters
    ----------
    folder : path of the campaign folder (with campaign.toml)
    progress : bool or None   progress bars of the stages (None: on a terminal only)
    echo : callable, optional  called with one line per stage as it starts
    bootstrap : int, optional  replicas of the bootstrap, instead of campaign.toml's [bootstrap] replicas

    Returns
    -------
    CampaignResult

    Raises
    ------
    ToolkitError
        The first refusal of any stage, naming its file.
    """
    import warnings as _warnings

    from modalid import __version__
    from modalid.data import Ball, Provenance, RacketModel, Source
    from modalid.frf.estimate import frf_set_from_hits
    from modalid.io.lab import read_hammer_test
    from modalid.data import FrfSet
    from modalid.identify.pipeline import DEFAULT_MAX_ORDER, identify
    from modalid.model.properties import read_properties
    from modalid.io.stringbed_tests import read_cor_tests, read_static_tests
    from modalid.stringbed.fit import identify_stringbed

    say = echo or (lambda s: None)
    bar = True if progress is None else bool(progress)    # the stages' bars hide themselves off a terminal
    cfg = read_campaign(folder)
    caught = []
    with _warnings.catch_warnings(record=True) as wlist:
        _warnings.simplefilter("always")
        props = read_properties(cfg.properties)
        say(f"[1/4] frf: {cfg.records}")
        records, points = read_hammer_test(cfg.records, cfg.points, progress=bar)
        frf = None
        skipped: tuple = ()
        if isinstance(records, FrfSet):
            frf_set = records
        else:
            skipped = tuple(records.skipped)
            try:
                frf = frf_set_from_hits(records.hits, points, estimator=cfg.estimator,
                                        force_window_s=cfg.force_window_s, exp_window_s=cfg.exp_window_s,
                                        progress=bar)
            except ToolkitError as exc:
                raise _stage(exc, cfg.records, cfg.file) from None
            frf_set = frf.frf_set
        say(f"[2/4] fit: {cfg.band_hz[0]:g}-{cfg.band_hz[1]:g} Hz")
        try:
            ident = identify(frf_set, cfg.band_hz, max_order=cfg.max_order or DEFAULT_MAX_ORDER, method=cfg.method,
                             modes=cfg.modes if isinstance(cfg.modes, str) else list(cfg.modes),
                             progress=None if progress is None else bool(progress))
        except ToolkitError as exc:
            raise _stage(exc, cfg.records, cfg.file) from None
        say(f"[3/4] stringbed: {cfg.cor_tests}" + (f" + {cfg.static_tests}" if cfg.static_tests else ""))
        cor = read_cor_tests(cfg.cor_tests)
        static = read_static_tests(cfg.static_tests) if cfg.static_tests else None
        try:
            sb = identify_stringbed(cor, static, ball_mass_kg=cfg.ball_mass_kg, law=cfg.law,
                                    e_bg_model=cfg.e_bg_model, law_source=cfg.law_source)
        except ToolkitError as exc:
            raise _stage(exc, cfg.cor_tests, cfg.file) from None
        n_boot = cfg.bootstrap_replicas if bootstrap is None else int(bootstrap)
        mboot = sboot = None
        if n_boot:
            from modalid.identify.bootstrap import bootstrap_modes
            from modalid.stringbed.bootstrap import bootstrap_stringbed
            say(f"[3b/4] bootstrap: {n_boot} replicas of the modes (resampled hits) and of the string bed "
                f"(resampled tests)")
            modes_arg = cfg.modes if isinstance(cfg.modes, str) else list(cfg.modes)

            def again(s):
                return identify(s, cfg.band_hz, max_order=cfg.max_order or DEFAULT_MAX_ORDER, method=cfg.method,
                                modes=modes_arg, progress=False)
            try:
                mboot = bootstrap_modes(ident, n_boot, seed=cfg.bootstrap_seed, refit=cfg.bootstrap_refit,
                                        identify_fn=again, progress=progress)
                sboot = bootstrap_stringbed(sb.stringbed, cor, static, n_replicas=n_boot, seed=cfg.bootstrap_seed,
                                            settings=sb.settings, dynamic=cfg.bootstrap_timedomain_law,
                                            progress=progress)
            except ToolkitError as exc:
                raise _stage(exc, cfg.records, cfg.file) from None
        say(f"[4/4] build: {cfg.properties}")
        caught = [str(w.message) for w in wlist]
    sources = [Source.of("campaign", cfg.file), Source.of("properties", cfg.properties)]
    if cfg.points:
        sources.append(Source.of("points", cfg.points))
    sources.append(Source.of("hammer_test", cfg.records))
    sources.append(Source.of("cor_tests", cfg.cor_tests))
    if cfg.static_tests:
        sources.append(Source.of("static_tests", cfg.static_tests))
    settings = cfg.settings()
    settings["fit"] = dict(ident.settings)
    settings["stringbed"] = dict(sb.settings)
    if frf is not None:
        settings["frf"] = {"estimator": frf_set.estimator, "force_window_s": frf.force_window_s,
                           "exp_window_s": frf_set.exponential_window_tau_s}
    log = frf_set.hits
    quality = {"hits_total": len(log.accepted), "hits_used": int(sum(bool(a) for a in log.accepted)),
               "hits_rejected": [f"point {p} hit {h}: {r}" for p, h, r in
                                 [(p, int(h), r) for p, h, a, r in zip(log.input_point_id, log.hit, log.accepted,
                                                                       log.reason) if not a]],
               "fit_error_mean": float(ident.fit_error.mean()), "fit_error_max": float(ident.fit_error.max()),
               "modes": ident.mode_table(), "stringbed": sb.fit_quality()}
    prov = Provenance(sources=tuple(sources), settings=settings, package_version=__version__, fit_quality=quality)
    model = RacketModel(name=cfg.name or props.name, properties=props,
                        modal=ident.modal_model() if mboot is None else mboot.modal,
                        stringbed=sb.stringbed, ball=Ball(mass_kg=cfg.ball_mass_kg), provenance=prov,
                        modal_replicas=None if mboot is None else mboot.replicas,
                        stringbed_replicas=None if sboot is None else sboot.replicas)
    return CampaignResult(config=cfg, model=model, frf=frf, frf_set=frf_set, identification=ident, stringbed=sb,
                          skipped=skipped, warnings=tuple(caught), modal_bootstrap=mboot, stringbed_bootstrap=sboot)
