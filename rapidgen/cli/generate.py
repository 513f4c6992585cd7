"""``rapidgen generate``: the RAPID modules for a fitted model (and a painting program).

    rapidgen generate model.json [--path FILE | --car-door] [--baked] [--speed v500]
                      [--zone z10] [--name NAME] -o DIR

writes ``DIR/Redundancy.mod`` (the fitted p(s), the ZYZ routines and ``RedTarget``) and, with a
path, the painting program ``DIR/<NAME>.mod`` (plus ``<NAME>_1.mod``, ... for a path longer
than ``--max-targets`` targets). Every file is named after the module it holds. All files are
written atomically together: on any error nothing is written. See :mod:`rapidgen.rapid.codegen` for
what the modules contain and why.
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path
from typing import Any

from rapidgen.cli.fit import add_painting_arguments
from rapidgen.cli.robotarg import add_robot_argument, robot_option
from rapidgen.errors import SourcePos, UserError
from rapidgen.fileio import atomic_write_files, check_output_dir
from rapidgen.fit.modelfile import load_model, model_robot
from rapidgen.paths.cardoor import car_door_path
from rapidgen.paths.load import RAPID_SUFFIXES, load_path
from rapidgen.paths.taskpath import TaskPath
from rapidgen.rapid import codegen
from rapidgen.rapid.formatting import sanitise_identifier


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``rapidgen generate``."""
    parser.add_argument("model", metavar="MODEL.json", help="model file written by rapidgen fit")
    src = parser.add_mutually_exclusive_group()
    src.add_argument("--path", metavar="FILE",
                     help="painting path: CSV x,y,z,q1..q4[,t] (mm, base frame) or a RAPID "
                          "module with robtargets; writes a painting program for it")
    src.add_argument("--car-door", action="store_true",
                     help="write the painting program for the built-in car-door S path")
    parser.add_argument("--online-only", action="store_true",
                        help="use the model's p(s) at every target and refuse a target no "
                             "segment serves within the axis margin (default: such targets, "
                             "and those where p(s) is worse than 98 %% of the path-level "
                             "reference or than a baseline, or makes a corner the "
                             "controller slows down for, hold the reference's pose)")
    parser.add_argument("--baked", action="store_true",
                        help="compute every target's orientation offline: the path-level "
                             "reference (the best smooth phi for this path, what the fit "
                             "approximates); the program calls no function per target")
    parser.add_argument("--speed", default=None, metavar="SPEEDDATA",
                        help="speed of the painting moves: a predefined speeddata, a TCP "
                             "speed in mm/s such as 257, a literal [200,500,5000,1000] or the "
                             "path module's own speeddata (default: the module's painting "
                             "speed, else v500)")
    parser.add_argument("--zone", default=None, metavar="ZONEDATA",
                        help="zonedata between targets: predefined or the path module's own "
                             "(default: the module's, else z10; the last target is fine)")
    add_painting_arguments(parser)
    parser.add_argument("--margin", type=float, default=None, metavar="DEG",
                        help="axis margin the program's targets keep from the range ends "
                             "(default: the one the model was fitted with, 0.5 deg for "
                             "models written before it was stored)")
    parser.add_argument("--name", metavar="NAME",
                        help="program module name (default: made from the path file's name)")
    parser.add_argument("--module-name", default="Redundancy", metavar="NAME",
                        help="name of the redundancy module (default Redundancy)")
    parser.add_argument("--errno", type=int, default=codegen.DEFAULT_ERRNO, metavar="N",
                        help="user error numbers raised by RedTarget: N outside the fitted "
                             "domain, N+1 for an unsuitable tool "
                             f"(default {codegen.DEFAULT_ERRNO})")
    parser.add_argument("--max-targets", type=int,
                        default=codegen.DEFAULT_MAX_TARGETS_PER_MODULE, metavar="N",
                        help="robtargets per module before a long path is split into data "
                             f"modules (default {codegen.DEFAULT_MAX_TARGETS_PER_MODULE})")
    add_robot_argument(parser, "the robot the model was fitted for (a model is refused "
                               "with another)")
    parser.add_argument("-o", "--output", default=".", metavar="DIR",
                        help="directory for the .mod files (default: current directory)")


def _program_name(args: argparse.Namespace, path: TaskPath) -> str:
    if args.name is not None:
        return str(args.name)
    if args.car_door:
        return "CarDoor"
    return sanitise_identifier(Path(args.path).stem, "path file name",
                               max_length=codegen.MAX_PROGRAM_NAME)


