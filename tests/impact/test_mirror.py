"""The racket's symmetry about its long axis (impact.mirror) and the twist trend of the shape field.

Truth: the finite-element rackets of sample_data (their modes are exactly even or odd across the
long axis: w(x) + y theta(x)) at the sample campaigns' points, whose frame points at 10, 8 and 2
o'clock lie on one side of the head only.
"""
from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from tests.support import whatif_truth as wt

from impact.mirror import MIN_PAIRS, pairs
from impact.shape_error import field_sigma
from impact.shapes import AXIS_BAND_M, ShapeField, shape_field, twist_trend_degree
from impact.whatif import apply_edits
from modalid.errors import PhysicsWarning

pytestmark = pytest.mark.numerics

FLIP = np.array([1.0, -1.0])


def _truth_parity(tr, xy, n):
    a, b = tr.mode_shapes(xy[:, 0], xy[:, 1]), tr.mode_shapes(xy[:, 0], -xy[:, 1])
    a, b = a[:, :n], b[:, :n]
    return np.where(((a - b) ** 2).sum(0) > ((a + b) ** 2).sum(0), -1, 1)


@pytest.mark.parametrize("folder", wt.FOLDERS)
@pytest.mark.parametrize("noise", [0.0, 0.02])
def test_parities_are_the_truths_bending_and_twist(folder, noise):
    """Each mode of the campaign's model is found even (bending) or odd (twist) as the FE truth's is,
    also with 2 % seeded noise on every measured value."""
    tr = wt.truth(folder)
    m = wt.identified_model(folder, tr).modal
    rng = np.random.default_rng(11)
    phi = m.mode_shape * (1 + noise * rng.standard_normal(m.mode_shape.shape))
    field = ShapeField(m.point_xy_m, phi, m.face_mask)
    sel = (tr.frequency_hz > wt.gen.RACKETS[folder]["band_hz"][0]) & (tr.frequency_hz < wt.gen.RACKETS[folder]["band_hz"][1])
    expect = _truth_parity(tr, m.point_xy_m, len(tr.frequency_hz))[sel]
    assert field.parity is not None
    np.testing.assert_array_equal(field.parity, expect)
    assert set(expect) == {-1, 1}                        # both kinds are in every campaign's band


def test_images_make_the_field_exactly_even_or_odd():
    """The sample layout's one-sided frame points get their images; with them the layout is symmetric
    and so is the field, mode by mode: phi(x, -y) = parity phi(x, y) everywhere (the spline is unique)."""
    tr = wt.truth("tsl")
    m = wt.identified_model("tsl", tr).modal
    field = shape_field(m)
    lonely = pairs(m.point_xy_m, AXIS_BAND_M)[1]
    assert lonely.sum() == 3 and not m.face_mask[lonely].any()       # 10, 8 and 2 o'clock on the frame
    img = field.point_xy_m[field.mirrored_mask]
    np.testing.assert_array_equal(img, m.point_xy_m[lonely] * FLIP)
    scale = np.abs(m.mode_shape).max()
    np.testing.assert_allclose(field(img), m.mode_shape[lonely] * field.parity, atol=1e-9 * scale)
    rng = np.random.default_rng(2)
    xc, af, bf, _, _ = wt.frame_geometry("tsl")
    q = np.column_stack([rng.uniform(xc - af, xc + af, 400), rng.uniform(0.0, bf, 400)])
    np.testing.assert_allclose(field(q * FLIP), field(q) * field.parity, atol=1e-9 * scale)
    # and the measured points keep their values
    np.testing.assert_allclose(field(m.point_xy_m), m.mode_shape, atol=1e-9 * scale)


def test_a_mode_of_no_clear_parity_leaves_the_points_as_measured():
    """An asymmetric racket (one mode mixed across the axis): no images, the field of the measured points."""
    m = wt.identified_model("is10").modal
    phi = m.mode_shape.copy()
    phi[:, 0] += 0.3 * np.abs(phi[:, 0]).max() * (m.point_xy_m[:, 1] > 0)
    field = ShapeField(m.point_xy_m, phi, m.face_mask)
    assert field.parity[0] == 0 and not field.mirrored_mask.any()
    plain = ShapeField(m.point_xy_m, phi, m.face_mask, mirror=False)
    q = np.array([[0.6, -0.12], [0.5, 0.1], [0.3, 0.0]])
    np.testing.assert_array_equal(field(q), plain(q))


