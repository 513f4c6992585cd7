"""PNG plots of a :class:`rapidgen.sim.simulate.Simulation` (the paper's Figs. 6 to 10).

matplotlib with the Agg backend (no screen needed). Axes are labelled with units: time in s,
manipulability U = |det J| in m^3, joint speeds in deg/s, positions in mm.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

if TYPE_CHECKING:
    from rapidgen.sim.simulate import Simulation

_STYLE = {
    "phi0": {"color": "tab:blue", "ls": "-.", "lw": 1.6},
    "fit": {"color": "tab:green", "ls": "-", "lw": 2.0},
    "family_max": {"color": "tab:red", "ls": "--", "lw": 1.6},
    "global_max": {"color": "tab:purple", "ls": ":", "lw": 1.4},
}


def _pyplot():  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:  # type: ignore[no-untyped-def]
    from rapidgen.fileio import atomic_write_files

    buf = __import__("io").BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    _pyplot().close(fig)
    atomic_write_files({path: buf.getvalue()})
    return path


def plot_manipulability(sim: Simulation, path: Path) -> Path:
    """Fig. 8: U over time for every strategy, and U(fit) / U(family max) below it."""
    from rapidgen.sim.simulate import LABELS

    plt = _pyplot()
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1.3]})
    for name, r in sim.results.items():
        st = _STYLE[name]
        ax.plot(sim.t, r.U, label=LABELS[name], color=st["color"], ls=st["ls"], lw=st["lw"])
    infeasible = ~sim.results["phi0"].feasible
    if infeasible.any():
        ymax = np.nanmax([np.nanmax(r.U) for r in sim.results.values()])
        ax.fill_between(sim.t, 0, ymax, where=infeasible, color="tab:blue", alpha=0.08,
                        label="phi = 0 infeasible (axis range / reach)")
    ax.set_ylabel("manipulability U = |det J| (m^3)")
    ax.set_title("Manipulability along the path")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    ax2.plot(sim.t, sim.ratio("fit"), color="tab:green", label="U(fit) / U(family max)")
    ax2.plot(sim.t, sim.ratio("phi0"), color="tab:blue", ls="-.", label="U(phi=0) / U(family max)")
    ax2.axhline(0.97, color="gray", lw=0.8, ls=":")
    ax2.set_ylabel("ratio")
    ax2.set_xlabel("time (s)")
    ax2.set_ylim(0, 1.1)
    ax2.legend(loc="lower right", fontsize=8)
    ax2.grid(alpha=0.3)
    return _save(fig, path)


def plot_joint_speed(sim: Simulation, path: Path) -> Path:
    """Fig. 9: ||qdot|| over time for every strategy."""
    from rapidgen.sim.simulate import LABELS

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for name in ("phi0", "fit", "family_max"):
        r = sim.results[name]
        st = _STYLE[name]
        ax.plot(sim.t, np.degrees(r.qdot_norm), label=LABELS[name], color=st["color"],
                ls=st["ls"], lw=st["lw"])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("joint speed norm ||qdot|| (deg/s)")
    ax.set_title("Norm of joint velocities")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_axis_speeds(sim: Simulation, path: Path) -> Path:
    """Every axis' speed against its limit, for phi = 0 and the fit."""
    plt = _pyplot()
    fig, axes = plt.subplots(3, 2, figsize=(10, 7.5), sharex=True)
    limits = np.degrees(sim.robot.qd_max)
    for i, ax in enumerate(axes.flat):
        for name in ("phi0", "fit"):
            st = _STYLE[name]
            ax.plot(sim.t, np.abs(np.degrees(sim.results[name].qdot[:, i])), color=st["color"],
                    ls=st["ls"], lw=1.3, label="phi = 0" if name == "phi0" else "fit")
        ax.axhline(limits[i], color="black", lw=1.0, ls="--", label="axis speed limit")
        ax.set_title(f"axis {i + 1}", fontsize=9)
        ax.set_ylabel("|speed| (deg/s)", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    return _save(fig, path)


def _ellipsoid_mesh(center: NDArray[np.float64], M: NDArray[np.float64], scale: float,
                    n: int = 14) -> tuple[NDArray[np.float64], ...]:
    """Surface of the ellipsoid {x : x^T (M)^-1 x = 1} scaled by ``scale``, about ``center``."""
    w, V = np.linalg.eigh(M)
    radii = np.sqrt(np.clip(w, 0.0, None)) * scale
    u = np.linspace(0, 2 * np.pi, n)
    v = np.linspace(0, np.pi, n // 2 + 1)
    xs = np.outer(np.cos(u), np.sin(v))
    ys = np.outer(np.sin(u), np.sin(v))
    zs = np.outer(np.ones_like(u), np.cos(v))
    pts = np.stack([xs, ys, zs], -1) * radii
    pts = pts @ V.T + center
    return pts[..., 0], pts[..., 1], pts[..., 2]


def plot_ellipsoids(sim: Simulation, path: Path, n_ellipsoids: int = 14,
                    door: bool = False) -> Path:
    """Figs. 6 and 7: translational manipulability ellipsoids J_v J_v^T along the path (mm),
    for phi = 0 and for the fit, with U at each ellipsoid. The ellipsoids are scaled for
    display; their relative sizes are true."""
    from rapidgen.sim.simulate import task_for_model

    plt = _pyplot()
    task = task_for_model(sim.model, sim.robot)
    idx = np.linspace(0, sim.t.size - 1, n_ellipsoids).round().astype(int)
    fig = plt.figure(figsize=(12, 5.5))
    mats: dict[str, NDArray[np.float64]] = {}
    for name in ("phi0", "fit"):
        q = sim.results[name].q[idx]
        J = task.jacobian(np.nan_to_num(q))
        Jv = J[:, :3, :]
        mats[name] = np.where(np.isfinite(q).all(axis=1)[:, None, None],
                              Jv @ np.swapaxes(Jv, -1, -2), np.nan)
    largest = np.nanmax([np.sqrt(np.nanmax(np.linalg.eigvalsh(np.nan_to_num(m))))
                         for m in mats.values()])
    scale = 40.0 / max(largest, 1e-9)  # the largest semi-axis drawn 40 mm long
    P = sim.p * 1000.0
    for k, name in enumerate(("fit", "phi0")):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        if door:
            from rapidgen.paths.cardoor import DOOR_V, DOOR_Y, door_point

            yy, vv = np.meshgrid(np.linspace(*DOOR_Y, 15), np.linspace(*DOOR_V, 11))
            skin = door_point(yy, vv) * 1000
            ax.plot_surface(skin[..., 0] + 8, skin[..., 1], skin[..., 2],
                            color="lightgray", alpha=0.35, linewidth=0)
        ax.plot(P[:, 0], P[:, 1], P[:, 2], color="black", lw=1.0)
        U = sim.results[name].U[idx]
        for j, i in enumerate(idx):
            M = mats[name][j]
            if not np.isfinite(M).all():
                ax.scatter(P[i, 0], P[i, 1], P[i, 2], color="red", marker="x", s=30)
                continue
            X, Y, Z = _ellipsoid_mesh(P[i], M, scale)
            ax.plot_surface(X, Y, Z, color="tab:green" if name == "fit" else "tab:blue",
                            alpha=0.55, linewidth=0)
            ax.text(P[i, 0] - 60, P[i, 1], P[i, 2] + 25, f"{1000 * U[j]:.0f}", fontsize=6)
        title = ("phi = -p(s): optimal redundancy resolution" if name == "fit"
                 else "phi = 0: non-optimal (x = infeasible)")
        ax.set_title(f"{title}\nlabels: U x 1000 (m^3)", fontsize=9)
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_zlabel("z (mm)")
        ax.view_init(elev=12, azim=-160)
        ax.set_box_aspect((0.6, 1.4, 1.0))
    return _save(fig, path)


def plot_executed(sim: Simulation, executed: Mapping[str, NDArray[np.float64] | float],
                  path: Path) -> Path:
    """Fig. 10: the manipulability the controller model executed against the simulated one."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(sim.t, sim.results["fit"].U, color="tab:green", ls="--", lw=1.6,
            label="fit, simulated (p applied at every step)")
    t = np.asarray(executed["t"])
    ax.plot(t, np.asarray(executed["U_executed"]), color="tab:green", lw=1.0, alpha=0.9,
            label="fit, executed (generated RAPID, controller model log)")
    ax.plot(sim.t, sim.results["phi0"].U, color="tab:blue", ls="-.", lw=1.2,
            label="phi = 0, simulated")
    diff = float(executed["max_abs_diff"])
    ax.set_title(f"Executed vs simulated manipulability (largest difference {diff:.2e} m^3)")
    ax.set_xlabel("time along the path (s)")
    ax.set_ylabel("manipulability U (m^3)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_all(sim: Simulation, out_dir: Path, executed: Mapping[str, FloatArray | float] | None
             = None, door: bool = False) -> dict[str, Path]:
    """Write the PNG plots into ``out_dir``; returns name -> path."""
    out: dict[str, Path] = {}
    out["manipulability"] = plot_manipulability(sim, out_dir / "manipulability.png")
    out["joint_speed"] = plot_joint_speed(sim, out_dir / "joint_speed.png")
    out["axis_speeds"] = plot_axis_speeds(sim, out_dir / "axis_speeds.png")
    out["ellipsoids"] = plot_ellipsoids(sim, out_dir / "ellipsoids.png", door=door)
    if executed is not None:
        out["executed"] = plot_executed(sim, executed, out_dir / "executed.png")
    return out


def plot_film(mesh: object, maps: dict[str, tuple[FloatArray, NDArray[np.bool_]]],
              file: Path) -> Path:
    """Film thickness maps (um) side by side, one per strategy, over the mesh's flat
    coordinates (mm); faces outside the painted area are shown pale."""
    from rapidgen.sim.film import Mesh

    assert isinstance(mesh, Mesh)
    n = len(maps)
    plt = _pyplot()
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.8), squeeze=False)
    uv = mesh.uv * 1000.0
    vmax = max(float(np.percentile(t[m], 99)) if m.any() else 1.0 for t, m in maps.values())
    im = None
    for ax, (label, (thick, mask)) in zip(axes[0], maps.items(), strict=True):
        shown = np.where(mask, thick, np.nan)
        im = ax.tripcolor(uv[:, 0], uv[:, 1], mesh.faces, facecolors=shown, cmap="viridis",
                          vmin=0.0, vmax=vmax)
        ax.set_title(label, fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlabel("mm")
    if im is not None:
        fig.colorbar(im, ax=list(axes[0]), label="film (um)", shrink=0.8)
    fig.suptitle("Paint film over the painted area (within R/2 of the TCP trace)", fontsize=10)
    return _save(fig, file)
