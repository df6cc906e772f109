"""Hand-written UFF datasets the way other systems export them (test helper).

The byte layout follows the UFF 58 / 58b, 15, 2411 and 164 record formats
(I-DEAS universal file specification as published by SDRC/Siemens and as
implemented by pyuff): record 1 of a 58b block is
``(I6,1A1,I6,I6,I12,I12,I6,I6,I12,I12)`` = type, 'b', byte order (1 little, 2
big endian), floating-point format (2 IEEE 754), number of ASCII lines (11),
number of binary bytes; records 6-11 are the DOF identification, data form and
axis records; the data are 4- or 8-byte floats (58b), or 6E13.5 (single
precision) / 4E20.12 (double precision) text (58).  Unlike pyuff's writer these
functions can write single precision binary, big-endian binary, CRLF line ends,
blank lines between datasets and Fortran ``D`` exponents, which real exports do.
"""
from __future__ import annotations

import struct

import numpy as np


def _line(text, nl):
    return text.rstrip("\n") + nl


def ds58(data, *, dx, x0=0.0, func_type=1, load_case=0, rsp_node=1, rsp_dir=3, ref_node=1, ref_dir=3,
         spec=12, len_exp=0, force_exp=0, denom_spec=0, denom_len_exp=0, denom_force_exp=0, x_spec=17,
         x_label="Time", x_unit="s", y_label="NONE", y_unit="NONE", denom_label="NONE", denom_unit="NONE",
         binary=None, precision=8, nl="\n", x=None, id1="NONE", ent="NONE") -> bytes:
    """One dataset 58 (ASCII, ``binary=None``) or 58b (``binary='<'`` or ``'>'``) as bytes.

    ``precision`` 4 or 8 bytes (ordinate data type 2/4 real, 5/6 complex); ``x`` given:
    uneven abscissa (abscissa spacing 0, x stored with the values).
    """
    data = np.asarray(data)
    cplx = np.iscomplexobj(data)
    odt = {(False, 4): 2, (False, 8): 4, (True, 4): 5, (True, 8): 6}[(cplx, precision)]
    n = data.size
    even = x is None
    cols = [data.real, data.imag] if cplx else [data]
    if not even:
        cols = [np.asarray(x, float)] + cols
    values = np.column_stack(cols).ravel()
    if binary:
        payload = struct.pack(f"{binary}{values.size}{'f' if precision == 4 else 'd'}", *values)
        bo = 1 if binary == "<" else 2
        head = f"{58:6d}b{bo:6d}{2:6d}{11:12d}{len(payload):12d}{0:6d}{0:6d}{0:12d}{0:12d}"
    else:
        head = f"{58:6d}"
    out = [f"{-1:6d}", head, f"{id1:<80s}"[:80], "NONE", "NONE", "NONE", "NONE",
           f"{func_type:5d}{0:10d}{0:5d}{load_case:10d} {ent:<10s}{rsp_node:10d}{rsp_dir:4d} "
           f"{ent:<10s}{ref_node:10d}{ref_dir:4d}",
           f"{odt:10d}{n:10d}{int(even):10d}{(x0 if even else 0.0):13.5e}{(dx if even else 0.0):13.5e}{0.0:13.5e}",
           f"{x_spec:10d}{0:5d}{0:5d}{0:5d} {x_label:<20s} {x_unit:<20s}",
           f"{spec:10d}{len_exp:5d}{force_exp:5d}{0:5d} {y_label:<20s} {y_unit:<20s}",
           f"{denom_spec:10d}{denom_len_exp:5d}{denom_force_exp:5d}{0:5d} {denom_label:<20s} {denom_unit:<20s}",
           f"{0:10d}{0:5d}{0:5d}{0:5d} {'NONE':<20s} {'NONE':<20s}"]
    text = "".join(_line(s, nl) for s in out).encode("utf-8")     # labels may hold "²"
    if binary:
        return text + payload + f"{-1:6d}{nl}".encode()
    if precision == 4:
        per, fmt = 6, "%13.5E"
    else:
        per, fmt = 4, "%20.11E"
    if not even:     # 2(E13.5,E20.12) real, E13.5,2E20.12 complex (double); 6E13.5 single
        if precision == 8:
            per = 3 if cplx else 4
            fmts = ["%13.5E", "%20.11E", "%20.11E"] if cplx else ["%13.5E", "%20.11E"] * 2
        else:
            fmts = ["%13.5E"] * 6
    else:
        fmts = [fmt] * per
    n_full = values.size // per
    line = "".join(fmts[:per]) + nl
    body = n_full * line % tuple(values[:n_full * per])
    rest = values[n_full * per:]
    if rest.size:
        body += "".join(fmts[:rest.size]) % tuple(rest) + nl
    return text + (body + f"{-1:6d}{nl}").encode("ascii")


def ds164(length=1.0, force=1.0, code=1, description="SI", nl="\n", d_exponent=True) -> bytes:
    """Dataset 164 (units); factors are 'file units per SI unit' (SI value = file value / factor)."""
    def num(v):
        s = f"{v:25.16E}"
        return s.replace("E", "D") if d_exponent else s
    rec = [f"{-1:6d}", f"{164:6d}", f"{code:10d}{description:<20s}{2:10d}",
           num(length) + num(force) + num(1.0), num(273.15)]
    return "".join(_line(s, nl) for s in rec + [f"{-1:6d}"]).encode("ascii")


def ds15(nodes, xyz, nl="\n") -> bytes:
    """Dataset 15 (nodes, single precision): 4I10,1P3E13.5."""
    rec = [f"{-1:6d}", f"{15:6d}"]
    for n, (x, y, z) in zip(nodes, xyz):
        rec.append(f"{int(n):10d}{0:10d}{0:10d}{1:10d}{x:13.5E}{y:13.5E}{z:13.5E}")
    return "".join(_line(s, nl) for s in rec + [f"{-1:6d}"]).encode("ascii")


def ds2411(nodes, xyz, nl="\n") -> bytes:
    """Dataset 2411 (nodes, double precision): 4I10 then 1P3D25.16 (Fortran D exponents)."""
    rec = [f"{-1:6d}", f"{2411:6d}"]
    for n, (x, y, z) in zip(nodes, xyz):
        rec.append(f"{int(n):10d}{0:10d}{0:10d}{1:10d}")
        rec.append("".join(f"{v:25.16E}".replace("E", "D") for v in (x, y, z)))
    return "".join(_line(s, nl) for s in rec + [f"{-1:6d}"]).encode("ascii")


def ds151(nl="\n") -> bytes:
    """Dataset 151 (header), which the toolkit skips."""
    rec = [f"{-1:6d}", f"{151:6d}", "racket test", "NONE", "vendor exporter 1.0", "13-Dec-26 10:00:00",
           "NONE", "NONE", "NONE", f"{-1:6d}"]
    return "".join(_line(s, nl) for s in rec).encode("ascii")
