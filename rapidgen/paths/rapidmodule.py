"""A painting path read from an existing RAPID module: its robtargets, in order of use.

The module is parsed with the interpreter's parser (``rapidinterp``). The robtargets are the
``ToPoint`` (and ``CirPoint``) arguments of the ``MoveL``/``MoveJ``/``MoveC`` instructions met
when reading the program from its entry routine (``main`` when there is one, else every routine
in order), following calls into the module's own procedures; a routine's body is read once, in
statement order, loops included once. A module without any motion instruction (a data module)
gives its robtargets in declaration order.

Accepted arguments: a robtarget name declared in the module, an inline aggregate, and
``Offs(p, dx, dy, dz)``. Values are evaluated statically: numbers, signs, ``+ - * /`` and names of
``num`` constants of the module. Targets given with ``\\WObj:=name`` are moved into the robot
base frame with that wobjdata (declared in the module); ``wobj0`` is the base frame.

Units: robtargets in mm (RAPID); the returned :class:`~rapidgen.paths.TaskPath` in m.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from rapidgen.errors import SourcePos, UserError
from rapidgen.paths.taskpath import QUAT_NORM_TOL, TaskPath

_MOVES = {"MOVEL": ("ToPoint",), "MOVEJ": ("ToPoint",), "MOVEC": ("CirPoint", "ToPoint")}


@dataclass
class _Target:
    name: str
    trans: np.ndarray  # mm
    rot: np.ndarray  # scalar first
    wobj: str | None
    where: SourcePos


def _sp(pos: object) -> SourcePos:
    line_text = pos.source_line() if hasattr(pos, "source_line") else None
    return SourcePos(getattr(pos, "file", None), getattr(pos, "line", None),
                     getattr(pos, "column", None), line_text)


class _Reader:
    """Static evaluation of the module's data."""

    def __init__(self, modules: list[Any], file: str) -> None:
        self.file = file
        self.decls: dict[str, object] = {}
        self.routines: dict[str, object] = {}
        self.order: list[object] = []
        for mod in modules:
            for d in mod.data:
                self.decls[d.name.upper()] = d
                self.order.append(d)
            for r in mod.routines:
                self.routines[r.name.upper()] = r
        for r in self.routines.values():
            for d in getattr(r, "decls", []):
                self.decls.setdefault(d.name.upper(), d)

    def fail(self, node: object, msg: str) -> UserError:
        return UserError(msg, _sp(getattr(node, "pos", None)))

    # -- values ---------------------------------------------------------------------------
    def value(self, e: object, depth: int = 0) -> object:
        from rapidinterp import nodes as n

        if depth > 50:
            raise self.fail(e, "constant definitions refer to each other in a circle")
        if isinstance(e, n.NumLit):
            return float(e.value)
        if isinstance(e, n.BoolLit | n.StrLit):
            return e.value
        if isinstance(e, n.UnOp) and e.op in ("-", "+"):
            v = self.value(e.operand, depth + 1)
            if not isinstance(v, float):
                raise self.fail(e, "a sign applies to a number here")
            return -v if e.op == "-" else v
        if isinstance(e, n.BinOp) and e.op in ("+", "-", "*", "/"):
            a, b = self.value(e.left, depth + 1), self.value(e.right, depth + 1)
            if not (isinstance(a, float) and isinstance(b, float)):
                raise self.fail(e, "only numbers can be combined in a robtarget here")
            if e.op == "/" and b == 0.0:
                raise self.fail(e, "division by zero")
            return {"+": a + b, "-": a - b, "*": a * b, "/": a / b if b else 0.0}[e.op]
        if isinstance(e, n.Aggregate):
            return [self.value(x, depth + 1) for x in e.items]
        if isinstance(e, n.NameRef):
            d = self.decls.get(e.name.upper())
            if d is None or getattr(d, "init", None) is None:
                raise self.fail(e, f"'{e.name}' is not a value declared in this module, so the "
                                   "path cannot be read from it")
            return self.value(d.init, depth + 1)  # type: ignore[attr-defined]
        raise self.fail(e, "this robtarget is not a constant rapidgen can read as a path "
                           "(give a declared robtarget, an aggregate or Offs(...))")

    def robtarget(self, e: object, name: str) -> tuple[np.ndarray, np.ndarray]:
        from rapidinterp import nodes as n

        if isinstance(e, n.FuncCall) and e.name.upper() == "OFFS":
            vals = [a.value for a in e.args]
            if len(vals) != 4 or any(a.name is not None for a in e.args):
                raise self.fail(e, "Offs takes (point, x offset, y offset, z offset)")
            trans, rot = self.robtarget(vals[0], name)
            offs = [self.value(v) for v in vals[1:]]
            if not all(isinstance(x, float) for x in offs):
                raise self.fail(e, "Offs offsets must be numbers")
            return trans + np.array(offs, dtype=float), rot
        if isinstance(e, n.NameRef):
            d = self.decls.get(e.name.upper())
            if d is not None and getattr(d, "init", None) is not None:
                # Report problems of a declared target at its declaration, not at its use.
                return self.robtarget(d.init, name)  # type: ignore[attr-defined]
        v = self.value(e)
        ok = (isinstance(v, list) and len(v) == 4 and isinstance(v[0], list) and len(v[0]) == 3
              and isinstance(v[1], list) and len(v[1]) == 4)
        if not ok:
            raise self.fail(e, f"'{name}' is not a robtarget [[x,y,z],[q1,q2,q3,q4],conf,extax]")
        trans = np.array(v[0], dtype=float)  # type: ignore[index]
        rot = np.array(v[1], dtype=float)  # type: ignore[index]
        norm = float(np.linalg.norm(rot))
        if abs(norm - 1.0) > QUAT_NORM_TOL:
            raise self.fail(e, f"robtarget '{name}' has an orient of norm {norm:.6f}, not 1")
        return trans, rot / norm

    def wobj_frame(self, name: str, node: object) -> np.ndarray:
        """The wobjdata's uframe * oframe (4x4, mm) for a name declared in the module."""
        from rapidgen.robot.rotations import matrix_from_quaternion

        if name.upper() == "WOBJ0":
            return np.eye(4)
        d = self.decls.get(name.upper())
        if d is None:
            raise self.fail(node, f"work object '{name}' is not declared in this module, so "
                                  "its targets cannot be placed in the robot base frame")
        v = self.value(d.init)  # type: ignore[attr-defined]
        try:
            frames = []
            for fr in (v[3], v[4]):  # type: ignore[index]
                T = np.eye(4)
                T[:3, :3] = matrix_from_quaternion(np.array(fr[1], dtype=float))
                T[:3, 3] = np.array(fr[0], dtype=float)
                frames.append(T)
        except (TypeError, IndexError, ValueError):
            raise self.fail(d, f"'{name}' is not a wobjdata") from None
        return frames[0] @ frames[1]


