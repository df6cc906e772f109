"""The toolkit's data: frozen, validated dataclasses with read-only arrays of fixed axes (SI units).

- :mod:`.model`: the racket model (properties, modes, string bed, ball, provenance);
- :mod:`.frf`: FRF sets (FRFs, hit log, per-hit spectra);
- :mod:`.replicas`: bootstrap replicas of the modes and the string bed;
- :mod:`.fields`: the validation of fields that every class uses.

Everything is importable from ``modalid.data``. Objects compare with :func:`same` (array-aware),
not ``==``. No stage, reader or writer is imported here: the data sit below the code that uses them.
"""
from modalid.data.fields import same
from modalid.data.model import (  # noqa: F401
    PROPERTY_FIELDS, OPTIONAL_PROPERTIES, FACE_AREA_TOLERANCE, Properties, REGIONS, DIRECTIONS,
    ModalModel, E_BG_MODELS, DynamicLaw, StringBed, RigidBody, Ball, Source, Provenance, RacketModel)
from modalid.data.frf import (  # noqa: F401
    FRF_UNITS, ESTIMATORS, HitLog, HitSpectra, FrfSet, FRF_SPIKE_FACTOR, check_frf_values)
from modalid.data.replicas import (  # noqa: F401
    MODAL_SOURCES, SOURCE_WORDS, percentile_interval, check_confidence, replica_seed, ModalReplicas,
    fitted_numbers, with_numbers, StringBedReplicas)

__all__ = [
    'same', 'PROPERTY_FIELDS', 'OPTIONAL_PROPERTIES', 'FACE_AREA_TOLERANCE', 'Properties',
    'REGIONS', 'DIRECTIONS', 'ModalModel', 'E_BG_MODELS', 'DynamicLaw', 'StringBed', 'RigidBody',
    'Ball', 'Source', 'Provenance', 'RacketModel', 'FRF_UNITS', 'ESTIMATORS', 'HitLog',
    'HitSpectra', 'FrfSet', 'FRF_SPIKE_FACTOR', 'check_frf_values', 'MODAL_SOURCES', 'SOURCE_WORDS', 'percentile_interval',
    'check_confidence', 'replica_seed', 'ModalReplicas', 'fitted_numbers', 'with_numbers',
    'StringBedReplicas']
