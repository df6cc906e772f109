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
    driving_point = ["21"]             # optional: every option of modalid fit, by its name
    flip_response_sign = false
    edge_margin = 0.15
    min_mpc = 0.6

    [stringbed]
    cor_tests = "cor_tests.csv"
    static_tests = "static_tests.csv"  # optional
    ball_mass_kg = 0.057               # optional: every option of modalid stringbed, by its name
    law = "exponential"                # optional: exponential | power
    e_bg_model = "constant"            # optional: constant | linear

    [bootstrap]                        # optional: confidence intervals (docs/uncertainty.rst)
    replicas = 40                      # N replicas of the modes (resampled hits) and of the
                                       # string bed (resampled tests); 0 or absent: none
    seed = 0                           # optional: seed of the resampling
    refit = "local"                    # optional: local | full (modalid fit --bootstrap-refit)
    timedomain_law = "covariance"      # optional: covariance | refit (the dynamic law's replicas)

Every section but the lab files is read by its settings type
(:mod:`modalid.settings`: ``[frf]`` :class:`~modalid.settings.FrfSettings`,
``[fit]`` :class:`~modalid.settings.FitSettings`, ``[stringbed]``
:class:`~modalid.settings.StringBedSettings`, ``[bootstrap]``
:class:`~modalid.settings.BootstrapSettings`): a key is the name of the
stage command's option (``--edge-margin`` -> ``edge_margin``, ``--no-refine``
-> ``refine = false``, ``--bootstrap-seed`` -> ``[bootstrap] seed``), so the
campaign runs exactly what the commands run one by one.  A refusal names the
field: ``campaign.toml: [fit] edge_margin: must lie in [0, 1), got 1.5``.

Paths are relative to the folder.  :func:`run_campaign` runs the library
stages -- hit checks and FRFs (:mod:`modalid.frf.estimate`), modal identification
(:mod:`modalid.identify.pipeline`), the string bed (:mod:`modalid.stringbed.fit`) and the
assembly with the physical properties -- in process, keeping every stage in a
:class:`CampaignResult`; the provenance lists every source file with its
SHA-256 and the settings of every stage.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from modalid.errors import InputError, ToolkitError
from modalid.inputs import input_file
from modalid.io.tomlfile import load_toml

from modalid.settings import (SECTIONS, BootstrapSettings, FitSettings, FrfSettings, StringBedSettings,
                              as_field, field_place)
from modalid import __version__
from modalid.data import Ball, FrfSet, Provenance, RacketModel, Source
from modalid.frf.estimate import frf_set_from_hits
from modalid.identify.bootstrap import bootstrap_modes, format_replicas
from modalid.identify.pipeline import identify
from modalid.identify.runs import identify_runs
from modalid.io.lab import read_hammer_test
from modalid.io.stringbed_tests import read_cor_tests, read_static_tests
from modalid.model.properties import read_properties
from modalid.physics.contact import reduced_mass
from modalid.stringbed.bootstrap import bootstrap_stringbed, format_stringbed_replicas
from modalid.stringbed.fit import identify_stringbed

_TOP = {"name", "properties", "points", "rebound_tests", *SECTIONS}
#: the lab files each section names (the other keys are the section's settings)
LAB_FILES = {"frf": ("records",), "fit": (), "stringbed": ("cor_tests", "static_tests"), "bootstrap": ()}


