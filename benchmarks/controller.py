"""Benchmark: a RAPID program of 1,000 MoveL targets over a 60 s path, run with logging.

The path is a circle of radius 100 mm in a horizontal plane in front of the IRB 140 (centre
[500, 0, 680] mm in the base frame, near the home pose), tool0 orientation fixed (30 deg below
horizontal, as at home), programmed at the speed that makes one
lap take 60 s; each MoveL then takes 60 ms, 15 interpolation periods of 4 ms, 15,000 in all.
Reports the wall time to load (parse and check) the module, to run it with the joint log, to
build the log and to write it as CSV. Target (issue 4): under 2 s for the run with logging.

Run: ``python benchmarks/controller.py [--targets 1000] [--seconds 60] [--repeat 3]``
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np
from rapidinterp.api import load_sources

from rapidgen.robot import kinematics
from rapidgen.robot.rotations import matrix_from_quaternion
from rapidgen.robot.spec import load_robot
from rapidgen.sim.controller import IRB140Controller


def program(n: int, seconds: float) -> str:
    """The benchmark module: ``n`` robtargets on a circle, one lap in ``seconds``."""
    robot = load_robot("irb140")
    quat = np.array([0.5, 0.0, 0.8660254, 0.0])  # tool0 pointing 30 deg below horizontal
    radius, centre = 100.0, np.array([500.0, 0.0, 680.0])
    ang = 2.0 * math.pi * np.arange(1, n + 1) / n
    pts = centre + radius * np.stack([np.cos(ang), np.sin(ang), np.zeros(n)], axis=1)
    # confdata from the IK solution nearest the home pose (the path stays in one configuration).
    T = np.eye(4)
    T[:3, :3] = matrix_from_quaternion(quat)
    T[:3, 3] = pts[0] * 1e-3
    sols = kinematics.ik_all(robot, T)
    ok = ~np.isnan(sols).any(axis=1)
    q0 = sols[ok][np.argmin(np.abs(sols[ok] - robot.home).max(axis=1))]
    conf = [int(c) for c in kinematics.confdata(robot, q0)]
    chord = 2.0 * radius * math.sin(math.pi / n)
    # 0.1 % above the nominal speed: the coordinates are rounded to 1e-4 mm, which makes some
    # chords a little longer than 15 periods at the exact speed.
    speed = chord * n / seconds * 1.001
    lines = ["MODULE Bench", f"  CONST robtarget path{{{n}}} := ["]
    rows = [f"    [[{p[0]:.4f},{p[1]:.4f},{p[2]:.4f}],[{quat[0]},{quat[1]},{quat[2]},{quat[3]}],"
            f"[{conf[0]},{conf[1]},{conf[2]},{conf[3]}],[9E9,9E9,9E9,9E9,9E9,9E9]]" for p in pts]
    lines.append(",\n".join(rows) + "];")
    lines += [
        f"  VAR speeddata vBench := [{speed:.6f}, 500, 5000, 1000];",
        "  PROC main()",
        f"    MoveJ path{{{n}}}, v100, fine, tool0;",
        f"    FOR i FROM 1 TO {n} DO",
        "      MoveL path{i}, vBench, z1, tool0;",
        "    ENDFOR",
        "  ENDPROC",
        "ENDMODULE",
    ]
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--targets", type=int, default=1000)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    text = program(args.targets, args.seconds)
    best: dict[str, float] = {}
    for _ in range(args.repeat):
        ctl = IRB140Controller()
        t0 = time.perf_counter()
        prog = load_sources({"bench.mod": text}, controller=ctl)
        t1 = time.perf_counter()
        prog.run("main")
        t2 = time.perf_counter()
        log = ctl.joint_log()
        t3 = time.perf_counter()
        with tempfile.TemporaryDirectory() as d:
            log.write_csv(Path(d) / "joints.csv")
        t4 = time.perf_counter()
        for k, v in {"load": t1 - t0, "run": t2 - t1, "log": t3 - t2, "csv": t4 - t3,
                     "run+log": t3 - t1, "total": t4 - t0}.items():
            best[k] = min(best.get(k, math.inf), v)
    moves = [m for m in ctl.motions if m.kind == "MoveL"]
    steps = sum(m.steps for m in moves)
    print(f"{len(moves)} MoveL, {steps} interpolation steps of {ctl.period * 1e3:g} ms "
          f"({steps * ctl.period:.3f} s of motion), {len(log)} log rows")
    for k, v in best.items():
        print(f"  {k:8s} {v:7.3f} s  (best of {args.repeat})")
    print(f"target: run with logging under 2 s -> {'met' if best['run+log'] < 2.0 else 'MISSED'}")


if __name__ == "__main__":
    main()
