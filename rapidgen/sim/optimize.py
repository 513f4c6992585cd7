"""``rapidgen optimize``'s work: the user's program in, the same program out with better
rotations about the spray axis at its painting targets.

1. read the modules (:func:`rapidgen.paths.rapidmodule.read_program`) and choose the painting
   moves (:func:`rapidgen.sim.painting.painting_moves`);
2. take the tool the painting moves use (a contradicting ``--tool`` is refused unless forced);
3. fit phi = -p(s) on the painting targets only (or load ``--model``, which must be fitted
   for that tool and cover the targets);
4. rewrite the painting targets' orient and confdata in place
   (:func:`rapidgen.rapid.roundtrip.rewrite_program`), or, online, wrap them in ``RedTarget``;
5. write the modules under their own file names into the output directory (with
   ``model.json`` when fitted here, ``Redundancy.mod`` for the online variant), all or none.

Input files are never overwritten: an output that is the same file as an input is refused.
A file's encoding, byte order mark and line endings are kept.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rapidgen.errors import SourcePos, UserError
from rapidgen.fileio import check_output_dir, same_file, staging_dir
from rapidgen.paths.painting import PaintSelection
from rapidgen.paths.rapidmodule import read_program
from rapidgen.rapid.roundtrip import RoundTrip, rewrite_program
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import SAME_TOOL_DEG, SAME_TOOL_MM, ToolData, tool_difference
from rapidgen.sim.painting import painting_moves, program_tool, resolve_tool


@dataclass
class OptimizeReport:
    """What optimize did: the selection, the tool, the round trip and the files written."""

    selection: PaintSelection
    tool_how: str
    roundtrip: RoundTrip
    written: list[Path]
    fit: Any = None
    notes: list[str] = field(default_factory=list)


def _read(files: list[str]) -> tuple[dict[str, str], dict[str, tuple[str, bool]]]:
    from rapidgen.fileio import read_text_file

    texts: dict[str, str] = {}
    enc: dict[str, tuple[str, bool]] = {}
    for f in files:
        text = read_text_file(f, "RAPID module", latin1_fallback=True)
        try:
            raw = Path(f).read_bytes()
        except OSError as exc:  # read_text_file just read it; a race, reported plainly
            raise UserError(f"cannot read the RAPID module: {exc.strerror}",
                            SourcePos(f)) from None
        bom = raw.startswith(b"\xef\xbb\xbf")
        body = raw[3:] if bom else raw
        try:
            body.decode("utf-8")
            enc[f] = ("utf-8", bom)
        except UnicodeDecodeError:
            enc[f] = ("latin-1", False)
        texts[f] = text
    return texts, enc


def optimize_program(files: list[str], out_dir: str, *, model_file: str | None = None,
                     paint_from: list[str] | None = None, paint_to: list[str] | None = None,
                     gun: str | None = None, tool: ToolData | None = None,
                     force_tool: bool = False, robot_name: str = "irb140",
                     samples: int = 5000, seed: int = 1, online: bool = False,
                     entry: str = "main", progress: bool | None = False,
                     tool_source: str = "--tool") -> OptimizeReport:
    """Run the round trip (module docstring); raises UserError, writing nothing, on a problem."""
    from rapidgen.fit.modelfile import load_model, save_model
    from rapidgen.rapid import codegen

    if not files:
        raise UserError("give at least one RAPID module")
    check_output_dir(out_dir)
    out = Path(out_dir)
    seen: dict[str, str] = {}
    for f in files:
        name = Path(f).name
        if name.lower() in seen:
            raise UserError(f"two modules share the file name {name} ({seen[name.lower()]} "
                            f"and {f}); they would overwrite each other in {out_dir}")
        seen[name.lower()] = f
        if same_file(f, out / name):
            raise UserError(f"writing into {out_dir} would overwrite the input {f}: give "
                            "another output directory", SourcePos(f))
    robot = load_robot(robot_name)
    texts, enc = _read(files)
    program = read_program(texts, entry)
    sel = painting_moves(program, paint_from, paint_to, gun)
    moves = sel.moves(program)
    own = program_tool(program, moves)
    if own is None:
        raise UserError("the painting moves name no tool: rapidgen keeps the program's own "
                        "tool and needs one", moves[0].where if moves else None)
    the_tool, tool_how = resolve_tool(own, tool, force_tool, tool_source)
    path = program.painting_path(moves)
    fit = None
    if model_file is not None:
        model = load_model(model_file)
        from rapidgen.robot.tooldata import parse_tooldata

        d, ang = tool_difference(parse_tooldata(model.tooldata, source=f"{model_file}: tooldata"),
                           the_tool)
        if d > SAME_TOOL_MM or ang > SAME_TOOL_DEG:
            raise UserError(f"the model was fitted for another tool than {own[0]} (TCP "
                            f"{d:.1f} mm, {ang:.1f} deg apart): fit it for this program",
                            SourcePos(model_file))
    else:
        from rapidgen.fit.pathfit import fit_model
        from rapidgen.rapid.usable import unusable_reasons

        # The program's own arm configuration (cfx) when its painting targets agree on one:
        # its air moves lead into the strokes on that branch.
        cfxs = {c[3] for m in moves if m.owner is not None
                for c in [program.reader.confdata(m.owner.node)] if c is not None}
        branches = (cfxs.pop(),) if len(cfxs) == 1 else None
        fit = fit_model(path, the_tool, robot, robot_file=robot_name, samples=samples,
                        seed=seed, progress=progress, branches=branches)
        problems = unusable_reasons(fit, path, robot)
        if problems:
            raise UserError("the fit on the painting targets is not usable: "
                            + "; ".join(problems) + ". Nothing was written")
        model = fit.model
    rt = rewrite_program(program, moves, model, robot, the_tool, online=online)
    written: list[Path] = []
    with staging_dir(out) as tmp:
        for f, text in rt.texts.items():
            encoding, bom = enc[f]
            data = text.encode(encoding)
            (tmp / Path(f).name).write_bytes((b"\xef\xbb\xbf" if bom else b"") + data)
            written.append(out / Path(f).name)
        if fit is not None:
            save_model(model, tmp / "model.json")
            written.append(out / "model.json")
        if online:
            red = codegen.render_redundancy(model, model_file or "model.json")
            if red.filename.lower() in seen:
                raise UserError(f"the program already has a module file {red.filename}")
            (tmp / red.filename).write_text(red.text, encoding="utf-8")
            written.append(out / red.filename)
    return OptimizeReport(selection=sel, tool_how=tool_how, roundtrip=rt, written=written,
                          fit=fit)


def summary_lines(rep: OptimizeReport) -> list[str]:
    """The report in plain words: what paints, which tool, what changed and what it gained."""
    rt = rep.roundtrip
    ub, ua = rt.u_before, rt.u_after
    lines = [f"painting targets: {len(rt.painting)}, {rep.selection.how}",
             f"tool: {rep.tool_how}",
             f"changed: {len(rt.changes)} values in "
             f"{len({(c.file, c.line) for c in rt.changes})} lines "
             "(orient and confdata of painting targets only)"]
    ok = np.isfinite(ub)
    if np.any(ok):
        ratio = ua[ok] / ub[ok]
        lines.append(f"manipulability at the painting targets: new / as programmed mean "
                     f"{float(np.mean(ratio)):.3f}, min {float(np.min(ratio)):.3f}, max "
                     f"{float(np.max(ratio)):.3f}")
    if not np.all(ok):
        lines.append(f"as programmed, {int(np.sum(~ok))} of {len(ub)} painting targets are out "
                     "of the robot's reach within its axis ranges; rewritten, all are reachable")
    lines += rt.notes
    return lines