def test_too_few_pairs_decide_nothing():
    """Points on one side of the axis only (half a face): nothing to check the symmetry on, no images."""
    m = wt.identified_model("eos120a").modal
    keep = m.point_xy_m[:, 1] >= 0
    xy, phi, face = m.point_xy_m[keep], m.mode_shape[keep], m.face_mask[keep]
    assert pairs(xy, AXIS_BAND_M)[0].sum() < MIN_PAIRS
    field = ShapeField(xy, phi, face)
    assert not field.mirrored_mask.any() and not np.any(field.parity)


def test_tape_on_the_unmeasured_side_of_the_head():
    """10 and 2 o'clock on the sample campaigns' points (a frame point at 2 o'clock only), 15 g on the
    four rackets not in sample_data: the 10 o'clock piece takes the image of the 2 o'clock point -- the
    first five modes within 0.6 % of the FE truth, MAC > 0.99, no extrapolation warning, the error within
    the estimate (without the images: 2.5 %, MAC 0.94, warned)."""
    for name, (folder, changes) in wt.VARIANTS.items():
        s = wt.spec(folder, **changes)
        model = wt.wide_model(folder, wt.solve(s), "sample")
        masses = [(w * 0.015, x, y) for w, x, y in wt.lead_places(folder)["10 and 2 o'clock"]]
        with warnings.catch_warnings():
            warnings.simplefilter("error", PhysicsWarning)
            new, rep = apply_edits(model, masses)
        e = wt.paired_errors(new.modal, wt.solve(s, masses))
        assert np.all(np.abs(e[:, 0]) < 0.006) and np.all(e[:, 1] > 0.99), (name, e)
        mod = rep.modification
        est = mod.truncation_error[:5] + 2 * mod.shape_error[:5] + 2e-4
        assert np.all(np.abs(e[:, 0]) <= est), (name, e[:, 0], est)
        # the report says which piece rests on an image (the one at -y)
        assert mod.near_image.tolist() == [False, True]
        said = [n for n in rep.lines() if "mirror image" in n]
        assert len(said) == 1 and f"{masses[1][2]:g}" in said[0], said


def test_the_shape_error_is_symmetric_and_zero_at_the_images():
    """field_sigma follows the points the field uses: at an image, the image's own error -- nil on the exactly
    symmetric FE racket, the asymmetry at the pairs times the image's value on a measured one (1 % noise) --;
    the same at a point and its mirror image (a point is left out with its image, so the images do not hide
    the error between the points)."""
    m = wt.identified_model("wood").modal
    field = shape_field(m)
    img = field.point_xy_m[field.mirrored_mask]
    np.testing.assert_allclose(field_sigma(m.point_xy_m, m.mode_shape, m.face_mask, img), 0.0, atol=1e-12)
    rng = np.random.default_rng(8)
    noisy = m.mode_shape * (1 + 0.01 * rng.standard_normal(m.mode_shape.shape))
    f1 = ShapeField(m.point_xy_m, noisy, m.face_mask)
    assert f1.mirrored_mask.sum() == 3 and np.all(f1.asymmetry > 0)
    np.testing.assert_allclose(field_sigma(m.point_xy_m, noisy, m.face_mask, img),
                               f1.asymmetry * np.abs(f1.used_shape[f1.mirrored_mask]), rtol=1e-9)
    xc, af, bf, _, _ = wt.frame_geometry("wood")
    q = np.array([[xc + 0.5 * af, 0.8 * bf], [xc - 0.3 * af, 0.9 * bf], [xc, bf - 0.004]])
    s1 = field_sigma(m.point_xy_m, m.mode_shape, m.face_mask, q)
    s2 = field_sigma(m.point_xy_m, m.mode_shape, m.face_mask, q * FLIP)
    assert np.all(s1 > 0)
    np.testing.assert_allclose(s2, s1, rtol=1e-9)


