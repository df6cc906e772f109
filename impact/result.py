"""The prediction result object and the predictions-CSV column contract."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

# The predictions CSV columns, in this order (docs/formats.rst, predictions).
COLUMNS = (
    "x_m", "y_m", "ball_speed_m_per_s", "racket_speed_m_per_s", "approach_speed_m_per_s",
    "reduced_mass_kg", "e_bg", "stiffness_n_per_m", "contact_time_s", "mean_force_n", "peak_force_n",
    "impulse_n_s", "deformation_m", "ball_deformation_m", "string_deformation_m", "vibration_energy_j",
    "string_bed_energy_j", "cor", "rebound_power", "ball_exit_speed_m_per_s", "twist_angle_rad", "flags",
)

# user-facing short names (seed symbols) -> column
QUANTITY_ALIASES = {
    "V_B": "ball_exit_speed_m_per_s", "e": "rebound_power", "e_r": "cor", "twist": "twist_angle_rad",
    "vibration": "vibration_energy_j", "Tc": "contact_time_s", "M_r": "reduced_mass_kg",
}

FLAG_WORDS = ("rigid", "cor_clamped", "speed_outside_tested_range", "outside_face", "shape_extrapolated")


@dataclass(frozen=True, eq=False)
class Prediction:
    """Predictions at n impact points: every column plus intermediate quantities.

    Attributes
    ----------
    columns : dict column name -> ndarray (n,)
        The numeric columns of :data:`COLUMNS` (``flags`` excluded).  Values are
        NaN where a point has no value (``outside_face``; the ball/string split
        when the ball's own law is unknown).
    flags : tuple of tuple of str (n,)
        Flag words of each point.
    intermediate : dict name -> ndarray
        Anything else the method computed, with the point axis first, for
        example ``spectrum_n_s`` (n, n_modes) |S(f_k)|, ``mode_shape_at_impact``
        (n, n_modes) phi_jk, ``modal_velocity_m_per_s`` (n, n_model_points,
        n_modes), ``twist_rate_rad_per_s`` (n,), ``e0_j`` (n,).
    racket : str
        The racket's name.
    method : str
        "approximate" or "timedomain".
    conditions : object
        The :class:`impact.conditions.Conditions` used.
    """

    columns: Mapping
    flags: tuple
    intermediate: Mapping = field(default_factory=dict)
    racket: str = ""
    method: str = "approximate"
    conditions: Any = None

    def __post_init__(self):
        cols = {k: np.asarray(v, dtype=float) for k, v in dict(self.columns).items()}
        missing = [c for c in COLUMNS[:-1] if c not in cols]
        if missing:
            raise ValueError(f"prediction lacks column(s) {', '.join(missing)}")
        n = cols["x_m"].shape[0]
        for k, v in cols.items():
            if v.shape != (n,):
                raise ValueError(f"column {k} has shape {v.shape}, expected ({n},)")
            v.setflags(write=False)
        flags = tuple(tuple(f) for f in self.flags)
        if len(flags) != n:
            raise ValueError(f"{len(flags)} flag entries for {n} points")
        object.__setattr__(self, "columns", cols)
        object.__setattr__(self, "flags", flags)
        object.__setattr__(self, "intermediate", dict(self.intermediate))

    def __len__(self) -> int:
        return self.columns["x_m"].shape[0]

    def __getitem__(self, name) -> np.ndarray:
        """A column by its name or by its seed symbol (``"V_B"``, ``"e"``, ``"e_r"``, ...)."""
        name = QUANTITY_ALIASES.get(name, name)
        if name in self.columns:
            return self.columns[name]
        return self.intermediate[name]

    def has_flag(self, word: str) -> np.ndarray:
        return np.array([word in f for f in self.flags], dtype=bool)

    def table(self) -> dict:
        """The predictions columns (docs/formats.rst) in order, flags ``;``-joined (for
        :func:`modalid.io.table.write_table`)."""
        data = {c: self.columns[c] for c in COLUMNS[:-1]}
        data["flags"] = [";".join(f) for f in self.flags]
        return data

    def to_dataframe(self):
        """A pandas DataFrame with the predictions columns (docs/formats.rst) in order (flags ``;``-joined)."""
        import pandas as pd
        return pd.DataFrame(self.table(), columns=list(COLUMNS))
