"""The static rules the compiler applies while it turns the AST into closures.

They are kept here, apart from the compiler, so that :mod:`rapidinterp.checker` (what
``rapidgen check`` runs) documents and names them, and so that the compiler's modules share
them without importing the checker. Each violation is a
:class:`~rapidinterp.errors.RapidSemanticError` with a position.
"""

from __future__ import annotations

from . import rtypes as T  # noqa: N812
from .errors import Pos, RapidSemanticError


def type_mismatch(what: str, expected: T.AnyType, got: T.AnyType, pos: Pos) -> RapidSemanticError:
    """The error for a value of type ``got`` where ``expected`` is required."""
    return RapidSemanticError(
        f"type mismatch: {what} expects {T.type_name(expected)}, got {T.type_name(got)}", pos
    )


def require_assignable(what: str, target: T.AnyType, value: T.AnyType, pos: Pos) -> None:
    """Raise a type mismatch unless ``value`` may be stored into ``target``."""
    if not T.assignable(target, value):
        raise type_mismatch(what, target, value, pos)


def require_bool(what: str, t: T.AnyType, pos: Pos) -> None:
    """Conditions of IF/WHILE and operands of AND/OR/XOR/NOT are bool."""
    if not (isinstance(t, T.RType) and t.kind == "bool"):
        raise type_mismatch(what, T.BOOL, t, pos)


def require_numeric(what: str, t: T.AnyType, pos: Pos) -> None:
    """Operands of arithmetic, indices and FOR bounds are num or dnum."""
    if not (isinstance(t, T.RType) and t.is_numeric):
        raise type_mismatch(what, T.NUM, t, pos)
