"""CSV tables with line-numbered refusals.

Every lab CSV of the toolkit (COR tests, static tests, rebound tests, points,
prediction points) goes through :func:`read_table`, so that a bad cell is
refused as ``FILE: line N, column 'x_m': not a number: 'abc'``.

Layout: a header line with column names, then one row a line; blank lines and
lines starting with ``#`` are ignored; extra columns are kept but not required.
"""
from __future__ import annotations

import csv
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from modalid.errors import InputError
from modalid.inputs import input_file
from modalid.outputs import atomic_path


@dataclass(frozen=True)
class Table:
    """A parsed CSV table.

    Attributes
    ----------
    path : str
        The file it came from.
    columns : dict of str to numpy.ndarray
        Numeric columns as float arrays, text columns as object arrays of str;
        an optional column that is absent is missing from the dict; an empty
        cell in an optional numeric column is NaN.
    line : numpy.ndarray of int
        The 1-based line number in the file of each row.
    """

    path: str
    columns: dict
    line: np.ndarray

    def __len__(self) -> int:
        return len(self.line)

    def __getitem__(self, name):
        return self.columns[name]

    def __contains__(self, name) -> bool:
        return name in self.columns

    def refuse(self, row: int, column: str | None, problem: str) -> InputError:
        """An :class:`InputError` naming row ``row`` (0-based) of this table."""
        place = f"line {int(self.line[row])}" + (f", column '{column}'" if column else "")
        return InputError(problem, file=self.path, place=place)


def read_table(path, required, optional=(), text=(), *, finite=True, min_rows=1) -> Table:
    """Read a CSV file with named columns.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    required : sequence of str
        Columns that must be present; every cell must be filled.
    optional : sequence of str
        Numeric columns that may be absent or have empty cells (NaN).
    text : sequence of str
        Which of the required/optional columns hold text rather than numbers.
    finite : bool
        Refuse NaN / inf in numeric cells that are filled.
    min_rows : int
        Refuse a table with fewer data rows.

    Raises
    ------
    InputError
        Naming the file, the line and the column.
    """
    path = input_file(path, "CSV file")
    try:
        raw = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"not a text CSV file (byte {exc.start} is not UTF-8)", file=path) from None
    lines = raw.splitlines()
    numbered = [(i + 1, ln) for i, ln in enumerate(lines) if ln.strip() and not ln.lstrip().startswith("#")]
    if not numbered:
        raise InputError("empty file: expected a header line with columns " + ",".join(required), file=path)
    header_line, header = numbered[0]
    names = [h.strip() for h in next(csv.reader([header]))]
    missing = [c for c in required if c not in names]
    if missing:
        raise InputError(f"missing column(s) {', '.join(repr(m) for m in missing)}; the header has "
                         f"{', '.join(names)}", file=path, place=f"line {header_line}")
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError(f"duplicate column(s) {', '.join(dup)}", file=path, place=f"line {header_line}")
    index = {n: i for i, n in enumerate(names)}
    wanted = [c for c in list(required) + list(optional) if c in index]
    text = set(text)
    fast = _numeric_fast(path, numbered, names, index, wanted, text, finite, min_rows)
    if fast is not None:
        return fast
    values = {c: [] for c in wanted}
    rows_line = []
    for lineno, ln in numbered[1:]:
        cells = next(csv.reader([ln]))
        if len(cells) != len(names):
            raise InputError(f"{len(cells)} cell(s) but the header has {len(names)} columns "
                             f"(a truncated or misaligned row?)", file=path, place=f"line {lineno}")
        cells = [c.strip() for c in cells]
        for c in wanted:
            cell = cells[index[c]]
            if cell == "":
                if c in required:
                    raise InputError("empty cell", file=path, place=f"line {lineno}, column '{c}'")
                values[c].append("" if c in text else np.nan)
                continue
            if c in text:
                values[c].append(cell)
                continue
            try:
                v = float(cell)
            except ValueError:
                raise InputError(f"not a number: {cell!r}", file=path,
                                 place=f"line {lineno}, column '{c}'") from None
            if finite and not np.isfinite(v):
                raise InputError(f"not a finite number: {cell!r}", file=path,
                                 place=f"line {lineno}, column '{c}'")
            values[c].append(v)
        rows_line.append(lineno)
    if len(rows_line) < min_rows:
        raise InputError(f"{len(rows_line)} data row(s), at least {min_rows} needed", file=path)
    cols = {c: (np.array(v, dtype=object) if c in text else np.array(v, dtype=float)) for c, v in values.items()}
    return Table(path=str(path), columns=cols, line=np.array(rows_line, dtype=int))


def _numeric_fast(path, numbered, names, index, wanted, text, finite, min_rows) -> Table | None:
    """The table parsed by numpy's C reader when every wanted column is numeric and every cell a plain number.

    None whenever anything is unusual (a text column, an empty, quoted, non-numeric or non-finite cell, a
    ragged row, too few rows): the line-by-line reader then finds and names the problem.  A COR campaign of
    10^6 rows reads in about a second instead of ten.
    """
    if text & set(wanted) or len(numbered) - 1 < max(min_rows, 1):
        return None
    body = [ln for _, ln in numbered[1:]]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            a = np.loadtxt(body, delimiter=",", comments=None, usecols=[index[c] for c in wanted], ndmin=2,
                           dtype=float, quotechar=None)
    except (ValueError, IndexError, TypeError):
        return None
    del body
    if a.shape != (len(numbered) - 1, len(wanted)) or (finite and not np.all(np.isfinite(a))):
        return None
    # a row with more or fewer cells than the header is refused by the line-by-line reader: count the commas
    if len(names) > 1 and any(ln.count(",") != len(names) - 1 or '"' in ln for _, ln in numbered[1:]):
        return None
    return Table(path=str(path), columns={c: np.ascontiguousarray(a[:, j]) for j, c in enumerate(wanted)},
                 line=np.fromiter((ln for ln, _ in numbered[1:]), dtype=int, count=len(numbered) - 1))


