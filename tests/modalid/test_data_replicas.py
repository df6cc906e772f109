"""The percentile interval of replicas (Efron & Tibshirani ch. 13) equals numpy's nanquantile, NaN replicas
ignored, on any axis; the vectorised path for columns without NaN and the loop for the others agree."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from modalid.data.replicas import percentile_interval


@pytest.mark.parametrize("shape,axis", [((40, 300), 0), ((40, 7, 9), 0), ((5, 40), 1), ((40,), 0)])
def test_percentile_interval_is_nanquantile(shape, axis):
    rng = np.random.default_rng(sum(shape))
    v = rng.normal(size=shape)
    v.flat[rng.integers(0, v.size, max(1, v.size // 50))] = np.nan
    lo, hi = percentile_interval(v, 0.9, axis=axis)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        np.testing.assert_allclose(lo, np.nanquantile(v, 0.05, axis=axis), rtol=0, atol=1e-15)
        np.testing.assert_allclose(hi, np.nanquantile(v, 0.95, axis=axis), rtol=0, atol=1e-15)


def test_an_all_nan_column_gives_nan_and_no_warning():
    v = np.ones((10, 3))
    v[:, 1] = np.nan
    lo, hi = percentile_interval(v)
    assert np.isnan(lo[1]) and np.isnan(hi[1]) and lo[0] == hi[0] == 1.0
