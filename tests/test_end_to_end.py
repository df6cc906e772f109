"""End to end on the sample lab campaigns: `modalid campaign` recovers the truth.

Every sample racket goes through :func:`modalid.pipeline.campaign.run_campaign` (hammer
records -> hit checks -> FRFs -> pLSCF/LSFD modes; COR + static tests -> string
bed; + properties), about 1-3 s a racket.  Stated tolerances: identified
frequencies within 1 % of the seed's Table 2 (and of the truth), damping within
10 % of the truth, shapes MAC > 0.99 and scale within 10 % of the mass-normalised
truth, the rejected hits exactly the injected bad ones, the static string-bed law within
5 % of its truth and e_BG within 0.01 of its clamped mean, the centre reduced mass within 3 % of
Table 1.  The CLI path and its refusals are checked on IS-10 only.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics

SAMPLE = Path(__file__).resolve().parents[1] / "sample_data"
RACKETS = ("is10", "tsl", "eos120a", "wood")
TABLE2_HZ = {"is10": (205, 400, 493, 532), "tsl": (200, 474, 557, 581), "eos120a": (137, 322, 391, 605)}
TABLE1_REDUCED_MASS_KG = {"is10": 0.179, "tsl": 0.152, "eos120a": 0.206}


@pytest.fixture(scope="module")
def results():
    from modalid.pipeline.campaign import run_campaign
    return {r: run_campaign(SAMPLE / r, progress=False) for r in RACKETS}


def _truth(r):
    return json.loads((SAMPLE / r / "truth.json").read_text())


@pytest.mark.parametrize("racket", ("is10", "tsl", "eos120a"))
def test_identified_frequencies_within_1_percent_of_table2(results, racket):
    f = results[racket].identification.natural_frequency_hz
    assert f.size == 4
    np.testing.assert_allclose(f, TABLE2_HZ[racket], rtol=0.01)


@pytest.mark.parametrize("racket", RACKETS)
def test_modes_match_the_truth(results, racket):
    res, t = results[racket], _truth(racket)
    m = res.model.modal
    tf = np.array(t["modes"]["natural_frequency_hz"])
    inband = np.flatnonzero(t["modes"]["in_fit_band"])
    np.testing.assert_allclose(m.natural_frequency_hz, tf[inband], rtol=0.01)
    np.testing.assert_allclose(m.damping_ratio, np.array(t["modes"]["damping_ratio"])[inband], rtol=0.10)
    assert m.mass_normalised
    S = np.array([t["modes"]["mode_shape_at_points"][p] for p in m.point_id])[:, inband]
    for k in range(m.n_modes):
        a, b = m.mode_shape[:, k], S[:, k]
        assert (a @ b) ** 2 / ((a @ a) * (b @ b)) > 0.99
        assert abs(abs(a @ b) / (b @ b) - 1) < 0.10


@pytest.mark.parametrize("racket", RACKETS)
def test_rejected_hits_are_the_injected_ones(results, racket):
    rejected = {(p, h) for p, h, _ in results[racket].rejected_hits}
    injected = {(b["input_point_id"], b["hit"]) for b in _truth(racket)["hammer_test"]["injected_bad_hits"]}
    assert rejected == injected
    reasons = {(p, h): r for p, h, r in results[racket].rejected_hits}
    for b in _truth(racket)["hammer_test"]["injected_bad_hits"]:
        assert reasons[(b["input_point_id"], b["hit"])].startswith(b["fault"])


@pytest.mark.parametrize("racket", RACKETS)
def test_string_bed_recovers_its_truth(results, racket):
    """The static tests give back the truth's restoring force; e_BG its clamped mean.

    The COR tests come from integrating a law with hysteresis (docs/sample_data.rst), which
    the seed's relations (K = pi^2 m_B / Tc^2) only approximate: the stored law is a fit
    of both, not the truth's restoring force.
    """
    fit, t = results[racket].stringbed, _truth(racket)["stringbed"]
    sb = results[racket].model.stringbed
    assert sb.law == "exponential"
    assert abs(fit.static_fit.params["alpha_n"] / t["alpha_n"] - 1) < 0.05
    assert abs(fit.static_fit.params["beta_per_m"] / t["beta_per_m"] - 1) < 0.05
    assert abs(sb.e_bg_intercept - np.mean(t["clamped_truth"]["e_bg"])) < 0.01


@pytest.mark.parametrize("racket", ("is10", "tsl", "eos120a"))
def test_centre_reduced_mass_within_3_percent_of_table1(results, racket):
    import impact
    model = results[racket].model
    p = model.properties
    pred = impact.predict(model, [[p.head_center_from_butt_m, 0.0]], impact.Conditions(ball_speed_m_per_s=10.0))
    mr = float(pred.to_dataframe()["reduced_mass_kg"].iloc[0])
    assert abs(mr / TABLE1_REDUCED_MASS_KG[racket] - 1) < 0.03


def test_provenance_names_every_source(results):
    from modalid.inputs import sha256_of
    res = results["is10"]
    roles = {s.role: s for s in res.model.provenance.sources}
    assert set(roles) == {"campaign", "properties", "points", "hammer_test", "cor_tests", "static_tests"}
    assert roles["hammer_test"].sha256 == sha256_of(SAMPLE / "is10" / "hammer_test.uff")
    assert res.model.provenance.fit_quality["hits_used"] == 75


def test_cli_writes_a_complete_model(tmp_path, capsys):
    from modalid.cli import main
    from modalid.model.file import read_model
    out = tmp_path / "is10.h5"
    assert main(["campaign", str(SAMPLE / "is10"), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "3 rejected" in text and "double hit" in text and "clipping" in text
    m = read_model(out, require=("properties", "modal", "stringbed"))
    assert m.name == "IS-10" and m.modal.n_modes == 4


def _copy(tmp_path):
    d = tmp_path / "is10"
    shutil.copytree(SAMPLE / "is10", d)
    return d


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace('records = "hammer_test.uff"', 'records = "missing.uff"'),
     "[frf] records: names 'missing.uff', which does not exist"),
    (lambda t: t.replace("band_hz = [150.0, 700.0]", "band_hz = [700.0, 150.0]"),
     "[fit] band_hz: needs 0 <= FMIN < FMAX"),
    (lambda t: t.replace('estimator = "H1"', 'estimator = "H3"'),
     "[frf] estimator: must be one of H1, H2, Hv"),
    (lambda t: t + "\n[extra]\nx = 1\n", "field 'extra': unknown field"),
    (lambda t: t.replace("[fit]", "[fit]\nbandhz = 3"), "[fit] bandhz: unknown field"),
    (lambda t: t.replace("name =", "name = = "), "not valid TOML"),
])
def test_cli_refuses_a_bad_campaign_toml(tmp_path, capsys, edit, message):
    from modalid.cli import main
    d = _copy(tmp_path)
    f = d / "campaign.toml"
    f.write_text(edit(f.read_text()))
    out = tmp_path / "x.h5"
    assert main(["campaign", str(d), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "campaign.toml" in err[0] and message in err[0]
    assert not out.exists()


def test_cli_refuses_a_folder_without_campaign_toml(tmp_path, capsys):
    from modalid.cli import main
    out = tmp_path / "x.h5"
    assert main(["campaign", str(tmp_path), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no campaign.toml" in err[0]
    assert not out.exists()


def test_cli_names_the_lab_file_a_stage_refuses(tmp_path, capsys):
    from modalid.cli import main
    d = _copy(tmp_path)
    (d / "cor_tests.csv").write_text("inbound_speed_m_per_s,rebound_speed_m_per_s\n25,abc\n")
    out = tmp_path / "x.h5"
    assert main(["campaign", str(d), "-o", str(out), "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cor_tests.csv" in err[0] and "line 2" in err[0]
    assert not out.exists()


# --------------------------------------------------------------------------- the seed's headline
# (docs/sample_data.rst).  The seed's method at its figure conditions, N_s = 56.9 N m and ball 10 m/s:
# IS-10's V_B is 5 % above the wooden racket's at the centre and 14 % at the top (Kawazoe, Fig. 11
# and its text); IS-10's e_r is above TSL's over the face (Fig. 9).

def _seed_conditions():
    from impact.conditions import Conditions, Swing
    return Conditions(ball_speed_m_per_s=10.0, swing=Swing(torque_n_m=56.9))


def _along_the_long_axis(model, u):
    """(n, 2) points x = x_c + u a on the long axis."""
    p = model.properties
    return np.column_stack([p.head_center_from_butt_m + np.asarray(u) * p.head_semi_axis_long_m, np.zeros(len(u))])


def test_is10_over_wood_ball_speed_as_the_seed(results):
    """V_B(IS-10) / V_B(wood) = 1.05 +- 0.02 at the head centre and 1.14 +- 0.03 at x_c + 0.6 a."""
    from impact import predict
    ratio = {}
    for u, name in ((0.0, "centre"), (0.6, "top")):
        v = {r: float(predict(results[r].model, _along_the_long_axis(results[r].model, [u]),
                              _seed_conditions())["ball_exit_speed_m_per_s"][0]) for r in ("is10", "wood")}
        ratio[name] = v["is10"] / v["wood"]
    assert abs(ratio["centre"] - 1.05) <= 0.02, ratio
    assert abs(ratio["top"] - 1.14) <= 0.03, ratio


def test_is10_cor_above_tsl_over_the_long_axis(results):
    """e_r(IS-10) > e_r(TSL) at every point of the long axis, at the same distance from the head centre."""
    from impact import predict
    d = np.linspace(-0.95, 0.95, 39) * min(results[r].model.properties.head_semi_axis_long_m for r in ("is10", "tsl"))
    e = {}
    for r in ("is10", "tsl"):
        m = results[r].model
        e[r] = predict(m, _along_the_long_axis(m, d / m.properties.head_semi_axis_long_m), _seed_conditions())["cor"]
    assert np.all(np.isfinite(e["is10"])) and np.all(np.isfinite(e["tsl"]))
    assert np.all(e["is10"] > e["tsl"]), d[np.argmin(e["is10"] - e["tsl"])]


@pytest.mark.parametrize("racket", RACKETS)
def test_dynamic_law_reproduces_the_clamped_truth(results, racket):
    """Integrated, the time domain's law fitted to the noisy COR tests gives the noise-free clamped
    truth of the sample law: every contact time within 3 %, every e_BG within 0.01."""
    from modalid.stringbed.dynamic import clamped_law_check
    law = results[racket].model.stringbed.dynamic
    assert law is not None
    t = _truth(racket)["stringbed"]["clamped_truth"]
    got = clamped_law_check(law, np.asarray(t["inbound_speed_m_per_s"]))
    e = got["cor"]
    np.testing.assert_allclose(e, t["e_bg"], atol=0.01)
    np.testing.assert_allclose(got["contact_time_s"], t["contact_time_s"], rtol=0.03)


@pytest.mark.parametrize("racket", RACKETS)
def test_timedomain_rebound_power_within_0_01_rms_of_the_truth(results, racket):
    """The time domain on the dynamic law against the noise-free rebound tests of the sample truth
    (free racket, about 30 m/s, 12 locations): RMS of e below 0.01; the approximate method is further."""
    from impact.analysis.report import rest_conditions
    from impact.timedomain.predict import predict_timedomain
    true = _truth(racket)["rebound_tests"]["true"]
    model = results[racket].model
    diff = []
    for t in true:
        p = predict_timedomain(model, np.array([[t["x_m"], t["y_m"]]]), rest_conditions(t["inbound_speed_m_per_s"]),
                               progress=False)
        diff.append(float(p["rebound_power"][0]) - t["rebound_power"])
    rms = float(np.sqrt(np.mean(np.square(diff))))
    assert rms < 0.01, (rms, diff)


def test_windowed_fit_with_a_pole_beyond_the_band_that_the_window_would_leave_undamped(tmp_path, capsys):
    """EOS120A with a 0.1 s exponential window, band 100-650 Hz: a pole the margin fits just above the band carries
    less damping than the window adds; it is not reported and does not stop the fit (it used to: 'leaves the mode
    at ... Hz with no damping'); the four Table-2 modes come out within 0.01 %, the bootstrap runs on them."""
    from modalid.cli import main
    d = SAMPLE / "eos120a"
    frf = tmp_path / "frf.h5"
    assert main(["frf", str(d / "hammer_test.uff"), "--points", str(d / "points.csv"), "--exp-window-s", "0.1",
                 "-o", str(frf)]) == 0
    for extra in ([], ["--bootstrap", "5"]):
        out = tmp_path / f"modes{len(extra)}.h5"
        assert main(["fit", str(frf), "--band-hz", "100", "650", *extra, "-o", str(out)]) == 0, capsys.readouterr().err
        from modalid.model.file import read_model
        f = read_model(out, require=("modal",)).modal.natural_frequency_hz
        np.testing.assert_allclose(f, TABLE2_HZ["eos120a"], rtol=1e-4)