@dataclass(frozen=True)
class CampaignConfig:
    """The parsed ``campaign.toml`` (paths resolved against the folder).

    Attributes
    ----------
    folder, file : Path                 the campaign folder and its campaign.toml
    name : str or None
    properties, points, records, cor_tests, static_tests, rebound_tests : Path or None
    frf : FrfSettings                   [frf]
    fit : FitSettings                   [fit]
    stringbed : StringBedSettings       [stringbed]
    bootstrap : BootstrapSettings       [bootstrap]
    """

    folder: Path
    file: Path
    name: str | None
    properties: Path
    points: Path | None
    records: Path
    cor_tests: Path
    fit: FitSettings
    frf: FrfSettings = field(default_factory=FrfSettings)
    stringbed: StringBedSettings = field(default_factory=StringBedSettings)
    bootstrap: BootstrapSettings = field(default_factory=BootstrapSettings)
    static_tests: Path | None = None
    rebound_tests: Path | None = None
    #: every run of the hammer test (``[frf] records`` a list: face and frame, two days, two references);
    #: ``(records,)`` for one file
    runs: tuple = ()

    @property
    def band_hz(self) -> tuple:
        return self.fit.band_hz

    def settings(self) -> dict:
        """JSON-ready settings of every stage (for the provenance): :meth:`Settings.to_dict` by section."""
        return {"campaign": {name: getattr(self, name).to_dict() for name in SECTIONS}}


def _refuse(file, key, problem):
    if "." in key:
        section, k = key.split(".", 1)
        return InputError(problem, file=file, place=field_place(section, k))
    return InputError(problem, file=file, place=f"field '{key}'")


