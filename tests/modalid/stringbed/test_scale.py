"""A high-speed-camera COR campaign (10^5 tests): read and fitted in bounded memory, to the law of a small sample.

The tests are synthesised from a known dynamic law (exponential + hunt_crossley_force, IS-10's fitted
values) integrated on the clamped bed, with seeded noise: 0.005 in e_BG and 0.5 % in the contact time.
"""
from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from modalid.io.table import read_table
from modalid.physics.clamped import integrate_clamped
from modalid.stringbed import dynamic
from modalid.stringbed.dynamic import fit_dynamic_law
from modalid.stringbed.fit import read_cor_tests

pytestmark = pytest.mark.numerics

M_B = 0.057
EP = {"alpha_n": 99.06, "beta_per_m": 57.43}
DP = {"damping_s_per_m": 0.00789, "damping_force_exponent": 0.624}
TRUTH = {**EP, **DP}


def _campaign(n, seed):
    """n COR tests of the truth at uniform speeds 15-36 m/s (the law interpolated from 400 integrated speeds)."""
    grid = np.linspace(14.0, 37.0, 400)
    r = integrate_clamped("exponential", EP, "hunt_crossley_force", DP, grid, M_B)
    rng = np.random.default_rng(seed)
    v = rng.uniform(15.0, 36.0, n)
    e = np.interp(v, grid, r["cor"]) + 0.005 * rng.standard_normal(n)
    tc = np.interp(v, grid, r["contact_time_s"]) * (1.0 + 0.005 * rng.standard_normal(n))
    return v, e * v, tc


@pytest.fixture(scope="module")
def big_csv(tmp_path_factory):
    v, vr, tc = _campaign(100_000, seed=11)
    path = tmp_path_factory.mktemp("campaign") / "cor_tests.csv"
    with open(path, "w") as f:
        f.write("inbound_speed_m_per_s,rebound_speed_m_per_s,contact_time_s\n")
        np.savetxt(f, np.column_stack([v, vr, tc]), fmt=["%.5f", "%.5f", "%.8f"], delimiter=",")
    return path


def test_reading_a_campaign_is_bounded_in_memory(big_csv):
    """10^5 rows (2.9 MB of text): the reader's peak stays within 20 times the text, and every row is there."""
    size = big_csv.stat().st_size
    tracemalloc.start()
    try:
        cor = read_cor_tests(big_csv)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(cor) == 100_000 and cor.line[0] == 2 and cor.line[-1] == 100_001
    assert peak < 20 * size, f"peak {peak / 1e6:.0f} MB for {size / 1e6:.1f} MB of CSV"
    v, vr, tc = _campaign(100_000, seed=11)
    np.testing.assert_allclose(cor.inbound_speed_m_per_s, v, atol=6e-6)
    np.testing.assert_allclose(cor.contact_time_s, tc, atol=6e-9)


def test_campaign_fit_is_bounded_and_agrees_with_a_small_sample(big_csv):
    """The law of 10^5 tests (integrated at MAX_TESTS of them) recovers the truth and the law of 60 tests."""
    cor = read_cor_tests(big_csv)
    v, vr, tc = cor.inbound_speed_m_per_s, cor.rebound_speed_m_per_s, cor.contact_time_s
    tracemalloc.start()
    try:
        big = fit_dynamic_law(v, vr, tc, M_B, damping="hunt_crossley_force", elastic="exponential")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # the starts of 76 parameter sets integrated at every test would need ~2 GB: bounded by MAX_TESTS instead
    assert peak < 200e6, f"peak {peak / 1e6:.0f} MB"
    assert big.speed_m_per_s.size == dynamic.MAX_TESTS
    assert any(f"integrated at {dynamic.MAX_TESTS} of the 100000 COR tests" in n for n in big.notes)
    small_i = np.arange(0, v.size, v.size // 60)[:60]
    small = fit_dynamic_law(v[small_i], vr[small_i], tc[small_i], M_B, damping="hunt_crossley_force",
                            elastic="exponential")
    for k, true in TRUTH.items():
        got, se = big.law.params[k], big.law.standard_errors[k]
        assert abs(got - true) < 4 * se, (k, got, true, se)
        # the same law as the small sample's, within the small sample's standard errors
        assert abs(got - small.law.params[k]) < 3 * small.law.standard_errors[k], k
    assert big.law.quality["e_bg_rms"] == pytest.approx(0.005, rel=0.2)
    assert big.law.quality["contact_time_rms_relative"] == pytest.approx(0.005, rel=0.2)


@pytest.mark.parametrize("text", [
    "a,b\n1, 2\n3 ,4\n", "a,b\n1,2\n\n# c\n3,4\n", "a,b\n1,2,\n3,4\n", "a,b\n1,\n3,4\n", "a,b\n1,nan\n",
    "a,b\n1,2#x\n", 'a,b\n"1",2\n', "a,b\n1,0x10\n", "a,b\n1,1e3\n", "a,b\n1,2\n3\n", "a,b,c\n1,2,x\n",
    "a,b\n+1,-2\n", "a,b\n1,inf\n", "a,b\n.5,5.\n", "a,b\n1,1d3\n", "a,b\n,2\n", "b,a\n2,1\n"])
def test_fast_reader_reads_what_the_line_reader_reads(tmp_path, monkeypatch, text):
    """numpy's C reader takes plain numeric tables; anything else goes to the line reader: same table or same error."""
    from modalid.errors import InputError
    from modalid.io import table
    path = tmp_path / "t.csv"
    path.write_text(text)

    def read():
        try:
            t = read_table(path, ["a"], ["b"])
            return {k: np.asarray(c).tolist() for k, c in t.columns.items()}, t.line.tolist()
        except InputError as exc:
            return str(exc)

    fast = read()
    monkeypatch.setattr(table, "_numeric_fast", lambda *a: None)
    slow = read()
    assert repr(fast) == repr(slow)
