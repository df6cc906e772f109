"""Readers of the hammer-test files: the format chosen in one place (:func:`modalid.io.formats.detect`).

:func:`read_hammer_test` reads what ``modalid frf`` and ``modalid campaign`` take (time records as UFF
or CSV, or a UFF of FRFs); :func:`read_frf_input` reads what ``modalid fit`` takes (an FRF set or a
UFF of FRFs). Both refuse, in one line naming the file, what is of another kind and say which
command takes it.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from modalid.data import FrfSet, check_frf_values
from modalid.errors import InputError
from modalid.inputs import input_file
from modalid.io.formats import FORMATS, detect
from modalid.io.frf_set import read_frf_set
from modalid.io.points import PointTable, points_from_nodes, read_points
from modalid.io.timecsv import read_time_csv
from modalid.io.uff import HoldsFrfs, TimeRecords, read_uff_time_records
from modalid.io.uff_frf import read_uff_frf_set


def read_hammer_test(path, points_path=None, progress=True, racket=True):
    """Read a hammer-test file and its point table (``racket``: refuse points off a racket's range, as a
    campaign does; False, ``modalid frf``: any structure, warned; :func:`modalid.io.points.read_points`).

    Returns
    -------
    (records, points) where records is a :class:`modalid.io.uff.TimeRecords`, or
    (FrfSet, None) when the file is a UFF of FRFs (function type 4).

    Raises
    ------
    InputError  anything unreadable, in one line.
    """
    path = input_file(path, "hammer-test file (UFF or CSV)")
    kind = detect(path)
    if kind in ("frf-set", "racket-model", "hdf5"):
        raise InputError(f"{FORMATS[kind]}, not hammer-test records: an FRF set goes to 'modalid fit'", file=path)
    points = read_points(points_path, racket=racket) if points_path else None
    if kind == "csv":
        records = TimeRecords(hits=read_time_csv(path))
    else:
        try:
            records = read_uff_time_records(path, progress=progress)
        except HoldsFrfs:
            s = read_uff_frf_set(path, points=points, progress=progress)
            check_frf_values(s, file=path)       # a corrupted line is refused, not averaged or fitted
            return s, None
        if points is None and records.nodes:
            points = points_from_nodes(records.nodes, file=path)
    if points is None:
        points = PointTable((), np.zeros((0, 2)), ())
    ids = list(dict.fromkeys([h.input_point_id for h in records.hits] +
                             [o for h in records.hits for o in h.output_point_id]))
    points.require(ids, file=points_path or path)
    return records, points


def read_frf_input(path, points=None, progress=True) -> FrfSet:
    """An FRF set from an FRF-set file (HDF5) or a UFF file of FRFs.

    ``points`` (a points CSV, of any structure: a coordinate beyond a racket's is warned, not refused)
    replaces the point table. Every FRF is checked for corrupted lines
    (:func:`modalid.data.check_frf_values`).
    """
    path = input_file(path, "FRF set (HDF5) or UFF file")
    kind = detect(path)
    if kind in ("uff", "binary"):        # a binary UFF 58b under another suffix is read as UFF (or refused as none)
        s = read_uff_frf_set(path, points=points, progress=progress)
        check_frf_values(s, file=path)       # a corrupted line is refused, not fitted
        return s
    if kind == "csv":
        raise InputError("a CSV table, not an FRF set: hammer time records (CSV) go to 'modalid frf' first",
                         file=path)
    s = read_frf_set(path)          # refuses a model file or another HDF5 schema in one line
    check_frf_values(s, file=path)
    if points is not None:
        ids = list(s.output_point_id) + list(s.input_point_id)
        table = read_points(points, racket=False).require(ids, file=points)      # any structure
        s = dataclasses.replace(s, point_id=table.point_id, point_xy_m=table.point_xy_m,
                                point_region=table.point_region)
    return s