def _float_cells(a, float_format: str) -> list:
    """``float_format % v`` of each value (NaN empty); a column with few distinct values
    (a condition, a constant, a coordinate of a grid) formats each distinct value once."""
    if a.size > 256:
        u, inv = np.unique(a, return_inverse=True)
        if u.size <= 0.6 * a.size:
            cells = ["" if v != v else float_format % v for v in u.tolist()]
            return [cells[i] for i in inv.ravel().tolist()]
    return ["" if v != v else float_format % v for v in a.tolist()]


def _cells(values, float_format: str) -> list:
    """The CSV cells of one column, as pandas ``to_csv`` writes them (QUOTE_MINIMAL, NaN empty)."""
    a = _column(values)
    if a.dtype.kind == "f":
        return _float_cells(a, float_format)
    if a.dtype.kind in "iub":
        return [str(v) for v in a.tolist()]
    values = a.tolist()
    cache: dict = {}              # text columns (flags, names) repeat a few values

    def text(v):
        if v is None or (isinstance(v, float) and v != v):
            return ""
        t = str(v)
        if any(c in t for c in ',"\n\r'):
            t = '"' + t.replace('"', '""') + '"'
        return t
    out = []
    for v in values:
        try:
            t = cache[v]
        except (KeyError, TypeError):
            t = text(v)
            try:
                cache[v] = t
            except TypeError:
                pass
        out.append(t)
    return out


def table_text(columns: dict, float_format: str = "%.9g", chunk: int = 20_000) -> str:
    """The CSV text of columns (equal-length sequences), in dict order.

    The same text as ``pandas.DataFrame(columns).to_csv(index=False, float_format=...)``:
    a header line, one line a row (each ending in a line feed), floats with
    ``float_format`` (NaN empty), integers and booleans with ``str``, text quoted when it
    holds a comma, a quote or a line break.  Rows are formatted ``chunk`` at a time by one
    ``%`` template a row (each float through ``float_format``, the text cells as they are,
    a column of NaN as empty cells); a row with a NaN elsewhere takes the cell-by-cell
    path.  About 8 x faster than pandas, which formats value by value through its writer
    (``benchmarks/bench_csv.py``).
    """
    names = list(columns)
    head = ",".join(_cells(np.array(names, dtype=object), float_format))
    cols = [_column(columns[k]) for k in names]
    lengths = {len(c) for c in cols}
    if len(lengths) > 1:
        raise ValueError(f"columns have different lengths {sorted(lengths)}")
    n = lengths.pop() if lengths else 0
    if not names or n == 0:
        return head + "\n"
    template, values, floats = [], [], []
    for c in cols:
        if isinstance(c, np.ndarray) and c.dtype.kind == "f" and not np.isnan(c).all():
            template.append(float_format)
            floats.append(c)
        elif isinstance(c, np.ndarray) and c.dtype.kind == "f":
            template.append("")                       # a column of NaN: empty cells
            c = None
        else:
            template.append("%s")
            c = _cells(c, float_format)
        values.append(c)
    template = ",".join(t.replace("%", "%%") if t not in (float_format, "%s") else t for t in template) + "\n"
    nan_row = np.zeros(n, bool)
    for f in floats:
        nan_row |= np.isnan(f)
    parts = [head + "\n"]
    used = [v for v in values if v is not None]
    for i in range(0, n, chunk):
        j = min(i + chunk, n)
        rows = zip(*[v[i:j].tolist() if isinstance(v, np.ndarray) else v[i:j] for v in used])
        if not nan_row[i:j].any():
            parts.append("".join(map(template.__mod__, rows)))
            continue
        slow = nan_row[i:j].tolist()
        kinds = [isinstance(v, np.ndarray) for v in values]
        for row, s in zip(rows, slow):
            if not s:
                parts.append(template % row)
                continue
            it = iter(row)
            cells = []
            for k, v in zip(kinds, values):
                if v is None:
                    cells.append("")
                    continue
                x = next(it)
                cells.append(("" if x != x else float_format % x) if k else x)
            parts.append(",".join(cells) + "\n")
    return "".join(parts)


def _column(values):
    """A column as a 1-D float array (numbers, None as NaN) or as its CSV cells."""
    a = values if isinstance(values, np.ndarray) else np.asarray(values)
    if a.dtype.kind == "O" and all(v is None or (isinstance(v, (int, float, np.number)) and not isinstance(v, bool))
                                   for v in a.tolist()):
        a = np.array([np.nan if v is None else v for v in a.tolist()], dtype=float)   # as pandas: None -> NaN
    if a.ndim != 1:
        raise ValueError(f"a column must be one-dimensional, got shape {a.shape}")
    return a.astype(float) if a.dtype.kind == "f" and a.dtype != np.float64 else a


def write_table(path, columns: dict, float_format: str = "%.9g") -> None:
    """Write columns (equal-length sequences) to CSV atomically, in dict order (:func:`table_text`)."""

    text = table_text(columns, float_format)
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
