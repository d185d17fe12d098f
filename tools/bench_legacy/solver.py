"""CoatingMPM: the explicit MPM coating driver (state, loads, sub-cycling, outputs).

The layer occupies 0 <= x <= width, 0 <= z <= thickness (x is r in the
axisymmetric model).  Particles start on a regular lattice, ``ppc`` per cell and
direction.  Quantities stored per particle are per radian (axisymmetric) or per
metre of depth (planar): mass m = rho V0 with V0 = r0 hp^2 or hp^2.  Report
totals multiply by 2 pi in r-z.  Kernels: kernels/coating/mpm2d.py (gpucav.kernels.coating.mpm2d).
"""
from __future__ import annotations

import logging
import math

import numpy as np
import taichi as ti  # importing Taichi (and the kernels) does not init it: init_taichi below does

from . import mpm2d as K

from gpucav.contracts import BlowUp
from gpucav.device import init_taichi
from gpucav.coating.materials import Constants, resolve
from gpucav.coating.options import Bottom, CoatingConfig, Geometry, LoadSource, MaterialModel, Side, Spatial, Temporal
from gpucav.coating.table_load import PressureTable

log = logging.getLogger(__name__)

_MODEL = {MaterialModel.ELASTIC: K.ELASTIC, MaterialModel.VISCOELASTIC: K.VISCO, MaterialModel.JOHNSON_COOK: K.JC}
_BOTTOM = {Bottom.BONDED: K.B_BONDED, Bottom.ABSORBING: K.B_ABSORBING, Bottom.FREE: K.B_FREE, Bottom.SLIP: K.B_SLIP,
           Bottom.CONTACT: K.B_CONTACT}
_SIDE = {Side.ABSORBING: K.S_ABSORBING, Side.FREE: K.S_FREE, Side.SLIP: K.S_SLIP}
GHOST = 3  # ghost node layers below x = 0 and z = 0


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


