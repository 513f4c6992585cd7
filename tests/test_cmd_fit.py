"""``rapidgen fit``: a valid model from the built-in path or a file, and clear errors."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from rapidgen.cli.main import main
from rapidgen.fit.modelfile import SCHEMA, load_model
from rapidgen.fit.pathfit import fit_model
from rapidgen.fit.segments import choose_segments
from rapidgen.fit.task import Task
from rapidgen.paths.cardoor import car_door_path
from rapidgen.paths.csvfile import write_path_csv
from rapidgen.paths.panels import hood_path
from rapidgen.paths.taskpath import TaskPath
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool, parse_tooldata

# door_model (tests/conftest.py): ``rapidgen fit --samples 300 --seed 3``, built once per run.


def test_fit_writes_a_valid_model_of_the_car_door(door_model: Path) -> None:
    doc = json.loads(door_model.read_text(encoding="utf-8"))
    assert doc["schema"] == SCHEMA
    m = load_model(door_model)
    assert m.samples == 300 and m.seed == 3
    assert 1 <= len(m.terms) <= 12
    assert m.branch["cfx"] in range(8)
    assert "cfx=" in m.family["description"]
    e = m.errors
    # Held out: a fifth of what was fitted (the reference's points and the kept samples).
    assert e["held_out"] > 0 and e["rms_deg"] > 0 and e["max_deg"] >= e["rms_deg"]
    assert isinstance(e["warnings"], list)
    # The domain holds the whole path, and the fit's phi keeps every axis in range there.
    robot = load_robot()
    task = Task(robot, parse_tooldata(m.tooldata).tframe, task_R=m.task_rotation)
    s, _ = task.task_of_pose(car_door_path().matrices())
    seg, usable = choose_segments(m, task, s, m.branch["cfx"])
    assert usable.all()
    q = task.ik(s, -m.p_segment(s, seg), m.branch["cfx"])
    assert np.all(task.within_limits(q))
    assert e["path"]["fit_infeasible_points"] == 0
    # Against the path-level reference, recomputed independently here (same task, same path).
    ref_u = e["path"]["reference_worst_u"]
    assert ref_u > 0 and np.min(task.manipulability(q)) >= 0.95 * ref_u
    assert 0.98 <= e["path"]["u_ratio_geomean"] <= 1.05


def test_fit_is_reproducible_with_a_seed(door_model: Path, tmp_path: Path) -> None:
    again = tmp_path / "again.json"
    assert main(["fit", "--samples", "300", "--seed", "3", "-q", "-o", str(again)]) == 0
    a, b = load_model(door_model), load_model(again)
    assert a.terms == b.terms
    np.testing.assert_array_equal(a.coefs, b.coefs)


def test_fit_reads_a_csv_path_and_prints_a_report(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    csv = tmp_path / "door.csv"
    write_path_csv(car_door_path(n_points=31), csv)
    out = tmp_path / "m.json"
    assert main(["fit", "--path", str(csv), "--samples", "200", "--terms", "5",
                 "-o", str(out)]) == 0
    report = capsys.readouterr().out
    assert "held-out" in report and "U(fit)/U(reference)" in report and str(out) in report
    m = load_model(out)
    assert len(m.terms) == 5
    assert m.report["path"]["poses"] == 31


def test_a_hood_gets_a_task_frame() -> None:
    out = fit_model(hood_path(n_points=41), default_tool(), load_robot(), samples=200, seed=2,
                    progress=False)
    m = out.model
    assert not np.allclose(m.task_rotation, np.eye(3))
    mid = 0.5 * (m.domain_min[4] + m.domain_max[4])
    assert abs(mid - math.pi / 2) < math.radians(20)
    spread = m.report["spread"]
    assert spread["stuck_fraction"] < 0.05


def _run_error(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(argv)
    return code, capsys.readouterr().err


def test_a_tool_on_axis_6_is_refused(tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "m.json"
    tool = "[TRUE,[[0,0,250],[1,0,0,0]],[1,[0,0,50],[1,0,0,0],0,0,0]]"
    code, err = _run_error(["fit", "--tool", tool, "--samples", "100", "-o", str(out)], capsys)
    assert code == 1
    assert "axis-6 axis" in err and "Traceback" not in err
    assert not out.exists()


def test_an_unreachable_path_is_refused(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    far = car_door_path(n_points=5)
    far = TaskPath(p=far.p + np.array([2.5, 0.0, 0.0]), q=far.q, t=far.t, name="far")
    csv = tmp_path / "far.csv"
    write_path_csv(far, csv)
    out = tmp_path / "m.json"
    code, err = _run_error(["fit", "--path", str(csv), "--samples", "100", "-o", str(out)],
                           capsys)
    assert code == 1
    assert f"{csv}: error: the path is not paintable" in err and "Traceback" not in err
    assert "at target 1: no rotation about the spray axis reaches the pose" in err
    assert not out.exists()
    # One pose out of reach among reachable ones: that pose is named.
    door = car_door_path(n_points=9)
    p = door.p.copy()
    p[4] += [2.5, 0.0, 0.0]
    write_path_csv(TaskPath(p=p, q=door.q, t=door.t, name="one"), csv)
    code, err = _run_error(["fit", "--path", str(csv), "--samples", "100", "-o", str(out)],
                           capsys)
    assert code == 1 and "not paintable" in err and "between target 4 and target 5" in err
    assert not out.exists()


def test_bad_options_are_one_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "m.json"
    code, err = _run_error(["fit", "--samples", "10", "-o", str(out)], capsys)
    assert code == 1 and "--samples 10 is out of range" in err
    code, err = _run_error(["fit", "--tool", "[TRUE,[[0,0]]]", "-o", str(out)], capsys)
    assert code == 1 and "error:" in err and "Traceback" not in err
    with pytest.raises(SystemExit) as exc:
        main(["fit", "--terms", "4", "--rms", "2", "-o", str(out)])
    assert exc.value.code == 2
    assert not out.exists()
