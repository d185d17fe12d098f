"""Wall loads (pressure map every step, peak and impulse maps) and point probes."""
from __future__ import annotations

import numpy as np
import warp as wp

from ..contracts import WallLoad
from .options import SIDES, WallPressure, wall_side  # noqa: F401  (wall_side: moved to options.py, kept importable)


class WallMaps:
    """Wall pressure map of one wall side, updated after every fluid step.

    ``peak`` = max over time of p [Pa]; ``impulse`` = int (p - p_ref) dt [Pa s].  ``mode`` face: p is the
    normal-momentum flux through the wall face from the same reconstruction and Riemann solver as the
    step (the load the scheme applies to the wall); cell: the pressure of the first interior cell, half a
    cell from the wall (lags the face by dx / 2c and misses the dynamic part of an impact).
    """

    def __init__(self, solver, side: str, p_ref: float, mode: WallPressure = WallPressure.FACE):
        self.solver, self.side, self.p_ref, self.mode = solver, side, p_ref, WallPressure(mode)
        self.axis, hi = divmod(SIDES.index(side), 2)
        g = solver.grid
        self.cell = g.halo + (g.cells[self.axis] - 1 if hi else 0)
        self.face = g.halo + (g.cells[self.axis] if hi else 0)
        shape = solver.boundaries.transverse_shape(self.axis)
        real, dev = solver.real, solver.device
        self.p = wp.zeros(shape, dtype=real, device=dev)
        self.peak = wp.full(shape, -np.inf if real is wp.float64 else -3.0e38, dtype=real, device=dev)
        self.impulse = wp.zeros(shape, dtype=real, device=dev)
        others = [a for a in range(g.dim) if a != self.axis]
        self.coords = tuple(g.centers(a) for a in others)

    def accumulate(self, dt: float) -> None:
        sv = self.solver
        if self.mode == WallPressure.FACE:
            wp.launch(sv.ks.accumulate_wall_face_loads, dim=self.p.shape, device=sv.device,
                      inputs=[sv.w, sv.mat, self.axis, self.face, *sv.grid.halos, sv.limiter, sv.riemann, sv.low_mach,
                              sv.real(sv.thinc_beta), sv.real(dt), sv.real(self.p_ref)],
                      outputs=[self.p, self.peak, self.impulse])
            return
        wp.launch(sv.k.accumulate_wall_loads, dim=self.p.shape, device=sv.device,
                  inputs=[sv.w, sv.nmat, sv.dim, self.axis, self.cell, *sv.grid.halos, sv.real(dt), sv.real(self.p_ref)],
                  outputs=[self.p, self.peak, self.impulse])

    def _squeeze(self, a: np.ndarray) -> np.ndarray:
        n = len(self.coords)
        return a.reshape(-1)[:1] if n == 0 else (a[0] if n == 1 else a)

    def load(self, t: float, geometry: str) -> WallLoad:
        """The current map as a gpucav.contracts.WallLoad.

        ``pressure``: host float64, one axis per entry of ``coords`` in order.  ``device_pressure``: the
        map's own Warp array ``self.p`` (no copy; overwritten by the next step), in the solver's float type
        and storage layout (n_t1, n_t0): 1D/2D (1, n), 3D (ny, nx) = ``pressure`` transposed."""
        geo = {"2d_axisymmetric": "axisymmetric", "2d_planar": "planar", "3d": "3d"}.get(geometry, "planar")
        p = self._squeeze(self.p.numpy()).astype(np.float64)
        if p.ndim == 2:  # device maps are (n_t1, n_t0); WallLoad wants one axis per entry of coords, in order
            p = np.ascontiguousarray(p.T)
        return WallLoad(coords=self.coords, pressure=p, geometry=geo, t=t, device_pressure=self.p)

    def maps(self) -> dict[str, np.ndarray]:
        return {"p_wall": self._squeeze(self.p.numpy()), "peak": self._squeeze(self.peak.numpy()),
                "impulse": self._squeeze(self.impulse.numpy())}


def probe_cells(grid, points) -> list[tuple[int, int, int]]:
    """Interior (k, j, i) index of the cell nearest to each point."""
    out = []
    for pt in points:
        idx = [int(np.argmin(np.abs(grid.centers(a) - pt[a]))) if a < grid.dim else 0 for a in range(3)]
        out.append((idx[2], idx[1], idx[0]))
    return out
