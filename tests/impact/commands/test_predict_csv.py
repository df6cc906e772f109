"""The predictions CSV of impact predict: written by write_table, decoded to the same values as before."""
from __future__ import annotations

import io

import numpy as np
import pandas as pd
import pytest

from tests.support.impact_models import is10, is10_properties, modal_from_fields  # noqa: E402

from impact.chain import predict  # noqa: E402
from impact.conditions import Conditions  # noqa: E402
from impact.points import face_grid  # noqa: E402
from modalid.io.table import read_table, write_table  # noqa: E402


@pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")  # sparse rim
def test_decoded_values_equal_for_a_prediction_grid(tmp_path):
    """A 5 mm grid's predictions: the file decodes to the values today's writer gave (9 digits)."""
    p = is10_properties()
    model = is10(modal=modal_from_fields(p, [205.0, 400.0], [lambda x, y: 2.5 * (x - 0.52) / 0.2,
                                                              lambda x, y: 4.0 * y / 0.13]))
    xy = np.vstack([face_grid(p, 0.005), [[0.1, 0.0]]])                      # one point off the face
    pred = predict(model, xy, Conditions())
    new = tmp_path / "new.csv"
    write_table(new, pred.table())
    old = io.StringIO(pred.to_dataframe().to_csv(index=False, float_format="%.9g"))
    a = pd.read_csv(old, keep_default_na=False, na_values=[""])
    b = pd.read_csv(new, keep_default_na=False, na_values=[""])
    assert a.equals(b)
    t = read_table(new, required=("x_m",), optional=("cor", "ball_exit_speed_m_per_s"))
    on = ~pred.has_flag("outside_face")
    np.testing.assert_allclose(t["cor"][on], pred["cor"][on], rtol=5e-9)   # 9 significant digits
    assert np.isnan(t["ball_exit_speed_m_per_s"][~on]).all()