def _module_setup(args: argparse.Namespace) -> tuple[TaskPath, dict[str, str | None], str]:
    """The painting path of a RAPID module and the data of its painting moves that the
    generated program keeps: tool, work object, speed and zone (names and literals)."""
    from rapidgen.paths.rapidmodule import read_program
    from rapidgen.sim.painting import painting_moves, read_sources

    program = read_program(read_sources([args.path]))
    sel = painting_moves(program, args.paint_from, args.paint_to, args.gun)
    moves = [m for m in sel.moves(program) if m.owner is not None]
    path = program.painting_path(moves, Path(args.path).stem)
    setup: dict[str, str | None] = {}

    def one(attr: str) -> str | None:
        vals = {getattr(m, attr) for m in moves}
        if attr in ("tool", "wobj") and len({(v or "").upper() for v in vals}) > 1:
            kind = "tools" if attr == "tool" else "work objects"
            raise UserError(f"the painting moves use several {kind} "
                            f"({', '.join(sorted(str(v) for v in vals))}); rapidgen generates "
                            "a program for one", SourcePos(args.path))
        # Speed and zone: what most painting moves use (the first is reached with MoveJ and
        # the last with fine in the generated program anyway).
        counts = Counter(getattr(m, attr) for m in (moves[1:] or moves))
        return counts.most_common(1)[0][0] if counts else None

    tool, wobj, speed, zone = one("tool"), one("wobj"), one("speed"), one("zone")
    if tool is not None and tool.upper() != "TOOL0":
        setup["tool_name"], setup["tooldata"] = tool, program.decl_text(tool)
    if wobj is not None and wobj.upper() != "WOBJ0":
        setup["wobj_name"], setup["wobjdata"] = wobj, program.decl_text(wobj)
    for attr, value, given in (("speed", speed, args.speed), ("zone", zone, args.zone)):
        name = given if given is not None else value
        if name is None:
            continue
        literal = program.decl_text(name) if program.decl(name) is not None else None
        if given is None and literal is None and name.lower() not in (
                codegen.PREDEFINED_SPEEDS if attr == "speed" else codegen.PREDEFINED_ZONES):
            continue  # an expression rapidgen cannot carry over: the default applies
        setup[attr] = name
        setup[f"{attr}_literal"] = literal
    return path, setup, sel.how


def run(args: argparse.Namespace) -> int:
    """Generate the modules and write them; prints one line per file written."""
    out = Path(args.output)
    check_output_dir(out)
    model = load_model(args.model)
    robot = model_robot(model, robot_option(args), args.model)
    if args.margin is not None:
        import math

        from rapidgen.cli.fit import check_margin

        check_margin(args.margin)
        # Every check of the program reads the model's margin (rapidgen.fit.segments).
        model.criterion["margin"] = math.radians(args.margin)
    path: TaskPath | None = None
    setup: dict[str, str | None] = {}
    if args.path is not None:
        if Path(args.path).suffix.lower() in RAPID_SUFFIXES:
            path, setup, how = _module_setup(args)
            print(f"painting targets: {len(path)}, {how}")
        else:
            if args.paint_from or args.paint_to or args.gun:
                raise UserError("--paint-from, --paint-to and --gun select moves of a RAPID "
                                "program", SourcePos(args.path))
            path = load_path(args.path)
    elif args.car_door:
        path = car_door_path()
    if args.online_only and args.baked:
        raise UserError("--online-only and --baked contradict each other: --baked stores the "
                        "path-level reference at every target, --online-only p(s) at every "
                        "target")
    if path is None and (args.baked or args.name is not None or args.online_only):
        raise UserError("--baked, --online-only and --name describe a painting program: give "
                        "--path FILE "
                        "or --car-door")
    options = None
    if path is not None:
        kw: dict[str, Any] = {k: v for k, v in setup.items() if v is not None}
        # An empty --speed '' is an error of the option, not "the default".
        kw.setdefault("speed", args.speed if args.speed is not None else "v500")
        kw.setdefault("zone", args.zone if args.zone is not None else "z10")
        options = codegen.ProgramOptions(
            name=_program_name(args, path), baked=args.baked,
            fallback=not args.online_only,
            max_targets_per_module=args.max_targets, **kw)
        for key in ("tool_name", "wobj_name", "speed", "zone"):
            if key in setup:
                print(f"kept from {args.path}: {key.replace('_name', '')} {setup[key]}")
    names = codegen.RedundancyNames(module=args.module_name)
    # The one output guard, now that the module names are known (before the generation).
    check_output_dir(out, names=[f"{names.module}.mod", *(
        (f"{options.name}.mod", f"{options.name}_*.mod") if options is not None else ())])
    modules = codegen.generate(model, str(args.model), path, options, names, errno=args.errno,
                               robot=robot)
    files = {out / m.filename: m.text for m in modules}
    stale = _stale_modules(out, modules)
    atomic_write_files(files)
    for f in stale:
        f.unlink(missing_ok=True)
    for m in modules:
        print(out / m.filename)
    for m in modules:
        for note in m.notes:
            print(f"note: {note}")
    for f in stale:
        print(f"removed {f} (a data module of an earlier, longer run of this program)")
    return 0


def _stale_modules(out: Path, modules: list[codegen.GeneratedModule]) -> list[Path]:
    """Split data modules ``<Name>_<k>.mod`` left in ``out`` by an earlier rapidgen run of the
    same program that this run does not write (they would be loaded with stale targets)."""
    import re

    if not out.is_dir() or len(modules) < 2:
        return []
    prog = modules[1].name
    written = {m.filename.lower() for m in modules}
    pattern = re.compile(rf"{re.escape(prog)}_\d+\.mod", re.IGNORECASE)
    stale = []
    for f in out.iterdir():
        if pattern.fullmatch(f.name) and f.name.lower() not in written and f.is_file():
            try:
                head = f.read_text(encoding="utf-8", errors="replace")[:2000]
            except OSError:
                continue
            if "Generated by rapidgen" in head and f"painting program {prog}" in head:
                stale.append(f)
    return sorted(stale)
