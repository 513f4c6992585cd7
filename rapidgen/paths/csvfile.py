"""Path files in CSV: header ``x,y,z,q1,q2,q3,q4`` (mm, orient scalar first) and an optional
``t`` column (s). Inside Python the path is in metres (:class:`~rapidgen.paths.taskpath.TaskPath`).
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from rapidgen.errors import SourcePos, UserError
from rapidgen.paths.taskpath import QUAT_NORM_TOL, TaskPath

_REQUIRED = ("x", "y", "z", "q1", "q2", "q3", "q4")


#: Largest |x|, |y|, |z| accepted (mm): 1 km, far beyond any robot, far below an overflow.
MAX_POSITION_MM = 1e6


def _delimiter(header: str) -> str:
    """The field separator of a path CSV, told from its header: ',', ';' or a tab."""
    if "," in header:
        return ","
    for d in (";", "\t"):
        if d in header:
            return d
    return ","


def _to_commas(line: str, delim: str) -> str:
    """A ';'- or tab-separated line as comma-separated, decimal commas as points."""
    return ",".join(f.strip().replace(",", ".") for f in line.split(delim))


def _pos(file: str, line_no: int, col: int, line: str) -> SourcePos:
    return SourcePos(file, line_no, col, line)


def parse_path_csv(text: str, file: str = "<path>") -> TaskPath:
    """Parse a path CSV (header ``x,y,z,q1,q2,q3,q4`` and optional ``t``; mm and s).

    Raises :class:`UserError` naming the line and column of the first problem.
    """
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise UserError("empty path file: expected a header x,y,z,q1,q2,q3,q4[,t]",
                        SourcePos(file, 1, 1, lines[0] if lines else ""))
    header_line = lines[0]
    delim = _delimiter(header_line)
    if delim != ",":
        # A European spreadsheet's export: ';' (decimal commas) or tabs between fields.
        lines = [_to_commas(ln, delim) for ln in lines]
        header_line = lines[0]
    header = [h.strip().lower() for h in next(csv.reader([header_line]))]
    missing = [c for c in _REQUIRED if c not in header]
    if missing:
        raise UserError(
            f"path header lacks column(s) {', '.join(missing)}: expected x,y,z,q1,q2,q3,q4[,t] "
            "(mm, quaternion scalar first)", _pos(file, 1, 1, header_line))
    unknown = [c for c in header if c not in (*_REQUIRED, "t")]
    if unknown:
        col = header_line.lower().find(unknown[0]) + 1
        raise UserError(f"unknown path column '{unknown[0]}' (allowed: x,y,z,q1,q2,q3,q4,t)",
                        _pos(file, 1, max(col, 1), header_line))
    has_t = "t" in header
    rows: list[list[float]] = []
    for idx, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split(",")
        if len(fields) != len(header):
            raise UserError(f"expected {len(header)} values, found {len(fields)}",
                            _pos(file, idx, 1, line))
        values: list[float] = []
        col = 1
        for name, raw in zip(header, fields, strict=True):
            stripped = raw.strip()
            lead = len(raw) - len(raw.lstrip())
            try:
                v = float(stripped)
            except ValueError:
                raise UserError(f"column '{name}': '{stripped}' is not a number",
                                _pos(file, idx, col + lead, line)) from None
            if not math.isfinite(v):
                raise UserError(f"column '{name}': {stripped} is not a finite number",
                                _pos(file, idx, col + lead, line))
            if name in ("x", "y", "z") and abs(v) > MAX_POSITION_MM:
                raise UserError(f"column '{name}': {stripped} mm is {abs(v) / 1e6:.3g} km from "
                                "the robot base: positions are in mm",
                                _pos(file, idx, col + lead, line))
            if name == "t" and abs(v) > 1e9:
                raise UserError(f"column 't': {stripped} s is not a time along a path",
                                _pos(file, idx, col + lead, line))
            values.append(v)
            col += len(raw) + 1
        row = dict(zip(header, values, strict=True))
        quat = [row["q1"], row["q2"], row["q3"], row["q4"]]
        norm = math.sqrt(sum(c * c for c in quat))
        if abs(norm - 1.0) > QUAT_NORM_TOL:
            qcol = line.find(fields[header.index("q1")]) + 1
            raise UserError(
                f"orientation [q1,q2,q3,q4] has norm {norm:.6f}, not 1 (tolerance "
                f"{QUAT_NORM_TOL:g}); give a unit quaternion, scalar first",
                _pos(file, idx, max(qcol, 1), line))
        rows.append([row[c] for c in _REQUIRED] + ([row["t"]] if has_t else []))
        if has_t and len(rows) > 1 and rows[-1][7] <= rows[-2][7]:
            tcol = line.find(fields[header.index("t")]) + 1
            raise UserError("time t must increase from row to row",
                            _pos(file, idx, max(tcol, 1), line))
    if not rows:
        raise UserError("path file has a header but no poses", _pos(file, 1, 1, header_line))
    arr = np.asarray(rows, dtype=np.float64)
    q = arr[:, 3:7] / np.linalg.norm(arr[:, 3:7], axis=1, keepdims=True)
    return TaskPath(p=arr[:, 0:3] / 1000.0, q=q, t=arr[:, 7] if has_t else None,
                    name=Path(file).stem, source=file)


def path_to_csv(path: TaskPath) -> str:
    """The path as CSV text (mm, quaternion scalar first, t in s when present)."""
    buf = io.StringIO()
    cols = list(_REQUIRED) + (["t"] if path.t is not None else [])
    buf.write(",".join(cols) + "\n")
    for i in range(len(path)):
        vals = [f"{1000.0 * c:.4f}" for c in path.p[i]] + [f"{c:.8f}" for c in path.q[i]]
        if path.t is not None:
            vals.append(f"{path.t[i]:.6f}")
        buf.write(",".join(vals) + "\n")
    return buf.getvalue()


def write_path_csv(path: TaskPath, file: str | Path) -> None:
    """Write ``path`` as a CSV file (atomically)."""
    from rapidgen.fileio import atomic_write_text

    atomic_write_text(file, path_to_csv(path))