class CoatingMPM:
    """State and stepping of one MPM coating layer on a Taichi arch."""

    STATE_KEYS = ("x", "x0", "v", "C", "F", "be", "J", "ep", "temp", "visc", "tau", "vm", "jbar", "state")
    table = None  # PressureTable when load.source = table (set in __init__; the 3D subclass has none)

    def __init__(self, cfg: CoatingConfig, device, *, precision: str = "float64"):
        init_taichi(device, default_fp=precision)
        self.ti = ti
        self.cfg = cfg
        self.mat: Constants = resolve(cfg.material)
        self.axisym = cfg.geometry == Geometry.AXISYMMETRIC
        fp = ti.f64 if precision == "float64" else ti.f32
        self.np_fp = np.float64 if precision == "float64" else np.float32
        h, w = cfg.thickness, cfg.width
        self.dx = dx = h / cfg.cells_across
        ppc = cfg.particles_per_cell
        self.hp = hp = dx / ppc
        room = int(math.ceil(cfg.headroom * h / dx))  # free grid above and beside the layer for bulging
        self.nx = int(math.ceil(w / dx)) + GHOST + 4 + room
        self.ny = int(math.ceil(h * (1.0 + cfg.headroom) / dx)) + GHOST + 4
        ncol, nrow = int(round(w / hp)), int(round(h / hp))
        if cfg.side == Side.SLIP:  # a mirror plane must sit on a grid line
            ncol = max(ppc, ppc * int(round(ncol / ppc)))
        self.width = ncol * hp
        self.thickness = nrow * hp
        ii, jj = np.meshgrid(np.arange(ncol), np.arange(nrow), indexing="ij")
        x0 = np.stack([(ii.ravel() + 0.5) * hp, (jj.ravel() + 0.5) * hp], axis=1)
        n = self.n = len(x0)
        vol0 = (x0[:, 0] if self.axisym else np.ones(n)) * hp * hp
        state = np.zeros(n, np.int32)
        state[jj.ravel() == nrow - 1] |= K.TOP
        state[ii.ravel() == ncol - 1] |= K.SIDEF
        state[jj.ravel() == 0] |= K.BOTTOMF
        self.top_idx = np.flatnonzero(state & K.TOP).astype(np.int32)
        self.top_idx = self.top_idx[np.argsort(x0[self.top_idx, 0])]
        self.bottom_idx = np.flatnonzero(state & K.BOTTOMF).astype(np.int32)
        self.bottom_idx = self.bottom_idx[np.argsort(x0[self.bottom_idx, 0])]
        self.side_idx = np.flatnonzero(state & K.SIDEF).astype(np.int32)
        self.vol0_np = vol0
        self.mass_np = self.mat.density * vol0

        def vec(k, m=None):
            return ti.Matrix.ndarray(k, m, fp, shape=n) if m else ti.Vector.ndarray(k, fp, shape=n)

        self.x, self.x0, self.v = vec(2), vec(2), vec(2)
        self.C, self.F = vec(2, 2), vec(2, 2)
        self.be, self.tau = vec(4), vec(4)
        self.J, self.ep, self.temp, self.vm, self.jbar = (ti.ndarray(fp, shape=n) for _ in range(5))
        self.vol0, self.mass = ti.ndarray(fp, shape=n), ti.ndarray(fp, shape=n)
        self.visc = ti.ndarray(fp, shape=(n, 8))
        self.state = ti.ndarray(ti.i32, shape=n)
        gshape = (self.nx, self.ny)
        self.gm = ti.ndarray(fp, shape=gshape)
        self.gv, self.gd, self.gj = (ti.Vector.ndarray(2, fp, shape=gshape) for _ in range(3))
        self.vmax = ti.ndarray(fp, shape=1)
        self.tab_dr = hp / 2.0
        self.ntab = int(math.ceil((self.width + 4 * dx) / self.tab_dr)) + 2
        self.ptab = ti.ndarray(fp, shape=self.ntab)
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
        ipm = np.zeros(K.N_INT, np.int32)
        ipm[[K.GOFF, K.AXISYM, K.MODEL, K.FBAR]] = [GHOST, int(self.axisym), _MODEL[m.model], int(cfg.fbar)]
        ipm[[K.BOTTOM, K.SIDE, K.NX, K.NY]] = [_BOTTOM[cfg.bottom], _SIDE[cfg.side], self.nx, self.ny]
        ipm[K.NTAB] = self.ntab
        ipm[K.SIDE_NODE] = GHOST + int(round(self.width / self.dx))
        self.prm.from_numpy(prm.astype(self.np_fp))
        self.ipm.from_numpy(ipm)
        self.prm_np, self.ipm_np = prm, ipm

    def _init_particles(self, x0, vol0, state) -> None:
        n, f = self.n, self.np_fp
        eye = np.tile(np.eye(2), (n, 1, 1))
        v0 = np.asarray(self.cfg.initial_velocity, float)
        self.load_state_dict({
            "x": x0, "x0": x0, "v": np.tile(v0, (n, 1)), "C": np.zeros((n, 2, 2)), "F": eye,
            "be": np.tile([1.0, 1.0, 0.0, 1.0], (n, 1)), "J": np.ones(n), "ep": np.zeros(n),
            "temp": np.full(n, self.mat.initial_temperature), "visc": np.zeros((n, 8)),
            "tau": np.zeros((n, 4)), "vm": np.zeros(n), "jbar": np.ones(n), "state": state,
            "substeps": np.array(0), "pscale": np.array(0.0), "vmax": np.array(float(np.linalg.norm(v0))),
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

    def set_pressure_profile(self, r: np.ndarray, p: np.ndarray) -> None:
        """Load p(r) [Pa] (linear interpolation, constant beyond the last point) on the top."""
        rt = np.arange(self.ntab) * self.tab_dr
        self.ptab.from_numpy(np.interp(rt, np.asarray(r, float), np.asarray(p, float)).astype(self.np_fp))
        self.pscale = 1.0
        self.fluid_load = True

    def synthetic_scale(self, t: float) -> float:
        ld = self.cfg.load
        return ld.amplitude * temporal_shape(ld.temporal, t, ld.t_peak, ld.duration)

    # ------------------------------------------------------------ stepping
    def stable_dt(self) -> float:
        """Wave-speed CFL: cfl dx / (c_p + |v|_max) [s]."""
        return self.cfg.cfl * self.dx / (self.mat.p_wave_speed + self._vmax_host)

    def substep(self, dt: float, pscale: float) -> None:
        """One MPM step of length dt with the pressure table scaled by pscale."""
        k = K
        k.clear_grid(self.gm, self.gv, self.gd, self.gj)
        k.p2g(self.x, self.x0, self.v, self.C, self.F, self.tau, self.vol0, self.mass, self.state, self.ptab,
              self.gm, self.gv, self.gd, self.prm, self.ipm, dt, pscale)
        k.fold_axis(self.gm, self.gv, self.gd, self.ipm)
        if self._mirror_bottom:
            k.fold_substrate(self.gm, self.gv, self.gd, self.ipm)
        k.grid_update(self.gm, self.gv, self.gd, self.prm, self.ipm, dt)
        k.g2p(self.x, self.x0, self.v, self.C, self.F, self.be, self.J, self.state, self.gv,
              self.prm, self.ipm, self.vmax, dt)
        if self.cfg.fbar:
            k.jbar_p2g(self.x, self.mass, self.J, self.state, self.gj, self.prm, self.ipm)
        k.stress_update(self.x, self.C, self.be, self.J, self.ep, self.temp, self.visc, self.tau, self.vm,
                        self.jbar, self.state, self.gj, self.prm, self.ipm, dt)
        self.substeps += 1

    def drive_affine(self, vel_grad: np.ndarray, dt: float) -> None:
        """Impose the grid velocity v = L x and update particles and stresses (no momentum
        solve): a homogeneous-deformation driver for constitutive verification."""
        L = self.ti.ndarray(self.ti.f64 if self.np_fp == np.float64 else self.ti.f32, shape=(2, 2))
        L.from_numpy(np.asarray(vel_grad, self.np_fp))
        K.set_affine_grid(self.gv, self.prm, self.ipm, L)
        K.g2p(self.x, self.x0, self.v, self.C, self.F, self.be, self.J, self.state, self.gv,
              self.prm, self.ipm, self.vmax, dt)
        K.stress_update(self.x, self.C, self.be, self.J, self.ep, self.temp, self.visc, self.tau, self.vm,
                        self.jbar, self.state, self.gj, self.prm, self.ipm, dt)

    def advance(self, t: float, dt: float) -> int:
        """Sub-cycle from t to t + dt at the MPM's own CFL; returns the sub-step count."""
        self._vmax_host = float(self.vmax.to_numpy()[0])
        self.vmax.from_numpy(np.zeros(1, self.np_fp))
        if not math.isfinite(self._vmax_host):
            raise BlowUp("coating", self.substeps, t, "-", "non-finite particle velocity")
        n = max(1, int(math.ceil(dt / self.stable_dt() * (1.0 - 1e-12))))
        h = dt / n
        for i in range(n):
            t_i = t + i * h
            if self.table is not None:
                self.set_pressure_profile(self.table.r, self.table.profile(t_i))
            self.substep(h, self.pscale if self.fluid_load else self.synthetic_scale(t_i))
        return n

    # ------------------------------------------------------------ queries
    def top_surface(self) -> np.ndarray:
        """(n_top, 4): x, z, v_x, v_z of the top-surface particles, sorted by initial x."""
        K.gather(self.top_dev, self.x, self.v, self.top_out)
        return self.top_out.to_numpy().astype(float)

    def pit_depth(self) -> float:
        """Downward displacement of the top surface at the centre [m] (positive = pit)."""
        top = self.top_surface()
        return float(self.thickness - 0.5 * self.hp - top[0, 1])

    def fields(self) -> dict[str, np.ndarray]:
        """Host copies of the particle fields used for output."""
        d = {k: getattr(self, k).to_numpy().astype(float) for k in ("x", "x0", "v", "ep", "vm", "jbar", "temp", "J")}
        d["state"] = self.state.to_numpy()
        d["pressure"] = -self.mat.bulk_modulus * np.log(d["jbar"]) / d["jbar"]
        return d

    def removed(self) -> tuple[float, float]:
        """Detached mass [kg] and volume [m^3] (axisymmetric: whole ring; planar: per metre)."""
        failed = (self.state.to_numpy() & K.FAILED) != 0
        f = 2.0 * math.pi if self.axisym else 1.0
        return f * float(self.mass_np[failed].sum()), f * float(self.vol0_np[failed].sum())

    def energies(self) -> tuple[float, float]:
        """Kinetic and Hencky strain energy (elastic part, J_bar volumetric) [J per radian or per m]."""
        v = self.v.to_numpy().astype(float)
        be = self.be.to_numpy().astype(float)
        jb = self.jbar.to_numpy().astype(float)
        live = (self.state.to_numpy() & K.FAILED) == 0
        kin = 0.5 * np.sum(self.mass_np[live] * np.sum(v[live] ** 2, axis=1))
        mean, half = 0.5 * (be[:, 0] + be[:, 1]), 0.5 * (be[:, 0] - be[:, 1])
        rad = np.sqrt(half ** 2 + be[:, 2] ** 2)
        e = 0.5 * np.log(np.stack([mean + rad, mean - rad, be[:, 3]], axis=1))
        d = e - e.sum(axis=1, keepdims=True) / 3.0
        g = self.prm_np[K.SHEAR]
        psi = 0.5 * self.mat.bulk_modulus * np.log(jb) ** 2 + g * np.sum(d * d, axis=1)
        return float(kin), float(np.sum(self.vol0_np[live] * psi[live]))

    def heat(self) -> float:
        """Heat added by plastic work, sum m c (T - T0) [J per radian or per m]."""
        t = self.temp.to_numpy().astype(float)
        return float(np.sum(self.mass_np * self.mat.specific_heat * (t - self.mat.initial_temperature)))

    def body_shape(self) -> tuple[float, float]:
        """Length along the axis and largest half-width of the body [m].

        Length: from the bottom face to the top face on the axis (x = 0 column),
        each face taken half a particle spacing beyond its particle centre, that
        half spacing stretched by the particle's F_zz.  Half-width: the largest
        x + hp/2 F_xx over the outer-side particles (the mushroom of a Taylor bar).
        """
        x = self.x.to_numpy().astype(float)
        F = self.F.to_numpy().astype(float)
        top, bot = self.top_idx[0], self.bottom_idx[0]
        h = 0.5 * self.hp
        length = (x[top, 1] + h * F[top, 1, 1]) - (x[bot, 1] - h * F[bot, 1, 1])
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
