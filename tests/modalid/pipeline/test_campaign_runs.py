"""A campaign of several runs (``[frf] records`` a list): the IS-10 sample's roving-hammer test split into two
runs by hammer point (the accelerometer at point 21 in both, the driving point in the first) gives the modes
of the campaign of the one file, within the identification's numerics; the refusals of a list name the field."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from modalid.errors import InputError
from modalid.io.uff import read_uff_time_records, write_uff_time_records
from modalid.pipeline.campaign import read_campaign, run_campaign
from tests.support.paths import SAMPLE

pytestmark = pytest.mark.numerics


def _campaign(tmp_path, name, records_line):
    d = tmp_path / name
    d.mkdir()
    for f in ("properties.toml", "points.csv", "cor_tests.csv", "static_tests.csv", "rebound_tests.csv"):
        shutil.copy(SAMPLE / "is10" / f, d / f)
    text = (SAMPLE / "is10" / "campaign.toml").read_text()
    text = text.replace('records = "hammer_test.uff"', records_line).split("[bootstrap]")[0]
    (d / "campaign.toml").write_text(text)
    return d


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("runs")
    rec = read_uff_time_records(SAMPLE / "is10" / "hammer_test.uff", progress=False)
    points = sorted({h.input_point_id for h in rec.hits}, key=lambda p: (p != "21", p))
    first = set(points[: len(points) // 2])             # the driving point 21 and half the others
    runs = {"run_a.uff": [h for h in rec.hits if h.input_point_id in first],
            "run_b.uff": [h for h in rec.hits if h.input_point_id not in first]}
    one = _campaign(tmp, "one", 'records = "hammer_test.uff"')
    shutil.copy(SAMPLE / "is10" / "hammer_test.uff", one / "hammer_test.uff")
    both = _campaign(tmp, "both", 'records = ["run_a.uff", "run_b.uff"]')
    for name, hits in runs.items():
        write_uff_time_records(both / name, hits)
    return one, both


def test_two_runs_give_the_modes_of_the_one_file(two_runs):
    one, both = two_runs
    r1 = run_campaign(one, progress=False)
    r2 = run_campaign(both, progress=False)
    m1, m2 = r1.model.modal, r2.model.modal
    assert m2.n_modes == m1.n_modes == 4
    # the same hits in another order of inputs: the poles agree to the least squares' rounding (1.5e-6 seen)
    np.testing.assert_allclose(m2.natural_frequency_hz, m1.natural_frequency_hz, rtol=1e-5)
    np.testing.assert_allclose(m2.damping_ratio, m1.damping_ratio, rtol=1e-3)
    order = [list(m2.point_id).index(p) for p in m1.point_id]
    # shapes to 1e-3 of each mode's largest value (near-node points differ most between BLAS kernels: 2e-4 seen)
    phi1 = np.asarray(m1.mode_shape)
    miss = np.abs(np.asarray(m2.mode_shape)[order] - phi1) / np.abs(phi1).max(axis=0)
    assert miss.max() <= 1e-3, miss.max(axis=0)
    roles = [s.role for s in r2.model.provenance.sources]
    assert roles.count("hammer_test") == 2                      # every run hashed into the provenance
    assert r2.runs_fit is not None and "run_a.uff, run_b.uff" in "\n".join(r2.summary_lines())
    # the runs' agreement in /modal and their layout in the provenance, as modalid fit RUN1 RUN2 writes them
    assert {"run_file", "run_pair_mac", "run_pair_scale_ratio"} <= set(m2.extras)
    fit = r2.model.provenance.settings["fit"]
    assert len(fit["runs"]) == 2 and "runs_matrix" in fit
    assert len(r2.model.provenance.settings["frf"]["force_window_s"]) == 2           # one window per run


def test_a_list_of_runs_is_checked_field_by_field(tmp_path):
    d = _campaign(tmp_path, "bad", 'records = ["run_a.uff", "missing.uff"]')
    (d / "run_a.uff").write_text("")
    with pytest.raises(InputError, match=r"\[frf\] records\[1\].*missing.uff.*does not exist"):
        read_campaign(d)
    d2 = _campaign(tmp_path, "twice", 'records = ["run_a.uff", "run_a.uff"]')
    (d2 / "run_a.uff").write_text("x")
    with pytest.raises(InputError, match="same file twice"):
        read_campaign(d2)
    d3 = _campaign(tmp_path, "empty", "records = []")
    with pytest.raises(InputError, match="empty list"):
        read_campaign(d3)
