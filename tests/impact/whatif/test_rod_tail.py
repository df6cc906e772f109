"""tests.support.rod_tail (a measurement toward issue 22): the rod fit recovers a rod of its own class.

Truth: a free rod whose log j and log GJ vary along it (known knot values); its first three modes,
at eight stations, are the 'identified' data.  The fitted rod must reproduce their frequencies and
give the tail above them at the head's station within a few per cent.
"""
from __future__ import annotations

import numpy as np
import pytest

from tests.support.rod_tail import KNOTS, fit_rod, rod, tail_at

pytestmark = pytest.mark.numerics


def test_the_fitted_rod_gives_the_tail_of_a_rod_of_its_class():
    length, knots = 0.685, np.linspace(0.0, 1.0, KNOTS)
    log_j = np.log(2e-3) + 1.8 * np.exp(-((knots - 0.75) / 0.15) ** 2)          # a heavy head near the tip
    log_gj = np.log(40.0) + 0.6 * np.sin(3.0 * knots)
    truth = rod(np.concatenate([log_j, log_gj]), length)
    n = 3
    stations = np.linspace(0.45, 0.65, 8)
    theta = truth.twist(stations, slice(0, n))
    inertia = float(np.sum(truth.inertia_per_m * np.diff(truth.edges_m)))
    fitted, misfit = fit_rod(length, inertia, truth.omega[:n], stations, theta)
    assert misfit < 1e-3
    band, x = 1.02 * truth.omega[n - 1], 0.52
    assert tail_at(fitted, x, band) == pytest.approx(tail_at(truth, x, band), rel=0.05)
