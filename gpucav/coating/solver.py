"""CoatingMPM: the explicit MPM coating driver (state, loads, sub-cycling, outputs), one code
for plane strain, axisymmetric r-z and the 3D quarter domain.

The layer occupies 0 <= x <= width, 0 <= z <= thickness (x is r in the
axisymmetric model); in 3D also 0 <= y <= width, a quarter of the layer with
symmetry planes x = 0 and y = 0 (the load is centred on the z axis, so the
synthetic pressure p(r, t) with r = sqrt(x^2 + y^2) is the same radial table).
Particles start on a regular lattice, ``ppc`` per cell and direction.
Quantities stored per particle are per radian (axisymmetric), per metre of
depth (planar) or true 3D values: mass m = rho V0 with V0 = r0 hp^2, hp^2 or
hp^3.  Report totals multiply by 2 pi in r-z and by 4 (the quarter) in 3D.
Kernels: kernels/coating/mpm.py (gpucav.kernels.coating.mpm), compiled per
(dim, axisym, unroll) and precision.
"""
from __future__ import annotations

import logging
import math

import numpy as np
import taichi as ti  # importing Taichi (and the kernels) does not init it: init_taichi below does
from scipy.interpolate import RegularGridInterpolator

import gpucav.kernels.coating.mpm as K

from ..contracts import BlowUp
from ..device import init_taichi
from .materials import Constants, resolve
from .options import Bottom, CoatingConfig, Geometry, LoadSource, MaterialModel, Side, Spatial, Temporal
from .table_load import PressureTable

log = logging.getLogger(__name__)

_MODEL = {MaterialModel.ELASTIC: K.ELASTIC, MaterialModel.VISCOELASTIC: K.VISCO, MaterialModel.JOHNSON_COOK: K.JC}
_BOTTOM = {Bottom.BONDED: K.B_BONDED, Bottom.ABSORBING: K.B_ABSORBING, Bottom.FREE: K.B_FREE, Bottom.SLIP: K.B_SLIP,
           Bottom.CONTACT: K.B_CONTACT, Bottom.KELVIN: K.B_KELVIN}
_SIDE = {Side.ABSORBING: K.S_ABSORBING, Side.FREE: K.S_FREE, Side.SLIP: K.S_SLIP}
GHOST = 3  # ghost node layers below x = 0 (y = 0) and z = 0


def spatial_shape(kind: Spatial, s: np.ndarray) -> np.ndarray:
    """f(r/dr) of the synthetic pulse, s = r/dr >= 0."""
    if kind == Spatial.GAUSSIAN:
        return np.exp(-s * s)
    if kind == Spatial.UNIFORM:
        return (s < 1.0).astype(float)
    return np.where(s < 1.0, 0.5 * (1.0 + np.cos(np.pi * np.minimum(s, 1.0))), 0.0)


def temporal_shape(kind: Temporal, t: float, t_peak: float, duration: float) -> float:
    """g(t) of the synthetic pulse (peak 1)."""
    if kind == Temporal.GAUSSIAN:
        return math.exp(-((t - t_peak) / duration) ** 2)
    if kind == Temporal.HALF_SINE:
        return math.sin(math.pi * t / duration) if 0.0 <= t <= duration else 0.0
    if kind == Temporal.TRIANGLE:
        if t < 0 or t > duration:
            return 0.0
        return t / t_peak if t < t_peak else (duration - t) / (duration - t_peak)
    if t < 0:
        return 0.0
    return min(t / t_peak, 1.0) if t_peak > 0 else 1.0