def _walk(reader: _Reader, body: list[Any], out: list[_Target], seen: set[str]) -> None:
    from rapidinterp import nodes as n

    for st in body:
        if isinstance(st, n.ProcCall):
            key = st.name.upper()
            if key in _MOVES:
                positional = [a for a in st.args if a.name is None]
                wobj = next((a for a in st.args if a.name and a.name.upper() == "WOBJ"), None)
                wname = None
                if wobj is not None and isinstance(wobj.value, n.NameRef):
                    wname = wobj.value.name
                for k in range(len(_MOVES[key])):
                    if k >= len(positional) or positional[k].value is None:
                        raise reader.fail(st, f"{st.name} without a target")
                    arg = positional[k].value
                    assert arg is not None
                    label = arg.name if isinstance(arg, n.NameRef) else f"{st.name} target"
                    trans, rot = reader.robtarget(arg, label)
                    out.append(_Target(label, trans, rot, wname, _sp(arg.pos)))
            elif key in reader.routines and key not in seen:
                r = reader.routines[key]
                _walk(reader, r.body, out, seen | {key})  # type: ignore[attr-defined]
        elif isinstance(st, n.If):
            for _, blk in st.branches:
                _walk(reader, blk, out, seen)
            if st.orelse:
                _walk(reader, st.orelse, out, seen)
        elif isinstance(st, n.For | n.While):
            _walk(reader, st.body, out, seen)
        elif isinstance(st, n.Test):
            for _, blk in st.cases:
                _walk(reader, blk, out, seen)
            if st.default:
                _walk(reader, st.default, out, seen)


def path_from_rapid(text: str, file: str = "<module>", entry: str = "main") -> TaskPath:
    """The path of a RAPID module (see the module docstring); raises UserError with positions."""
    from rapidinterp.errors import RapidError
    from rapidinterp.parser import parse

    from rapidgen.robot.rotations import matrix_from_quaternion, quaternion_from_matrix

    try:
        modules = parse(text, file)
    except RapidError as exc:
        pos = exc.pos
        raise UserError(exc.message, SourcePos(pos.file, pos.line, pos.column, pos.source_line())
                        if pos else None) from None
    reader = _Reader(modules, file)
    targets: list[_Target] = []
    if entry.upper() in reader.routines:
        _walk(reader, reader.routines[entry.upper()].body, targets, {entry.upper()})  # type: ignore[attr-defined]
    else:
        for key, r in reader.routines.items():
            _walk(reader, r.body, targets, {key})  # type: ignore[attr-defined]
    if not targets:
        for d in reader.order:
            if getattr(d, "type_name", "").upper() == "ROBTARGET" and d.init is not None:  # type: ignore[attr-defined]
                trans, rot = reader.robtarget(d.init, d.name)  # type: ignore[attr-defined]
                targets.append(_Target(d.name, trans, rot, None, _sp(d.pos)))  # type: ignore[attr-defined]
    if not targets:
        raise UserError(f"{file}: no robtargets found: the module has no MoveL/MoveJ/MoveC and "
                        "declares no robtarget")
    p = np.empty((len(targets), 3))
    q = np.empty((len(targets), 4))
    frames: dict[str, np.ndarray] = {}
    for i, tg in enumerate(targets):
        T = np.eye(4)
        T[:3, :3] = matrix_from_quaternion(tg.rot)
        T[:3, 3] = tg.trans
        if tg.wobj is not None:
            key = tg.wobj.upper()
            if key not in frames:
                frames[key] = reader.wobj_frame(tg.wobj, None)
            T = frames[key] @ T
        p[i] = T[:3, 3] / 1000.0
        q[i] = quaternion_from_matrix(T[:3, :3])
    from pathlib import Path

    return TaskPath(p=p, q=q, t=None, name=Path(file).stem, source=file,
                    target_names=[t.name for t in targets])
