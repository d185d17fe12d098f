"""CoatingMPM3D: the 3D driver (quarter domain 0 <= x, y <= width, 0 <= z <= thickness).

Same interface as the 2D ``CoatingMPM`` (the adapter uses either); the load is
centred on the z axis (symmetry planes x = 0 and y = 0), so the synthetic
pressure p(r, t) with r = sqrt(x^2 + y^2) is the radial table of the 2D solver.
Per-particle masses and volumes are true 3D values (no per-radian factor); totals
reported for the whole layer multiply the quarter by 4.
"""
from __future__ import annotations

import math

import numpy as np
import taichi as ti  # importing Taichi (and the kernels) does not init it: init_taichi below does
from scipy.interpolate import RegularGridInterpolator

from . import mpm2d as K
from . import mpm3d as K3

from gpucav.device import init_taichi
from gpucav.coating.materials import resolve
from gpucav.coating.options import Bottom, CoatingConfig, Side
from .solver import GHOST, CoatingMPM


class CoatingMPM3D(CoatingMPM):
    """3D MPM layer on a Taichi arch (kernels in gpucav.kernels.coating.mpm3d)."""

    STATE_KEYS = CoatingMPM.STATE_KEYS

    def __init__(self, cfg: CoatingConfig, device, *, precision: str = "float64"):  # noqa: D107
        init_taichi(device, default_fp=precision)
        self.ti, self.cfg = ti, cfg
        self._unroll = bool(device.is_cuda)  # unrolled stencils: fast on GPUs, slow to compile on CPUs
        self.mat = resolve(cfg.material)
        self.axisym = False
        fp = ti.f64 if precision == "float64" else ti.f32
        self.np_fp = np.float64 if precision == "float64" else np.float32
        h, w = cfg.thickness, cfg.width
        self.dx = dx = h / cfg.cells_across
        self.hp = hp = dx / cfg.particles_per_cell
        room = int(math.ceil(cfg.headroom * h / dx))
        self.nx = self.ny = int(math.ceil(w / dx)) + GHOST + 4 + room
        self.nz = int(math.ceil(h * (1.0 + cfg.headroom) / dx)) + GHOST + 4
        ncol, nrow = int(round(w / hp)), int(round(h / hp))
        if cfg.side == Side.SLIP:  # a mirror plane must sit on a grid line
            ncol = max(cfg.particles_per_cell, cfg.particles_per_cell * int(round(ncol / cfg.particles_per_cell)))
        self.width, self.thickness = ncol * hp, nrow * hp
        ii, jj, kk = (a.ravel() for a in np.meshgrid(np.arange(ncol), np.arange(ncol), np.arange(nrow),
                                                     indexing="ij"))
        x0 = np.stack([(ii + 0.5) * hp, (jj + 0.5) * hp, (kk + 0.5) * hp], axis=1)
        n = self.n = len(x0)
        state = np.zeros(n, np.int32)
        state[kk == nrow - 1] |= K.TOP
        state[ii == ncol - 1] |= K.SIDEF
        state[jj == ncol - 1] |= K3.SIDEY
        state[kk == 0] |= K.BOTTOMF
        top = np.flatnonzero(state & K.TOP)
        self.top_idx = top[np.argsort(np.hypot(x0[top, 0], x0[top, 1]), kind="stable")].astype(np.int32)
        self.top_xy0 = x0[self.top_idx, :2]  # initial lattice of the top particles (for maps)
        self.vol0_np = np.full(n, hp ** 3)
        self.mass_np = self.mat.density * self.vol0_np
        V, M = ti.Vector.ndarray, ti.Matrix.ndarray
        self.x, self.x0, self.v = V(3, fp, shape=n), V(3, fp, shape=n), V(3, fp, shape=n)
        self.C, self.F, self.be, self.tau = (M(3, 3, fp, shape=n) for _ in range(4))
        self.J, self.ep, self.temp, self.vm, self.jbar = (ti.ndarray(fp, shape=n) for _ in range(5))
        self.vol0, self.mass = ti.ndarray(fp, shape=n), ti.ndarray(fp, shape=n)
        self.visc = ti.ndarray(fp, shape=(n, 18))
        self.state = ti.ndarray(ti.i32, shape=n)
        g = (self.nx, self.ny, self.nz)
        self.gm = ti.ndarray(fp, shape=g)
        self.gv, self.gd = V(3, fp, shape=g), V(3, fp, shape=g)
        self.gj = V(2, fp, shape=g)
        self.vmax = ti.ndarray(fp, shape=1)
        self.tab_dr = hp / 2.0
        self.ntab = int(math.ceil((math.sqrt(2.0) * self.width + 4 * dx) / self.tab_dr)) + 2
        self.ptab = ti.ndarray(fp, shape=self.ntab)
        self.nmap = int(math.ceil((self.width + 4 * dx) / self.tab_dr)) + 2
        self.pmap = ti.ndarray(fp, shape=(self.nmap, self.nmap))
        self.top_out = V(4, fp, shape=len(self.top_idx))
        self.top_dev = ti.ndarray(ti.i32, shape=len(self.top_idx))
        self.top_dev.from_numpy(self.top_idx)
        self.prm = ti.ndarray(fp, shape=K.N_FLOAT)
        self.ipm = ti.ndarray(ti.i32, shape=K.N_INT)
        self._write_params()
        self.ipm = ti.ndarray(ti.i32, shape=K3.N_INT3)
        ipm = np.zeros(K3.N_INT3, np.int32)
        ipm[: K.N_INT] = self.ipm_np
        ipm[K3.NZ_SLOT] = self.nz
        self.ipm.from_numpy(ipm)
        self.ipm_np = ipm
        eye = np.tile(np.eye(3), (n, 1, 1))
        self.load_state_dict({
            "x": x0, "x0": x0, "v": np.zeros((n, 3)), "C": np.zeros((n, 3, 3)), "F": eye, "be": eye,
            "J": np.ones(n), "ep": np.zeros(n), "temp": np.full(n, self.mat.initial_temperature),
            "visc": np.zeros((n, 18)), "tau": np.zeros((n, 3, 3)), "vm": np.zeros(n), "jbar": np.ones(n),
            "state": state,
        })
        self.vol0.from_numpy(self.vol0_np.astype(self.np_fp))
        self.mass.from_numpy(self.mass_np.astype(self.np_fp))
        self.pscale, self.fluid_load, self.substeps, self._vmax_host = 0.0, False, 0, 0.0
        self._mirror_bottom = cfg.bottom in (Bottom.BONDED, Bottom.SLIP)
        self.set_synthetic_table()

    def substep(self, dt: float, pscale: float) -> None:
        """One 3D MPM step of length dt with the pressure table scaled by pscale."""
        k = K3
        k.clear_grid3(self.gm, self.gv, self.gd, self.gj)
        k.p2g3(self.x, self.v, self.C, self.F, self.tau, self.vol0, self.mass, self.state, self.ptab, self.pmap,
               self.gm, self.gv, self.gd, self.prm, self.ipm, dt, pscale, self._unroll)
        k.fold3(self.gm, self.gv, self.gd, self.ipm, 0)
        if self.cfg.side == Side.SLIP:
            k.fold3_side(self.gm, self.gv, self.gd, self.ipm, 0)
        k.fold3(self.gm, self.gv, self.gd, self.ipm, 1)
        if self.cfg.side == Side.SLIP:
            k.fold3_side(self.gm, self.gv, self.gd, self.ipm, 1)
        if self._mirror_bottom:
            k.fold3(self.gm, self.gv, self.gd, self.ipm, 2)
        k.grid_update3(self.gm, self.gv, self.gd, self.prm, self.ipm, dt)
        k.g2p3(self.x, self.v, self.C, self.F, self.be, self.J, self.state, self.gv, self.prm, self.ipm,
               self.vmax, dt, self._unroll)
        if self.cfg.fbar:
            k.jbar_p2g3(self.x, self.mass, self.J, self.state, self.gj, self.prm, self.ipm)
        k.stress_update3(self.x, self.C, self.be, self.J, self.ep, self.temp, self.visc, self.tau, self.vm,
                         self.jbar, self.state, self.gj, self.prm, self.ipm, dt)
        self.substeps += 1

    def _set_map_flag(self, on: bool) -> None:
        self.ipm_np[K3.MAP2D] = int(on)
        self.ipm.from_numpy(self.ipm_np)

    def set_synthetic_table(self) -> None:
        super().set_synthetic_table()
        if hasattr(self, "pmap"):
            self._set_map_flag(False)

    def set_pressure_profile(self, r, p) -> None:
        super().set_pressure_profile(r, p)
        self._set_map_flag(False)

    def set_pressure_map(self, x: np.ndarray, y: np.ndarray, p: np.ndarray) -> None:
        """Load the wall pressure p[i, j] at (x[i], y[j]) [Pa] (rectilinear, increasing).

        The quarter domain sees the map at (|x|, |y|); where the fluid wall covers
        several quadrants their values are averaged (the layer is mirror-symmetric).
        Outside the map the nearest edge value is used.
        """
        x, y, p = np.asarray(x, float), np.asarray(y, float), np.asarray(p, float)
        f = RegularGridInterpolator((x, y), p, bounds_error=False, fill_value=None)
        g = np.arange(self.nmap) * self.tab_dr
        gx, gy = np.meshgrid(np.clip(g, x.min(), x.max()), np.clip(g, y.min(), y.max()), indexing="ij")
        acc, cnt = np.zeros_like(gx), 0
        for sx in (1.0, -1.0):
            for sy in (1.0, -1.0):
                px, py = sx * gx, sy * gy
                if (sx < 0 and x.min() >= 0) or (sy < 0 and y.min() >= 0):
                    continue
                acc += f(np.stack([np.clip(px, x.min(), x.max()), np.clip(py, y.min(), y.max())], axis=-1))
                cnt += 1
        self.pmap.from_numpy((acc / cnt).astype(self.np_fp))
        self.pscale, self.fluid_load = 1.0, True
        self._set_map_flag(True)

    def surface_velocity_map(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Top normal velocity v_z [m/s] on the (x, y) grid, from the top particles' lattice."""
        vz = self.top_surface()[:, 3]
        ux, uy = np.unique(self.top_xy0[:, 0]), np.unique(self.top_xy0[:, 1])
        grid = np.zeros((len(ux), len(uy)))
        grid[np.searchsorted(ux, self.top_xy0[:, 0]), np.searchsorted(uy, self.top_xy0[:, 1])] = vz
        f = RegularGridInterpolator((ux, uy), grid, bounds_error=False, fill_value=None)
        gx, gy = np.meshgrid(np.abs(np.asarray(x, float)), np.abs(np.asarray(y, float)), indexing="ij")
        return f(np.stack([np.clip(gx, ux[0], ux[-1]), np.clip(gy, uy[0], uy[-1])], axis=-1))

    def state_dict(self) -> dict[str, np.ndarray]:
        d = super().state_dict()
        d["pmap"] = self.pmap.to_numpy()
        d["map2d"] = np.array(int(self.ipm_np[K3.MAP2D]))
        return d

    def load_state_dict(self, d: dict[str, np.ndarray]) -> None:
        super().load_state_dict(d)
        if "pmap" in d:
            self.pmap.from_numpy(np.asarray(d["pmap"]).astype(self.np_fp))
            self._set_map_flag(bool(int(d["map2d"])))

    def drive_affine(self, vel_grad, dt):  # pragma: no cover - 2D only
        raise NotImplementedError("drive_affine is implemented for the 2D solver only")

    def top_surface(self) -> np.ndarray:
        """(n_top, 4): r, z, v_r, v_z of the top particles, sorted by initial r."""
        K3.gather3(self.top_dev, self.x, self.v, self.top_out)
        return self.top_out.to_numpy().astype(float)

    def removed(self) -> tuple[float, float]:
        """Detached mass [kg] and volume [m^3] of the whole layer (4 x the quarter)."""
        failed = (self.state.to_numpy() & K.FAILED) != 0
        return 4.0 * float(self.mass_np[failed].sum()), 4.0 * float(self.vol0_np[failed].sum())

    def energies(self) -> tuple[float, float]:
        """Kinetic and Hencky strain energy of the quarter domain [J]."""
        v = self.v.to_numpy().astype(float)
        be = self.be.to_numpy().astype(float)
        jb = self.jbar.to_numpy().astype(float)
        live = (self.state.to_numpy() & K.FAILED) == 0
        kin = 0.5 * np.sum(self.mass_np[live] * np.sum(v[live] ** 2, axis=1))
        e = 0.5 * np.log(np.linalg.eigvalsh(be))
        d = e - e.sum(axis=1, keepdims=True) / 3.0
        psi = 0.5 * self.mat.bulk_modulus * np.log(jb) ** 2 + self.prm_np[K.SHEAR] * np.sum(d * d, axis=1)
        return float(kin), float(np.sum(self.vol0_np[live] * psi[live]))
