"""Where a random panel's program is slower than the best feasible baseline, target by target,
from the controller model's log (issue 20, the programmed speed held).

    nice -n 10 python benchmarks/speed_diag.py 36 --speed 1000
    nice -n 10 python benchmarks/speed_diag.py 4025 --speed 500 --all

Fits the panel of benchmarks/random_panels.py (same seed, scaling, tool and samples), runs the
baselines, the fit and the reference through the controller model at ``--speed`` (mm/s) with
zone z10 (rapidgen.sim.cycle, as the benchmark does), and prints per target (the log's samples
nearest to it): the path below 95 % of the programmed speed (mm) per strategy, the limit the
log names there, the largest axis speed of the two steps at that target over the controller's
limit (``u``, joints from the strategy's targets, at the programmed speed) and the z10 corner
there (``L``, :func:`rapidgen.fit.segments.run_corner_loads`: the joint velocity change over
the blend window over the axis accelerations). A row is printed where the fit is slow on more
of that target's path than the best baseline (``--all``: every target where any is slow).
Reading it: ``u`` above 1 is an axis at its speed, ``L`` above 1 a corner the controller
slows for; a slow target whose own u and L are below 1 is on a neighbour's ramp (the axis
accelerations bound how fast the controller slows down and speeds up again).
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from rapidgen.controller.motion import limit_name
from rapidgen.fit.modelfile import task_of_pose
from rapidgen.fit.pathfit import fit_model
from rapidgen.fit.reference import _joint_diff
from rapidgen.fit.segments import run_corner_loads
from rapidgen.fit.strategies import strategy_targets
from rapidgen.paths.random_panels import random_panel, scale_to_reach
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool
from rapidgen.sim import cycle

BASELINES = ("phi0", "own", "const")
#: The controller model plans with this share of the axis limits (motion.Limits).
LIMIT_SHARE = 0.98


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("seed", type=int)
    ap.add_argument("--speed", type=float, default=1000.0, help="programmed speed, mm/s")
    ap.add_argument("--samples", type=int, default=5000)
    ap.add_argument("--robot", default="irb140")
    ap.add_argument("--all", action="store_true", help="every target where any is slow")
    a = ap.parse_args(argv)
    robot = load_robot(a.robot)
    path = scale_to_reach(random_panel(a.seed)[1], robot)
    tool = default_tool()
    out = fit_model(path, tool, robot, robot_file=a.robot, samples=a.samples, seed=1,
                    progress=False)
    ref = out.reference
    rule = ("off" if ref.fast_steps is None else "dropped" if ref.fast_steps < 0
            else f"kept except at {ref.fast_steps} steps")
    print(f"panel {a.seed}: {len(path)} targets, reference branch {ref.cfx}, motion rule "
          f"{rule}; v{a.speed:g} z10")
    st = dict(strategy_targets(out.model, path, robot))
    s, _ = task_of_pose(out.model, path.matrices())
    P = path.p
    n = len(P)
    ds = np.maximum(np.linalg.norm(np.diff(P, axis=0), axis=1), 1e-6)
    qd = np.asarray(robot.qd_max, dtype=float) * LIMIT_SHARE
    v = a.speed / 1000.0
    rows: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
    for name in (*BASELINES, "fit", "reference"):
        f = cycle.strategy_cycle(st[name], tool.tframe, robot, a.speed, "z10")
        if not f.ran or f.log is None:
            continue
        log = f.log
        near = np.argmin(np.linalg.norm(log.xyz[:, None, :] / 1000.0 - P[None], axis=2),
                         axis=1)
        step = np.r_[0.0, np.linalg.norm(np.diff(log.xyz, axis=0), axis=1)]
        slow = log.tcp_speed < 0.95 * a.speed
        per = np.bincount(near[slow], weights=step[slow], minlength=n)
        code = np.zeros(n, dtype=np.int64)
        for k in np.flatnonzero(per > 0):
            code[k] = np.bincount(log.limit[slow & (near == k)], minlength=8).argmax()
        q = np.radians(st[name].q_deg)
        use = np.max(np.abs(_joint_diff(np.diff(q, axis=0))) / ds[:, None] * v / qd, axis=1)
        u = np.maximum(np.r_[0.0, use], np.r_[use, 0.0])
        load = np.r_[0.0, run_corner_loads(out.task, s, q, speed=v), 0.0]
        rows[name] = (per, code, u, load)
        print(f"  {name:9s} slow {f.share_slow:6.1%} of {f.path_length_mm:.0f} mm")
    base = [b for b in BASELINES if b in rows]
    if "fit" not in rows:
        print("  the fit did not run", file=sys.stderr)
        return 1
    names = [*base, "fit", "reference"]
    print("  target | slow mm " + " ".join(f"{nm:>9s}" for nm in names)
          + " | limit, u, L per strategy")
    best = (min(base, key=lambda b: float(np.sum(rows[b][0]))) if base else None)
    for t in range(n):
        fit_mm = float(rows["fit"][0][t])
        base_mm = float(rows[best][0][t]) if best else math.inf
        if not (fit_mm > base_mm + 1.0 or (a.all and max(rows[nm][0][t] for nm in names) > 0)):
            continue
        cells = "; ".join(f"{nm} {limit_name(int(rows[nm][1][t]))} u {rows[nm][2][t]:.2f} "
                          f"L {rows[nm][3][t]:.2f}" for nm in names)
        print(f"  t{t:<5d} | " + " ".join(f"{rows[nm][0][t]:9.1f}" for nm in names)
              + f" | {cells}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
