"""Settings of the FRF estimation (``modalid frf``, ``campaign.toml [frf]``)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Literal, Optional

from modalid.errors import InputError
from modalid.settings.base import Settings, option
from modalid.settings.names import ESTIMATORS

Estimator = Literal[ESTIMATORS]


@dataclass(frozen=True)
class FrfSettings(Settings, section="frf"):
    """Every setting of hits -> FRF set (:func:`modalid.frf.estimate.frf_set_from_hits`).

    Attributes
    ----------
    estimator : str                   one of :data:`modalid.settings.names.ESTIMATORS`
    force_window_s : float or None    force window length after the pulse onset [s] (None: 5 x the median pulse)
    exp_window_s : float or None      exponential window time constant [s] (None: no window)
    hit_spectra : bool                keep the windowed spectra of every accepted hit (for the bootstrap)
    """

    estimator: Estimator = option("H1", help="FRF estimator")
    force_window_s: Optional[float] = option(None, kind="optional_float", metavar="W", unit="s",
                                             default_text="5 x the median pulse duration",
                                             help="force window length after the onset [s]")
    exp_window_s: Optional[float] = option(None, kind="optional_float", metavar="TAU", unit="s",
                                           default_text="no exponential window",
                                           help="exponential window time constant [s]")
    hit_spectra: bool = option(True, flag="--no-hit-spectra", cli_value=False,
                               help="do not keep the per-hit spectra (a smaller file; 'modalid fit --bootstrap' "
                                    "then uses the covariance of the fit instead of resampling the hits)")

    SECTION: ClassVar[str] = "frf"

    def __post_init__(self):
        if self.estimator not in ESTIMATORS:
            raise InputError(f"must be one of {', '.join(ESTIMATORS)}, got {self.estimator!r}", place="frf.estimator")
        for name in ("force_window_s", "exp_window_s"):
            v = getattr(self, name)
            if v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                raise InputError(f"must be positive, got {v!r} (a time in s)", place=f"frf.{name}")
            object.__setattr__(self, name, float(v))
        if not isinstance(self.hit_spectra, bool):
            raise InputError(f"must be true or false, got {self.hit_spectra!r}", place="frf.hit_spectra")

    def keywords(self) -> dict:
        """The keywords of :func:`modalid.frf.estimate.frf_set_from_hits`."""
        return {"estimator": self.estimator, "force_window_s": self.force_window_s,
                "exp_window_s": self.exp_window_s, "keep_spectra": self.hit_spectra}