def kelvin_support(cfg: CoatingConfig, mat: Constants) -> dict[str, float]:
    """Spring and dashpot per unit area of the 'kelvin' bottom: k_n, k_t [Pa/m], c_n, c_t [Pa s/m].

    The bed stands for the half-space of the layer's own material below the modelled block.
    Static stiffness: a rigid disc of radius a on an elastic half-space moves by F (1 - nu) / (4 G a)
    under a normal force and by F (2 - nu) / (8 G a) under a tangential one (Boussinesq; the
    Lysmer-analog footing constants), so per footprint area pi a^2
    k_n = 4 G / (pi (1 - nu) a) and k_t = k_n 2 (1 - nu) / (2 - nu), with G the long-term shear
    modulus.  a = width in r-z and plane strain (a plane-strain half-space has no finite static
    stiffness, so the strip is given the disc's), a = 2 width / sqrt(pi) in 3D (the full
    2 width x 2 width footprint of the quarter domain as a disc of equal area).  Damping: the
    Lysmer-Kuhlemeyer radiation dashpots c_n = rho c_p, c_t = rho c_s (instantaneous moduli), which
    pass a normally incident wave without reflection.  An explicit support_stiffness or
    support_damping replaces the normal value and scales the tangential one by the same ratio.
    """
    g, kb = mat.g_inf, mat.bulk_modulus
    nu = (3.0 * kb - 2.0 * g) / (2.0 * (3.0 * kb + g))
    a = cfg.width * (2.0 / math.sqrt(math.pi) if cfg.geometry == Geometry.THREE_D else 1.0)
    kn0 = 4.0 * g / (math.pi * (1.0 - nu) * a)
    kt0 = kn0 * 2.0 * (1.0 - nu) / (2.0 - nu)
    cn0, ct0 = mat.density * mat.p_wave_speed, mat.density * mat.shear_wave_speed
    kn = kn0 if cfg.support_stiffness is None else float(cfg.support_stiffness)
    cn = cn0 if cfg.support_damping is None else float(cfg.support_damping)
    return {"k_n": kn, "k_t": kt0 * kn / kn0, "c_n": cn, "c_t": ct0 * cn / cn0, "poisson": nu, "radius": a}


