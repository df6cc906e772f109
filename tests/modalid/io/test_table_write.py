"""write_table: the text pandas to_csv(float_format="%.9g") writes, decoded to the same values."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from modalid.io.table import read_table, table_text, write_table


def _pandas_text(cols):
    return pd.DataFrame(cols).to_csv(index=False, float_format="%.9g")


def test_same_text_as_pandas_for_every_kind_of_column():
    rng = np.random.default_rng(7)
    n = 3000                                    # above the distinct-value shortcut's threshold
    x = rng.standard_normal(n) * 10.0 ** rng.integers(-12, 12, n)
    x[::17] = np.nan
    x[5], x[6], x[7], x[8] = 0.0, -0.0, np.inf, -np.inf
    cols = {
        "x_m": x,
        "constant": np.full(n, 10.0),                       # one distinct value
        "few": rng.choice([0.1, 1e-7, 123456789.5, 2.5], n),
        "count": rng.integers(-5, 5, n),
        "ok": rng.random(n) > 0.5,
        "flags": rng.choice(["", "rigid", "cor_clamped;outside_face", 'a,"quoted"', "line\nbreak"], n).tolist(),
        "mixed": [None if i % 3 == 0 else float(i) / 7 for i in range(n)],
        "names": [None if i % 4 == 0 else f"p{i % 9}" for i in range(n)],
    }
    assert table_text(cols) == _pandas_text(cols)


def test_refuses_columns_of_different_lengths(tmp_path):
    with pytest.raises(ValueError, match="different lengths"):
        write_table(tmp_path / "t.csv", {"a": [1.0, 2.0], "b": [1.0]})
    assert not (tmp_path / "t.csv").exists()


def test_empty_table_has_the_header_only(tmp_path):
    write_table(tmp_path / "t.csv", {"a": [], "b": []})
    assert (tmp_path / "t.csv").read_text() == "a,b\n" == _pandas_text({"a": [], "b": []})
