"""Figs. 11-12 of a fig13_cavitating_jet run from its checkpoints alone (no VTK frames, no pyvista: the GPU
machine).  One column per checkpoint (periodic ckpt_*.h5, wall_limit.h5, final.h5; sorted by time, one per time):

* top row (Fig. 11): side view (x, z) of the nuclei in the slab |y| <= ``--slab`` around the jet axis, colour by
  radius, dots (nuclei grown past 2 R0 drawn larger), over the azimuthal vorticity omega_y = du_x/dz - du_z/dx of the with-nuclei fluid on the
  cell plane nearest y = 0 (``--no-vorticity``: nuclei only, no simulation is built);
* bottom row (Fig. 12): the wall seen from the nozzle, nuclei within ``--wall-band`` of the wall over the
  instantaneous wall-pressure map of the with-nuclei run (the checkpoint's fluid/wall_p).

    python tools/fig13_nuclei_snapshots.py RUN_DIR OUT.png [--device cuda] [--slab 2.5e-4] [--wall-band 2.5e-4]
                                           [--panels 6] [--title TEXT]

The vorticity needs the fluid's primitives: the run's case (from the checkpoint) is built once on ``--device``
and each checkpoint's state loaded into it (GPU memory of the run itself).  3D runs only.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def checkpoints(run: Path) -> list[tuple[float, Path]]:
    """(t, path) of the run's checkpoints that hold nuclei (tools/checkpoint_slices.checkpoints)."""
    here = str(Path(__file__).resolve().parent)  # tools/: on sys.path when run as a script, not when loaded by path
    if here not in sys.path:
        sys.path.insert(0, here)
    from checkpoint_slices import checkpoints as all_checkpoints

    return all_checkpoints(run, need="nuclei/pos")


def pick(items: list, panels: int) -> list:
    if len(items) <= panels:
        return items
    idx = np.unique(np.linspace(0, len(items) - 1, panels).round().astype(int))
    return [items[i] for i in idx]


def nuclei_of(path: Path) -> dict[str, np.ndarray]:
    with h5py.File(path, "r") as f:
        act = f["nuclei/active"][()].astype(bool)
        out = {"pos": f["nuclei/pos"][()][act], "R": f["nuclei/R"][()][act], "R0": f["nuclei/R0"][()][act],
               "t": float(f["sim/t"][()])}
        out["wall_p"] = f["fluid/wall_p"][()] if "fluid/wall_p" in f else None
        out["case"] = json.loads(f.attrs["case"])
    return out


