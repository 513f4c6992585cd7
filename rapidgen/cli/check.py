"""``rapidgen check FILE.mod [MORE.mod ...] [--syntax]``: a RAPID linter.

Parses the modules and, unless ``--syntax``, checks them together the way loading them into a
task would: every name known, types compatible, argument lists complete, no assignment to a
CONST. Nothing runs. Exit 0 and no output when clean; otherwise each problem is printed as
``FILE:LINE:COL: error: ...`` with the source line and a caret, and the exit code is 1: every
file's first syntax error, or else the first error of each routine (a declaration error stops
the check). ``--syntax`` only parses (for modules that lean on others not given).
"""

from __future__ import annotations

import argparse
import sys

from rapidinterp.checker import check_sources

from rapidgen.errors import SourcePos, UserError
from rapidgen.fileio import read_text_file


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``rapidgen check``."""
    parser.add_argument("files", nargs="+", metavar="FILE.mod", help="RAPID modules to check")
    parser.add_argument("--syntax", action="store_true",
                        help="only parse (each file on its own); skip the name and type checks")


def _read(path: str) -> str:
    return read_text_file(path, "RAPID module", latin1_fallback=True)


def run(args: argparse.Namespace) -> int:
    """Check; return 0 when clean, 1 when a problem was reported."""
    sources = {f: _read(f) for f in args.files}
    for f, text in sources.items():
        if not text.strip():
            raise UserError("the RAPID module is empty: no MODULE ... ENDMODULE",
                            SourcePos(f, 1, 1, ""))
    errors = check_sources(sources, syntax_only=args.syntax)
    for exc in errors:
        sys.stderr.write(exc.format() + "\n")
    return 1 if errors else 0