class CoatingMPM:
    """State and stepping of one MPM coating layer (2D or 3D) on a Taichi arch."""

    STATE_KEYS = ("x", "x0", "v", "C", "F", "be", "J", "ep", "temp", "visc", "tau", "vm", "jbar", "state")

    def __init__(self, cfg: CoatingConfig, device, *, precision: str = "float64"):
        init_taichi(device, default_fp=precision)
        self.ti = ti
        self.cfg = cfg
        self.mat: Constants = resolve(cfg.material)
        self.dim = d = 3 if cfg.geometry == Geometry.THREE_D else 2
        self.axisym = cfg.geometry == Geometry.AXISYMMETRIC
        # unrolled 3^dim P2G/G2P and F-bar (jbar_p2g, stress_update) stencils: always in 2D; in 3D fast on GPUs but
        # slow to compile on CPUs
        self._unroll = d == 2 or bool(device.is_cuda)
        fp = self._fp = ti.f64 if precision == "float64" else ti.f32
        self.np_fp = np.float64 if precision == "float64" else np.float32
        h, w = cfg.thickness, cfg.width
        self.dx = dx = h / cfg.cells_across
        ppc = cfg.particles_per_cell
        self.hp = hp = dx / ppc
        room = int(math.ceil(cfg.headroom * h / dx))  # free grid above and beside the layer for bulging
        self.nx = int(math.ceil(w / dx)) + GHOST + 4 + room
        nz = int(math.ceil(h * (1.0 + cfg.headroom) / dx)) + GHOST + 4
        if d == 2:
            self.ny, self.nz = nz, 0
        else:
            self.ny, self.nz = self.nx, nz
        ncol, nrow = int(round(w / hp)), int(round(h / hp))
        if cfg.side == Side.SLIP:  # a mirror plane must sit on a grid line
            ncol = max(ppc, ppc * int(round(ncol / ppc)))
        self.width = ncol * hp
        self.thickness = nrow * hp
        lattice = [np.arange(ncol)] * (d - 1) + [np.arange(nrow)]
        idx = [a.ravel() for a in np.meshgrid(*lattice, indexing="ij")]
        x0 = np.stack([(a + 0.5) * hp for a in idx], axis=1)
        n = self.n = len(x0)
        state = np.zeros(n, np.int32)
        state[idx[-1] == nrow - 1] |= K.TOP
        state[idx[0] == ncol - 1] |= K.SIDEF
        if d == 3:
            state[idx[1] == ncol - 1] |= K.SIDEY
        state[idx[-1] == 0] |= K.BOTTOMF
        if d == 2:
            vol0 = (x0[:, 0] if self.axisym else np.ones(n)) * hp * hp
            radius = x0[:, 0]
            order = {"kind": "quicksort"}
        else:
            vol0 = np.full(n, hp ** 3)
            radius = np.hypot(x0[:, 0], x0[:, 1])
            order = {"kind": "stable"}
        self.top_idx = np.flatnonzero(state & K.TOP).astype(np.int32)
        self.top_idx = self.top_idx[np.argsort(radius[self.top_idx], **order)]
        self.bottom_idx = np.flatnonzero(state & K.BOTTOMF).astype(np.int32)
        self.bottom_idx = self.bottom_idx[np.argsort(radius[self.bottom_idx], **order)]
        self.side_idx = np.flatnonzero(state & K.SIDEF).astype(np.int32)
        self.top_xy0 = x0[self.top_idx, : d - 1]  # initial lattice of the top particles (3D maps)
        self.vol0_np = vol0
        self.mass_np = self.mat.density * vol0

        def vec(k, m=None, shape=n):
            return ti.Matrix.ndarray(k, m, fp, shape=shape) if m else ti.Vector.ndarray(k, fp, shape=shape)

        self.x, self.x0, self.v = vec(d), vec(d), vec(d)
        self.C, self.F = vec(d, d), vec(d, d)
        # b_e and tau: 2D the 4-vector (xx, zz, xz, hoop), 3D the symmetric matrix
        self.be, self.tau = (vec(4), vec(4)) if d == 2 else (vec(3, 3), vec(3, 3))
        self.J, self.ep, self.temp, self.vm, self.jbar = (ti.ndarray(fp, shape=n) for _ in range(5))
        self.vol0, self.mass = ti.ndarray(fp, shape=n), ti.ndarray(fp, shape=n)
        self.nvisc = 8 if d == 2 else 18
        self.visc = ti.ndarray(fp, shape=(n, self.nvisc))
        self.state = ti.ndarray(ti.i32, shape=n)
        gshape = (self.nx, self.ny) if d == 2 else (self.nx, self.ny, self.nz)
        self.gm = ti.ndarray(fp, shape=gshape)
        self.gv, self.gd = vec(d, shape=gshape), vec(d, shape=gshape)
        self.gj = vec(2, shape=gshape)
        self.vmax = ti.ndarray(fp, shape=1)
        self.tab_dr = hp / 2.0
        reach = self.width if d == 2 else math.sqrt(2.0) * self.width  # farthest top radius
        self.ntab = int(math.ceil((reach + 4 * dx) / self.tab_dr)) + 2
        self.ptab = ti.ndarray(fp, shape=self.ntab)
        self.nmap = int(math.ceil((self.width + 4 * dx) / self.tab_dr)) + 2 if d == 3 else 1
        self.pmap = ti.ndarray(fp, shape=(self.nmap, self.nmap))  # (x, y) wall map, 3D only
        self.top_out = ti.Vector.ndarray(4, fp, shape=len(self.top_idx))
        self.top_dev = ti.ndarray(ti.i32, shape=len(self.top_idx))
        self.top_dev.from_numpy(self.top_idx)
        self.prm = ti.ndarray(fp, shape=K.N_FLOAT)
        self.ipm = ti.ndarray(ti.i32, shape=K.N_INT)
        self._write_params()
        self._init_particles(x0, vol0, state)
        self.pscale = 0.0  # multiplies the pressure table [-] (synthetic: P_m g(t))
        self.fluid_load = False
        self._mirror_bottom = cfg.bottom in (Bottom.BONDED, Bottom.SLIP)
        self.substeps = 0
        self._vmax_host = 0.0
        self.set_synthetic_table()
        self.table = None  # PressureTable when load.source = table: p(r, t) re-read every sub-step
        if cfg.load.source == LoadSource.TABLE:
            self.table = PressureTable.from_config(cfg.load)

    # ------------------------------------------------------------ setup
    def _write_params(self) -> None:
        m, cfg = self.mat, self.cfg
        prm = np.zeros(K.N_FLOAT)
        visco = m.model == MaterialModel.VISCOELASTIC
        prm[[K.DX, K.INV_DX, K.WIDTH, K.RHO, K.BULK]] = [self.dx, 1.0 / self.dx, self.width, m.density, m.bulk_modulus]
        prm[K.SHEAR] = m.g_inf if visco else m.shear_modulus
        prm[[K.G0, K.TAU]] = [m.g0, m.tau]
        big = 1e300 if self.np_fp == np.float64 else 1e30
        jc = m.model == MaterialModel.JOHNSON_COOK
        prm[[K.JC_A, K.JC_B, K.JC_N, K.JC_C, K.JC_M]] = [m.jc_a if jc else big, m.jc_b, m.jc_n, m.jc_c, m.jc_m]
        prm[[K.T_REF, K.T_MELT, K.REF_RATE, K.RATE_MIN]] = [m.t_ref, m.t_melt, m.ref_strain_rate, m.rate_ratio_min]
        prm[[K.SPEC_HEAT, K.BETA]] = [m.specific_heat, m.taylor_quinney]
        prm[K.FAIL_EP] = min(m.failure_plastic_strain, big)
        prm[K.FAIL_STRAIN] = min(m.failure_strain, big)
        prm[K.TAB_DR] = self.hp / 2.0
        # dashpot impedances rho c: wave fronts travel with the instantaneous moduli (G0 if viscoelastic)
        prm[K.IMP_P] = m.density * m.p_wave_speed
        prm[K.IMP_S] = m.density * m.shear_wave_speed
        prm[K.HP] = self.hp
        prm[K.WALL_MU] = cfg.wall_friction
        prm[K.FBAR_BLEND] = cfg.fbar_blend if cfg.fbar else 0.0
        self.support = kelvin_support(cfg, m) if cfg.bottom == Bottom.KELVIN else None
        if self.support is not None:
            sup = self.support
            prm[[K.SUP_KN, K.SUP_KT, K.SUP_CN, K.SUP_CT]] = [sup["k_n"], sup["k_t"], sup["c_n"], sup["c_t"]]
        ipm = np.zeros(K.N_INT, np.int32)
        ipm[[K.GOFF, K.AXISYM, K.MODEL, K.FBAR]] = [GHOST, int(self.axisym), _MODEL[m.model], int(cfg.fbar)]
        ipm[[K.BOTTOM, K.SIDE, K.NX, K.NY, K.NZ]] = [_BOTTOM[cfg.bottom], _SIDE[cfg.side], self.nx, self.ny, self.nz]
        ipm[K.NTAB] = self.ntab
        ipm[K.SIDE_NODE] = GHOST + int(round(self.width / self.dx))
        self.prm.from_numpy(prm.astype(self.np_fp))
        self.ipm.from_numpy(ipm)
        self.prm_np, self.ipm_np = prm, ipm

    def _init_particles(self, x0, vol0, state) -> None:
        n, f, d = self.n, self.np_fp, self.dim
        eye = np.tile(np.eye(d), (n, 1, 1))
        vx, vz = (float(c) for c in self.cfg.initial_velocity)
        v0 = np.array([vx, vz] if d == 2 else [vx, 0.0, vz])
        be = np.tile([1.0, 1.0, 0.0, 1.0], (n, 1)) if d == 2 else eye
        self.load_state_dict({
            "x": x0, "x0": x0, "v": np.tile(v0, (n, 1)), "C": np.zeros((n, d, d)), "F": eye, "be": be,
            "J": np.ones(n), "ep": np.zeros(n), "temp": np.full(n, self.mat.initial_temperature),
            "visc": np.zeros((n, self.nvisc)), "tau": np.zeros_like(be), "vm": np.zeros(n), "jbar": np.ones(n),
            "state": state, "substeps": np.array(0), "pscale": np.array(0.0),
            "vmax": np.array(float(np.linalg.norm(v0))),
        })
        self.vol0.from_numpy(vol0.astype(f))
        self.mass.from_numpy(self.mass_np.astype(f))

    # ------------------------------------------------------------ loads
    def set_synthetic_table(self) -> None:
        """Fill the pressure table with f(r/dr) (the synthetic load's spatial shape)."""
        ld = self.cfg.load
        r = np.arange(self.ntab) * self.tab_dr
        self.ptab.from_numpy(spatial_shape(ld.spatial, r / ld.radius).astype(self.np_fp))
        self.fluid_load = False
        self._set_map_flag(False)

    def set_pressure_profile(self, r: np.ndarray, p: np.ndarray) -> None:
        """Load p(r) [Pa] (linear interpolation, constant beyond the last point) on the top
        (r = x in plane strain, the radius in r-z and 3D)."""
        rt = np.arange(self.ntab) * self.tab_dr
        self.ptab.from_numpy(np.interp(rt, np.asarray(r, float), np.asarray(p, float)).astype(self.np_fp))
        self.pscale = 1.0
        self.fluid_load = True
        self._set_map_flag(False)

    def _set_map_flag(self, on: bool) -> None:
        if self.dim == 3 and int(self.ipm_np[K.MAP2D]) != int(on):
            self.ipm_np[K.MAP2D] = int(on)
            self.ipm.from_numpy(self.ipm_np)

    def set_pressure_map(self, x: np.ndarray, y: np.ndarray, p: np.ndarray) -> None:
        """Load the wall pressure p[i, j] at (x[i], y[j]) [Pa] (rectilinear, increasing); 3D only.

        The quarter domain sees the map at (|x|, |y|); where the fluid wall covers
        several quadrants their values are averaged (the layer is mirror-symmetric).
        Outside the map the nearest edge value is used.
        """
        if self.dim != 3:
            raise ValueError("set_pressure_map: the (x, y) wall map is for the 3D layer; 2D takes set_pressure_profile")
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

    def synthetic_scale(self, t: float) -> float:
        ld = self.cfg.load
        return ld.amplitude * temporal_shape(ld.temporal, t, ld.t_peak, ld.duration)

    # ------------------------------------------------------------ stepping
    def stable_dt(self) -> float:
        """Wave-speed CFL: cfl dx / (c_p + |v|_max) [s]."""
        return self.cfg.cfl * self.dx / (self.mat.p_wave_speed + self._vmax_host)

    def substep(self, dt: float, pscale: float) -> None:
        """One MPM step of length dt with the pressure table scaled by pscale."""
        self._vmax_dirty = True  # g2p raises the device's running maximum
        d, ax, un = self.dim, self.axisym, self._unroll
        K.clear_grid(self.gm, self.gv, self.gd, self.gj, d)
        K.p2g(self.x, self.x0, self.v, self.C, self.F, self.tau, self.vol0, self.mass, self.state, self.ptab,
              self.pmap, self.gm, self.gv, self.gd, self.prm, self.ipm, dt, pscale, d, ax, un)
        for axis in range(d - 1):  # symmetry planes x = 0 (y = 0), then slip outer sides
            K.fold(self.gm, self.gv, self.gd, self.ipm, axis, d)
            if self.cfg.side == Side.SLIP:
                K.fold_side(self.gm, self.gv, self.gd, self.ipm, axis, d)
        if self._mirror_bottom:
            K.fold(self.gm, self.gv, self.gd, self.ipm, d - 1, d)
        K.grid_update(self.gm, self.gv, self.gd, self.prm, self.ipm, dt, d)
        K.g2p(self.x, self.x0, self.v, self.C, self.F, self.be, self.J, self.state, self.gv,
              self.prm, self.ipm, self.vmax, dt, d, ax, un)
        if self.cfg.fbar:
            K.jbar_p2g(self.x, self.mass, self.J, self.state, self.gj, self.prm, self.ipm, d, un)
        K.stress_update(self.x, self.C, self.be, self.J, self.ep, self.temp, self.visc, self.tau, self.vm,
                        self.jbar, self.state, self.gj, self.prm, self.ipm, dt, d, un)
        self.substeps += 1

    def drive_affine(self, vel_grad: np.ndarray, dt: float) -> None:
        """Impose the grid velocity v = L x and update particles and stresses (no momentum
        solve): a homogeneous-deformation driver for constitutive verification."""
        L = self.ti.ndarray(self._fp, shape=(self.dim, self.dim))
        L.from_numpy(np.asarray(vel_grad, self.np_fp))
        d, ax, un = self.dim, self.axisym, self._unroll
        K.set_affine_grid(self.gv, self.prm, self.ipm, L, d)
        K.g2p(self.x, self.x0, self.v, self.C, self.F, self.be, self.J, self.state, self.gv,
              self.prm, self.ipm, self.vmax, dt, d, ax, un)
        K.stress_update(self.x, self.C, self.be, self.J, self.ep, self.temp, self.visc, self.tau, self.vm,
                        self.jbar, self.state, self.gj, self.prm, self.ipm, dt, d, un)

    def advance(self, t: float, dt: float) -> int:
        """Sub-cycle from t to t + dt at the MPM's own CFL; returns the sub-step count.

        The sub-step comes from the largest particle speed of the previous advance's sub-steps, read (one
        scalar read, the only host sync of an advance) and checked for finiteness at the end of that advance,
        before the caller hands the surface velocity to the fluid. Only when sub-steps ran outside an advance
        or a state was loaded since is it read here first."""
        if self._vmax_dirty:
            self._take_vmax(t)
        n = max(1, int(math.ceil(dt / self.stable_dt() * (1.0 - 1e-12))))
        h = dt / n
        for i in range(n):
            t_i = t + i * h
            if self.table is not None:
                self.set_pressure_profile(self.table.r, self.table.profile(t_i))
            self.substep(h, self.pscale if self.fluid_load else self.synthetic_scale(t_i))
        self._take_vmax(t + dt)
        return n

    def _take_vmax(self, t: float) -> None:
        """Read the device's running maximum particle speed into the host, stop on a non-finite one (g2p
        feeds +inf for a NaN speed), and restart the maximum from zero."""
        v = float(self.vmax.to_numpy()[0])
        if not math.isfinite(v):
            raise self._blowup(t)
        self.vmax.fill(0.0)  # on the device: no host-to-device copy in the coupled step
        self._vmax_host = v
        self._vmax_dirty = False

    def _blowup(self, t: float) -> BlowUp:
        """BlowUp for a non-finite particle velocity, saying where it is and how squeezed the particles are.

        A NaN velocity does not show in the positions: g2p clamps x to the grid, and a NaN lands on the
        clamp (r = 1e-3 dx, z = -2 dx), so a blown-up top particle reads as a pit 2 dx below the substrate.
        """
        x, v, J = self.x.to_numpy(), self.v.to_numpy(), self.J.to_numpy()
        live = (self.state.to_numpy() & K.FAILED) == 0
        bad = live & ~np.isfinite(v).all(axis=1)
        x0 = self.x0.to_numpy()
        where = "-"
        if bad.any():
            i = np.flatnonzero(bad)
            k = i[np.argmin(np.hypot(x0[i, 0], x0[i, -1]))]
            where = (f"{int(bad.sum())} particles, one starting at x0 = ({', '.join(f'{c:.3e}' for c in x0[k])}) m "
                     f"({'top face' if self.state.to_numpy()[k] & K.TOP else 'interior'})")
        ok = live & ~bad & np.isfinite(J)
        jmin = float(J[ok].min()) if ok.any() else math.nan
        return BlowUp("coating", self.substeps, t, where,
                      f"non-finite particle velocity (smallest finite particle J = det F: {jmin:.3g})")

    # ------------------------------------------------------------ queries
    def top_surface(self) -> np.ndarray:
        """(n_top, 4): r, z, v_r, v_z of the top-surface particles, sorted by initial r
        (r = x in plane strain)."""
        K.gather(self.top_dev, self.x, self.v, self.top_out, self.dim)
        return self.top_out.to_numpy().astype(float)

    def surface_velocity_map(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Top normal velocity v_z [m/s] on the (x, y) grid, from the top particles' lattice (3D)."""
        vz = self.top_surface()[:, 3]
        ux, uy = np.unique(self.top_xy0[:, 0]), np.unique(self.top_xy0[:, 1])
        grid = np.zeros((len(ux), len(uy)))
        grid[np.searchsorted(ux, self.top_xy0[:, 0]), np.searchsorted(uy, self.top_xy0[:, 1])] = vz
        f = RegularGridInterpolator((ux, uy), grid, bounds_error=False, fill_value=None)
        gx, gy = np.meshgrid(np.abs(np.asarray(x, float)), np.abs(np.asarray(y, float)), indexing="ij")
        return f(np.stack([np.clip(gx, ux[0], ux[-1]), np.clip(gy, uy[0], uy[-1])], axis=-1))

    def pit_depth(self) -> float:
        """Downward displacement of the top surface at the centre [m] (positive = pit)."""
        top = self.top_surface()
        return float(self.thickness - 0.5 * self.hp - top[0, 1])

    def plastic_fibre_shortening(self) -> tuple[np.ndarray, np.ndarray]:
        """Permanent (plastic) shortening of every vertical material fibre of the layer [m].

        A particle's plastic stretch along the layer normal Z is lambda_p = sqrt((F^T b_e^-1 F)_ZZ)
        (C_p = F^T b_e^-1 F is the plastic right Cauchy-Green tensor of the b_e formulation, so
        lambda_p = 1 wherever the particle never yielded, whatever its elastic strain or rotation;
        it is set to exactly 1 there).  A fibre is the column of particles that start at one lateral lattice point;
        its plastic shortening is sum hp (1 - lambda_p) over the column (> 0: the fibre is
        permanently shorter, a pit; < 0: longer, pile-up).  Returns the columns' initial radius
        (r = x in plane strain, sqrt(x^2 + y^2) in 3D) and their shortening, sorted by radius; failed
        particles count as unstretched.
        """
        d = self.dim
        F = self.F.to_numpy().astype(float)
        be = self.be.to_numpy().astype(float)
        if d == 2:
            b = np.empty((self.n, 2, 2))
            b[:, 0, 0], b[:, 1, 1], b[:, 0, 1] = be[:, 0], be[:, 1], be[:, 2]
            b[:, 1, 0] = be[:, 2]
        else:
            b = be
        fz = F[:, :, d - 1]  # F e_Z
        lam = np.sqrt(np.einsum("ni,ni->n", fz, np.linalg.solve(b, fz[..., None])[..., 0]))
        lam[(self.state.to_numpy() & K.FAILED) != 0] = 1.0
        lam[self.ep.to_numpy() <= 0.0] = 1.0  # never yielded: b_e = F F^T, lambda_p = 1 (drop the round-off)
        x0 = self.x0.to_numpy().astype(float)
        keys = np.round(x0[:, : d - 1] / self.hp - 0.5).astype(np.int64)
        cols, inv = np.unique(keys, axis=0, return_inverse=True)
        short = np.bincount(inv.ravel(), weights=self.hp * (1.0 - lam), minlength=len(cols))
        r = (cols[:, 0] + 0.5) * self.hp if d == 2 else np.hypot(cols[:, 0] + 0.5, cols[:, 1] + 0.5) * self.hp
        order = np.argsort(r, kind="stable")
        return r[order], short[order]

    def fields(self) -> dict[str, np.ndarray]:
        """Host copies of the particle fields used for output."""
        d = {k: getattr(self, k).to_numpy().astype(float) for k in ("x", "x0", "v", "ep", "vm", "jbar", "temp", "J")}
        d["state"] = self.state.to_numpy()
        # jbar is the J the pressure used: J_bar, or with coating.fbar_blend theta J_bar^(1 - theta) J^theta
        d["pressure"] = -self.mat.bulk_modulus * np.log(d["jbar"]) / d["jbar"]
        return d

    @property
    def total_factor(self) -> float:
        """Stored (per radian / per metre / quarter) to reported totals: 2 pi in r-z, 1 planar, 4 in 3D."""
        return 2.0 * math.pi if self.axisym else (4.0 if self.dim == 3 else 1.0)

    def removed(self) -> tuple[float, float]:
        """Detached mass [kg] and volume [m^3] (axisymmetric: whole ring; planar: per metre;
        3D: the whole layer, 4 x the quarter)."""
        failed = (self.state.to_numpy() & K.FAILED) != 0
        f = self.total_factor
        return f * float(self.mass_np[failed].sum()), f * float(self.vol0_np[failed].sum())

    def energies(self) -> tuple[float, float]:
        """Kinetic and Hencky strain energy (elastic part, J_bar volumetric; with coating.fbar_blend theta
        the blend's (1 - theta) K/2 ln^2 J_bar + theta K/2 ln^2 J) [J per radian, per m, or of the 3D
        quarter domain]."""
        v = self.v.to_numpy().astype(float)
        be = self.be.to_numpy().astype(float)
        jb = self.jbar.to_numpy().astype(float)
        live = (self.state.to_numpy() & K.FAILED) == 0
        kin = 0.5 * np.sum(self.mass_np[live] * np.sum(v[live] ** 2, axis=1))
        if self.dim == 2:
            mean, half = 0.5 * (be[:, 0] + be[:, 1]), 0.5 * (be[:, 0] - be[:, 1])
            rad = np.sqrt(half ** 2 + be[:, 2] ** 2)
            e = 0.5 * np.log(np.stack([mean + rad, mean - rad, be[:, 3]], axis=1))
        else:
            e = 0.5 * np.log(np.linalg.eigvalsh(be))
        d = e - e.sum(axis=1, keepdims=True) / 3.0
        g = self.prm_np[K.SHEAR]
        th = float(self.prm_np[K.FBAR_BLEND])
        if 0.0 < th < 1.0:  # jbar holds J_used: the blend's energy (1 - theta) U(J_bar) + theta U(J)
            lj = np.log(self.J.to_numpy().astype(float))
            lb = (np.log(jb) - th * lj) / (1.0 - th)
            vol = (1.0 - th) * lb ** 2 + th * lj ** 2
        else:
            vol = np.log(jb) ** 2
        psi = 0.5 * self.mat.bulk_modulus * vol + g * np.sum(d * d, axis=1)
        return float(kin), float(np.sum(self.vol0_np[live] * psi[live]))

    def heat(self) -> float:
        """Heat added by plastic work, sum m c (T - T0) [J per radian, per m or of the quarter]."""
        t = self.temp.to_numpy().astype(float)
        return float(np.sum(self.mass_np * self.mat.specific_heat * (t - self.mat.initial_temperature)))

    def body_shape(self) -> tuple[float, float]:
        """Length along the axis and largest half-width of the body [m].

        Length: from the bottom face to the top face on the axis (the x = 0 (y = 0)
        column), each face taken half a particle spacing beyond its particle centre,
        that half spacing stretched by the particle's F_zz.  Half-width: the largest
        x + hp/2 F_xx over the outer-side (x = W) particles (the mushroom of a Taylor bar).
        """
        x = self.x.to_numpy().astype(float)
        F = self.F.to_numpy().astype(float)
        top, bot = self.top_idx[0], self.bottom_idx[0]
        h = 0.5 * self.hp
        z = self.dim - 1
        length = (x[top, z] + h * F[top, z, z]) - (x[bot, z] - h * F[bot, z, z])
        s = self.side_idx
        half_width = float(np.max(x[s, 0] + h * F[s, 0, 0]))
        return float(length), half_width

    # ------------------------------------------------------------ checkpoints
    def state_dict(self) -> dict[str, np.ndarray]:
        d = {k: getattr(self, k).to_numpy() for k in self.STATE_KEYS}
        d["substeps"] = np.array(self.substeps)
        d["pscale"] = np.array(self.pscale)
        d["ptab"] = self.ptab.to_numpy()
        d["fluid_load"] = np.array(int(self.fluid_load))
        d["vmax"] = np.array(max(self._vmax_host, float(self.vmax.to_numpy()[0])))
        if self.dim == 3:
            d["pmap"] = self.pmap.to_numpy()
            d["map2d"] = np.array(int(self.ipm_np[K.MAP2D]))
        return d

    def load_state_dict(self, d: dict[str, np.ndarray]) -> None:
        for k in self.STATE_KEYS:
            arr = np.asarray(d[k])
            getattr(self, k).from_numpy(arr.astype(np.int32 if k == "state" else self.np_fp))
        self.substeps = int(d.get("substeps", 0))
        self.pscale = float(d.get("pscale", 0.0))
        if "ptab" in d:
            self.ptab.from_numpy(np.asarray(d["ptab"]).astype(self.np_fp))
            self.fluid_load = bool(int(d["fluid_load"]))
        vm = float(d.get("vmax", 0.0))
        self.vmax.from_numpy(np.array([vm], self.np_fp))
        self._vmax_dirty = True  # the next advance takes its sub-step from this value
        if "pmap" in d and self.dim == 3:
            self.pmap.from_numpy(np.asarray(d["pmap"]).astype(self.np_fp))
            self._set_map_flag(bool(int(d["map2d"])))
