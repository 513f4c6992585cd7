"""Static checks that the compiler runs before anything executes.

The compiler (:mod:`rapidinterp.program`) resolves every name and type while it turns the
AST into closures, so "checking" a program is compiling it. The rule helpers live in
:mod:`rapidinterp.rules` (re-exported here); this module lists the rules and holds the entry
point :func:`check_sources` that loads modules without running anything.

Rules (each violation is a :class:`~rapidinterp.errors.RapidSemanticError` with a position):

* every data, routine, type, record component and label name must be known;
* no two declarations of one name in one scope (PERS of the same name and type are shared);
* assignments and arguments must have compatible types (num and dnum convert);
* CONST data, FOR loop variables and ERRNO cannot be assigned or passed to VAR/INOUT;
* VAR/INOUT/PERS parameters need data (not an expression) as the argument;
* a call must give every required argument, no unknown optional argument, at most one of a
  group of alternatives, and no more positional arguments than the routine has;
* RETURN must carry a value in a FUNC and none in a PROC; RETRY/TRYNEXT only in ERROR
  handlers; conditions must be bool; DIV/MOD/indices need numeric operands.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from .errors import RapidError
from .parser import parse
from .program import Program
from .rules import require_assignable, require_bool, require_numeric, type_mismatch
from .signals import SignalSpec

__all__ = ["check_sources", "require_assignable", "require_bool", "require_numeric",
           "type_mismatch"]


def check_sources(sources: Mapping[str, str], syntax_only: bool = False,
                  signals: Sequence[SignalSpec] | None = None) -> list[RapidError]:
    """Parse (and unless ``syntax_only``, compile and check) the given files, without running.

    ``sources`` maps file names to text. ``signals``: the I/O configuration's signals
    (:func:`rapidinterp.signals.parse_signals`); without it an undeclared name where a signal
    is expected is taken as one (see :class:`~rapidinterp.program.Program`). Returns the
    problems found, in source order, empty when clean: every file's syntax error, or (when
    all files parse) the declaration error that stops the check, or the first error of each
    routine."""
    modules = []
    errors: list[RapidError] = []
    for name, text in sources.items():
        try:
            modules.extend(parse(text, name))
        except RapidError as exc:
            errors.append(exc)
    if errors or syntax_only:
        return errors
    try:
        program = Program(modules, all_errors=True, signals=signals)
    except RapidError as exc:
        return [exc]
    return sorted(program.errors, key=_order)


def _order(e: RapidError) -> tuple[str, int, int]:
    p = e.pos
    return (p.file, p.line, p.column) if p is not None else ("", 0, 0)
