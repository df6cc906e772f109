"""Impact points: centreline, face grid, points files (with line-numbered refusals)."""
from __future__ import annotations


import numpy as np
import pytest

from tests.support.impact_models import is10_properties  # noqa: E402

from impact.io import read_impact_points as read_points  # noqa: E402
from impact.points import centerline, face_grid, grid_axes, parse_point  # noqa: E402
from modalid.errors import InputError  # noqa: E402


def test_centerline_rim_to_rim_with_centre():
    p = is10_properties()
    c = centerline(p, 41)
    assert c.shape == (41, 2) and np.all(c[:, 1] == 0)
    assert c[0, 0] == pytest.approx(p.head_center_from_butt_m - p.head_semi_axis_long_m)
    assert c[-1, 0] == pytest.approx(p.head_center_from_butt_m + p.head_semi_axis_long_m)
    assert c[20, 0] == pytest.approx(p.head_center_from_butt_m)
    assert p.on_face(c[:, 0], c[:, 1]).all()
    with pytest.raises(InputError):
        centerline(p, 1)


def test_face_grid_covers_the_ellipse():
    p = is10_properties()
    g = face_grid(p, 0.001)
    assert p.on_face(g[:, 0], g[:, 1]).all()
    # number of 1 mm cells ~ the face area in mm^2
    assert len(g) == pytest.approx(p.head_ellipse_area_m2 / 1e-6, rel=0.01)
    assert np.any(np.all(np.isclose(g, [p.head_center_from_butt_m, 0.0]), axis=1))
    xs, ys = grid_axes(p, 0.01)
    assert np.allclose(np.diff(xs), 0.01) and np.allclose(ys, -ys[::-1])
    with pytest.raises(InputError, match="> 0"):
        face_grid(p, 0.0)


def test_read_points_and_refusals(tmp_path):
    f = tmp_path / "pts.csv"
    f.write_text("x_m,y_m,label\n0.5,0.0,c\n# comment\n0.6,0.04,t\n")
    assert np.allclose(read_points(f), [[0.5, 0.0], [0.6, 0.04]])
    bad = tmp_path / "bad.csv"
    bad.write_text("x_m,y_m\n0.5,0\n0.6,abc\n")
    with pytest.raises(InputError, match=r"bad\.csv: line 3, column 'y_m': not a number"):
        read_points(bad)
    hdr = tmp_path / "hdr.csv"
    hdr.write_text("x,y\n0.5,0\n")
    with pytest.raises(InputError, match="missing column"):
        read_points(hdr)


def test_parse_point():
    assert parse_point("0.51,-0.02") == (0.51, -0.02)
    for bad in ("0.5", "a,b", "0.5,0.1,0.2", "nan,0"):
        with pytest.raises(InputError, match="--at"):
            parse_point(bad)
