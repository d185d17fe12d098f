"""Snapshots of tracked nuclei from a run's VTK frames (paper Figs. 11-12): points coloured by radius over the flow.

Reads ``nuclei.pvd`` (points with point data ``R``) and, when present, ``fluid.pvd`` (cell data
``vorticity_z``, ``alpha_<gas>``) from a run directory; pyvista and matplotlib are imported here only.  On an r-z
grid the nuclei (3D points, z along the axis) are drawn at (r, z) = (sqrt(x^2 + y^2), z) over the azimuthal
vorticity; on a 3D grid at (x, z), a side view, over nothing.  Cells whose gas volume fraction exceeds 1/2
(resolved cavities, e.g. converted nuclei) are outlined.
"""
from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from .plots import figure, save_figure


def _frames(pvd: Path) -> list[tuple[float, Path]]:
    if not pvd.is_file():
        return []
    rows = re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd.read_text())
    return [(float(t), pvd.parent / f) for t, f in rows]


def nuclei_snapshots(run_dir: str | os.PathLike, path: str | os.PathLike, *, panels: int = 6,
                     length_unit: float = 1e-3, unit_name: str = "mm", title: str = "") -> Path | None:
    """Up to ``panels`` frames evenly chosen from the run (t = 0 left out when there are more): nuclei at
    (r, z) or (x, z), size and colour by radius.  Returns the PNG path, or None without nuclei frames (then
    pyvista is not imported: a run without VTK output draws its other plots where pyvista is missing)."""
    run = Path(run_dir)
    nuc = _frames(run / "nuclei.pvd")
    if not nuc:  # no VTK frames (e.g. output.vtk_frames=0 where pyvista is missing): nothing to draw
        return None
    import pyvista as pv  # noqa: PLC0415  (optional heavy dependency, needed only to read the frames)
    fluid = dict(_frames(run / "fluid.pvd"))
    if len(nuc) > panels:
        pick = np.unique(np.linspace(1, len(nuc) - 1, panels).round().astype(int))
        nuc = [nuc[i] for i in pick]
    clouds = [(t, pv.read(str(f))) for t, f in nuc]
    r_all = np.concatenate([c.point_data["R"] for _, c in clouds if c.n_points] or [np.zeros(1)])
    vmax = float(np.percentile(r_all, 99.5)) if r_all.size else 1.0
    ncol = min(3, len(clouds))
    nrow = (len(clouds) + ncol - 1) // ncol
    fig, axes = figure(nrow, ncol, figsize=(4.2 * ncol, 3.8 * nrow), squeeze=False, layout="constrained")
    sc = None
    for ax, (t, cloud) in zip(axes.ravel(), clouds):
        grid = pv.read(str(fluid[t])) if t in fluid else None
        rz = grid is not None and grid.dimensions[2] == 2 and grid.dimensions[1] > 2  # one-cell-thick: 2D
        if grid is not None and rz:
            x, y = np.asarray(grid.x), np.asarray(grid.y)
            shape = (len(y) - 1, len(x) - 1)
            if "vorticity_z" in grid.cell_data:
                om = np.asarray(grid.cell_data["vorticity_z"]).reshape(shape)
                lim = float(np.percentile(np.abs(om), 99.0)) or 1.0
                ax.pcolormesh(x / length_unit, y / length_unit, om, cmap="RdBu_r", vmin=-lim, vmax=lim,
                              shading="flat", alpha=0.6)
            for name in grid.cell_data:
                if name.startswith("alpha_") and name not in ("alpha_water", "alpha_liquid"):
                    a = np.asarray(grid.cell_data[name]).reshape(shape)
                    if a.max() > 0.5:
                        xc, yc = 0.5 * (x[1:] + x[:-1]), 0.5 * (y[1:] + y[:-1])
                        ax.contour(xc / length_unit, yc / length_unit, a, levels=[0.5], colors="k", linewidths=0.8)
        if cloud.n_points:
            p = np.asarray(cloud.points)
            R = np.asarray(cloud.point_data["R"])
            h = np.hypot(p[:, 0], p[:, 1]) if rz or grid is None else p[:, 0]
            order = np.argsort(R)
            sc = ax.scatter(h[order] / length_unit, p[order, 2] / length_unit, c=R[order] * 1e6,
                            s=0.3 + 30 * (R[order] / vmax) ** 2,
                            cmap="viridis", vmin=0.0, vmax=vmax * 1e6, linewidths=0)
        ax.set_title(f"t = {t * 1e6:.1f} us, {cloud.n_points} nuclei", fontsize=9)
        ax.set_xlabel(f"{'r' if rz else 'x'} [{unit_name}]"), ax.set_ylabel(f"z [{unit_name}]")
        ax.set_aspect("equal")
    for ax in axes.ravel()[len(clouds):]:
        ax.axis("off")
    if sc is not None:
        fig.colorbar(sc, ax=axes.ravel().tolist(), label="nucleus radius R [um]", shrink=0.9)
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)


__all__ = ["nuclei_snapshots"]
