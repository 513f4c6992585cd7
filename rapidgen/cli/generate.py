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
from pathlib import Path

from rapidgen.errors import UserError
from rapidgen.fileio import atomic_write_files
from rapidgen.fit.modelfile import load_model
from rapidgen.paths.cardoor import car_door_path
from rapidgen.paths.load import load_path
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
    parser.add_argument("--baked", action="store_true",
                        help="compute every target's orientation offline: the program calls "
                             "no function per target")
    parser.add_argument("--speed", default="v500", metavar="SPEEDDATA",
                        help="speed of the painting moves: a predefined speeddata (default "
                             "v500) or a TCP speed in mm/s such as 257")
    parser.add_argument("--zone", default="z10", metavar="ZONEDATA",
                        help="predefined zonedata between targets (default z10; the last "
                             "target is always fine)")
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
    parser.add_argument("-o", "--output", default=".", metavar="DIR",
                        help="directory for the .mod files (default: current directory)")


def _program_name(args: argparse.Namespace, path: TaskPath) -> str:
    if args.name is not None:
        return str(args.name)
    if args.car_door:
        return "CarDoor"
    return sanitise_identifier(Path(args.path).stem, "path file name",
                               max_length=codegen.MAX_PROGRAM_NAME)


def run(args: argparse.Namespace) -> int:
    """Generate the modules and write them; prints one line per file written."""
    model = load_model(args.model)
    path: TaskPath | None = None
    if args.path is not None:
        path = load_path(args.path)
    elif args.car_door:
        path = car_door_path()
    if path is None and (args.baked or args.name is not None):
        raise UserError("--baked and --name describe a painting program: give --path FILE "
                        "or --car-door")
    options = None
    if path is not None:
        options = codegen.ProgramOptions(
            name=_program_name(args, path), speed=args.speed, zone=args.zone, baked=args.baked,
            max_targets_per_module=args.max_targets)
    names = codegen.RedundancyNames(module=args.module_name)
    modules = codegen.generate(model, str(args.model), path, options, names, errno=args.errno)
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise UserError(f"{out}: not a directory")
    atomic_write_files({out / m.filename: m.text for m in modules})
    for m in modules:
        print(out / m.filename)
    return 0