class Vorticity:
    """omega_y on the plane nearest y = 0 of each checkpoint's with-nuclei fluid (the case built once)."""

    def __init__(self, case_dict: dict, device: str):
        from gpucav.config import Case
        from gpucav.device import select
        from gpucav.simulation import build_simulation

        self.sim = build_simulation(Case.from_dict(case_dict).checked(), select(device))
        g = self.sim.fluid.solver.grid
        self.x, self.y, self.z = g.centers(0), g.centers(1), g.centers(2)
        self.j = int(np.argmin(np.abs(self.y)))

    def __call__(self, path: Path) -> np.ndarray:
        from gpucav.io import h5

        state, _ = h5.read_checkpoint(path)
        self.sim.load_state_dict(state)
        self.sim.fluid._prim = None  # the primitives of this state
        u = self.sim.fluid.primitives()["u"]  # (3, nz, ny, nx)
        ux, uz = u[0][:, self.j, :], u[2][:, self.j, :]
        return np.gradient(ux, self.z, axis=0) - np.gradient(uz, self.x, axis=1)  # (nz, nx)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--slab", type=float, default=2.5e-4, help="half-thickness of the side view's slab |y| [m]")
    ap.add_argument("--wall-band", type=float, default=2.5e-4, help="nuclei this close to the wall in the wall view [m]")
    ap.add_argument("--panels", type=int, default=6)
    ap.add_argument("--no-vorticity", action="store_true")
    ap.add_argument("--title", default="")
    a = ap.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    items = pick(checkpoints(a.run), a.panels)
    if not items:
        print(f"no checkpoint with nuclei under {a.run / 'checkpoints'}")
        return 1
    snaps = [nuclei_of(p) for _t, p in items]
    case = snaps[0]["case"]
    axes = case["fluid"]["axes"]
    if len(axes) != 3:
        print("3D runs only")
        return 1
    (x0, x1), (y0, y1), (z0, z1) = ((ax["lo"], ax["hi"]) for ax in axes)
    vort = None if a.no_vorticity else Vorticity(case, a.device)
    r_all = np.concatenate([s["R"] for s in snaps if len(s["R"])] or [np.zeros(1)])
    vmax = float(np.percentile(r_all, 99.5)) if r_all.size else 1.0
    mm = 1e3
    n = len(snaps)

    def size(r: np.ndarray, r0: np.ndarray) -> np.ndarray:  # marker area [pt^2]: dots for a dense cloud, and
        # nuclei grown past twice their equilibrium radius drawn larger
        return 0.03 + 12.0 * min(1.0, 2000.0 / max(len(r), 1)) * (r / vmax) ** 2 + 8.0 * (r > 2.0 * r0) * np.minimum(r / vmax, 1.0)

    fig, ax = plt.subplots(2, n, figsize=(3.3 * n, 7.2), squeeze=False, layout="constrained")
    sc = None
    for c, ((_t, path), s) in enumerate(zip(items, snaps)):
        p, R, R0 = s["pos"], s["R"], s["R0"]
        top, bot = ax[0, c], ax[1, c]
        if vort is not None:
            om = vort(path)
            lim = float(np.percentile(np.abs(om), 99.0)) or 1.0
            top.pcolormesh(vort.x * mm, vort.z * mm, om, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="auto",
                           alpha=0.6, rasterized=True)
        sel = np.abs(p[:, 1]) <= a.slab
        o = np.argsort(R[sel])
        sc = top.scatter(p[sel][o, 0] * mm, p[sel][o, 2] * mm, c=R[sel][o] * 1e6, s=size(R[sel][o], R0[sel][o]),
                         cmap="viridis", vmin=0.0, vmax=vmax * 1e6, linewidths=0)
        top.set_xlim(x0 * mm, x1 * mm), top.set_ylim(z0 * mm, z1 * mm), top.set_aspect("equal")
        top.set_title(f"t = {s['t'] * 1e6:.2f} us: {sel.sum()} of {len(R)} nuclei\nin |y| <= {a.slab * mm:g} mm",
                      fontsize=8)
        top.set_xlabel("x [mm]"), top.set_ylabel("z [mm] (wall on top)")
        if s["wall_p"] is not None:
            wp_ = s["wall_p"]
            im = bot.imshow(wp_ / 1e6, origin="lower", extent=[x0 * mm, x1 * mm, y0 * mm, y1 * mm], cmap="magma")
            fig.colorbar(im, ax=bot, label="wall pressure [MPa]", shrink=0.8)
        near = p[:, 2] >= z1 - a.wall_band
        o = np.argsort(R[near])
        bot.scatter(p[near][o, 0] * mm, p[near][o, 1] * mm, c=R[near][o] * 1e6, s=size(R[near][o], R0[near][o]),
                    cmap="viridis", vmin=0.0, vmax=vmax * 1e6, linewidths=0)
        bot.set_xlim(x0 * mm, x1 * mm), bot.set_ylim(y0 * mm, y1 * mm), bot.set_aspect("equal")
        bot.set_title(f"{near.sum()} nuclei within {a.wall_band * mm:g} mm\nof the wall", fontsize=8)
        bot.set_xlabel("x [mm]"), bot.set_ylabel("y [mm]")
    if sc is not None:
        fig.colorbar(sc, ax=ax[0, :].tolist(), label="nucleus radius R [um]", shrink=0.8)
    fig.suptitle(a.title or "fig13_cavitating_jet from its checkpoints: nuclei by radius over omega_y (top, Fig. 11),\n"
                 "near the wall over the wall pressure (bottom, Fig. 12)", fontsize=9)
    fig.savefig(a.out, dpi=100)
    times = ", ".join(f"{s['t'] * 1e6:.2f}" for s in snaps)
    print(f"wrote {a.out} ({n} checkpoints: t = {times} us)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
