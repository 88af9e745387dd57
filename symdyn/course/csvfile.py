"""Reading the course's CSV files (rosters, assignments, answers).

UTF-8 with or without a byte-order mark, quoted fields with commas and
newlines (RFC 4180, as spreadsheets write them); a file that is not such CSV
is an error naming the file and the line. Column names are matched without
case and surrounding spaces; other columns are ignored.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from ..errors import ProblemError
from ..model.problem import read_bytes

__all__ = ["read_table", "MAX_CSV_SIZE", "MAX_FIELD"]

#: Largest CSV file read, in bytes.
MAX_CSV_SIZE = 50_000_000
#: Largest field csv reads (a larger answer is a row of its own, "too large").
MAX_FIELD = 10_000_000


def _read_bytes(path):
    return read_bytes(path, MAX_CSV_SIZE)


def read_table(path, required, *, text=None):
    """``[(line, {column: value})]`` of a CSV file with a header row holding
    ``required`` columns (lower case); ``line`` is the line the row starts on.

    Raises
    ------
    ProblemError
        naming the file and line of a fault: not UTF-8, a malformed row (an
        unclosed quote, a stray quote, the wrong number of fields), a missing
        column.
    """
    name = str(path)
    if text is None:
        raw = _read_bytes(Path(path))
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            line = raw[:exc.start].count(b"\n") + 1
            raise ProblemError(f"the file is not UTF-8 text (byte {exc.start})", file=name,
                               line=line) from None
    old = csv.field_size_limit()
    csv.field_size_limit(MAX_FIELD)
    try:
        reader = csv.reader(io.StringIO(text, newline=""), strict=True)
        rows, start = [], 1
        try:
            for record in reader:
                rows.append((start, record))
                start = reader.line_num + 1
        except csv.Error as exc:
            raise ProblemError(f"malformed CSV: {exc}", file=name, line=start) from None
    finally:
        csv.field_size_limit(old)
    rows = [(ln, r) for ln, r in rows if r and any(c.strip() for c in r)]
    if not rows:
        raise ProblemError("the file is empty (a header row is needed)", file=name, line=1)
    head_line, header = rows[0]
    cols = [c.strip().lower() for c in header]
    missing = [c for c in required if c not in cols]
    if missing:
        raise ProblemError(f"the header has no column {', '.join(missing)} (it has "
                           f"{', '.join(cols) or 'none'}; needed: {', '.join(required)})",
                           file=name, line=head_line)
    dup = [c for c in required if cols.count(c) > 1]
    if dup:
        raise ProblemError(f"the column {dup[0]} is there twice", file=name, line=head_line)
    out = []
    for ln, r in rows[1:]:
        if len(r) != len(cols):
            raise ProblemError(f"malformed CSV: {len(r)} fields where the header has "
                               f"{len(cols)} (a comma or a quote in a field needs the field "
                               "in double quotes)", file=name, line=ln)
        out.append((ln, {c: v for c, v in zip(cols, r) if c}))
    return out
