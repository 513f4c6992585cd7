"""The Jinja environment that renders the RAPID templates (``templates/*.mod.j2``).

Templates are named after what they produce; every value they print goes through the filters
of :mod:`rapidgen.rapid.formatting` (``num`` knows RAPID ``num`` is float32).
"""

from __future__ import annotations

from pathlib import Path

import jinja2

from rapidgen.rapid.formatting import check_identifier, format_int, format_num, format_string


def templates_dir() -> Path:
    """The directory of the ``*.mod.j2`` templates: the installed package, else the source tree."""
    try:
        from importlib.resources import files

        root = files("rapidgen.templates")
        path = Path(str(root))
        if (path / "redundancy.mod.j2").is_file():
            return path
    except (ImportError, ModuleNotFoundError, TypeError):
        pass
    # pytest may run against the source tree without the package being installed: the
    # templates/ directory sits next to the rapidgen package.
    return Path(__file__).resolve().parents[2] / "templates"


def make_environment() -> jinja2.Environment:
    """The Jinja environment of the RAPID templates.

    StrictUndefined (a missing value is an error, never an empty string), trim_blocks and
    lstrip_blocks (template control lines leave no blank lines or indentation behind),
    keep_trailing_newline, no autoescaping (RAPID is not HTML). Values reach the templates
    already formatted by :mod:`rapidgen.rapid.formatting`; the filters ``num``, ``int``, ``str`` and
    ``ident`` give templates the same formatting for anything they print themselves.
    """
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir())),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["num"] = format_num
    env.filters["int"] = format_int
    env.filters["str"] = format_string
    env.filters["ident"] = check_identifier
    return env
