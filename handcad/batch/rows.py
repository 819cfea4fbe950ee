"""``hands.csv``: one row per person. Columns ``name``, ``hand_length_mm``, ``hand_breadth_mm``, optional
``seed`` (default 0) and ``side`` (default right).

A file that cannot be read as such a table is refused whole (:class:`InputError`,
exit 2); a row with a bad value, a hand outside the supported range or a name
used twice fails on its own (``Row.error``), and the other rows still run.
"""
from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass

from handcad.core.errors import HandcadError, InputError, cut
from handcad.core.fileio import read_text
from handcad.core.frames import SIDES

REQUIRED = ("name", "hand_length_mm", "hand_breadth_mm")
OPTIONAL = ("seed", "side")
NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_-]{0,63}$")
MAX_ROWS = 10_000


@dataclass
class Row:
    line: int                  # line of hands.csv (the header is line 1)
    name: str
    inputs: dict | None        # what the task gets (None when the row is invalid)
    error: str = ""            # why the row is invalid


def _float(field: str, text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(field, text, "must be a number in mm") from None
    if not math.isfinite(v):
        raise InputError(field, text, "must be a finite number in mm")
    return v


def _seed(text: str) -> int:
    if text == "":
        return 0
    if not re.fullmatch(r"\d{1,10}", text) or int(text) >= 2**32:
        raise InputError("seed", text, "must be a whole number in 0..4294967295")
    return int(text)


def parse_row(line: int, rec: dict, budget_scale: float) -> Row:
    """One validated row: the task's inputs, or the reason the row cannot run."""
    from handcad.design.profile import from_measurements

    name = (rec.get("name") or "").strip()
    try:
        if not NAME.match(name):
            raise InputError("name", name, "must start with a letter and hold only letters, digits, _ and - "
                             "(it names the row's folder), at most 64 characters")
        length = _float("hand_length_mm", (rec.get("hand_length_mm") or "").strip())
        breadth = _float("hand_breadth_mm", (rec.get("hand_breadth_mm") or "").strip())
        side = (rec.get("side") or "").strip().lower() or "right"
        if side not in SIDES:
            raise InputError("side", side, f"must be one of {', '.join(SIDES)}")
        seed = _seed((rec.get("seed") or "").strip())
        from_measurements(length, breadth, name=name)          # the supported range, before any work
    except HandcadError as err:
        return Row(line, name, None, cut(str(err), 300))
    inputs = {"name": name, "hand_length_mm": length, "hand_breadth_mm": breadth, "seed": seed, "side": side,
              "budget_scale": float(budget_scale)}
    return Row(line, name, inputs)


def read_rows(path, budget_scale: float = 1.0) -> list[Row]:
    """Every row of ``hands.csv``, in file order; names used twice fail from their second use on."""
    src = str(path)
    text = read_text("hands", path, "CSV text")
    reader = csv.DictReader(io.StringIO(text))
    header = [h.strip() for h in (reader.fieldnames or [])]
    if not header:
        raise InputError("hands", src, f"must start with a header line: {', '.join(REQUIRED)} [, seed, side]")
    missing = [c for c in REQUIRED if c not in header]
    unknown = [c for c in header if c not in REQUIRED + OPTIONAL]
    if missing or unknown:
        raise InputError("hands columns", ",".join(header), f"must be {', '.join(REQUIRED)} and optionally "
                         f"{', '.join(OPTIONAL)}" + (f" ({missing[0]} is missing)" if missing
                                                      else f" ({unknown[0]} is unknown)"), src)
    reader.fieldnames = header
    rows, seen = [], {}
    for rec in reader:
        line = reader.line_num
        if not any((v or "").strip() for v in rec.values() if isinstance(v, str)):
            continue                                             # blank line
        if len(rows) >= MAX_ROWS:
            raise InputError("hands", src, f"at most {MAX_ROWS} rows")
        if None in rec:
            rows.append(Row(line, (rec.get("name") or "").strip(), None,
                            f"line {line}: fields = {len(header) + len(rec[None])}: must be {len(header)}, one "
                            "per column of the header"))
            continue
        row = parse_row(line, rec, budget_scale)
        if row.inputs is not None and row.name in seen:
            row = Row(line, row.name, None, f"name = {row.name!r}: already used on line {seen[row.name]} "
                      "(each row writes the folder of its name)")
        elif row.inputs is not None:
            seen[row.name] = line
        rows.append(row)
    if not rows:
        raise InputError("hands", src, "holds no rows")
    return rows