# --------------------------------------------------------------------------- the twist trend

def test_the_head_field_holds_a_twist_whose_rate_varies_along_x():
    """A shape y theta(x), theta a quartic in x, is reproduced exactly by the field through the head's
    points (its tail holds y x^k, k <= 4), between the points and at the rim, within the stations of the
    points off the axis; beyond them the twist rate is held (no quartic extrapolated)."""
    m = wt.identified_model("is10").modal
    xy = m.point_xy_m
    xc, af, bf, _, _ = wt.frame_geometry("is10")

    def twist(p):
        u = (p[:, 0] - xc) / af
        return (p[:, 1] * (1.0 + 0.8 * u - 1.5 * u ** 2 + 0.6 * u ** 3 + 0.9 * u ** 4))[:, None]
    field = ShapeField(xy, twist(xy), m.face_mask, mirror=False)
    off = np.abs(xy[:, 1]) > 1e-4
    lo, hi = xy[off, 0].min(), xy[off, 0].max()
    q = np.array([[xc, bf - 0.002], [xc + 0.5 * af, 0.85 * bf], [lo + 0.002, -0.7 * bf], [hi - 0.002, 0.5 * bf]])
    assert np.all(field.weight(q) == 1.0)
    np.testing.assert_allclose(field(q), twist(q), atol=1e-9 * np.abs(twist(xy)).max())
    # beyond the last station the field is the spline's, its twist rate held: no quartic growing past it
    beyond = np.array([[hi + 0.03, 0.02]])
    assert np.abs(field(beyond)[0, 0]) < 2 * np.abs(twist(xy)).max()


def test_the_twist_trend_drops_terms_the_points_cannot_carry():
    """The twist rate is fitted, not interpolated through the stations of the points off the axis: at most
    their number less 2 (two stations: none, three: y x); points on a line carry none."""
    two = np.array([[0.4, 0.05], [0.4, -0.05], [0.5, 0.05], [0.5, -0.05], [0.45, 0.0], [0.3, 0.0], [0.6, 0.0]])
    assert twist_trend_degree(two, 4) == 0
    three = np.vstack([two, [[0.55, 0.04], [0.55, -0.04]]])
    assert twist_trend_degree(three, 4) == 1
    line = np.column_stack([np.linspace(0, 1, 9), np.zeros(9)])
    assert twist_trend_degree(line, 4) == 0
    rng = np.random.default_rng(0)
    spread = rng.uniform(-1, 1, (40, 2))
    assert twist_trend_degree(spread, 4) == 4


def test_mirror_images_only_where_a_point_lacks_one():
    """A point whose image has a measured point within 10 mm is a pair, not given a second image."""
    m = wt.identified_model("is10").modal
    xy = m.point_xy_m.copy()
    lonely = np.flatnonzero(pairs(xy, AXIS_BAND_M)[1])
    extra = xy[lonely[:1]] * FLIP + np.array([[0.004, 0.003]])        # 5 mm from one image
    xy2 = np.vstack([xy, extra])
    phi2 = np.vstack([m.mode_shape, shape_field(m)(extra)])
    face2 = np.concatenate([m.face_mask, [False]])
    field = ShapeField(xy2, phi2, face2)
    assert field.mirrored_mask.sum() == len(lonely) - 1
    skew = dataclasses.replace(m, point_xy_m=xy2, mode_shape=phi2, point_id=m.point_id + ("new",),
                               point_region=m.point_region + ("frame",))
    assert shape_field(skew).mirrored_mask.sum() == len(lonely) - 1


def test_points_near_the_axis_are_not_their_own_pairs():
    """A one-sided layout whose axis points were digitised 0.5 mm off the axis: a point within the match
    distance of its own image is no pair, so nothing is decided and no image added (an asymmetric mode
    mixed in would otherwise pass as even)."""
    tr = wt.truth("tsl")
    m = wt.identified_model("tsl", tr).modal
    keep = m.point_xy_m[:, 1] >= 0
    xy = m.point_xy_m[keep].copy()
    xy[xy[:, 1] == 0, 1] = 5e-4
    phi = tr.mode_shapes(xy[:, 0], xy[:, 1])[:, :4]
    phi[:, 0] += 0.5 * phi[:, 1] * np.abs(phi[:, 0]).max() / np.abs(phi[:, 1]).max()
    field = ShapeField(xy, phi, m.face_mask[keep])
    assert not np.any(field.parity) and not field.mirrored_mask.any()


