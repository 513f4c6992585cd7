"""Read a painting path from a file: CSV or a RAPID module (by the file's suffix)."""

from __future__ import annotations

from pathlib import Path

from rapidgen.errors import SourcePos, UserError
from rapidgen.paths.csvfile import parse_path_csv
from rapidgen.paths.rapidmodule import path_from_rapid
from rapidgen.paths.taskpath import TaskPath

#: Suffixes read as RAPID modules; anything else is read as CSV.
RAPID_SUFFIXES = (".mod", ".modx", ".prg", ".sys")


def load_path(file: str | Path) -> TaskPath:
    """Read a path from a CSV file or a RAPID module (``.mod``/``.modx``/``.prg``/``.sys``)."""
    fpath = Path(file)
    try:
        text = fpath.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise UserError("no such path file", SourcePos(str(file))) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"cannot read path file: {exc}", SourcePos(str(file))) from None
    if fpath.suffix.lower() in RAPID_SUFFIXES:
        return path_from_rapid(text, str(file))
    return parse_path_csv(text, str(file))
