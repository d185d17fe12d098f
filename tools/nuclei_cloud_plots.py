"""Pictures of a nuclei cloud run from its VTK frames (bubble_cloud_collapse, bubble_cloud_near_wall).

    python tools/nuclei_cloud_plots.py RUN_DIR [--times 1.6e-6,2.2e-6,2.4e-6] [--out cloud.png]
           [--mirror x,y,z] [--slice z=0]

Top row: the nuclei at the frames nearest to the given times, mirrored across the run's symmetry planes
(``--mirror``: the axes whose lo face is one; the whole cloud of an octant run), marker area ~ R^2, colour R / R0.
Bottom row: the fluid pressure on a grid plane (``--slice``, e.g. z=0 for the cloud's mid-plane, y=0 for a wall
case's vertical plane), mirrored the same way, with the nuclei within one cell of it.  Needs the run's
``output.vtk_frames`` > 0 (nuclei.pvd, fluid.pvd).
"""
from __future__ import annotations

import argparse
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pyvista as pv  # noqa: E402

AX = "xyz"


def frames(run: Path, stream: str) -> list[tuple[float, Path]]:
    text = (run / f"{stream}.pvd").read_text()
    return [(float(t), run / f) for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', text)]


def nearest(fr: list[tuple[float, Path]], t: float) -> tuple[float, Path]:
    return min(fr, key=lambda e: abs(e[0] - t))


def mirrored(pts: np.ndarray, vals: np.ndarray, axes: list[int]) -> tuple[np.ndarray, np.ndarray]:
    P, V = pts, vals
    for a in axes:
        Q = P.copy()
        Q[:, a] = -Q[:, a]
        P, V = np.concatenate([P, Q]), np.concatenate([V, V])
    return P, V


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--times", default="1.6e-6,2.2e-6,2.4e-6")
    ap.add_argument("--out", default="")
    ap.add_argument("--mirror", default="x,y,z")
    ap.add_argument("--slice", default="z=0")
    ap.add_argument("--R0", type=float, default=2e-6)
    a = ap.parse_args()
    run = Path(a.run)
    axes = [AX.index(c) for c in a.mirror.split(",") if c]
    sa, sv = a.slice.split("=")
    sa, sv = AX.index(sa), float(sv)
    nuc, flu = frames(run, "nuclei"), frames(run, "fluid")
    times = [float(v) for v in a.times.split(",")]
    fig = plt.figure(figsize=(4.2 * len(times), 8.2))
    rmax = None
    for col, t in enumerate(times):
        tn, fn = nearest(nuc, t)
        cloud = pv.read(fn)
        pts, R = mirrored(np.asarray(cloud.points), np.asarray(cloud.point_data["R"]), axes)
        ax = fig.add_subplot(2, len(times), col + 1, projection="3d")
        sc = ax.scatter(pts[:, 0] * 1e6, pts[:, 1] * 1e6, pts[:, 2] * 1e6, s=6.0 * (R / a.R0) ** 2, c=R / a.R0,
                        cmap="viridis", vmin=0.0, vmax=2.5, depthshade=True)
        if rmax is None:  # the same box for every frame: the first frame's extent
            rmax = [(float(pts[:, b].min()) * 1e6 * 1.05, float(pts[:, b].max()) * 1e6 * 1.05) for b in range(3)]
            rmax = [(min(lo, 0.0), hi) for lo, hi in rmax]
        ax.set_xlim(*rmax[0]), ax.set_ylim(*rmax[1]), ax.set_zlim(*rmax[2])
        ax.set_title(f"t = {tn * 1e6:.2f} us, nuclei (R / R0)", fontsize=9)
        ax.set_xlabel("x [um]", fontsize=7), ax.set_ylabel("y [um]", fontsize=7), ax.set_zlabel("z [um]", fontsize=7)
        ax.tick_params(labelsize=6)
        if col == len(times) - 1:
            fig.colorbar(sc, ax=ax, shrink=0.6, label="R / R0")
        tf, ff = nearest(flu, t)
        grid = pv.read(ff)
        nx, ny, nz = (d - 1 for d in grid.dimensions)
        p = np.asarray(grid.cell_data["p"]).reshape(nz, ny, nx) if "p" in grid.cell_data else \
            np.asarray(grid.point_data["p"]).reshape(nz + 1, ny + 1, nx + 1)
        faces = [np.asarray(grid.x), np.asarray(grid.y), np.asarray(grid.z)]
        centres = [0.5 * (f[1:] + f[:-1]) for f in faces]
        k = int(np.argmin(np.abs(centres[sa] - sv)))
        plane = np.take(p, k, axis=2 - sa)  # (rows: the higher remaining axis, cols: the lower)
        u, v = [b for b in range(3) if b != sa]
        cu, cv = centres[u], centres[v]
        if u in axes:
            plane, cu = np.concatenate([plane[:, ::-1], plane], axis=1), np.concatenate([-cu[::-1], cu])
        if v in axes:
            plane, cv = np.concatenate([plane[::-1], plane], axis=0), np.concatenate([-cv[::-1], cv])
        ax2 = fig.add_subplot(2, len(times), len(times) + col + 1)
        lim = max(float(np.abs(plane - 1e5).max()), 1.0)
        im = ax2.pcolormesh(cu * 1e6, cv * 1e6, (plane - 1e5) / 1e3, cmap="RdBu_r", vmin=-lim / 1e3, vmax=lim / 1e3,
                            shading="nearest")
        near = np.abs(pts[:, sa] - sv) < (faces[sa][1] - faces[sa][0])
        ax2.scatter(pts[near, u] * 1e6, pts[near, v] * 1e6, s=4.0 * (R[near] / a.R0) ** 2, facecolors="none",
                    edgecolors="k", linewidths=0.5)
        ax2.set_aspect("equal")
        ax2.set_title(f"p - 0.1 MPa [kPa] on {AX[sa]} = {sv * 1e6:g} um, t = {tf * 1e6:.2f} us", fontsize=8)
        ax2.set_xlabel(f"{AX[u]} [um]", fontsize=7), ax2.set_ylabel(f"{AX[v]} [um]", fontsize=7)
        ax2.tick_params(labelsize=6)
        fig.colorbar(im, ax=ax2, shrink=0.8)
    fig.tight_layout()
    out = Path(a.out) if a.out else run / "cloud.png"
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