@pytest.mark.parametrize("mix, expect", [(0.05, 1), (0.15, 0)])
def test_evenness_is_judged_at_the_pairs_not_on_the_axis(mix, expect):
    """A bending mode with a twist mixed in at `mix` of its amplitude at the pairs: even within PARITY_TOL
    (0.1), of no clear parity above it -- the axis points, where the twist vanishes, do not vouch for it."""
    tr = wt.truth("is10")
    m = wt.identified_model("is10", tr).modal
    f0 = shape_field(m)
    even, odd = np.flatnonzero(f0.parity == 1)[0], np.flatnonzero(f0.parity == -1)[0]
    paired = pairs(m.point_xy_m, AXIS_BAND_M)[0]
    scale = np.sqrt((m.mode_shape[paired, even] ** 2).mean() / (m.mode_shape[paired, odd] ** 2).mean())
    phi = m.mode_shape.copy()
    phi[:, even] += mix * scale * m.mode_shape[:, odd]
    assert ShapeField(m.point_xy_m, phi, m.face_mask).parity[even] == expect


def test_a_zero_column_is_even_and_does_not_stop_the_images():
    m = wt.identified_model("eos120a").modal
    phi = np.column_stack([m.mode_shape, np.zeros(len(m.point_xy_m))])
    field = ShapeField(m.point_xy_m, phi, m.face_mask)
    assert field.parity[-1] == 1 and field.mirrored_mask.sum() == 3
    np.testing.assert_array_equal(field(field.point_xy_m)[:, -1], 0.0)


def test_no_image_beside_a_measured_point():
    """A point whose image has a measured point 10-20 mm away is neither a pair nor given an image (it would
    sit beside a measured value with its own noise)."""
    m = wt.identified_model("tsl").modal
    xy = m.point_xy_m.copy()
    i = np.flatnonzero(pairs(xy, AXIS_BAND_M)[1])[0]
    xy2 = np.vstack([xy, xy[i] * FLIP + np.array([0.012, 0.0])])      # 12 mm from the image
    phi2 = np.vstack([m.mode_shape, shape_field(m)(xy2[-1:])])
    face2 = np.concatenate([m.face_mask, [False]])
    paired, lonely = pairs(xy2, AXIS_BAND_M)
    assert not paired[i] and not lonely[i] and not lonely[-1]
    field = ShapeField(xy2, phi2, face2)
    assert field.mirrored_mask.sum() == 2
    assert not np.any(np.all(np.isclose(field.point_xy_m, xy[i] * FLIP), axis=1))


def test_a_replica_takes_the_nominal_parities():
    """The per-replica path (impact.analysis.uncertainty.replica_model): each replica's field takes the nominal
    modes' parities, so a noisy replica keeps the same images."""
    from impact.shapes import PARITY_EXTRA
    m = wt.identified_model("wood").modal
    rng = np.random.default_rng(4)
    noisy = m.mode_shape + 0.08 * np.abs(m.mode_shape).max(0) * rng.standard_normal(m.mode_shape.shape)
    alone = ShapeField(m.point_xy_m, noisy, m.face_mask)
    assert not alone.mirrored_mask.any()                            # too noisy to decide alone
    nominal = shape_field(m).parity
    rep = dataclasses.replace(m, mode_shape=noisy, extras={PARITY_EXTRA: (nominal, "1")})
    field = shape_field(rep)
    np.testing.assert_array_equal(field.parity, nominal)
    assert field.mirrored_mask.sum() == 3
    # a parity the shapes contradict (a file's extra, a mode's sign flipped), or not one a mode, is not taken
    for wrong in (-nominal, nominal[:2], np.full(nominal.size, 7)):
        bad = dataclasses.replace(m, extras={PARITY_EXTRA: (wrong, "1")})
        assert not shape_field(bad).mirrored_mask.any()
