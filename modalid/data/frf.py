"""The data of an FRF set: the FRFs with their coherence, the hit log, the per-hit spectra.

Written and read by :mod:`modalid.io.frf_set` (schema ``frf-set``, docs/schemas.rst); made by
:mod:`modalid.frf.estimate` from hammer hits or by :mod:`modalid.io.uff.frf` from a UFF file of
FRFs; fitted by :mod:`modalid.identify`. Axes: ``frf`` (n_freq, n_outputs, n_inputs).

FRFs follow the e^{+i w t} convention: an SDOF receptance has a negative imaginary part at
resonance.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from modalid.data.fields import frozen_array, frozen_strings
from modalid.data.model import DIRECTIONS, REGIONS
from modalid.errors import InputError, ValidationError
from modalid.settings.names import ESTIMATORS as _FRF_ESTIMATORS
from modalid.synth import FRF_KINDS

FRF_UNITS = {"receptance": "m/N", "mobility": "m/s/N", "accelerance": "m/s^2/N"}
#: how an FRF set's FRFs were made: estimated from hits (H1, H2, Hv) or imported from a file of FRFs
ESTIMATORS = _FRF_ESTIMATORS + ("imported",)


@dataclass(frozen=True, eq=False)
class HitLog:
    """Every hit of a test, accepted or not, with its reason.

    Attributes
    ----------
    input_point_id : tuple of str (n_hits,)
    hit : ndarray of int (n_hits,)       hit number at that point
    accepted : ndarray of bool (n_hits,)
    reason : tuple of str (n_hits,)      "" when accepted
    """

    input_point_id: Any = ()
    hit: Any = ()
    accepted: Any = ()
    reason: Any = ()

    def __post_init__(self):
        ids = frozen_strings(self, "input_point_id")
        n = len(ids)
        frozen_array(self, "hit", (n,), dtype=int)
        frozen_array(self, "accepted", (n,), dtype=bool)
        frozen_strings(self, "reason", n)


@dataclass(frozen=True, eq=False)
class HitSpectra:
    """The windowed DFTs of every accepted hit, from which FRFs can be re-estimated.

    Attributes
    ----------
    hit_row : ndarray of int (n_used,)          row of each hit in the hit log
    input_index : ndarray of int (n_used,)      its input point (index into ``input_point_id``)
    measured : ndarray of bool (n_used, n_outputs)  the outputs the hit measured
    force : ndarray complex (n_freq, n_used)    DFT of the windowed force [N] (numpy ``rfft``,
                                                the 0 Hz line dropped as in the FRF set)
    response : ndarray complex (n_freq, n_used, n_outputs)  DFT of the windowed responses
                                                [unit of the response]; 0 where not measured

    Notes
    -----
    The sums over the hits h of an input point j, G_ff = sum |F_h|^2,
    G_xx = sum |X_h|^2, G_xf = sum X_h conj(F_h), give the FRF set's ``frf``
    through :func:`modalid.frf.estimate.estimate`; weights on the hits (a
    bootstrap resample) give the FRFs of the resample.
    """

    hit_row: Any
    input_index: Any
    measured: Any
    force: Any
    response: Any

    def __post_init__(self):
        rows = frozen_array(self, "hit_row", (None,), dtype=int)
        n = rows.size
        frozen_array(self, "input_index", (n,), dtype=int)
        meas = frozen_array(self, "measured", (n, None), dtype=bool)
        F = frozen_array(self, "force", (None, n), dtype=complex)
        frozen_array(self, "response", (F.shape[0], n, meas.shape[1]), dtype=complex)

    @property
    def n_used(self) -> int:
        return self.hit_row.size


@dataclass(frozen=True, eq=False)
class FrfSet:
    """Averaged FRFs with coherence and the point table.

    Attributes
    ----------
    frequency_hz : ndarray (n_freq,)
    frf : ndarray complex (n_freq, n_outputs, n_inputs)  in SI units of ``frf_kind``
    coherence : ndarray (n_freq, n_outputs, n_inputs)    in [0, 1]
    output_point_id, input_point_id : tuple of str
    point_id, point_xy_m (n_points, 2), point_region : the point table
    frf_kind : "receptance" | "mobility" | "accelerance"
    estimator : "H1" | "H2" | "Hv" | "imported"
    exponential_window_tau_s : float   time constant of the response window (0: none)
    hits : HitLog
    n_averaged : ndarray of int (n_outputs, n_inputs)
    measured_direction : "x" | "y" | "z" | "none"   axis of the hammer and the sensors (the FRFs are
                         along its + direction); "none" when the records do not say
    spectra : HitSpectra or None  per-hit DFTs (schema v2; None for imported FRFs and v1 files)
    measured : ndarray of bool (n_outputs, n_inputs) or None   which FRFs were measured (None: all); an
               FRF not measured (several runs combined, :mod:`modalid.frf.combine`) is 0 with coherence 0
    """

    frequency_hz: Any
    frf: Any
    coherence: Any
    output_point_id: Any
    input_point_id: Any
    point_id: Any
    point_xy_m: Any
    point_region: Any
    frf_kind: str = "accelerance"
    estimator: str = "H1"
    exponential_window_tau_s: float = 0.0
    hits: HitLog = field(default_factory=HitLog)
    n_averaged: Any = None
    measured_direction: str = "none"
    spectra: HitSpectra | None = None
    measured: Any = None

    def __post_init__(self):
        if self.measured_direction not in DIRECTIONS:
            raise ValidationError(f"must be one of {DIRECTIONS}, got {self.measured_direction!r}",
                                  place="field 'measured_direction'")
        f = frozen_array(self, "frequency_hz", (None,))
        if np.any(np.diff(f) <= 0) or np.any(f < 0):
            raise ValidationError("must be non-negative and increasing", place="field 'frequency_hz'")
        outs = frozen_strings(self, "output_point_id")
        ins = frozen_strings(self, "input_point_id")
        frozen_array(self, "frf", (f.size, len(outs), len(ins)), dtype=complex)
        c = frozen_array(self, "coherence", (f.size, len(outs), len(ins)))
        if np.any(c < -1e-9) or np.any(c > 1 + 1e-9):
            raise ValidationError("must lie in [0, 1]", place="field 'coherence'")
        ids = frozen_strings(self, "point_id")
        frozen_array(self, "point_xy_m", (len(ids), 2))
        reg = frozen_strings(self, "point_region", len(ids))
        bad = [r for r in reg if r not in REGIONS]
        if bad:
            raise ValidationError(f"region {bad[0]!r} is not one of {REGIONS}", place="field 'point_region'")
        unknown = [p for p in outs + ins if p not in ids]
        if unknown:
            raise ValidationError(f"point {unknown[0]!r} is not in the point table", place="field 'point_id'")
        if self.frf_kind not in FRF_KINDS:
            raise ValidationError(f"must be one of {FRF_KINDS}", place="field 'frf_kind'")
        if self.estimator not in ESTIMATORS:
            raise ValidationError(f"must be one of {ESTIMATORS}", place="field 'estimator'")
        tau = float(self.exponential_window_tau_s)
        if not np.isfinite(tau) or tau < 0:
            raise ValidationError("must be >= 0", place="field 'exponential_window_tau_s'")
        object.__setattr__(self, "exponential_window_tau_s", tau)
        if self.n_averaged is None:
            object.__setattr__(self, "n_averaged", np.ones((len(outs), len(ins)), dtype=int))
        frozen_array(self, "n_averaged", (len(outs), len(ins)), dtype=int)
        if self.measured is not None:
            meas = frozen_array(self, "measured", (len(outs), len(ins)), dtype=bool)
            if not (meas.any(axis=0).all() and meas.any(axis=1).all()):
                raise ValidationError("every output and every input needs a measured FRF", place="field 'measured'")
            if meas.all():
                object.__setattr__(self, "measured", None)
        sp = self.spectra
        if sp is not None:
            if not isinstance(sp, HitSpectra):
                raise ValidationError("must be a HitSpectra or None", place="field 'spectra'")
            if sp.force.shape[0] != f.size or sp.measured.shape[1] != len(outs):
                raise ValidationError(f"per-hit spectra have {sp.force.shape[0]} lines x {sp.measured.shape[1]} "
                                      f"output(s), the FRFs {f.size} x {len(outs)}", place="group hits/spectra")
            if sp.n_used and (sp.input_index.min() < 0 or sp.input_index.max() >= len(ins)
                              or sp.hit_row.min() < 0 or sp.hit_row.max() >= len(self.hits.hit)):
                raise ValidationError("per-hit spectra point outside the inputs or the hit log",
                                      place="group hits/spectra")

    @property
    def complete(self) -> bool:
        """Every FRF of the output x input matrix measured."""
        return self.measured is None

    @property
    def measured_mask(self) -> np.ndarray:
        """(n_outputs, n_inputs) bool: which FRFs were measured."""
        if self.measured is None:
            return np.ones(self.frf.shape[1:], dtype=bool)
        return np.asarray(self.measured, dtype=bool)

    @property
    def omega_rad_per_s(self) -> np.ndarray:
        return 2 * np.pi * self.frequency_hz

    def point_xy(self, ids) -> np.ndarray:
        """Coordinates (n, 2) of the given point ids."""
        index = {p: i for i, p in enumerate(self.point_id)}
        return self.point_xy_m[[index[p] for p in ids]]


#: an FRF line this many times the median |H| of its FRF is corrupted (a resonance with zeta = 0.0005
#: stands about 1e3-1e4 times above the median)
FRF_SPIKE_FACTOR = 1e6


def check_frf_values(frf_set, file=None) -> None:
    """Refuse an FRF set holding a corrupted line: |H| above :data:`FRF_SPIKE_FACTOR` x the median of its FRF.

    Raises
    ------
    InputError
        Naming the file, the output / input pair, the frequency and both numbers.
    """
    H = np.abs(np.asarray(frf_set.frf))
    for o in range(H.shape[1]):
        for i in range(H.shape[2]):
            h = H[:, o, i]
            med = float(np.median(h))
            k = int(np.argmax(h))
            if med > 0 and h[k] > FRF_SPIKE_FACTOR * med:
                raise InputError(f"corrupted FRF: |H| = {h[k]:.3g} at {frf_set.frequency_hz[k]:.6g} Hz, "
                                 f"{h[k] / med:.3g} times the median of that FRF (a bit flip or a corrupted value; "
                                 f"no resonance stands that high): re-export the file", file=file,
                                 place=f"output {frf_set.output_point_id[o]} / input {frf_set.input_point_id[i]}")
