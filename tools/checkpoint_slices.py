"""Pictures of a 3D (or 2D) fluid run from its checkpoints alone (no VTK frames, no pyvista: the GPU machine):
one column per checkpoint (sorted by time, one per time), the gas volume fraction (top) and the pressure
(bottom) on the cell plane nearest ``--y`` (3D: the x-z plane; 2D: the whole x-y plane), with the dirt
particle's outline (a cube / sphere of the case, at the checkpoint's position and orientation) when there is one.

    python tools/checkpoint_slices.py RUN_DIR OUT.png [--device cuda] [--y 0] [--panels 6] [--title TEXT]

The run's case (from the checkpoint) is built once on ``--device`` and each checkpoint's state loaded into it, so
that the fluid's own primitives are drawn (GPU memory of the run itself).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def checkpoints(run: Path, need: str | None = None) -> list[tuple[float, Path]]:
    """(t, path) of the run's checkpoints, sorted by time, one per time (final.h5 preferred), MPI pieces left out
    (the index file is read instead); with ``need``, only those holding that dataset (e.g. 'nuclei/pos')."""
    by_t: dict[float, Path] = {}
    for p in sorted((run / "checkpoints").glob("*.h5")):
        if ".p0" in p.name:
            continue
        try:
            with h5py.File(p, "r") as f:
                t = float(f["sim/t"][()])
                if need is not None and need not in f:
                    continue
        except (OSError, KeyError):
            continue
        if t not in by_t or p.name == "final.h5":
            by_t[t] = p
    return sorted(by_t.items())


def pick(items: list, panels: int) -> list:
    if len(items) <= panels:
        return items
    idx = np.unique(np.linspace(0, len(items) - 1, panels).round().astype(int))
    return [items[i] for i in idx]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--y", type=float, default=0.0, help="3D: the x-z plane nearest this y [m]")
    ap.add_argument("--panels", type=int, default=6)
    ap.add_argument("--title", default="")
    a = ap.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gpucav.config import Case
    from gpucav.device import select
    from gpucav.io import h5
    from gpucav.simulation import build_simulation

    items = pick(checkpoints(a.run), a.panels)
    if not items:
        print(f"no checkpoint under {a.run / 'checkpoints'}")
        return 1
    with h5py.File(items[0][1], "r") as f:
        case = Case.from_dict(json.loads(f.attrs["case"])).checked()
    sim = build_simulation(case, select(a.device))
    fl = sim.fluid
    g = fl.solver.grid
    dim = g.dim
    mats = [m.name for m in case.fluid.materials]
    gas = [i for i, m in enumerate(case.fluid.materials) if m.eos.value == "ideal_gas"]
    x = g.centers(0)
    if dim == 3:
        ys, zs = g.centers(1), g.centers(2)
        j = int(np.argmin(np.abs(ys - a.y)))
        vert, vlabel = zs, "z"
    else:
        j, vert, vlabel = None, g.centers(1), "y"
    mm = 1e6  # um
    n = len(items)
    fig, ax = plt.subplots(2, n, figsize=(3.4 * n, 6.4), squeeze=False, layout="constrained")
    body = None
    if case.particles is not None and case.particles.bodies:
        b0 = case.particles.bodies[0]
        body = (b0.shape.value, b0.size)
    for c, (t, path) in enumerate(items):
        state, _ = h5.read_checkpoint(path)
        sim.load_state_dict(state)
        fl._prim = None  # the primitives of this state
        pr = fl.primitives()
        alpha = sum(pr["alpha"][i] for i in gas) if gas else np.zeros_like(pr["p"])
        p = pr["p"]
        if dim == 3:
            alpha, p = alpha[:, j, :], p[:, j, :]
        for r, (field, cmap, label) in enumerate(((alpha, "Blues", "gas volume fraction"),
                                                  (p / 1e6, "viridis", "p [MPa]"))):
            im = ax[r, c].pcolormesh(x * mm, vert * mm, field, cmap=cmap, shading="auto", rasterized=True,
                                     vmin=0.0 if r == 0 else None, vmax=1.0 if r == 0 else None)
            fig.colorbar(im, ax=ax[r, c], label=label, shrink=0.8)
            ax[r, c].set_aspect("equal")
            ax[r, c].set_xlabel("x [um]"), ax[r, c].set_ylabel(f"{vlabel} [um]")
            if body is not None and "particles/body/x" in state:
                X = np.asarray(state["particles/body/x"])[0]
                half = 0.5 * body[1]
                h = X[2] if dim == 3 else X[1]
                if body[0] == "sphere":
                    ax[r, c].add_patch(plt.Circle((X[0] * mm, h * mm), half * mm, fill=False, color="r", lw=0.8))
                else:  # the cube's centre square (orientation left out: the picture shows where it is)
                    ax[r, c].add_patch(plt.Rectangle(((X[0] - half) * mm, (h - half) * mm), 2 * half * mm,
                                                     2 * half * mm, fill=False, color="r", lw=0.8))
        ax[0, c].set_title(f"t = {t * 1e6:.3f} us" + (f", plane y = {ys[j] * mm:.2f} um" if dim == 3 else ""),
                           fontsize=8)
    fig.suptitle(a.title or f"{case.name} from its checkpoints ({', '.join(mats)})", fontsize=9)
    fig.savefig(a.out, dpi=100)
    print(f"wrote {a.out} ({n} checkpoints: t = {', '.join(f'{t * 1e6:.3f}' for t, _ in items)} us)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
