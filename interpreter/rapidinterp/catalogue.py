"""The catalogue of RobotWare built-ins: types, predefined data and signatures, read from data.

``robotware.txt`` (package data beside this module) is one table of what RobotWare declares:
the types (``signaldo``, ``iodev``, ``triggdata`` ...), predefined data (``ROB_1``,
``EGM_STATE_CONNECTED`` ...), error constants and the signatures of instructions and functions
in the syntax of ABB's reference manual. Reading it at import registers the types in
:data:`rapidinterp.rtypes.BUILTIN_TYPES` and the error names in
:data:`rapidinterp.values.ERROR_NUMBERS`; :mod:`rapidinterp.builtins` takes every signature from
here, with a Python implementation for what the interpreter simulates and a "not simulated" stop
for the rest. A malformed line is a bug of the package and raises at import with its line
number.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from importlib import resources
from typing import Any

from . import rtypes as T  # noqa: N812
from .values import error_number, f32

__all__ = ["CATALOGUE_DATA", "SIGNATURES", "CatParam", "Signature", "load"]


@dataclass(frozen=True)
class CatParam:
    """One parameter: ``group`` ties the optional alternatives ``\\X | \\Y`` together."""

    name: str
    type: T.RType
    mode: str | None
    optional: bool
    group: int | None
    ndims: int


@dataclass(frozen=True)
class Signature:
    """An instruction (``rtype`` None) or function of the catalogue; ``line`` in the table."""

    name: str
    params: tuple[CatParam, ...]
    rtype: T.RType | None
    line: int


#: Built-in signatures by upper-case name.
SIGNATURES: dict[str, Signature] = {}
#: Predefined data of the catalogue: name -> (type, value).
CATALOGUE_DATA: dict[str, tuple[T.RType, Any]] = {}

_PARAM = re.compile(r"^(\\)?(?:(VAR|PERS|INOUT)\s+)?([A-Za-z_]\w*)\s+([A-Za-z_]\w*)(\{\*\})?$")


class CatalogueError(Exception):
    """A malformed line in robotware.txt (a packaging bug, not a user error)."""


def _type(name: str, line: int) -> T.RType:
    if name.lower() == "anytype":
        return T.ANYTYPE
    if name.lower() == "anynum":
        return T.ANYNUM
    t = T.BUILTIN_TYPES.get(name.upper())
    if t is None:
        raise CatalogueError(f"robotware.txt:{line}: unknown type '{name}'")
    return t


def _params(text: str, line: int) -> tuple[CatParam, ...]:
    out: list[CatParam] = []
    text = text.strip()
    if not text:
        return ()
    group = 0
    for part in text.split(","):
        alts = [a.strip() for a in part.split("|")]
        parsed = []
        for a in alts:
            m = _PARAM.match(a)
            if m is None:
                raise CatalogueError(f"robotware.txt:{line}: cannot read parameter '{a}'")
            opt, mode, tname, pname, arr = m.groups()
            parsed.append((bool(opt), mode, _type(tname, line), pname, 1 if arr else 0))
        if len(parsed) == 1:
            opt, mode, t, pname, nd = parsed[0]
            out.append(CatParam(pname, t, mode, opt, None, nd))
        elif all(p[0] for p in parsed):
            group += 1
            for _, mode, t, pname, nd in parsed:
                out.append(CatParam(pname, t, mode, True, group, nd))
        else:
            # Required alternatives (SetGO Signal, Value | Dvalue) are told apart by type on a
            # controller; here they are one parameter of the first name taking either type.
            numeric = all(p[2].is_numeric for p in parsed)
            opt, mode, _, pname, nd = parsed[0]
            out.append(CatParam(pname, T.ANYNUM if numeric else T.ANYTYPE, mode, False, None, nd))
    return tuple(out)


def _value(t: T.RType, text: str, line: int) -> Any:
    if t.kind == "opaque":
        return text  # mecunit names and the like: an identity, nothing to compute with
    try:
        raw = json.loads(text.replace("TRUE", "true").replace("FALSE", "false"))
    except json.JSONDecodeError:
        raise CatalogueError(f"robotware.txt:{line}: cannot read value '{text}'") from None
    return _convert(t, raw, line)


def _convert(t: T.RType, raw: Any, line: int) -> Any:
    if t.kind == "num":
        return f32(float(raw))
    if t.kind == "dnum":
        return float(raw)
    if t.kind in ("bool", "string"):
        return raw
    if t.kind == "record":
        if not isinstance(raw, list) or len(raw) != len(t.fields):
            raise CatalogueError(f"robotware.txt:{line}: {t.name} needs {len(t.fields)} values")
        return [_convert(ft, x, line) for (_, ft), x in zip(t.fields, raw, strict=True)]
    raise CatalogueError(f"robotware.txt:{line}: no literal for type {t.name}")


def load(text: str) -> None:
    """Read the table ``text`` into the registries (types first, in order of the lines)."""
    for lineno, raw in enumerate(text.splitlines(), 1):
        body = raw.split("#", 1)[0].strip()
        if not body:
            continue
        word, _, rest = body.partition(" ")
        rest = rest.strip()
        if word == "TYPE":
            name, kind = rest.split()
            T.BUILTIN_TYPES[name.upper()] = T.RType(name, kind)
        elif word == "ALIAS":
            base, name = rest.split()
            T.BUILTIN_TYPES[name.upper()] = T.make_alias(name, _type(base, lineno))
        elif word == "RECORD":
            name, _, comps = rest.partition(" ")
            fields = []
            for c in comps.split(","):
                tname, fname = c.split()
                fields.append((fname, _type(tname, lineno)))
            T.BUILTIN_TYPES[name.upper()] = T.RType(name, "record", fields)
        elif word == "CONST":
            tname, name, value = rest.split(None, 2)
            t = _type(tname, lineno)
            CATALOGUE_DATA[name] = (t, _value(t, value, lineno))
        elif word == "ERRNUM":
            for name in rest.split():
                error_number(name)
        elif word in ("PROC", "FUNC"):
            rtype = None
            if word == "FUNC":
                tname, _, rest = rest.partition(" ")
                rtype = _type(tname, lineno)
            m = re.match(r"^([A-Za-z_]\w*)\s*\((.*)\)$", rest.strip())
            if m is None:
                raise CatalogueError(f"robotware.txt:{lineno}: cannot read '{raw.strip()}'")
            name = m.group(1)
            SIGNATURES[name.upper()] = Signature(name, _params(m.group(2), lineno), rtype, lineno)
        else:
            raise CatalogueError(f"robotware.txt:{lineno}: unknown line kind '{word}'")


load(resources.files(__package__).joinpath("robotware.txt").read_text(encoding="utf-8"))
