"""The I/O of a painting program on the IRB 140 controller model: triggers fire at its 4 ms
interpolation steps, the joint log shows the gun against the path, ``rapidgen run --signals
--inputs --answers``, and :mod:`rapidgen.sim.io` (gun signal, on-intervals, painted motions).

Expected trigger times are computed independently from the joint log: a distance trigger
fires at the first 4 ms row whose TCP has travelled that far along the stroke (the stroke is
straight along base y, so the distance is the change of y); the controller accelerates and
decelerates, so these are not L / v.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from rapidinterp.api import IOSetup
from rapidinterp.errors import RapidError
from rapidinterp.signals import parse_inputs, parse_signals

from rapidgen.cli.main import main
from rapidgen.sim.io import gun_signal, on_intervals, painted_motions
from rapidgen.sim.runner import run_program

TOOL = "PERS tooldata tGun := [TRUE,[[0,0,100],[1,0,0,0]],[1,[0,0,50],[1,0,0,0],0,0,0]];"
P10 = "[[500,-100,500],[0,0,1,0],[-1,0,-1,0],[9E9,9E9,9E9,9E9,9E9,9E9]]"
P20 = "[[500,100,500],[0,0,1,0],[0,0,-1,0],[9E9,9E9,9E9,9E9,9E9,9E9]]"
P30 = "[[550,100,500],[0,0,1,0],[0,0,-1,0],[9E9,9E9,9E9,9E9,9E9,9E9]]"

# A TACO/RoboDK-style program: SetDO between moves, then a TriggL that switches the gun on
# 30 mm after the start and off 45 mm before the end of a 200 mm stroke.
PROGRAM = f"""MODULE Paint
{TOOL}
VAR triggdata gunOn;
VAR triggdata gunOff;
PROC main()
  MoveJ {P10}, v200, fine, tGun;
  SetDO doAir, 1;
  WaitTime 0.1;
  TriggIO gunOn, 30 \\Start \\DOp:=doSpray, 1;
  TriggIO gunOff, 45 \\DOp:=doSpray, 0;
  TriggL {P20}, v100, gunOn \\T2:=gunOff, fine, tGun;
  MoveL {P30}, v100, fine, tGun;
  SetDO doAir, 0;
