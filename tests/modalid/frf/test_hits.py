"""Hit checks: every injected bad hit is rejected with the right reason, clean hits are kept."""
from __future__ import annotations

import numpy as np
import pytest

from modalid.frf.hits import CheckSettings, check_hit, check_hits, find_pulse, summary_lines
from modalid.io.records import Hit
from modalid.simulate import Fault, simulate_hit

from tests.support.hammer_truth import FS, N, PULSE_S, RIGID, TRUTH

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics

KW = dict(sample_rate_hz=FS, n_samples=N, pulse_width_s=PULSE_S, force_noise_n=0.05, response_noise=0.05)


def _hit(fault=None, seed=1, **kw):
    args = {**KW, **kw}
    return simulate_hit(TRUTH, RIGID, "4", ["6", "1"], fault=fault, seed=seed, **args)


def test_clean_hit_is_accepted():
    h = _hit()
    assert check_hit(h) == ""
    p = find_pulse(h.force_n)
    # the onset is found at the pretrigger (0.01 s) and the width is the pulse's (1 ms) within 2 samples
    assert abs(p.onset - 0.01 * FS) <= 2
    assert abs((p.end - p.onset) / FS - PULSE_S) <= 2 / FS
    assert abs(p.peak_n - 200.0) < 1.0


@pytest.mark.parametrize("fault, reason", [
    (Fault(double_hit_delay_s=0.003), "double hit"),
    (Fault(double_hit_delay_s=0.05, double_hit_ratio=0.2), "double hit"),
    (Fault(clip_fraction=0.8), "clipping: response at point"),
    (Fault(clip_fraction=0.9, clip_channel="force"), "clipping: force"),
])
def test_injected_fault_is_rejected_with_its_reason(fault, reason):
    assert check_hit(_hit(fault)).startswith(reason)


def test_double_hit_reports_the_second_pulse():
    import re
    r = check_hit(_hit(Fault(double_hit_delay_s=0.004, double_hit_ratio=0.5)))
    m = re.search(r"pulse of ([0-9.]+) N \((\d+) % of the first\) ([0-9.]+) ms after", r)
    assert m, r
    assert abs(float(m.group(1)) - 100.0) < 1.5          # amplitude of the second pulse [N]
    assert m.group(2) == "50"
    assert abs(float(m.group(3)) - 4.0) < 2e3 / FS       # onset-to-onset delay [ms], within 2 samples


def test_weak_hit_relative_to_the_others_at_its_point():
    hits = [_hit(seed=s) for s in range(3)] + [_hit(Fault(weak_factor=0.1), seed=9)]
    hits = [Hit(h.input_point_id, k + 1, h.sample_rate_hz, h.force_n, h.response, h.output_point_id)
            for k, h in enumerate(hits)]
    log = check_hits(hits, progress=False)
    assert log.accepted.tolist() == [True, True, True, False]
    assert log.reason[3].startswith("too weak") and "10 %" in log.reason[3]
    # absolute floor
    assert check_hit(hits[0], CheckSettings(min_force_n=500.0)).startswith("too weak")


def test_not_decayed_suggests_an_exponential_window_which_cures_it():
    short = _hit(n_samples=2048)       # 0.125 s: mode 1 (140 Hz, zeta 1.2 %) is at ~27 % at the end
    r = check_hit(short)
    assert r.startswith("not decayed") and "--exp-window-s" in r
    assert check_hit(short, exp_window_tau_s=0.02) == ""


def test_no_pretrigger_and_no_trigger():
    assert check_hit(_hit(pretrigger_s=0.0)).startswith("no pretrigger")
    rng = np.random.default_rng(0)
    noise = Hit("4", 1, FS, rng.normal(0, 0.05, N), rng.normal(0, 0.05, (N, 1)), ["6"])
    assert check_hit(noise).startswith("no trigger")


def test_log_keeps_every_hit_and_the_summary_counts_them():
    hits = [_hit(seed=1), _hit(Fault(clip_fraction=0.7), seed=2), _hit(seed=3)]
    hits = [Hit(p, k, h.sample_rate_hz, h.force_n, h.response, h.output_point_id)
            for (p, k), h in zip([("4", 1), ("4", 2), ("5", 1)], hits)]
    log = check_hits(hits, progress=False)
    assert list(log.input_point_id) == ["4", "4", "5"] and log.hit.tolist() == [1, 2, 1]
    lines = summary_lines(log)
    assert lines[0] == "point 4: 2 hit(s), 1 used"
    assert lines[1] == "point 5: 1 hit(s), 1 used"
    assert lines[2].startswith("  rejected: point 4 hit 2: clipping")
    assert lines[-1] == "2 of 3 hits used"


def test_quantised_but_unclipped_record_is_not_called_clipped():
    h = _hit()
    q = 200.0 / 2 ** 15          # a 16-bit converter with +-200 N... range 2x the peak
    f = np.round(h.force_n / (2 * q)) * (2 * q)
    hq = Hit(h.input_point_id, 1, FS, f, h.response, h.output_point_id)
    assert check_hit(hq) == ""
