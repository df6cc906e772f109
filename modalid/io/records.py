"""Hammer-test time records: one :class:`Hit` a hammer blow.

A hit is the force record of one blow at one input point and the response
records of every sensor for that blow, sampled together.  Readers
(:mod:`modalid.io.uff`, :mod:`modalid.io.timecsv`), the simulator
(:mod:`modalid.simulate`) and the hit checks (:mod:`modalid.frf.hits`) all speak
this one type.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from modalid.data.fields import frozen_array, frozen_strings
from modalid.errors import ValidationError

RESPONSE_KINDS = ("acceleration", "velocity", "displacement")
RESPONSE_UNITS = {"acceleration": "m/s^2", "velocity": "m/s", "displacement": "m"}
#: FRF kind obtained from force -> response of each kind
FRF_KIND_OF_RESPONSE = {"acceleration": "accelerance", "velocity": "mobility", "displacement": "receptance"}


@dataclass(frozen=True, eq=False)
class Hit:
    """One hammer blow: force and response time histories (SI units).

    Attributes
    ----------
    input_point_id : str            the point hit (excitation DOF, +z)
    hit : int                       hit number at that point, 1-based, in file order
    sample_rate_hz : float          sampling rate [Hz]
    force_n : ndarray (n_samples,)  hammer force [N], +z
    response : ndarray (n_samples, n_outputs)  response of each sensor, +z, in
                                    m/s^2, m/s or m (``response_kind``)
    output_point_id : tuple of str (n_outputs,)
    response_kind : "acceleration" | "velocity" | "displacement"
    start_time_s : float            time of the first sample [s]
    source : str                    where it came from ("records 3-5", "line 12", ...)
    label : str                     free text (for simulated hits: the injected fault)
    measured_direction : str        axis of the force and the responses, "x", "y", "z" or "none"
                                    (not given); the values are along its + direction
    """

    input_point_id: str
    hit: int
    sample_rate_hz: float
    force_n: Any
    response: Any
    output_point_id: Any
    response_kind: str = "acceleration"
    start_time_s: float = 0.0
    source: str = ""
    label: str = ""
    measured_direction: str = "none"

    def __post_init__(self):
        if self.measured_direction not in ("x", "y", "z", "none"):
            raise ValidationError("must be 'x', 'y', 'z' or 'none'", place="field 'measured_direction'")
        object.__setattr__(self, "input_point_id", str(self.input_point_id))
        object.__setattr__(self, "hit", int(self.hit))
        fs = float(self.sample_rate_hz)
        if not np.isfinite(fs) or fs <= 0:
            raise ValidationError(f"must be positive, got {self.sample_rate_hz!r}", place="field 'sample_rate_hz'")
        object.__setattr__(self, "sample_rate_hz", fs)
        f = frozen_array(self, "force_n", (None,))
        outs = frozen_strings(self, "output_point_id")
        resp = np.asarray(self.response, dtype=float)
        if resp.ndim == 1:
            object.__setattr__(self, "response", resp[:, None])
        frozen_array(self, "response", (f.size, len(outs)))
        if f.size < 4:
            raise ValidationError(f"has {f.size} samples; at least 4 are needed", place="field 'force_n'")
        if self.response_kind not in RESPONSE_KINDS:
            raise ValidationError(f"must be one of {RESPONSE_KINDS}", place="field 'response_kind'")
        object.__setattr__(self, "start_time_s", float(self.start_time_s))

    @property
    def n_samples(self) -> int:
        return self.force_n.size

    @property
    def time_s(self) -> np.ndarray:
        """Sample times [s]."""
        return self.start_time_s + np.arange(self.n_samples) / self.sample_rate_hz

    @property
    def duration_s(self) -> float:
        """Record length T = N / fs [s]."""
        return self.n_samples / self.sample_rate_hz
