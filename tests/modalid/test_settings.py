"""Settings declared once (modalid.settings): one field, one option, one campaign.toml key.

* every option of ``modalid frf``, ``fit`` and ``stringbed`` (but the files) is a field of its
  settings type, hence of its ``campaign.toml`` section, and every field is an option;
* the command line and ``campaign.toml`` build the same settings from the same values;
* a refusal names the flag on the command line and the field in a campaign;
* the choices are the registries' keys, and the settings import no numerical module;
* ``modalid campaign`` with non-default options of every stage gives the model of the
  commands run one by one with those options.
"""
from __future__ import annotations

import dataclasses
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from modalid.cli import main
from modalid.settings import (SECTIONS, BootstrapSettings, FitSettings, FrfSettings, StringBedSettings,
                              add_settings_arguments)
from modalid.settings import names

pytestmark = pytest.mark.numerics

ROOT = Path(__file__).resolve().parents[2]
SAMPLE = ROOT / "sample_data"

#: the options of each command that are files or outputs, not settings (campaign.toml names the files itself)
FILE_OPTIONS = {"frf": {"-h", "--help", "--points", "--plots", "-o", "--output"},
                "fit": {"-h", "--help", "--points", "--plots", "--name", "-o", "--output"},
                "stringbed": {"-h", "--help", "--default", "--static", "--plots", "--name", "-o", "--output"}}
#: the settings types whose fields each command's options are
COMMAND_SETTINGS = {"frf": (FrfSettings,), "fit": (FitSettings, BootstrapSettings),
                    "stringbed": (StringBedSettings, BootstrapSettings)}


