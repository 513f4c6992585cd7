"""``rapidgen simulate`` and ``rapidgen demo`` end to end, small and seeded."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rapidgen.cli.main import main
from rapidgen.sim.programs import read_joint_log
from rapidgen.sim.simulate import read_strategy_csv

# demo_dir (tests/conftest.py): ``rapidgen demo --samples 300 -q``, built once per run and read
# by test_report.py too.


def test_demo_writes_every_artefact(demo_dir: Path) -> None:
    for name in ("model.json", "Redundancy.mod", "CarDoor.mod", "CarDoorPath.mod",
                 "car_door_path.csv", "baked/CarDoorBaked.mod", "joints.csv", "phi0.csv",
                 "fit.csv", "family_max.csv", "global_max.csv", "summary.json",
                 "manipulability.png", "joint_speed.png", "axis_speeds.png", "ellipsoids.png",
                 "executed.png"):
        f = demo_dir / name
        assert f.is_file() and f.stat().st_size > 0, name
    assert not [p for p in demo_dir.rglob("*.tmp")]
    assert not [p for p in demo_dir.iterdir() if p.name.startswith(".rapidgen-")]


def test_demo_summary_equals_its_csvs(demo_dir: Path) -> None:
    summary = json.loads((demo_dir / "summary.json").read_text())
    fit = read_strategy_csv((demo_dir / "fit.csv").read_text())
    phi0 = read_strategy_csv((demo_dir / "phi0.csv").read_text())
    assert np.nanmin(fit["ratio_to_reference"]) == pytest.approx(summary["ratio_min"], rel=1e-5)
    assert np.nanmean(fit["ratio_to_reference"]) == pytest.approx(summary["ratio_mean"],
                                                                    rel=1e-5)
    assert np.nanmax(fit["qdot_norm"]) == pytest.approx(summary["peak_qdot_fit_deg_s"], rel=1e-4)
    assert np.mean(phi0["feasible"]) == pytest.approx(summary["phi0_feasible_fraction"])


def test_demo_executed_program_matches_simulation(demo_dir: Path) -> None:
    summary = json.loads((demo_dir / "summary.json").read_text())
    log = read_joint_log(demo_dir / "joints.csv")
    # Independent check of the log's manipulability: |det J| at the logged joints.
    from rapidgen.robot import kinematics
    from rapidgen.robot.spec import load_robot

    robot = load_robot()
    q = np.radians(np.column_stack([log[f"j{i}"] for i in range(1, 7)]))
    U = np.abs(np.linalg.det(kinematics.jacobian(robot, q[::50])))
    np.testing.assert_allclose(log["manipulability"][::50], U, rtol=1e-6)
    assert summary["executed_max_rel_diff"] < 0.02
    # The executed program ends where the path ends (mm).
    path = np.loadtxt(demo_dir / "car_door_path.csv", delimiter=",", skiprows=1)
    end = np.array([log["x"][-1], log["y"][-1], log["z"][-1]])
    np.testing.assert_allclose(end, path[-1, :3], atol=0.01)


def test_simulate_cli_without_execution(demo_dir: Path, tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sim"
    rc = main(["simulate", "--model", str(demo_dir / "model.json"), "-o", str(out),
               "--no-execute", "--dt", "20"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "U(fit) / U(family max): minimum" in text
    assert not (out / "executed.png").exists() and (out / "fit.csv").is_file()
    fit = read_strategy_csv((out / "fit.csv").read_text())
    assert np.allclose(np.diff(fit["t"])[:-1], 0.02)


def test_simulate_compares_with_an_existing_log(demo_dir: Path, tmp_path: Path) -> None:
    out = tmp_path / "sim"
    # --no-cycle: the cycle runs and the film are checked through the demo and
    # test_simulate_cli_without_execution; here it is the comparison with the log.
    rc = main(["simulate", "--model", str(demo_dir / "model.json"), "-o", str(out),
               "--log", str(demo_dir / "joints.csv"), "--dt", "20", "--no-cycle"])
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    assert math.isfinite(s["executed_max_abs_diff"])
    assert not (out / "cycle.json").exists()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--dt", "0"], "--dt 0 ms is out of range"),
        (["--speed", "-5"], "--speed -5 mm/s is out of range"),
        (["--fast", "0"], "--fast 0 mm/s is out of range"),
        (["--mesh", "no_such_mesh.stl"], "mesh file not found"),
        (["--spray", "no_such_gun.json"], "the gun file does not exist"),
    ],
)
def test_simulate_bad_options_are_one_clear_error(demo_dir: Path, tmp_path: Path,
                                                  args: list[str], words: str) -> None:
    out = tmp_path / "sim"
    res = subprocess.run([sys.executable, "-m", "rapidgen", "simulate", "--model",
                          str(demo_dir / "model.json"), "-o", str(out), "--no-execute", *args],
                         capture_output=True, text=True, check=False)
    assert res.returncode == 1
    assert words in res.stderr and "Traceback" not in res.stderr
    assert not out.exists() or not any(out.iterdir())


def test_simulate_with_a_broken_model_writes_nothing(tmp_path: Path) -> None:
    bad = tmp_path / "model.json"
    bad.write_text('{"schema": "rapidgen.model/1", "robot": ')
    out = tmp_path / "sim"
    res = subprocess.run([sys.executable, "-m", "rapidgen", "simulate", "--model", str(bad),
                          "-o", str(out)], capture_output=True, text=True, check=False)
    assert res.returncode == 1
    assert str(bad) in res.stderr and "Traceback" not in res.stderr
    assert not out.exists() or not any(out.iterdir())


def test_demo_fit_is_near_the_family_maximum_and_beats_phi0(demo_dir: Path) -> None:
    # Issue 7's check on the built-in path, here with a small seeded fit (300 samples): within
    # 3% of the family maximum at every 4 ms sample, and better than phi = 0 where phi = 0 is
    # worst. benchmarks/fit_quality.py reports the full 5000-sample figures.
    fit = read_strategy_csv((demo_dir / "fit.csv").read_text())
    phi0 = read_strategy_csv((demo_dir / "phi0.csv").read_text())
    assert np.all(fit["feasible"] == 1)
    assert np.nanmin(fit["ratio_to_family_max"]) >= 0.97
    U0, Uf = phi0["manipulability"], fit["manipulability"]
    both = np.isfinite(U0) & np.isfinite(Uf)
    k = np.flatnonzero(both)[np.argmin(U0[both])]
    assert Uf[k] > U0[k]


def test_demo_cycle_and_film_figures_per_strategy(demo_dir: Path) -> None:
    """cycle.json: every strategy at v500 and v1000; the unreachable ones say why; the film
    figures agree with the film CSVs; the faster run is shorter and leaves less paint."""
    recs = json.loads((demo_dir / "cycle.json").read_text())
    names = {r["strategy"] for r in recs}
    assert {"phi0", "fit", "const"} <= names
    assert sorted({r["speed_mm_s"] for r in recs}) == [500.0, 1000.0]
    by = {(r["strategy"], r["speed_mm_s"]): r for r in recs}
    for r in recs:
        if not r["ran"]:
            assert r["why"] and r["cycle_time_s"] is None
            continue
        # Never faster than the programmed speed over the logged path length.
        assert r["cycle_time_s"] >= r["path_length_mm"] / r["speed_mm_s"]
        assert 0.0 <= r["share_below_95pct"] <= 1.0
        assert r["min_speed_mm_s"] <= r["speed_mm_s"] * (1 + 1e-9)
    fit5, fit10 = by[("fit", 500.0)], by[("fit", 1000.0)]
    assert fit5["ran"] and fit10["ran"]
    assert fit10["cycle_time_s"] < fit5["cycle_time_s"]
    ratio = fit10["film"]["mean_um"] / fit5["film"]["mean_um"]
    assert 0.45 < ratio < 0.6  # about half: twice the speed, a little more at start and stop
    csv = np.loadtxt(demo_dir / "film_fit.csv", delimiter=",", skiprows=1)
    painted = csv[:, 6] > 0.5
    assert np.mean(csv[painted, 5]) == pytest.approx(fit5["film"]["mean_um"], rel=0.02)
    assert (demo_dir / "film.png").stat().st_size > 0
