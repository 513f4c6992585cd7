"""Quality of the redundancy fit on three paths, against the targets of issue 5.

    python benchmarks/fit_quality.py [--samples 5000] [--seed 1] [--weightings] [--cli]

For the built-in car door, a hood (spray axis nearly straight down: task frame) and a panel off
to the side (rapidgen.paths.panels), it runs the whole fit (rapidgen.fit.pathfit.fit_model) and
prints:

- held-out RMS and max of phi_fit - phi* (deg) on samples the fit never saw, and the terms;
- on held-out samples: U(phi_fit) / U(phi_sample), mean and 5th percentile;
- along the path: U(phi_fit) / U(phi*) and W(phi_fit) / W(phi*), mean and min (phi* of the same
  family, W = U * L the criterion with the axis-range factor);
- against phi = 0: the poses where phi = 0 is infeasible, and U_fit / U_0 at the feasible pose
  where U_0 is lowest (the paper's "+400 % at the second turn" figure);
- the fit's wall time.

``--weightings`` repeats the car door with every least-squares weighting; ``--cli`` times the
``rapidgen fit`` command itself (a fresh process, 5000 samples), the figure the 10 s target is
about. ``--capacity`` fits the car door's samples with full polynomials of degree 2 to 4 in all
five variables (21 to 126 terms, no selection): an in-sample lower bound on what any fit in the
polynomial part of this function space can do.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from rapidgen.fit.pathfit import FitOutcome, fit_model
from rapidgen.paths.cardoor import car_door_path
from rapidgen.paths.panels import hood_path, side_path
from rapidgen.paths.taskpath import TaskPath
from rapidgen.robot.spec import load_robot
from rapidgen.robot.tooldata import default_tool

TARGETS = {"rms_deg": 2.0, "terms": 12, "u_ratio_mean": 0.99, "u_ratio_min": 0.97,
           "cli_seconds": 10.0}


def _fmt(v: object, f: str = ".3f") -> str:
    return "n/a" if v is None else format(v, f)


def run_one(path: TaskPath, samples: int, seed: int, weighting: str = "none") -> FitOutcome:
    return fit_model(path, default_tool(), load_robot(), samples=samples, seed=seed,
                     progress=False, weighting=weighting)


def report(name: str, out: FitOutcome) -> list[str]:
    e = out.model.errors
    c = e["path"]
    h = e["held_out_ratios"]
    sp = out.model.report["spread"]
    ok = lambda cond: "ok " if cond else "MISS"  # noqa: E731
    lines = [
        f"{name}: {len(out.model.terms)} terms, {out.model.samples} samples, family "
        f"cfx={out.model.branch['cfx']}, weighting {e['weighting']}, "
        f"{out.timings['total_s']:.1f} s",
        f"  [{ok(e['rms_deg'] <= TARGETS['rms_deg'])}] held-out RMS {e['rms_deg']:.2f} deg "
        f"(max {e['max_deg']:.1f}) on {e['held_out']} samples; target <= 2 deg",
        f"         held-out U(fit)/U(sample) mean {h['u_ratio_mean']:.3f}, 5th pct "
        f"{h['u_ratio_p05']:.3f}; W mean {h['w_ratio_mean']:.3f}",
        f"  [{ok((c['u_ratio_mean'] or 0) >= TARGETS['u_ratio_mean'])}] path U(fit)/U(phi*) mean "
        f"{_fmt(c['u_ratio_mean'])}; target >= 0.99",
        f"  [{ok((c['u_ratio_min'] or 0) >= TARGETS['u_ratio_min'])}] path U(fit)/U(phi*) min "
        f"{_fmt(c['u_ratio_min'])}; target >= 0.97",
        f"         path W(fit)/W(phi*) mean {_fmt(c['w_ratio_mean'])}, min "
        f"{_fmt(c['w_ratio_min'])}; phi error RMS {c['phi_rms_deg']:.2f} deg; fit infeasible "
        f"at {c['fit_infeasible_points']} poses; closest axis to its range end: axis "
        f"{c['min_axis_margin_axis']} at {c['min_axis_margin_deg']:.1f} deg",
        f"         phi = 0 infeasible at {c['phi0_infeasible_points']} of {c['points']} poses; "
        f"U_fit/U_0 at the worst feasible phi = 0 pose "
        f"{_fmt(c['u_fit_over_u0_at_worst_phi0_point'], '.2f')} (range "
        f"{_fmt(c['u_fit_over_u0_min'], '.2f')}..{_fmt(c['u_fit_over_u0_max'], '.2f')})",
        f"         sample spread: bins {', '.join(f'{v:.0%}' for v in sp['bins_occupied'])}; "
        f"acceptance {sp['acceptance']:.0%}; stuck chains {sp['stuck_fraction']:.1%}; "
        f"multi-valued {_fmt(e['multivalued_fraction'], '.2%')}",
    ]
    return lines


def capacity(out: FitOutcome) -> list[str]:
    """Full polynomials in u (all five variables) fitted to all samples, in-sample RMS."""
    from itertools import combinations_with_replacement

    ss = out.samples
    u = out.model.normalisation.apply(ss.s)
    phi = ss.phi
    lines = []
    for deg in (2, 3, 4):
        cols = [np.ones(len(u))]
        for d in range(1, deg + 1):
            for combo in combinations_with_replacement(range(5), d):
                cols.append(np.prod(u[:, combo], axis=1))
        A = np.stack(cols, axis=1)
        coef = np.linalg.lstsq(A, phi, rcond=None)[0]
        rms = math.degrees(float(np.sqrt(np.mean((A @ coef - phi) ** 2))))
        lines.append(f"  full polynomial of degree {deg} ({A.shape[1]} terms): in-sample RMS "
                     f"{rms:.2f} deg")
    return lines


def time_cli(samples: int, seed: int) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "rapidgen", "fit", "--samples", str(samples),
                        "--seed", str(seed), "-q", "-o", str(Path(tmp) / "m.json")], check=True)
        return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=5000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--weightings", action="store_true")
    ap.add_argument("--cli", action="store_true")
    ap.add_argument("--capacity", action="store_true")
    args = ap.parse_args()
    door = run_one(car_door_path(), args.samples, args.seed)
    for name, out in (("car door", door),
                      ("hood", run_one(hood_path(), args.samples, args.seed)),
                      ("side", run_one(side_path(), args.samples, args.seed))):
        print("\n".join(report(name, out)))
    if args.capacity:
        print("capacity of the function space on the car door's samples:")
        print("\n".join(capacity(door)))
    if args.weightings:
        for w in ("curvature", "loss"):
            print("\n".join(report(f"car door ({w})", run_one(car_door_path(), args.samples,
                                                               args.seed, w))))
    if args.cli:
        t = time_cli(args.samples, args.seed)
        flag = "ok " if t <= TARGETS["cli_seconds"] else "MISS"
        print(f"[{flag}] rapidgen fit --samples {args.samples}: {t:.1f} s wall (target < 10 s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
