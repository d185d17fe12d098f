"""BEM outputs: the bubble surface as pyvista PolyData and the paper-style plots (Figs. 3, 4, 6)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.plots import figure as _figure
from ..io.plots import save_figure as _save


def surface_polydata(ev, n_theta: int = 48):
    """Surface of revolution of the meridian, with phi, dphi/dn and velocity as point data."""
    import pyvista as pv  # optional heavy dependency, only for VTK output

    r, z = ev.geo.r, ev.geo.z
    n = r.size
    th = np.linspace(0.0, 2 * np.pi, n_theta, endpoint=False)
    c, s = np.cos(th), np.sin(th)
    pts = np.stack([np.outer(r, c).ravel(), np.outer(r, s).ravel(), np.repeat(z, n_theta)], axis=1)
    i = np.arange(n - 1)[:, None]
    j = np.arange(n_theta)[None, :]
    a = i * n_theta + j
    b = i * n_theta + (j + 1) % n_theta
    quads = np.stack([np.full(a.size, 4), a.ravel(), b.ravel(), (b + n_theta).ravel(), (a + n_theta).ravel()], 1)
    mesh = pv.PolyData(pts, quads.ravel())
    rep = lambda f: np.repeat(np.asarray(f, dtype=float), n_theta)  # noqa: E731
    mesh.point_data["phi"] = rep(ev.phi)
    mesh.point_data["dphi_dn"] = rep(ev.q)
    vel = np.stack([np.outer(ev.ur, c).ravel(), np.outer(ev.ur, s).ravel(), rep(ev.uz)], axis=1)
    mesh.point_data["velocity"] = vel
    mesh.field_data["time"] = np.array([ev.t])
    return mesh.clean()


def make_plots(module, out_dir) -> list[Path]:
    """Fig. 3 contours (growth / collapse), Fig. 4 jet velocity, Fig. 6 wall pressure, R_eq(t)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    h = {k: np.asarray(v) for k, v in module.history.items()}
    paths = []
    t_us = h["t"] * 1e6
    name = module.case.name

    fig, axes = _figure(1, 2, figsize=(10, 4.8), sharey=True)
    t_max = module.t_R_max
    for t, r, z in module.contours:
        ax = axes[0] if t <= t_max else axes[1]
        for sgn in (1, -1):
            ax.plot(sgn * r * 1e6, z * 1e6, lw=0.7, color="tab:blue" if t <= t_max else "tab:red")
    for ax, title in zip(axes, ("(a) growth", "(b) collapse")):
        if module.phys.wall:
            ax.axhline(0.0, color="k", lw=2)
        ax.set_aspect("equal")
        ax.set_xlabel("r [um]")
        ax.set_title(title)
    axes[0].set_ylabel("z [um] (wall at z = 0)")
    fig.suptitle(f"{name}: BEM contours every {module.cfg.contour_every} steps")
    paths.append(_save(fig, out / "bem_contours.png"))

    fig, ax = _figure(figsize=(6.4, 4.0))
    late = h["t"] >= module.t_R_max  # collapse phase: the pole speed before and after the jet forms
    ax.plot(t_us[late], h["jet_tip_velocity"][late], "--", lw=1, label="far pole (jet tip once involuted)")
    ax.plot(t_us, h["jet_velocity"], "-", lw=1.5, label="eq. 33, reversed-curvature jet volume (paper)")
    ax.plot(t_us, h["jet_velocity_rim"], ":", lw=1.5, label="eq. 33, volume closed at the rim")
    ax.set_xlabel("time [us]")
    ax.set_ylabel("jet velocity toward the wall [m/s]")
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8)
    ax.set_title(f"{name}: re-entrant jet (Fig. 4 style)")
    paths.append(_save(fig, out / "bem_jet_velocity.png"))

    if module.phys.wall and np.isfinite(h["p_wall"]).any():
        fig, ax = _figure(figsize=(6.4, 4.0))
        ph = np.asarray(module.probe_history)
        for k, rk in enumerate(module.probes):
            ax.plot(t_us, ph[:, k] / 1e6, label=f"r = {rk * 1e6:.1f} um")
        ax.set_xlabel("time [us]")
        ax.set_ylabel("wall pressure [MPa]")
        ax.legend()
        ax.set_title(f"{name}: wall pressure (incompressible BEM)")
        paths.append(_save(fig, out / "bem_wall_pressure.png"))

    fig, ax = _figure(figsize=(6.4, 4.0))
    ax.plot(t_us, h["R_eq"] * 1e6)
    ax.set_xlabel("time [us]")
    ax.set_ylabel("equivalent radius [um]")
    ax.set_title(f"{name}: equivalent radius")
    paths.append(_save(fig, out / "bem_radius.png"))
    return paths


__all__ = ["surface_polydata", "make_plots"]