def read_campaign(folder) -> CampaignConfig:
    """Read and check ``DIR/campaign.toml``; every named file must exist.

    Raises
    ------
    InputError
        One line naming campaign.toml and the field (``[fit] edge_margin``): not a folder,
        no campaign.toml, bad TOML, an unknown or missing field, a wrong type or value,
        a file that does not exist.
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
    for s, settings_type in SECTIONS.items():
        v = data.get(s, {})
        if not isinstance(v, dict):
            raise _refuse(f, s, "must be a table ([" + s + "])")
        try:
            settings = settings_type.from_mapping(v, ignore=LAB_FILES[s])
        except ToolkitError as exc:
            raise (as_field(exc, f) or exc.at(file=f)) from None
        sec[s] = (v, settings)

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

    name = data.get("name")
    if name is not None and (not isinstance(name, str) or not name.strip()):
        raise _refuse(f, "name", "must be a non-empty string")
    records = sec["frf"][0].get("records")
    if isinstance(records, list):       # several runs fitted together (docs/identification_runs.rst)
        if not records:
            raise _refuse(f, "frf.records", "an empty list: name one hammer-test file, or a list of runs")
        runs = tuple(path(f"frf.records[{k}]", r) for k, r in enumerate(records))
        if len({os.path.realpath(r) for r in runs}) < len(runs):
            raise _refuse(f, "frf.records", "names the same file twice: each run is fitted once")
    else:
        runs = (path("frf.records", records),)
    return CampaignConfig(
        folder=folder, file=f, name=name,
        properties=path("properties", data.get("properties")),
        points=path("points", data.get("points"), required=False),
        rebound_tests=path("rebound_tests", data.get("rebound_tests"), required=False),
        records=runs[0], runs=runs,
        cor_tests=path("stringbed.cor_tests", sec["stringbed"][0].get("cor_tests")),
        static_tests=path("stringbed.static_tests", sec["stringbed"][0].get("static_tests"), required=False),
        frf=sec["frf"][1], fit=sec["fit"][1], stringbed=sec["stringbed"][1], bootstrap=sec["bootstrap"][1])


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
    runs_fit : modalid.identify.runs.RunsFit or None   several runs fitted together (``[frf] records`` a list)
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
    #: the fit of several runs (combined FRF set, the runs' agreement), None for one run
    runs_fit: Any = None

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
        files = ", ".join(r.name for r in (c.runs or (c.records,)))
        lines.append(f"  frf: {files}: {n_hits} hit(s), {used} used, {n_hits - used} rejected; "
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
        if self.runs_fit is not None:
            lines.append("    " + self.runs_fit.combined.describe())
            if self.runs_fit.agreement is not None:
                lines += ["    " + ln for ln in self.runs_fit.agreement.format().splitlines()]
        sb = self.stringbed
        text = sb.summary().splitlines()
        lines.append("  " + (text[0] if text else "string bed"))
        lines += ["  " + ln for ln in text[1:]]
        p = m.properties
        mr = float(reduced_mass(p.head_center_from_butt_m, 0.0, p.mass_kg, p.cg_from_butt_m, p.inertia_cg_kg_m2,
                                p.inertia_long_axis_kg_m2))
        lines.append(f"  build: {c.properties.name}: M = {p.mass_kg * 1e3:.1f} g, x_G = {p.cg_from_butt_m * 1e3:.1f} mm, "
                     f"I_GY = {p.inertia_cg_kg_m2 * 1e3:.2f} g m^2, I_GX = {p.inertia_long_axis_kg_m2 * 1e3:.3f} g m^2; "
                     f"free-racket reduced mass at the head centre {mr * 1e3:.1f} g")
        if self.modal_bootstrap is not None:
            lines += ["  " + ln for ln in format_replicas(m.modal, self.modal_bootstrap).splitlines()]
            lines += ["  " + ln for ln in format_stringbed_replicas(m.stringbed, self.stringbed_bootstrap).splitlines()]
        for w in self.warnings:
            lines.append(f"  warning: {w}")
        lines.append(f"  sources: {len(m.provenance.sources)} file(s) with SHA-256 in /provenance")
        return lines


def _stage(exc: ToolkitError, file, config_file=None) -> ToolkitError:
    """Name the file a library refusal came from when it did not; a refused setting is
    named as its campaign.toml field (a campaign has no command-line options)."""
    if config_file is not None:
        named = as_field(exc, config_file, while_reading=file)
        if named is not None:
            return named
    return exc if exc.file else exc.at(file=file)


def _provenance(cfg, boot, ident, sb, frfs, frf_set, runs_fit=None):
    """The campaign model's provenance: every source file hashed, every stage's settings, the fit quality."""
    sources = [Source.of("campaign", cfg.file), Source.of("properties", cfg.properties)]
    if cfg.points:
        sources.append(Source.of("points", cfg.points))
    for run in (cfg.runs or (cfg.records,)):
        sources.append(Source.of("hammer_test", run))
    sources.append(Source.of("cor_tests", cfg.cor_tests))
    if cfg.static_tests:
        sources.append(Source.of("static_tests", cfg.static_tests))
    settings = cfg.settings()
    settings["campaign"]["bootstrap"] = boot.to_dict()        # with the --bootstrap override
    settings["fit"] = dict(ident.settings, **(runs_fit.settings() if runs_fit is not None else {}))
    settings["stringbed"] = dict(sb.settings)
    windows = [f.force_window_s for f in frfs if f is not None]
    if windows:        # the windows used (a force window not given is chosen from the pulses), one per run
        settings["frf"] = {**cfg.frf.to_dict(), "estimator": frf_set.estimator,
                           "force_window_s": windows[0] if len(frfs) == 1 else [
                               None if f is None else f.force_window_s for f in frfs],
                           "exp_window_s": frf_set.exponential_window_tau_s}
    log = frf_set.hits
    quality = {"hits_total": len(log.accepted), "hits_used": int(sum(bool(a) for a in log.accepted)),
               "hits_rejected": [f"point {p} hit {h}: {r}" for p, h, r in
                                 [(p, int(h), r) for p, h, a, r in zip(log.input_point_id, log.hit, log.accepted,
                                                                       log.reason) if not a]],
               "fit_error_mean": float(np.nanmean(ident.fit_error)), "fit_error_max": float(np.nanmax(ident.fit_error)),
               "modes": ident.mode_table(), "stringbed": sb.fit_quality()}
    prov = Provenance(sources=tuple(sources), settings=settings, package_version=__version__, fit_quality=quality)
    return prov


def _modal(ident, runs_fit, mboot):
    """The /modal group: the fit's (or the bootstrap's centre), with the runs' agreement in its extras."""
    modal = ident.modal_model() if mboot is None else mboot.modal
    return modal if runs_fit is None else runs_fit.modal_model(modal)