def _subparsers():
    import argparse

    from modalid.cli import available_commands
    from modalid.cliutil import build_parser
    top = build_parser("modalid", "test", available_commands())
    sub = next(a for a in top._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_every_option_is_a_field_and_every_field_an_option():
    parsers = _subparsers()
    flags_of = {cmd: {s.flag for t in types for s in t.specs()} for cmd, types in COMMAND_SETTINGS.items()}
    for cmd, types in COMMAND_SETTINGS.items():
        options = {o for a in parsers[cmd]._actions for o in a.option_strings}
        settings_options = options - FILE_OPTIONS[cmd]
        # an option that is no file is a field of the command's settings types (and so a campaign key)
        assert settings_options <= flags_of[cmd], (cmd, settings_options - flags_of[cmd])
        # every field of the stage's own type is an option of the command
        own = {s.flag for s in types[0].specs()}
        assert own <= options, (cmd, own - options)
    # the bootstrap's fields are options of fit or of stringbed
    boot = {s.flag for s in BootstrapSettings.specs()}
    fit_opts = {o for a in parsers["fit"]._actions for o in a.option_strings}
    sb_opts = {o for a in parsers["stringbed"]._actions for o in a.option_strings}
    assert boot <= fit_opts | sb_opts
    # each option's destination is its field's (from_args reads it back)
    for cmd, types in COMMAND_SETTINGS.items():
        dest = {o: a.dest for a in parsers[cmd]._actions for o in a.option_strings}
        for s in (s for t in types for s in t.specs() if s.flag in dest):
            assert dest[s.flag] == s.dest, (cmd, s.flag)


def test_every_field_is_a_key_of_its_campaign_section_and_the_reverse():
    from modalid.pipeline import campaign
    from modalid.settings import Settings
    assert set(campaign._TOP) >= set(SECTIONS) and Settings.registry == SECTIONS
    for section, t in SECTIONS.items():
        keys = set(t.keys())
        assert len(keys) == len(t.specs())                 # one key a field
        assert set(t(**({"band_hz": (1.0, 2.0)} if t is FitSettings else {})).to_dict()) == keys
        assert not keys & set(campaign.LAB_FILES[section])    # files are not settings


# one non-default value for every field, as on the command line and in campaign.toml
NON_DEFAULT = {
    "frf": {"estimator": ("H2", ["--estimator", "H2"]), "force_window_s": (0.03, ["--force-window-s", "0.03"]),
            "exp_window_s": (0.2, ["--exp-window-s", "0.2"]), "hit_spectra": (False, ["--no-hit-spectra"])},
    "fit": {"band_hz": ([120.0, 650.0], ["--band-hz", "120", "650"]), "max_order": (33, ["--max-order", "33"]),
            "modes": ([205.0, 400.0], ["--modes", "205", "--modes", "400"]),
            "method": ("lsce", ["--method", "lsce"]),
            "driving_point": (["21", "7"], ["--driving-point", "21", "--driving-point", "7"]),
            "tol_frequency": (0.02, ["--tol-frequency", "0.02"]), "tol_damping": (0.07, ["--tol-damping", "0.07"]),
            "tol_vector": (0.03, ["--tol-vector", "0.03"]), "max_damping": (0.1, ["--max-damping", "0.1"]),
            "cluster_distance": (0.03, ["--cluster-distance", "0.03"]), "min_orders": (4, ["--min-orders", "4"]),
            "keep_fraction": (0.2, ["--keep-fraction", "0.2"]), "modes_window": (0.08, ["--modes-window", "0.08"]),
            "levels": (["s"], ["--levels", "s"]), "min_mpc": (0.5, ["--min-mpc", "0.5"]),
            "min_contribution": (0.04, ["--min-contribution", "0.04"]), "min_gain": (2.5, ["--min-gain", "2.5"]),
            "min_coherence": (0.4, ["--min-coherence", "0.4"]), "edge_margin": (0.1, ["--edge-margin", "0.1"]),
            "weak_min_orders": (0.2, ["--weak-min-orders", "0.2"]), "weak_min_gain": (6.0, ["--weak-min-gain", "6"]),
            "collinear_mac": (0.85, ["--collinear-mac", "0.85"]),
            "neighbour_halfbands": (8.0, ["--neighbour-halfbands", "8"]),
            "refine": (False, ["--no-refine"]), "flip_response_sign": (True, ["--flip-response-sign"]),
            "lower_residual": (False, ["--no-lower-residual"]), "upper_residual": (False, ["--no-upper-residual"]),
            "blas_threads": (2, ["--blas-threads", "2"])},
    "stringbed": {"ball_mass_kg": (0.058, ["--ball-mass-kg", "0.058"]), "law": ("power", ["--law", "power"]),
                  "e_bg_model": ("linear", ["--e-bg-model", "linear"]),
                  "law_source": ("static", ["--law-source", "static"]),
                  "exclude_outliers": (True, ["--exclude-outliers"]), "timedomain_law": (False, ["--no-timedomain-law"]),
                  "timedomain_elastic": ("power", ["--timedomain-elastic", "power"]),
                  "timedomain_damping": ("kelvin_voigt", ["--timedomain-damping", "kelvin_voigt"])},
    "bootstrap": {"replicas": (7, ["--bootstrap", "7"]), "seed": (3, ["--bootstrap-seed", "3"]),
                  "refit": ("full", ["--bootstrap-refit", "full"]),
                  "timedomain_law": ("refit", ["--bootstrap-timedomain-law"])},
}


@pytest.mark.parametrize("section", list(SECTIONS))
def test_command_line_and_campaign_section_give_the_same_settings(section):
    import argparse
    t = SECTIONS[section]
    table = NON_DEFAULT[section]
    assert set(table) == set(t.keys())                   # the table covers every field
    p = argparse.ArgumentParser()
    add_settings_arguments(p, t)
    from_cli = t.from_args(p.parse_args([a for _, argv in table.values() for a in argv]))
    from_toml = t.from_mapping({k: v for k, (v, _) in table.items()})
    assert from_cli == from_toml
    default = t.from_mapping({"band_hz": [1.0, 2.0]} if t is FitSettings else {})
    for k, (v, _) in table.items():                    # every value arrived, and differs from the default
        got = from_toml.get(k)
        assert (list(got) if isinstance(got, tuple) else got) == v, k
        assert from_toml.get(k) != default.get(k), k
    d = from_toml.to_dict()                            # the provenance: JSON-ready, and it reads back
    import json
    assert t.from_mapping(json.loads(json.dumps(d))) == from_toml


def test_defaults_of_the_settings_are_the_library_defaults():
    import inspect

    from modalid.frf.estimate import frf_set_from_hits
    from modalid.stringbed.fit import identify_stringbed
    sig = inspect.signature(identify_stringbed).parameters
    for k, v in StringBedSettings().keywords().items():
        assert sig[k].default == v, k
    sig = inspect.signature(frf_set_from_hits).parameters
    for k, v in FrfSettings().keywords().items():
        assert sig[k].default == v, k


def test_the_choices_are_the_registries_keys():
    from modalid.frf import estimate
    from modalid.identify import bootstrap as mboot, poles
    from modalid.physics.laws import DAMPINGS, LAWS
    from modalid.stringbed import bootstrap as sboot
    from modalid.stringbed.core import fit_e_bg
    assert tuple(LAWS) == names.ELASTIC_LAWS
    assert tuple(DAMPINGS) == names.DAMPING_LAWS
    assert tuple(poles.ESTIMATORS) == names.POLE_METHODS
    assert tuple(estimate.ESTIMATORS) == names.ESTIMATORS
    assert mboot.REFITS == names.REFITS and sboot.DYNAMIC_MODES == names.DYNAMIC_MODES
    v = np.linspace(20, 30, 6)
    for model in names.E_BG_MODELS:                    # every e_BG model the settings offer is fitted
        assert fit_e_bg(v, 0.8 + 0.001 * (v - 25), model).model == model
    from modalid.errors import FitError
    with pytest.raises((FitError, ValueError)):
        fit_e_bg(v, 0.8 + 0 * v, "quadratic")
    import typing
    from modalid.settings import fit as sfit, stringbed as ssb
    assert typing.get_args(sfit.Method) == names.POLE_METHODS
    assert typing.get_args(ssb.TimedomainDamping) == ("auto",) + tuple(DAMPINGS)


def test_the_settings_and_the_parsers_import_no_numerical_module():
    code = ("import sys; import modalid.settings; from modalid.cli import available_commands; "
            "from modalid.cliutil import build_parser; build_parser('modalid', 'x', available_commands()); "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('numpy', 'scipy', 'h5py') or "
            "m.startswith(('modalid.identify', 'modalid.frf', 'modalid.stringbed'))]; print(','.join(bad))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == ""


@pytest.mark.parametrize("section, key, value, flag_argv, problem", [
    ("fit", "edge_margin", 1.5, ["--edge-margin", "1.5"], "must lie in [0, 1), got 1.5"),
    ("fit", "min_mpc", 1.2, ["--min-mpc", "1.2"], "must lie in [0, 1], got 1.2"),
    ("fit", "tol_frequency", 0.0, ["--tol-frequency", "0"], "tolerance must lie in (0, 1), got 0"),
    ("fit", "levels", ["s", "x"], ["--levels", "s,x"], "must be distinct statuses among o, f, d, v, s"),
    ("fit", "min_orders", 0, ["--min-orders", "0"], "must be a whole number >= 1, got 0"),
    ("fit", "blas_threads", -1, ["--blas-threads", "-1"], "must be >= 0, got -1"),
])
def test_a_bad_fit_setting_is_named_as_the_field_and_as_the_flag(tmp_path, capsys, section, key, value, flag_argv,
                                                                 problem):
    camp = _campaign_copy(tmp_path)
    _set(camp / "campaign.toml", section, {key: value})
    rc = main(["campaign", str(camp), "-q", "-o", str(tmp_path / "r.h5")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    assert f"campaign.toml: [{section}] {key}: {problem}" in err[0]
    frf = tmp_path / "frf.h5"
    _frf_file(frf)
    rc = main(["fit", str(frf), "--band-hz", "150", "700", *flag_argv, "-o", str(tmp_path / "m.h5")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and f"option {flag_argv[0]}: {problem}" in err[0], err
    assert not (tmp_path / "r.h5").exists() and not (tmp_path / "m.h5").exists()


def test_a_bad_stringbed_or_bootstrap_setting_is_named_as_the_field(tmp_path, capsys):
    for section, key, value, problem in (("stringbed", "ball_mass_kg", 57, "57 kg is no tennis ball"),
                                         ("stringbed", "timedomain_damping", "viscous", "must be one of auto, "),
                                         ("bootstrap", "seed", -1, "must be a non-negative integer"),
                                         ("frf", "hit_spectra", "no", "must be true or false")):
        camp = _campaign_copy(tmp_path / key)
        _set(camp / "campaign.toml", section, {key: value})
        rc = main(["campaign", str(camp), "-q", "-o", str(tmp_path / "r.h5")])
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2 and len(err) == 1 and f"campaign.toml: [{section}] {key}: {problem}" in err[0], err
    rc = main(["stringbed", str(SAMPLE / "is10" / "cor_tests.csv"), "--ball-mass-kg", "57", "-o",
               str(tmp_path / "sb.h5")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and "option --ball-mass-kg: 57 kg is no tennis ball" in err[0]


def test_a_library_refusal_of_a_setting_names_the_field():
    from modalid.errors import FitError
    from modalid.settings import as_field, as_option
    with pytest.raises(FitError) as e:
        FitSettings(band_hz=(100.0, 500.0), edge_margin=2.0)
    assert e.value.place == "fit.edge_margin"
    assert as_option(e.value).message == "option --edge-margin: must lie in [0, 1), got 2"
    assert as_field(e.value, "campaign.toml").message == "campaign.toml: [fit] edge_margin: must lie in [0, 1), got 2"


# --------------------------------------------------------------------------- campaign == the commands one by one

def _campaign_copy(dest: Path) -> Path:
    dest.mkdir(parents=True, exist_ok=True)
    camp = dest / "is10"
    shutil.copytree(SAMPLE / "is10", camp)
    return camp


def _set(toml: Path, section: str, values: dict):
    """Write ``values`` into ``[section]`` of a campaign.toml (replacing keys already there)."""
    import tomllib
    data = tomllib.loads(toml.read_text())
    data.setdefault(section, {}).update(values)
    toml.write_text(_dump(data))


def _dump(data: dict) -> str:
    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return '"' + v + '"'
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)
    lines = [f"{k} = {val(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for k, v in data.items():
        if isinstance(v, dict):
            lines += ["", f"[{k}]"] + [f"{kk} = {val(vv)}" for kk, vv in v.items()]
    return "\n".join(lines) + "\n"


def _frf_file(path: Path):
    d = SAMPLE / "is10"
    assert main(["frf", str(d / "hammer_test.uff"), "--points", str(d / "points.csv"), "-o", str(path)]) == 0


def _flipped_records(src: Path, points: Path, dest: Path):
    """The hammer test with every response times -1 (accelerometer mounted the other way)."""
    from modalid.io.lab import read_hammer_test
    from modalid.io.uff import write_uff_time_records
    records, table = read_hammer_test(src, points, progress=False)
    hits = [dataclasses.replace(h, response=-h.response) for h in records.hits]
    write_uff_time_records(dest, hits)


def _compare_models(a, b):
    """Two racket models agree within the numerics (the same computation, through files or in process)."""
    ma, mb = a.modal, b.modal
    assert ma.point_id == mb.point_id and ma.natural_frequency_hz.size == mb.natural_frequency_hz.size
    np.testing.assert_allclose(ma.natural_frequency_hz, mb.natural_frequency_hz, rtol=1e-9)
    np.testing.assert_allclose(ma.damping_ratio, mb.damping_ratio, rtol=1e-6)
    scale = np.max(np.abs(ma.mode_shape))
    np.testing.assert_allclose(ma.mode_shape, mb.mode_shape, rtol=0, atol=1e-7 * scale)
    sa, sb = a.stringbed, b.stringbed
    assert sa.law == sb.law and sa.e_bg_model == sb.e_bg_model and set(sa.params) == set(sb.params)
    for k in sa.params:
        np.testing.assert_allclose(sa.params[k], sb.params[k], rtol=1e-9)
    np.testing.assert_allclose(sa.e_bg_intercept, sb.e_bg_intercept, rtol=1e-12)
    assert (sa.dynamic is None) == (sb.dynamic is None)
    assert a.ball.mass_kg == b.ball.mass_kg
    for ra, rb in ((a.modal_replicas, b.modal_replicas), (a.stringbed_replicas, b.stringbed_replicas)):
        assert (ra is None) == (rb is None)
    if a.modal_replicas is not None:
        ra, rb = a.modal_replicas, b.modal_replicas
        assert ra.n_replicas == rb.n_replicas and ra.seed == rb.seed
        np.testing.assert_allclose(ra.natural_frequency_hz, rb.natural_frequency_hz, rtol=1e-8)
        sa_r, sb_r = a.stringbed_replicas, b.stringbed_replicas
        assert sa_r.names == sb_r.names and np.array_equal(sa_r.failed, sb_r.failed)
        np.testing.assert_allclose(sa_r.values, sb_r.values, rtol=1e-8)


def test_campaign_gives_the_model_of_the_commands_run_one_by_one(tmp_path, capsys):
    """Non-default settings of every stage (sign flip, driving point, edge margin, selection thresholds,
    string-bed families, bootstrap) in campaign.toml == the same options of frf, fit, stringbed, build."""
    from modalid.model.file import read_model
    camp = _campaign_copy(tmp_path)
    _flipped_records(camp / "hammer_test.uff", camp / "points.csv", camp / "flipped.uff")
    fit = {"band_hz": [150.0, 700.0], "max_order": 30, "driving_point": ["21"], "flip_response_sign": True,
           "edge_margin": 0.1, "min_mpc": 0.5, "tol_frequency": 0.015, "min_gain": 2.5, "min_coherence": 0.4,
           "cluster_distance": 0.025}
    toml = camp / "campaign.toml"
    _set(toml, "frf", {"records": "flipped.uff", "exp_window_s": 0.5})
    _set(toml, "fit", fit)
    _set(toml, "stringbed", {"law_source": "dynamic", "e_bg_model": "linear", "timedomain_law": False,
                             "exclude_outliers": True, "ball_mass_kg": 0.0575})
    _set(toml, "bootstrap", {"replicas": 3, "seed": 5})
    assert main(["campaign", str(camp), "-q", "-o", str(tmp_path / "campaign.h5")]) == 0
    capsys.readouterr()

    w = tmp_path / "one_by_one"
    w.mkdir()
    assert main(["frf", str(camp / "flipped.uff"), "--points", str(camp / "points.csv"), "--exp-window-s", "0.5",
                 "-o", str(w / "frf.h5")]) == 0
    assert main(["fit", str(w / "frf.h5"), "--band-hz", "150", "700", "--max-order", "30", "--driving-point", "21",
                 "--flip-response-sign", "--edge-margin", "0.1", "--min-mpc", "0.5", "--tol-frequency", "0.015",
                 "--min-gain", "2.5", "--min-coherence", "0.4", "--cluster-distance", "0.025",
                 "--bootstrap", "3", "--bootstrap-seed", "5", "-o", str(w / "modes.h5")]) == 0
    assert main(["stringbed", str(camp / "cor_tests.csv"), "--static", str(camp / "static_tests.csv"),
                 "--law-source", "dynamic", "--e-bg-model", "linear", "--no-timedomain-law", "--exclude-outliers",
                 "--ball-mass-kg", "0.0575", "--bootstrap", "3", "--bootstrap-seed", "5",
                 "-o", str(w / "sb.h5")]) == 0
    assert main(["build", str(camp / "properties.toml"), "--modes", str(w / "modes.h5"), "--stringbed",
                 str(w / "sb.h5"), "-o", str(w / "racket.h5")]) == 0
    capsys.readouterr()
    a, b = read_model(tmp_path / "campaign.h5"), read_model(w / "racket.h5")
    _compare_models(a, b)
    # the settings reached the stages: the provenance records them, and they changed the fit
    st = a.provenance.settings
    for k, v in fit.items():
        assert st["fit"][k] == v and st["campaign"]["fit"][k] == v, k
    assert st["stringbed"]["e_bg_model"] == "linear" and a.stringbed.e_bg_model == "linear"
    assert a.stringbed.dynamic is None and a.ball.mass_kg == 0.0575
    assert [str(x) for x in b.modal.extras["mode_scale_point"][0]] == ["21"] * b.modal.natural_frequency_hz.size
    assert b.provenance.settings["bootstrap"]["seed"] == 5 and a.modal_replicas.n_replicas == 3
    # flipping the flipped records back gives the modes of the original records (mass-normalised, same sign)
    ref = tmp_path / "ref"
    ref.mkdir()
    assert main(["frf", str(camp / "hammer_test.uff"), "--points", str(camp / "points.csv"), "--exp-window-s", "0.5",
                 "-o", str(ref / "frf.h5")]) == 0
    assert main(["fit", str(ref / "frf.h5"), "--band-hz", "150", "700", "--max-order", "30", "--driving-point", "21",
                 "--edge-margin", "0.1", "--min-mpc", "0.5", "--tol-frequency", "0.015", "--min-gain", "2.5",
                 "--min-coherence", "0.4", "--cluster-distance", "0.025", "--bootstrap", "3", "--bootstrap-seed", "5",
                 "-o", str(ref / "modes.h5")]) == 0
    m = read_model(ref / "modes.h5", require=("modal",)).modal
    capsys.readouterr()
    np.testing.assert_allclose(a.modal.natural_frequency_hz, m.natural_frequency_hz, rtol=1e-9)
    np.testing.assert_allclose(a.modal.mode_shape, m.mode_shape, rtol=0, atol=1e-7 * np.max(np.abs(m.mode_shape)))
    assert a.modal.mass_normalised and m.mass_normalised
