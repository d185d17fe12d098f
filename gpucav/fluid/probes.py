"""Wall loads (pressure map every step, peak and impulse maps) and point probes."""
from __future__ import annotations

import numpy as np
import warp as wp

from ..contracts import WallLoad
from ..kernels.fluid import jet_kernels_for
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

    def accumulate(self, dt: float, clock: bool = False) -> None:
        """Update the maps after a step of dt (``clock``: the device clock's dt, nothing on an idle step)."""
        sv = self.solver
        cl = [sv.clock, 1 if clock else 0]
        if self.mode == WallPressure.FACE:
            wp.launch(sv.ks.accumulate_wall_face_loads, dim=self.p.shape, device=sv.device,
                      inputs=[sv.w, sv.mat, sv.slope_weights[self.axis], self.axis, self.face, *sv.grid.halos,
                              sv.limiter, sv.riemann, sv.low_mach, sv.real(sv.thinc_beta), sv.real(dt),
                              sv.real(self.p_ref), *cl],
                      outputs=[self.p, self.peak, self.impulse])
            return
        wp.launch(sv.k.accumulate_wall_loads, dim=self.p.shape, device=sv.device,
                  inputs=[sv.w, sv.nmat, sv.dim, self.axis, self.cell, *sv.grid.halos, sv.real(dt), sv.real(self.p_ref),
                          *cl],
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


class WallShearMaps:
    """Wall-shear maps of one wall side (kernels/fluid/jet.py), updated after every fluid step.

    ``tau`` [Pa]: the stress along each transverse axis of the wall (increasing axis order; one in 2D, where
    it is signed: + along +axis, e.g. outward in r), from the second-order one-sided gradient of the first
    two cells with the first cell's eq. 11 mixture viscosity; ``abs`` = |tau|; ``peak`` = max over time of
    |tau|; ``rms`` = sqrt(int |tau|^2 dt / elapsed time).  A map is stored (n_t1, n_t0) like WallMaps.
    """

    def __init__(self, solver, side: str):
        self.solver, self.side = solver, side
        self.axis, self.hi = divmod(SIDES.index(side), 2)
        shape = solver.boundaries.transverse_shape(self.axis)
        real, dev = solver.real, solver.device
        self.tau = [wp.zeros(shape, dtype=real, device=dev) for _ in range(2)]
        self.abs = wp.zeros(shape, dtype=real, device=dev)
        self.peak = wp.zeros(shape, dtype=real, device=dev)
        self.sumsq = wp.zeros(shape, dtype=real, device=dev)
        self.elapsed = 0.0
        g = solver.grid
        self.coords = tuple(g.centers(a) for a in range(g.dim) if a != self.axis)
        self.kj = jet_kernels_for(real)

    def accumulate(self, dt: float, clock: bool = False) -> None:
        """Update the maps after a step of dt (``clock``: the device clock's dt, nothing on an idle step; the
        elapsed time then follows from the run's dt sequence, add_elapsed)."""
        sv, g = self.solver, self.solver.grid
        wp.launch(self.kj.accumulate_wall_shear, dim=self.abs.shape, device=sv.device,
                  inputs=[sv.w, sv.visc, sv.nmat, sv.dim, self.axis, self.hi, g.halo, g.cells[self.axis], *g.halos,
                          *sv.centers, *sv.faces, sv.real(dt), sv.clock, 1 if clock else 0],
                  outputs=[self.tau[0], self.tau[1], self.abs, self.peak, self.sumsq])
        if not clock:
            self.elapsed += dt

    def add_elapsed(self, dts) -> None:
        """elapsed += each dt of a device-clock run, in order (as accumulate would have)."""
        for dt in dts:
            self.elapsed += dt

    def _squeeze(self, a: np.ndarray) -> np.ndarray:
        return a[0] if len(self.coords) == 1 else a

    def maps(self) -> dict[str, np.ndarray]:
        """Host copies: tau (per transverse axis), abs, peak, rms [Pa] (2D: 1-D arrays along the wall)."""
        sq = self.sumsq.numpy()
        rms = np.sqrt(sq / self.elapsed) if self.elapsed > 0 else np.sqrt(np.zeros_like(sq))
        out = {f"tau_{i}": self._squeeze(t.numpy()) for i, t in enumerate(self.tau[: len(self.coords)])}
        out.update(abs=self._squeeze(self.abs.numpy()), peak=self._squeeze(self.peak.numpy()), rms=self._squeeze(rms))
        return out

    def state_dict(self) -> dict[str, np.ndarray]:
        return {"shear_peak": self.peak.numpy().copy(), "shear_sumsq": self.sumsq.numpy().copy(),
                "shear_elapsed": np.array(self.elapsed)}

    def load_state_dict(self, d: dict[str, np.ndarray]) -> None:
        self.peak.assign(d["shear_peak"])
        self.sumsq.assign(d["shear_sumsq"])
        self.elapsed = float(d["shear_elapsed"])
        self.accumulate(0.0)

    def face_index(self, point) -> tuple[int, int]:
        """(t1, t0) index of the wall face nearest to ``point`` projected on the wall."""
        others = [a for a in range(self.solver.grid.dim) if a != self.axis]
        idx = [int(np.argmin(np.abs(c - point[a]))) for c, a in zip(self.coords, others)] + [0]
        return idx[1], idx[0]


def probe_cells(grid, points) -> list[tuple[int, int, int]]:
    """Interior (k, j, i) index of the cell nearest to each point."""
    out = []
    for pt in points:
        idx = [int(np.argmin(np.abs(grid.centers(a) - pt[a]))) if a < grid.dim else 0 for a in range(3)]
        out.append((idx[2], idx[1], idx[0]))
    return out
