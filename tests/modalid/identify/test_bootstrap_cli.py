"""`modalid frf/fit/stringbed/build/campaign` with the bootstrap: replicas in the files, tables with intervals,
one-line refusals."""
from __future__ import annotations

import shutil

import h5py
import numpy as np
import pytest

from modalid.cli import main
from modalid.errors import SchemaError
from modalid.io.frf_set import write_frf_set
from modalid.io.table import write_table
from modalid.pipeline.campaign import read_campaign, run_campaign
from modalid.model.file import read_model, write_model
from modalid.stringbed.core import synthesize_cor_tests, synthesize_static_tests

from tests.support.bootstrap_truth import BAND, SB_TRUTH, campaign
from tests.support.paths import SAMPLE


def _one_error_line(err):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("modalid: error: "), err
    return lines[0]


@pytest.fixture(scope="module")
def frf_file(tmp_path_factory):
    return write_frf_set(tmp_path_factory.mktemp("frf") / "frf.h5", campaign(11))


def test_fit_bootstrap_stores_replicas_and_prints_intervals(frf_file, tmp_path, capsys):
    out = tmp_path / "modes.h5"
    rc = main(["fit", str(frf_file), "--band-hz", str(BAND[0]), str(BAND[1]), "--max-order", "12",
               "--bootstrap", "16", "--bootstrap-seed", "3", "-o", str(out)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert "16 replicas from resampled hits (9 accepted hits in 3 strata)" in cap.out
    assert "95 % interval" in cap.out and "/modal/replicas (16)" in cap.out
    m = read_model(out, require=("modal",))
    r = m.modal_replicas
    assert r.n_replicas == 16 and r.seed == 3 and r.source == "hits" and r.matched.all()
    assert r.mode_shape.shape == (16, 3, 2)
    np.testing.assert_allclose(np.median(r.natural_frequency_hz, axis=0), m.modal.natural_frequency_hz, rtol=1e-3)
    with h5py.File(out) as f:
        assert f["modal/replicas/natural_frequency_hz"].attrs["units"] == "Hz"
        assert f["modal/replicas"].attrs["n_replicas"] == 16


def test_fit_without_hit_spectra_says_the_fit_covariance_stood_in(tmp_path, capsys):
    frf = tmp_path / "frf.h5"
    s = campaign(12)
    import dataclasses
    write_frf_set(frf, dataclasses.replace(s, spectra=None))
    out = tmp_path / "modes.h5"
    rc = main(["fit", str(frf), "--band-hz", str(BAND[0]), str(BAND[1]), "--max-order", "12", "--bootstrap", "8",
               "-o", str(out)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert "from the covariance of the fit (no per-hit spectra in the FRF set" in cap.out
    assert read_model(out, require=("modal",)).modal_replicas.source == "fit-covariance"


def test_fit_bootstrap_refusals(frf_file, tmp_path, capsys):
    out = tmp_path / "modes.h5"
    rc = main(["fit", str(frf_file), "--band-hz", "100", "500", "--max-order", "12", "--bootstrap", "1",
               "-o", str(out)])
    line = _one_error_line(capsys.readouterr().err)
    assert rc == 2 and "option --bootstrap: needs at least 2 replicas" in line and not out.exists()
    rc = main(["fit", str(frf_file), "--band-hz", "100", "500", "--max-order", "12", "--bootstrap", "4",
               "--bootstrap-seed", "-1", "-o", str(out)])
    assert rc == 2 and "--bootstrap-seed" in _one_error_line(capsys.readouterr().err)


def _stringbed_files(tmp_path, seed=0, noise=True):
    speeds = np.linspace(20.0, 30.0, 12)
    cor = synthesize_cor_tests("exponential", SB_TRUTH.params, 0.83, speeds, e_bg_noise=0.01 if noise else 0.0,
                               contact_time_noise_s=4e-5 if noise else 0.0, peak_force_noise=0.0, seed=seed)
    st = synthesize_static_tests("exponential", SB_TRUTH.params, np.linspace(0.002, 0.03, 10),
                                 force_noise_n=3.0 if noise else 0.0, seed=seed + 1)
    write_table(tmp_path / "cor.csv", cor)
    write_table(tmp_path / "static.csv", st)
    return tmp_path / "cor.csv", tmp_path / "static.csv"


def test_stringbed_bootstrap_and_build_carry_the_replicas(frf_file, tmp_path, capsys):
    cor, static = _stringbed_files(tmp_path)
    sb = tmp_path / "sb.h5"
    rc = main(["stringbed", str(cor), "--static", str(static), "--no-timedomain-law", "--bootstrap", "12",
               "-o", str(sb)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert "12 replicas from resampled tests (12 COR with contact time, 10 static ball_on_strings)" in cap.out
    assert "params.alpha_n" in cap.out and "/stringbed/replicas (12)" in cap.out
    modes = tmp_path / "modes.h5"
    assert main(["fit", str(frf_file), "--band-hz", "100", "500", "--max-order", "12", "--bootstrap", "10",
                 "-o", str(modes)]) == 0
    racket = tmp_path / "racket.h5"
    props = SAMPLE / "is10" / "properties.toml"
    capsys.readouterr()
    rc = main(["build", str(props), "--modes", str(modes), "--stringbed", str(sb), "-o", str(racket)])
    out = capsys.readouterr().out
    assert rc == 0 and "bootstrap replicas /modal/replicas (10), /stringbed/replicas (12)" in out
    m = read_model(racket, require=("properties", "modal", "stringbed"))
    assert m.modal_replicas.n_replicas == 10 and m.stringbed_replicas.n_replicas == 12
    alpha = m.stringbed_replicas.column("params.alpha_n")
    assert np.all(np.isfinite(alpha)) and np.std(alpha) > 0
    assert m.stringbed_replicas.stringbed(m.stringbed, 0).params["alpha_n"] == alpha[0]


def test_a_replicas_group_that_does_not_fit_its_group_is_refused(frf_file, tmp_path, capsys):
    modes = tmp_path / "modes.h5"
    assert main(["fit", str(frf_file), "--band-hz", "100", "500", "--max-order", "12", "--bootstrap", "4",
                 "-o", str(modes)]) == 0
    with h5py.File(modes, "a") as f:
        g = f["modal/replicas"]
        data = g["mode_shape"][()][:, :2, :]
        del g["mode_shape"]
        g.create_dataset("mode_shape", data=data)
    with pytest.raises(SchemaError, match="replicas have 2 modes at 2 points, /modal 2 at 3"):
        read_model(modes, require=("modal",))


def test_readers_ignore_groups_they_do_not_know(frf_file, tmp_path):
    modes = tmp_path / "modes.h5"
    assert main(["fit", str(frf_file), "--band-hz", "100", "500", "--max-order", "12", "-o", str(modes)]) == 0
    with h5py.File(modes, "a") as f:
        f["modal"].create_group("a_future_group").attrs["x"] = 1
        f.create_group("another_future_group")
    m = read_model(modes, require=("modal",))
    assert m.modal is not None and m.modal_replicas is None
    write_model(tmp_path / "again.h5", m)


def test_campaign_toml_bootstrap_field(tmp_path, capsys):
    d = tmp_path / "is10"
    shutil.copytree(SAMPLE / "is10", d)
    toml = d / "campaign.toml"
    text = toml.read_text().split("\n[bootstrap]")[0]       # IS-10's own asks for 40 replicas
    toml.write_text(text + "\n[bootstrap]\nreplicas = 6\nseed = 2\n")
    cfg = read_campaign(d)
    assert cfg.bootstrap.replicas == 6 and cfg.bootstrap.seed == 2 and cfg.bootstrap.refit == "local"
    res = run_campaign(d, progress=False)
    assert res.model.modal_replicas.n_replicas == 6 and res.model.stringbed_replicas.n_replicas == 6
    assert any("6 replicas from resampled hits (75 accepted hits in 26 strata)" in ln for ln in res.summary_lines())
    toml.write_text(text + "\n[bootstrap]\nreplicas = 1\n")
    rc = main(["campaign", str(d), "-o", str(tmp_path / "r.h5")])
    line = _one_error_line(capsys.readouterr().err)
    assert rc == 2 and "[bootstrap] replicas" in line and "at least 2" in line
    toml.write_text(text + "\n[bootstrap]\nreplica = 10\n")
    rc = main(["campaign", str(d), "-o", str(tmp_path / "r.h5")])
    assert rc == 2 and "unknown field" in _one_error_line(capsys.readouterr().err)
