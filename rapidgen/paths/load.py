"""Read a painting path from a file: CSV or a RAPID module (by the file's suffix)."""

from __future__ import annotations

from pathlib import Path

from rapidgen.fileio import read_text_file
from rapidgen.paths.csvfile import parse_path_csv
from rapidgen.paths.rapidmodule import path_from_rapid
from rapidgen.paths.taskpath import TaskPath

#: Suffixes read as RAPID modules; anything else is read as CSV.
RAPID_SUFFIXES = (".mod", ".modx", ".prg", ".sys")


def load_path(file: str | Path) -> TaskPath:
    """Read a path from a CSV file or a RAPID module (``.mod``/``.modx``/``.prg``/``.sys``)."""
    fpath = Path(file)
    rapid = fpath.suffix.lower() in RAPID_SUFFIXES
    text = read_text_file(fpath, "path file", latin1_fallback=rapid)
    if rapid:
        return path_from_rapid(text, str(file))
    return parse_path_csv(text, str(file))
