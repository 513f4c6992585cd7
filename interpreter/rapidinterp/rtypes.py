"""RAPID data types: atomic types, records (built-in and user ``RECORD``), aliases, arrays.

At run time a value is a plain Python object, chosen for speed:

=========== ===============================================================
num         ``float`` holding an IEEE single-precision value (see values.f32)
dnum        ``float`` (double)
bool        ``bool``
string      ``str`` (at most 80 characters)
record      ``list`` of component values, in declaration order
array       ``list`` (nested lists for 2 and 3 dimensions), index i at [i-1]
=========== ===============================================================

Built-in records and their components follow ABB's "Technical reference manual - RAPID
Instructions, Functions and Data types" (data types pos, orient, pose, confdata, extjoint,
robjoint, robtarget, jointtarget, speeddata, zonedata, loaddata, tooldata, wobjdata).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


class RType:
    """A RAPID data type. ``kind`` is ``num``, ``dnum``, ``bool``, ``string``, ``record``,
    ``switch``, or one of the RobotWare object kinds of :mod:`rapidinterp.catalogue`:
    ``signal`` (the value is the signal's name), ``clock`` (``[seconds, start or None]``) and
    ``opaque`` (a Python object owned by the built-ins, None until set). Aliases share
    ``kind`` and ``fields`` with their base, and ``base`` points to the underlying type so that
    compatibility compares bases."""

    __slots__ = ("base", "copy", "field_index", "fields", "kind", "name", "upper")

    def __init__(self, name: str, kind: str,
                 fields: list[tuple[str, RType]] | None = None) -> None:
        self.name = name
        self.upper = name.upper()
        self.kind = kind
        self.fields: list[tuple[str, RType]] = fields or []
        self.field_index = {f.upper(): i for i, (f, _) in enumerate(self.fields)}
        self.base: RType = self
        self.copy: Callable[[Any], Any] | None = None
        if kind == "record":
            self.copy = _record_copier(self)
        elif kind == "clock":
            self.copy = list.copy

    @property
    def is_record(self) -> bool:
        """True for record types (values are lists)."""
        return self.kind == "record"

    @property
    def is_numeric(self) -> bool:
        """True for num and dnum (and their aliases)."""
        return self.kind in ("num", "dnum")

    def __repr__(self) -> str:
        return f"RType({self.name})"


def make_alias(name: str, base: RType) -> RType:
    """``ALIAS base name``: a new name for ``base`` (compatible with it)."""
    t = RType.__new__(RType)
    t.name = name
    t.upper = name.upper()
    t.kind = base.kind
    t.fields = base.fields
    t.field_index = base.field_index
    t.base = base.base
    t.copy = base.copy
    return t


def _record_copier(t: RType) -> Callable[[Any], Any]:
    subs = [ft.copy for _, ft in t.fields]
    if all(s is None for s in subs):
        return list.copy

    def copy(v: list[Any]) -> list[Any]:
        return [c(x) if c is not None else x for c, x in zip(subs, v, strict=True)]

    return copy


class ArrayType:
    """An array of ``elem`` with ``dims`` (sizes, or None for ``{*}`` parameters)."""

    __slots__ = ("copy", "dims", "elem", "ndims")

    def __init__(self, elem: RType, dims: tuple[int | None, ...]) -> None:
        self.elem = elem
        self.dims = dims
        self.ndims = len(dims)
        self.copy = _array_copier(elem, self.ndims)

    @property
    def name(self) -> str:
        """``num{3}``-style name for messages."""
        inner = ",".join("*" if d is None else str(d) for d in self.dims)
        return f"{self.elem.name}{{{inner}}}"

    def __repr__(self) -> str:
        return f"ArrayType({self.name})"


def _array_copier(elem: RType, ndims: int) -> Callable[[Any], Any]:
    ec = elem.copy
    if ndims == 1:
        if ec is None:
            return list.copy
        return lambda v: [ec(x) for x in v]
    inner = _array_copier(elem, ndims - 1)
    return lambda v: [inner(x) for x in v]


AnyType = RType | ArrayType

NUM = RType("num", "num")
DNUM = RType("dnum", "dnum")
BOOL = RType("bool", "bool")
STRING = RType("string", "string")
SWITCH = RType("switch", "switch")

POS = RType("pos", "record", [("x", NUM), ("y", NUM), ("z", NUM)])
ORIENT = RType("orient", "record", [("q1", NUM), ("q2", NUM), ("q3", NUM), ("q4", NUM)])
POSE = RType("pose", "record", [("trans", POS), ("rot", ORIENT)])
CONFDATA = RType("confdata", "record", [("cf1", NUM), ("cf4", NUM), ("cf6", NUM), ("cfx", NUM)])
EXTJOINT = RType("extjoint", "record", [(f"eax_{c}", NUM) for c in "abcdef"])
ROBJOINT = RType("robjoint", "record", [(f"rax_{i}", NUM) for i in range(1, 7)])
ROBTARGET = RType("robtarget", "record",
                  [("trans", POS), ("rot", ORIENT), ("robconf", CONFDATA), ("extax", EXTJOINT)])
JOINTTARGET = RType("jointtarget", "record", [("robax", ROBJOINT), ("extax", EXTJOINT)])
SPEEDDATA = RType("speeddata", "record",
                  [("v_tcp", NUM), ("v_ori", NUM), ("v_leax", NUM), ("v_reax", NUM)])
ZONEDATA = RType("zonedata", "record",
                 [("finep", BOOL), ("pzone_tcp", NUM), ("pzone_ori", NUM), ("pzone_eax", NUM),
                  ("zone_ori", NUM), ("zone_leax", NUM), ("zone_reax", NUM)])
LOADDATA = RType("loaddata", "record",
                 [("mass", NUM), ("cog", POS), ("aom", ORIENT), ("ix", NUM), ("iy", NUM),
                  ("iz", NUM)])
TOOLDATA = RType("tooldata", "record", [("robhold", BOOL), ("tframe", POSE), ("tload", LOADDATA)])
WOBJDATA = RType("wobjdata", "record",
                 [("robhold", BOOL), ("ufprog", BOOL), ("ufmec", STRING), ("uframe", POSE),
                  ("oframe", POSE)])
# Marker types of built-in parameters that take num or dnum (Abs, Incr ...) and any data
# (ValToStr, StrToVal ...); never the type of data.
ANYNUM = RType("num", "anynum")
ANYTYPE = RType("anytype", "anytype")

ERRNUM = make_alias("errnum", NUM)
INTNUM = make_alias("intnum", NUM)

BUILTIN_TYPES: dict[str, RType] = {
    t.upper: t
    for t in (NUM, DNUM, BOOL, STRING, SWITCH, POS, ORIENT, POSE, CONFDATA, EXTJOINT,
              ROBJOINT, ROBTARGET, JOINTTARGET, SPEEDDATA, ZONEDATA, LOADDATA, TOOLDATA,
              WOBJDATA, ERRNUM, INTNUM)
}


def default_value(t: AnyType) -> Any:
    """The value RAPID gives data without an initial value: 0, FALSE, "" componentwise."""
    if isinstance(t, ArrayType):
        return _default_array(t.elem, list(t.dims))
    k = t.kind
    if k in ("num", "dnum"):
        return 0.0
    if k == "bool":
        return False
    if k == "string":
        return ""
    if k == "record":
        return [default_value(ft) for _, ft in t.fields]
    if k == "clock":
        # [accumulated seconds, start time while running or None]
        return [0.0, None]
    return None


def _default_array(elem: RType, dims: list[int | None]) -> list[Any]:
    n = dims[0] or 0
    if len(dims) == 1:
        return [default_value(elem) for _ in range(n)]
    return [_default_array(elem, dims[1:]) for _ in range(n)]


def same_type(a: AnyType, b: AnyType) -> bool:
    """Exact compatibility (aliases resolved; arrays need equal element type and rank)."""
    if isinstance(a, ArrayType) or isinstance(b, ArrayType):
        if not (isinstance(a, ArrayType) and isinstance(b, ArrayType)):
            return False
        if a.ndims != b.ndims or a.elem.base is not b.elem.base:
            return False
        return all(x is None or y is None or x == y
                   for x, y in zip(a.dims, b.dims, strict=True))
    return a.base is b.base


def assignable(target: AnyType, value: AnyType) -> bool:
    """May a value of type ``value`` be stored in data of type ``target``? num and dnum
    convert into each other (RAPID converts implicitly between them)."""
    if same_type(target, value):
        return True
    if isinstance(target, RType) and isinstance(value, RType):
        return target.is_numeric and value.is_numeric
    return False


def type_name(t: AnyType | None) -> str:
    """The type's name for messages."""
    if t is None:
        return "no value"
    return t.name