def _run_frf_set(run, cfg, bar):
    """One run's FRF set (from its hits, or as the file holds it), its FrfResult (None for FRFs) and skipped records."""
    records, points = read_hammer_test(run, cfg.points, progress=bar)
    if isinstance(records, FrfSet):
        return records, None, ()
    try:
        frf = frf_set_from_hits(records.hits, points, **cfg.frf.keywords(), progress=bar)
    except ToolkitError as exc:
        raise _stage(exc, run, cfg.file) from None
    return frf.frf_set, frf, tuple(records.skipped)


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

    say = echo or (lambda s: None)
    bar = True if progress is None else bool(progress)    # the stages' bars hide themselves off a terminal
    cfg = read_campaign(folder)
    caught = []
    with _warnings.catch_warnings(record=True) as wlist:
        _warnings.simplefilter("always")
        props = read_properties(cfg.properties)
        runs = cfg.runs or (cfg.records,)
        say(f"[1/4] frf: {', '.join(str(r) for r in runs)}")
        sets, frfs, skipped = [], [], ()
        for run in runs:
            frf_set, frf, skip = _run_frf_set(run, cfg, bar)
            sets.append(frf_set)
            frfs.append(frf)
            skipped += skip
        frf = frfs[0]
        say(f"[2/4] fit: {cfg.fit.band_hz[0]:g}-{cfg.fit.band_hz[1]:g} Hz"
            + (f", {len(runs)} runs together" if len(runs) > 1 else ""))
        runs_fit = None
        try:
            if len(runs) > 1:
                runs_fit = identify_runs(sets, cfg.fit, names=[str(r) for r in runs])
                ident, frf_set = runs_fit.ident, runs_fit.combined.frf_set
            else:
                frf_set = sets[0]
                ident = identify(frf_set, cfg.fit, progress=None if progress is None else bool(progress))
        except ToolkitError as exc:
            raise _stage(exc, cfg.records if len(runs) == 1 else None, cfg.file) from None
        say(f"[3/4] stringbed: {cfg.cor_tests}" + (f" + {cfg.static_tests}" if cfg.static_tests else ""))
        cor = read_cor_tests(cfg.cor_tests)
        static = read_static_tests(cfg.static_tests) if cfg.static_tests else None
        try:
            sb = identify_stringbed(cor, static, **cfg.stringbed.keywords())
        except ToolkitError as exc:
            raise _stage(exc, cfg.cor_tests, cfg.file) from None
        boot = cfg.bootstrap if bootstrap is None else cfg.bootstrap.replace(replicas=int(bootstrap))
        mboot = sboot = None
        if boot:
            say(f"[3b/4] bootstrap: {boot.replicas} replicas of the modes (resampled hits) and of the string bed "
                f"(resampled tests)")
            try:
                mboot = bootstrap_modes(ident, boot, progress=progress)
                sboot = bootstrap_stringbed(sb.stringbed, cor, static, n_replicas=boot.replicas, seed=boot.seed,
                                            settings=sb.settings, dynamic=boot.timedomain_law, progress=progress)
            except ToolkitError as exc:
                raise _stage(exc, cfg.records, cfg.file) from None
        say(f"[4/4] build: {cfg.properties}")
        caught = [str(w.message) for w in wlist]
    prov = _provenance(cfg, boot, ident, sb, frfs, frf_set, runs_fit)
    model = RacketModel(name=cfg.name or props.name, properties=props,
                        modal=_modal(ident, runs_fit, mboot),
                        stringbed=sb.stringbed, ball=Ball(mass_kg=cfg.stringbed.ball_mass_kg), provenance=prov,
                        modal_replicas=None if mboot is None else mboot.replicas,
                        stringbed_replicas=None if sboot is None else sboot.replicas)
    return CampaignResult(config=cfg, model=model, frf=frf, frf_set=frf_set, identification=ident, stringbed=sb,
                          skipped=skipped, warnings=tuple(caught), modal_bootstrap=mboot, stringbed_bootstrap=sboot,
                          runs_fit=runs_fit)
