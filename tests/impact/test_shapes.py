"""The shape field's geometry in NumPy (a prediction imports no scipy): the convex hull and the nearest
measured point agree with scipy.spatial on random layouts."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull, cKDTree

from impact.shapes import _Hull, convex_hull, nearest_distance


@pytest.mark.parametrize("seed", range(20))
def test_hull_and_nearest_point_equal_scipy_s(seed):
    rng = np.random.default_rng(seed)
    xy = rng.normal(size=(int(rng.integers(3, 80)), 2)) * [0.15, 0.1]
    assert set(convex_hull(xy).tolist()) == set(ConvexHull(xy).vertices.tolist())
    q = rng.normal(size=(500, 2)) * 0.3
    np.testing.assert_allclose(nearest_distance(xy, q, chunk=97), cKDTree(xy).query(q)[0], rtol=1e-12, atol=1e-15)
    eq = ConvexHull(xy).equations
    inside = np.all(q @ eq[:, :2].T + eq[:, 2] <= 1e-12, axis=1)
    assert np.array_equal(_Hull(xy).distance(q) == 0.0, inside)


def test_hull_of_a_square_with_inner_and_collinear_points():
    xy = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [0.5, 0.0], [0.2, 0.3]], float)
    assert sorted(convex_hull(xy).tolist()) == [0, 1, 2, 3]      # the edge midpoint is no vertex
    d = _Hull(xy).distance([[2.0, 0.5], [0.5, 0.5], [-1.0, -1.0]])
    np.testing.assert_allclose(d, [1.0, 0.0, np.sqrt(2.0)], rtol=1e-12)