ENDPROC
ENDMODULE
"""


def _first_row_at(log: object, t0: float, y0: float, dist: float) -> float:
    """Time (s) of the first log row after ``t0`` whose TCP has moved ``dist`` mm along y."""
    t = log.t  # type: ignore[attr-defined]
    y = log.xyz[:, 1]  # type: ignore[attr-defined]
    k = np.flatnonzero((t > t0 + 1e-9) & (y - y0 >= dist - 1e-6))
    return float(t[k[0]])


def test_triggers_fire_at_interpolation_steps_and_the_log_shows_the_gun() -> None:
    run = run_program({"t.mod": PROGRAM})
    c = run.controller
    movej, stroke, move2 = c.motions
    assert stroke.kind == "MoveL" and stroke.length_mm == pytest.approx(200.0)
    t0 = stroke.t_start
    assert t0 == pytest.approx(movej.duration + 0.1)
    log = run.log
    # 30 mm after the start, and 45 mm before the end (155 mm along the 200 mm stroke)
    t_on = _first_row_at(log, t0, -100.0, 30.0)
    t_off = _first_row_at(log, t0, -100.0, 155.0)
    spray = run.world.io.get("doSpray").history
    assert [v for _, v in spray] == [1.0, 0.0]
    assert spray[0][0] == pytest.approx(t_on, abs=1e-9)
    assert spray[1][0] == pytest.approx(t_off, abs=1e-9)
    # on the controller's 4 ms grid
    for t, _ in spray:
        assert (t - t0) / 0.004 == pytest.approx(round((t - t0) / 0.004), abs=1e-6)
    cols = log.columns()
    assert list(cols)[-2:] == ["doAir", "doSpray"]
    on = log.t[cols["doSpray"] > 0.5]
    assert on[0] == pytest.approx(t_on) and on[-1] == pytest.approx(t_off - 0.004)
    # where the gun is on, the TCP is between 30 mm and 155 mm along the stroke
    y_on = log.xyz[cols["doSpray"] > 0.5, 1]
    assert y_on.min() >= -70.0 - 1e-6 and y_on.max() < -100.0 + 155.0
    assert np.all(cols["doAir"][(log.t > movej.duration) & (log.t <= move2.t_start
                                                          + move2.duration - 1e-9)] == 1.0)
    header = log.csv_text().splitlines()[0].split(",")
    assert header[-3:] == ["limit", "doAir", "doSpray"]


def test_gun_signal_intervals_and_painted_motions() -> None:
    run = run_program({"t.mod": PROGRAM})
    assert gun_signal(run.world) == "doSpray"  # set by a trigger, though doAir changed first
    assert gun_signal(run.world, "DOAIR") == "doAir"
    spans = on_intervals(run.world, "doSpray", run.controller.now)
    stroke = run.controller.motions[1]
    t0 = stroke.t_start
    t_on = _first_row_at(run.log, t0, -100.0, 30.0)
    t_off = _first_row_at(run.log, t0, -100.0, 155.0)
    assert len(spans) == 1
    assert spans[0][0] == pytest.approx(t_on) and spans[0][1] == pytest.approx(t_off)
    painted = painted_motions(run.controller, spans)
    assert [p.fraction for p in painted] == pytest.approx(
        [0.0, (t_off - t_on) / stroke.duration, 0.0])


def test_equipment_lag_and_time_triggers() -> None:
    prog = PROGRAM.replace("TriggIO gunOn, 30 \\Start \\DOp:=doSpray, 1;",
                           "TriggEquip gunOn, 30 \\Start, 0.1 \\DOp:=doSpray, 1;").replace(
        "TriggIO gunOff, 45 \\DOp:=doSpray, 0;", "TriggIO gunOff, 0.2 \\Time \\DOp:=doSpray, 0;")
    run = run_program({"t.mod": prog})
    stroke = run.controller.motions[1]
    t0 = stroke.t_start
    spray = run.world.io.get("doSpray").history
    # 30 mm along, minus the 0.1 s equipment lag; 0.2 s before the stroke's end
    assert spray[0][0] == pytest.approx(_first_row_at(run.log, t0, -100.0, 30.0) - 0.1)
    assert spray[1][0] == pytest.approx(t0 + stroke.duration - 0.2, abs=0.004 + 1e-9)


def test_an_output_starts_at_its_signal_file_value_in_the_log() -> None:
    io = IOSetup(parse_signals("doAir, DO, 1\ndoSpray, DO\n"))
    run = run_program({"t.mod": PROGRAM.replace("  SetDO doAir, 1;\n", "")}, io=io)
    cols = run.log.columns()
    last = run.controller.motions[-1]
    before = run.log.t <= last.t_start + last.duration - 1e-9
    assert np.all(cols["doAir"][before] == 1.0)  # initial 1 until SetDO doAir, 0 at the end
    assert run.world.io.get("doAir").history[0][1] == 0.0


def test_waitdi_handshake_advances_the_controller_clock() -> None:
    prog = PROGRAM.replace("  WaitTime 0.1;\n", "  WaitDI diAirOk, 1;\n")
    with pytest.raises(RapidError, match="WaitDI diAirOk = 1 can never be satisfied"):
        run_program({"t.mod": prog})
    sig = "doAir, DO\ndoSpray, DO\ndiAirOk, DI\n"
    io = IOSetup(parse_signals(sig), parse_inputs("@doAir=1+0.35, diAirOk, 1\n"))
    run = run_program({"t.mod": prog}, io=io)
    movej, stroke, _ = run.controller.motions
    assert stroke.t_start == pytest.approx(movej.duration + 0.35)


def test_cli_run_with_signals_inputs_answers(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                             ) -> None:
    mod = tmp_path / "paint.mod"
    mod.write_text(PROGRAM.replace("PROC main()\n", "VAR num k;\nPROC main()\n"
                                   '  TPReadFK k, "Paint?", "Yes", "No", "", "", "";\n'
                                   "  IF k <> 1 RETURN;\n  WaitDI diAirOk, 0;\n"))
    sig = tmp_path / "io.sig"
    sig.write_text("doAir, DO\ndoSpray, DO\ndiAirOk, DI, 1\n")
    inputs = tmp_path / "in.txt"
    inputs.write_text("0.5, diAirOk, 0\n")
    answers = tmp_path / "ans.txt"
    answers.write_text("TPReadFK, Yes\n")
    log = tmp_path / "j.csv"
    assert main(["run", str(mod), "--signals", str(sig), "--inputs", str(inputs),
                 "--answers", str(answers), "--log", str(log)]) == 0
    rows = list(csv.DictReader(log.open()))
    assert "doSpray" in rows[0] and "doAir" in rows[0]
    first = next(r for r in rows if r["doAir"] == "1")
    # the program waits for diAirOk = 0 (at 0.5 s) before the MoveJ starts
    assert float(rows[0]["t"]) == pytest.approx(0.504)
    assert float(first["t"]) > 0.5
    answers.write_text("TPReadNum, 3\n")
    assert main(["run", str(mod), "--signals", str(sig), "--answers", str(answers)]) == 1
    err = capsys.readouterr().err
    assert f"{answers}:1:1: error: the next scripted answer is for TPReadNum" in err
    sig.write_text("doAir, DO\ndoSpray, DX\n")
    assert main(["run", str(mod), "--signals", str(sig)]) == 1
    err = capsys.readouterr().err
    assert f"{sig}:2:10: error: signal type 'DX' is not one of" in err
