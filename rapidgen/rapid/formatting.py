"""How rapidgen writes numbers and names into RAPID source.

Every number that goes into generated RAPID passes through :func:`format_num`, and every name
through :func:`check_identifier` (names rapidgen chose) or :func:`sanitise_identifier` (names
derived from user input, such as a path file's stem). Nothing else in the code generator
formats a float or invents an identifier.

Numbers. RAPID ``num`` is an IEEE single-precision float (DESIGN.md, Conventions). A literal
is therefore written as the *shortest* decimal string that reads back to exactly the same
float32 as the value rounded to float32: nothing is lost by printing (the controller could not
hold more digits) and nothing is printed that the controller would throw away. NaN and
infinities have no RAPID literal and are refused, as are finite values beyond the float32 range
(they would become infinite on the controller). The output never depends on the locale
(numpy's formatting is locale-independent; the decimal separator is always ``.``). Unused
external axes are written ``9E+09``, the way RobotStudio writes them.

Identifiers. RAPID identifiers (Technical reference manual - RAPID kernel, "Identifiers"):
at most 32 characters, a letter first, then letters, digits or underscores; not a reserved word
(``rapidinterp.reserved.RESERVED_WORDS``); case-insensitive.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable

import numpy as np
from rapidinterp.reserved import RESERVED_WORDS

from rapidgen.errors import UserError

#: RobotStudio's value for an external axis that is not used.
UNUSED_EXTAX = "9E+09"

#: Longest RAPID identifier, in characters (RAPID kernel manual, "Identifiers").
MAX_IDENTIFIER_LENGTH = 32

_FLOAT32_MAX = float(np.finfo(np.float32).max)
_IDENT_RE = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")

# Positional notation between these magnitudes, scientific (``1.5E-05``) outside: the way
# RobotStudio prints quaternion components such as 8.62312E-05, and short either way.
_POSITIONAL_MIN = 1e-4
_POSITIONAL_MAX = 1e7


def _context(what: str | None) -> str:
    return f" ({what})" if what else ""


def to_float32(value: float, what: str | None = None) -> np.float32:
    """``value`` rounded to IEEE single precision, refusing NaN, infinity and overflow.

    ``what`` names the quantity in the error message (e.g. ``"term 3 coefficient"``).
    """
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise UserError(f"not a number{_context(what)}: {value!r}") from None
    if math.isnan(x):
        raise UserError(f"NaN cannot be written as a RAPID num{_context(what)}")
    if math.isinf(x):
        raise UserError(f"infinity cannot be written as a RAPID num{_context(what)}")
    if abs(x) > _FLOAT32_MAX:
        raise UserError(f"{x!r} is beyond the range of a RAPID num (IEEE single precision, "
                        f"|x| <= {_FLOAT32_MAX:.6g}){_context(what)}")
    with np.errstate(over="ignore"):
        f = np.float32(x)
    if not np.isfinite(f):  # rounds up to infinity right at the edge of the range
        raise UserError(f"{x!r} is beyond the range of a RAPID num{_context(what)}")
    return f


def format_num(value: float, what: str | None = None) -> str:
    """The RAPID literal of ``value`` as a float32 ``num``: shortest exact round trip.

    ``float(np.float32(format_num(v))) == float(np.float32(v))`` for every finite ``v`` in the
    float32 range. Integers print without a decimal point (``100``), small and large magnitudes
    in scientific notation with an upper-case ``E`` (``8.62312E-05``, ``9E+09``), negative zero
    as ``0``. Raises :class:`UserError` for NaN, infinities and values beyond float32.
    """
    f = to_float32(value, what)
    if f == 0:
        return "0"
    mag = abs(float(f))
    if _POSITIONAL_MIN <= mag < _POSITIONAL_MAX:
        text = np.format_float_positional(f, unique=True, trim="-")
    else:
        text = np.format_float_scientific(f, unique=True, trim="-", exp_digits=2).upper()
    # numpy's unique float32 repr is the shortest string that round-trips; check it anyway,
    # since a silently wrong literal is the worst thing this module could produce.
    if np.float32(float(text)) != f:  # pragma: no cover - numpy guarantees it
        raise AssertionError(f"float32 literal {text} does not round-trip {f!r}")
    return text


def format_int(value: int | float | np.integer, what: str | None = None) -> str:
    """An integer-valued ``num`` (confdata, array sizes, error numbers) as a RAPID literal.

    Refuses non-integers and integers beyond 8388608 = 2^23 in magnitude, the largest up to
    which a float32 ``num`` holds every integer exactly.
    """
    x = float(value)
    if not math.isfinite(x) or x != int(x):
        raise UserError(f"expected an integer{_context(what)}, got {value!r}")
    n = int(x)
    if abs(n) > 8388608:
        raise UserError(f"integer {n} is beyond the exact integer range of a RAPID num "
                        f"(|n| <= 8388608){_context(what)}")
    return str(n)


def format_bool(value: bool) -> str:
    """``TRUE`` or ``FALSE``."""
    return "TRUE" if value else "FALSE"


def format_string(value: str, what: str | None = None) -> str:
    """A RAPID string literal: at most 80 characters, ``"`` doubled, ``\\`` doubled.

    Only printable ASCII is accepted, so that the module is the same in every code page the
    controller may use; anything else is refused with the offending character named.
    """
    if len(value) > 80:
        raise UserError(f"a RAPID string holds at most 80 characters, got {len(value)}"
                        f"{_context(what)}: {value[:40]!r}...")
    for ch in value:
        if not (32 <= ord(ch) < 127):
            raise UserError(f"character {ch!r} cannot be written in a RAPID string"
                            f"{_context(what)}; use printable ASCII")
    return '"' + value.replace("\\", "\\\\").replace('"', '""') + '"'


def format_nums(values: Iterable[float], what: str | None = None) -> str:
    """Comma-separated literals (no spaces), as inside a RAPID aggregate."""
    return ",".join(format_num(v, f"{what} [{i}]" if what else None)
                    for i, v in enumerate(values))


def identifier_problem(name: str) -> str | None:
    """Why ``name`` is not a valid RAPID identifier, or ``None`` when it is."""
    if not name:
        return "it is empty"
    if len(name) > MAX_IDENTIFIER_LENGTH:
        return f"it has {len(name)} characters, RAPID allows at most {MAX_IDENTIFIER_LENGTH}"
    if not name[0].isascii() or not name[0].isalpha():
        return "it must start with a letter (A-Z, a-z)"
    bad = next((c for c in name if not (c.isascii() and (c.isalnum() or c == "_"))), None)
    if bad is not None:
        return f"character {bad!r} is not allowed (letters, digits and _ only)"
    if not _IDENT_RE.match(name):  # pragma: no cover - the checks above cover every case
        return "it is not of the form letter {letter | digit | _}"
    if name.upper() in RESERVED_WORDS:
        return f"{name.upper()} is a RAPID reserved word"
    return None


def check_identifier(name: str, what: str = "name") -> str:
    """Return ``name`` if it is a valid RAPID identifier, else raise :class:`UserError`.

    ``what`` says what the name is for (``"module name"``), so the message is specific.
    """
    problem = identifier_problem(name)
    if problem is not None:
        raise UserError(f"{what} {name!r} is not a valid RAPID identifier: {problem}")
    return name


def sanitise_identifier(raw: str, what: str = "name", max_length: int = MAX_IDENTIFIER_LENGTH
                        ) -> str:
    """A valid RAPID identifier made from a user-supplied string such as a file stem.

    Runs of characters other than ASCII letters and digits become one ``_``; leading and
    trailing ``_`` are dropped; a name that does not start with a letter gets the prefix
    ``P``; the result is cut to ``max_length`` characters; a reserved word gets the suffix
    ``_``. A string with no letter or digit at all is refused (there is nothing to keep).
    """
    if max_length < 2 or max_length > MAX_IDENTIFIER_LENGTH:
        raise ValueError(f"max_length must be in 2..{MAX_IDENTIFIER_LENGTH}")
    body = re.sub(r"[^A-Za-z0-9]+", "_", raw).strip("_")
    if not body:
        raise UserError(f"{what} {raw!r} has no letters or digits to make a RAPID identifier "
                        f"from; give a name explicitly")
    if not body[0].isalpha():
        body = "P" + body
    body = body[:max_length].rstrip("_")
    if body.upper() in RESERVED_WORDS:
        body = (body + "_")[:max_length]
        if body.upper() in RESERVED_WORDS:  # pragma: no cover - no reserved word ends in _
            raise UserError(f"{what} {raw!r} is a RAPID reserved word; give another name")
    return check_identifier(body, what)


def check_unique(names: Iterable[str], what: str = "generated names") -> None:
    """Refuse two names that RAPID, being case-insensitive, would take for the same one."""
    seen: dict[str, str] = {}
    for n in names:
        key = n.upper()
        if key in seen:
            raise UserError(f"{what}: {seen[key]!r} and {n!r} are the same RAPID name "
                            f"(RAPID ignores case); choose different names")
        seen[key] = n
