"""The nuclei as a module of the coupling loop (``Case.nuclei``): seeding, injection, series, VTK, checkpoints."""
from __future__ import annotations

import logging
import math

import numpy as np
import warp as wp
from scipy.integrate import solve_ivp

from ..bubble import BubbleParams, keller_herring_accel
from ..contracts import BlowUp, add_source
from ..driving import driving_pressure, driving_pressure_rate
from ..grid import Grid
from ..materials import density_from_pressure
from . import cloud_reference, conversion, reports
from .options import NucleiConfig, NucleiReport, ReferenceField, SizeConfig, SizeDistribution
from .axisym import AxisymmetricNucleiSolver, RzGridInfo
from .solver import STATE_FIELDS, GridInfo, LiquidProps, NucleiSolver

log = logging.getLogger(__name__)

# report 'cloud': the retarded interacting-bubble reference costs ~N^2 x steps on the host (one CPU core: 31 nuclei
# 8 s, 125 nuclei 5 min per 6.5 us), so it runs up to this many nuclei; beyond, its keys are absent
RETARDED_MAX = 64

SIDES = ("x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi")


def draw_radii(size: SizeConfig, m: int, rng: np.random.Generator) -> np.ndarray:
    """m equilibrium radii from a size distribution [m]."""
    if size.distribution == SizeDistribution.MONODISPERSE:
        return np.full(m, size.R_median)
    if size.distribution == SizeDistribution.LOG_NORMAL:
        return np.clip(np.exp(rng.normal(math.log(size.R_median), size.ln_sigma, m)), size.R_min, size.R_max)
    q = 1.0 - size.power_exponent  # inverse CDF of p ~ R^-a on [R_min, R_max]
    u = rng.uniform(0.0, 1.0, m)
    if abs(q) < 1e-12:
        return size.R_min * (size.R_max / size.R_min) ** u
    return (size.R_min**q + u * (size.R_max**q - size.R_min**q)) ** (1.0 / q)


def seed_region(region, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.asarray(region.lo, float), np.asarray(region.hi, float)
    if min(region.lattice) > 0:
        n = np.asarray(region.lattice)
        axes = [lo[a] + (np.arange(n[a]) + 0.5) * (hi[a] - lo[a]) / n[a] for a in range(3)]
        z, y, x = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
        pos = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
        return pos, draw_radii(region.size, len(pos), rng)
    if region.min_spacing <= 0:  # vectorised (10^7 nuclei): oversample the box, keep the ball if asked
        pos = np.zeros((0, 3))
        while len(pos) < region.count:
            x = rng.uniform(lo, hi, (2 * region.count + 16, 3))
            if region.sphere:
                x = x[np.sum(((x - 0.5 * (lo + hi)) / (0.5 * (hi - lo))) ** 2, axis=1) <= 1.0]
            if region.cylinder:
                x = x[np.sum(((x[:, :2] - 0.5 * (lo + hi)[:2]) / (0.5 * (hi - lo)[:2])) ** 2, axis=1) <= 1.0]
            pos = np.concatenate([pos, x])[: region.count]
        return pos, draw_radii(region.size, len(pos), rng)
    pts: list[np.ndarray] = []
    tries = 0
    while len(pts) < region.count and tries < 1000 * max(region.count, 1):
        tries += 1
        x = rng.uniform(lo, hi)
        if region.sphere and np.sum(((x - 0.5 * (lo + hi)) / (0.5 * (hi - lo))) ** 2) > 1.0:
            continue
        if region.cylinder and np.sum(((x[:2] - 0.5 * (lo + hi)[:2]) / (0.5 * (hi - lo)[:2])) ** 2) > 1.0:
            continue
        if region.min_spacing > 0 and pts and np.min(np.linalg.norm(np.asarray(pts) - x, axis=1)) < region.min_spacing:
            continue
        pts.append(x)
    pos = np.asarray(pts).reshape(-1, 3)
    return pos, draw_radii(region.size, len(pos), rng)


def field_row(field, v: int) -> np.ndarray:
    """Row v of a deposited field on the host: of a Warp array only that row crosses (a seventh of the field), else
    (the MPI root's host stand-in) its .numpy()[v]."""
    return field[v].numpy() if isinstance(field, wp.array) else field.numpy()[v]


def broken_nucleus(s, g, count: int) -> tuple[str, str]:
    """(where, what) of the first broken nucleus of solver ``s`` (or a view shaped like one) on grid ``g``, by the
    kernel's own test (step_nuclei: active, and R non-finite or <= 0, or R' non-finite)."""
    R, Rd = s.R.numpy()[: s.used], s.Rd.numpy()[: s.used]
    found = np.flatnonzero((s.active.numpy()[: s.used] != 0) & ~(np.isfinite(R) & (R > 0) & np.isfinite(Rd)))
    bad = int(found[0]) if len(found) else 0  # never empty: the kernel counted these very values
    x = s.pos.numpy()[bad]
    cell = (tuple(int(np.clip((x[a] - g.lo[a]) // g.dx[a], 0, g.cells[a] - 1)) for a in range(3))
            if np.all(np.isfinite(x)) else f"unknown (position {tuple(float(v) for v in x)})")
    return (f"nucleus {bad} in cell (i, j, k) = {cell}",
            f"{count} nuclei with a non-finite or non-positive radius or wall speed (R = {R[bad]!r}, "
            f"R' = {Rd[bad]!r}, p_enc = {float(s.p_new.numpy()[bad]):.4g} Pa)")


class NucleiModule:
    """Adapter around NucleiSolver; ``sample(fluid)`` / ``step`` / ``deposit(fluid)`` in the loop's order."""

    name = "nuclei"
    units = {"nuclei_count": "1", "nuclei_gas_volume": "m^3", "nuclei_void_fraction_max": "1", "nuclei_R0": "m",
             "nuclei_collapses": "1", "nuclei_cap_hits": "1", "nuclei_R_min_over_R0": "1",
             "nuclei_liquid_mass_error": "1"}

    def __init__(self, case, device):
        self.case, self.cfg = case, case.nuclei
        cfg: NucleiConfig = self.cfg
        dev = device.warp if hasattr(device, "warp") else str(device)
        grid = Grid.from_axes(case.fluid.axes, case.fluid.geometry.value)
        kinds = {s: case.fluid.boundaries.kind(s).value for s in SIDES}
        # r-z: 3D nuclei, ring-kernel exchange with the grid (gpucav/nuclei/axisym.py; the nuclei's z = grid axis 1)
        self.axisymmetric = grid.geometry == "2d_axisymmetric"
        self.ginfo = RzGridInfo.from_rz_grid(grid, kinds) if self.axisymmetric else GridInfo.from_grid(grid, kinds)
        lq = case.liquid
        self.liquid = LiquidProps(lq.density, lq.sound_speed, lq.viscosity if cfg.include_viscosity else 0.0,
                                  lq.surface_tension if cfg.include_surface_tension else 0.0,
                                  lq.vapor_pressure if cfg.include_vapor else 0.0)
        seeds = [self._hand_placed()] + [seed_region(r, np.random.default_rng(r.seed)) + (None,) for r in cfg.regions]
        count = sum(len(s[1]) for s in seeds)
        inj = cfg.inflow
        cap = cfg.capacity or int(count + (1.1 * inj.rate * case.time.t_end + 8 if inj is not None else 0))
        cap += cfg.conversion.spare_slots if cfg.conversion is not None else 0
        real = wp.float64 if case.precision.value == "float64" else wp.float32
        self.solver = self.make_solver(cap, real, dev)
        for pos, R0, peq in seeds:
            if len(R0):
                p_eq = np.full(len(R0), cfg.equilibrium_pressure) if peq is None else peq
                self.solver.add(pos, R0, np.zeros((len(R0), 3)) if peq is None else self._hand_vel, p_eq)
        if cfg.two_way:  # the seeded nuclei are in the mixture from t = 0 (void fraction; rates are zero)
            self.solver.deposit()
        self.conversion = conversion.from_case(self, case)  # nucleus <-> resolved gas (None: off)
        if self.conversion is not None:
            self.units = {**self.units, **self.conversion.units}
        self.injected = 0
        self.cap_hits = 0
        self.removed = 0
        self.view = None
        self.mass0 = None
        self._last_dt = 0.0  # the flow step before the next sample (the fluid has just taken it)
        self._steps = 0  # nuclei steps taken (the step a BlowUp names; checkpointed)
        self.alpha_layer = math.nan  # report 'sound_speed': mean deposited void fraction between the probes at step 1

    def make_solver(self, capacity: int, real, device: str):
        """The solver that holds this module's nuclei (gpucav/nuclei/distributed.py: one MPI block's)."""
        solver = AxisymmetricNucleiSolver if self.axisymmetric else NucleiSolver
        return solver(self.cfg, self.liquid, self.ginfo, capacity=capacity, real=real, device=device)

    def _hand_placed(self):
        b = self.cfg.bubbles
        self._hand_vel = np.array([n.velocity for n in b], dtype=float).reshape(-1, 3)
        peq = np.array([self.cfg.equilibrium_pressure if n.equilibrium_pressure is None else n.equilibrium_pressure
                        for n in b], dtype=float)
        return np.array([n.position for n in b], dtype=float).reshape(-1, 3), np.array([n.R0 for n in b]), peq

    # ------------------------------------------------------------ the loop
    def max_dt(self, t: float) -> float:
        return self.solver.max_dt() if self.cfg.two_way else math.inf

    def sample(self, t: float) -> dict[str, float]:
        """The series row at an output sample."""
        return self._series_row(float(t))

    def couple(self, fluid) -> None:
        """Attach to the fluid (a contracts.FluidView, or the fluid adapter holding one as ``solver``): check the
        grid and install the source hook.  build_simulation calls it before the first step, so that the first
        fluid step after a restart already sees the deposited field of the checkpoint."""
        view = getattr(fluid, "solver", fluid)
        cells = tuple(view.grid.cells) + (1,) * (3 - len(view.grid.cells))
        if tuple(view.grid.halos) != tuple(self.ginfo.halos) or cells != tuple(self.ginfo.cells):
            raise ValueError("nuclei: the fluid grid differs from the one the nuclei were built for")
        self.view = view
        if self.cfg.two_way:
            add_source(view, self.solver.source)

    def sample_fluid(self, fluid) -> None:
        """Loop order, after the fluid step: read the fluid at the nuclei (coupling first if not yet coupled)."""
        if self.view is None:
            self.couple(fluid)
        self.solver.sample(self.view.w, self.view.nmat, self._last_dt)

    def step(self, t: float, dt: float) -> None:
        self._inject(t, dt)
        self._last_dt = dt
        self.solver.step(t, dt)
        hits, gone = self.solver.take_counters()
        self.cap_hits += hits
        self.removed += gone
        self._steps += 1
        if self.solver.broken:  # stop with where and when (the runner writes the blow-up checkpoint)
            raise BlowUp("nuclei", self._steps, t + dt, *broken_nucleus(self.solver, self.ginfo, self.solver.broken))

    def deposit(self, fluid=None) -> None:
        if self.cfg.two_way:
            self.solver.deposit()
            if self.cfg.report == NucleiReport.SOUND_SPEED and math.isnan(self.alpha_layer):
                i0, i1 = sorted(self._probe_index(k) for k in (0, 1))
                self.alpha_layer = float(field_row(self.solver.field, 0)[:, :, i0: i1 + 1].mean())
        if self.conversion is not None and fluid is not None:
            self.conversion.after_deposit(fluid)

    def _inject(self, t: float, dt: float) -> None:
        inj = self.cfg.inflow
        if inj is None or inj.rate <= 0:
            return
        due = int(math.floor(inj.rate * (t + dt))) - self.injected
        if due <= 0:
            return
        rng = np.random.default_rng([inj.seed, self.injected])  # counter-based: a restart draws the same nuclei
        lo, hi = np.asarray(inj.lo, float), np.asarray(inj.hi, float)
        pos = rng.uniform(lo, np.maximum(hi, lo), (due, 3))
        a, sd = divmod(SIDES.index(inj.side), 2)
        if inj.radius > 0:  # a round orifice: uniform over the disc about the rectangle's centre (area-uniform)
            c = 0.5 * (lo + hi)
            rad, ang = inj.radius * np.sqrt(rng.uniform(0.0, 1.0, due)), rng.uniform(0.0, 2.0 * np.pi, due)
            t0, t1 = [b for b in range(3) if b != (2 if self.axisymmetric else a)]
            pos[:, t0], pos[:, t1] = c[t0] + rad * np.cos(ang), c[t1] + rad * np.sin(ang)
        R0 = draw_radii(inj.size, due, rng)
        face = (self.ginfo.lo, self.ginfo.hi)[sd][a]
        if self.axisymmetric:  # the grid's axial sides (y) are the nuclei's z
            a = 2
        pos[:, a] = face + (R0 * 1.0001 if sd == 0 else -R0 * 1.0001)
        self.solver.add(pos, R0, np.tile(inj.velocity, (due, 1)), np.full(due, self.cfg.equilibrium_pressure))
        self.injected += due

    # ------------------------------------------------------------- output
    def _series_row(self, t: float) -> dict[str, float]:
        s = self.solver
        n = s.used
        act = s.active.numpy()[:n] != 0
        R = s.R.numpy()[:n]
        ext = s.ext.numpy()[:n]
        share = s.share.numpy()[:n]
        row = {"nuclei_count": float(act.sum()),
               "nuclei_gas_volume": float((share * 4.0 / 3.0 * np.pi * R**3)[act].sum()),
               "nuclei_void_fraction_max": float(field_row(s.field, 0).max()) if self.cfg.two_way else 0.0,
               "nuclei_R0": float(R[0]) if n else math.nan,
               "nuclei_collapses": float(ext[:, 5].sum()), "nuclei_cap_hits": float(self.cap_hits),
               "nuclei_R_min_over_R0": float(ext[:, 6].min()) if n else math.nan}
        row["nuclei_liquid_mass_error"] = self._liquid_mass_error()
        if self.conversion is not None:
            row.update(self.conversion.sample())
        return row

    def _liquid_mass_error(self) -> float:
        """(M - M0) / M0 of the liquid mass sum (1 - alpha) rho V (source form: not conserved to round-off)."""
        v = self.view
        if v is None or not self.cfg.two_way or self.solver.cell_count > 2_000_000:
            return math.nan
        w = v.grid.interior(v.w.numpy())
        n = v.nmat
        rho = (w[:n] * w[n:2 * n]).sum(axis=0)
        liquid = (1.0 - field_row(self.solver.field, 0)) * rho
        if self.axisymmetric:  # annular cells 2 pi r dr dz
            m = float((liquid * self.ginfo.cell_volumes()).sum())
        else:
            m = float(liquid.sum() * np.prod(self.ginfo.dx))
        if self.mass0 is None:
            self.mass0 = m
        return (m - self.mass0) / self.mass0

    def summary(self, series: dict[str, np.ndarray]) -> dict[str, tuple[float, str]]:
        s = self.solver
        n = s.used
        ext = s.ext.numpy()[:n]
        out = {"nuclei_seeded": (float(n), "1"), "nuclei_injected": (float(self.injected), "1"),
               "nuclei_removed": (float(self.removed), "1"), "nuclei_cap_hits": (float(self.cap_hits), "1"),
               "nuclei_collapses": (float(ext[:, 5].sum()) if n else 0.0, "1")}
        if n:
            out.update({"nuclei_R_max": (float(ext[0, 1]), "m"), "nuclei_t_R_max": (float(ext[0, 0]), "s"),
                        "nuclei_t_min": (float(ext[0, 2]) if ext[0, 2] > 0 else math.nan, "s"),
                        "nuclei_R_min": (float(ext[0, 3]) if ext[0, 2] > 0 else math.nan, "m")})
        vf = np.asarray(series.get("nuclei_void_fraction_max", []), float)
        if self.cfg.two_way and vf.size and np.isfinite(vf).any():
            # the largest deposited void fraction at the output samples; above nuclei.alpha_max the sources clip it
            # and the dilute point-bubble model is outside its range there (the fig13 3D jet reached ~5 in clusters)
            vmax = float(np.nanmax(vf))
            out["nuclei_void_fraction_max"] = (vmax, "1")
            out["nuclei_void_fraction_over_cap_samples"] = (float(np.sum(vf > self.cfg.alpha_max)), "1")
            if vmax > self.cfg.alpha_max:
                log.warning("nuclei: the deposited void fraction reached %.3g (nuclei.alpha_max %.3g clips it in the "
                            "sources) in %d of %d samples: the dilute point-bubble model is outside its range there",
                            vmax, self.cfg.alpha_max, int(np.sum(vf > self.cfg.alpha_max)), vf.size)
        if "nuclei_liquid_mass_error" in series and np.isfinite(series["nuclei_liquid_mass_error"]).any():
            e = series["nuclei_liquid_mass_error"]
            out["liquid_mass_error"] = (float(np.nanmax(np.abs(e))), "1")
        if self.cfg.report == NucleiReport.SOUND_SPEED:
            out.update(self.sound_speed_report(series))
        if self.cfg.report == NucleiReport.CLOUD and n:
            out.update(self.cloud_report())
        if self.cfg.reference_ode and n:
            ref = self.reference_ode(float(s.R0.numpy()[0]), float(s.pg0.numpy()[0]))
            for key, mine, theirs in (("R_max_error", ext[0, 1], ref[1]), ("t_min_error", ext[0, 2], ref[2]),
                                      ("R_min_error", ext[0, 3], ref[3])):
                out[key] = ((float(mine) - theirs) / theirs if ext[0, 2] > 0 else math.nan, "1")
            out.update({"reference_R_max": (ref[1], "m"), "reference_t_min": (ref[2], "s"),
                        "reference_R_min": (ref[3], "m")})
        if self.conversion is not None:
            out.update(self.conversion.summary(series))
        return out

    def _probe_index(self, k: int) -> int:
        """x index of the cell centre nearest to fluid probe k (as the fluid's probes pick it)."""
        g = self.ginfo
        x = self.case.fluid.probes.points[k][0]
        return int(np.clip(math.floor((x - g.lo[0]) / g.dx[0]), 0, g.cells[0] - 1))

    def sound_speed_report(self, series: dict[str, np.ndarray]) -> dict[str, tuple[float, str]]:
        """Low-frequency sound speed of a uniform bubbly layer crossed along x by a weak pulse.

        Measured: sound_speed = (x_1 - x_0) / (t_1 - t_0), t_i the time centroid of the pulse at fluid probe i
        (reports.pulse_centroid: the omega -> 0 group delay, so the low-frequency limit itself), x_i the probe's
        cell centre; sound_speed_peak uses the times of the pulse peaks instead (the group speed at the pulse's
        frequencies, below the limit by ~(3/2)(f / f0)^2).  Reference: the omega -> 0 limit of the linear
        theory with the model's own gas law, 1 / (rho_m c^2) = (1 - alpha) / (rho_l c_l^2) + alpha / K, with
        K = k p_g0 - 2 sigma / (3 R0) per nucleus (volume-weighted harmonic mean), alpha the mean deposited void
        fraction between the probes after the first step, rho_l and c_l the fluid's liquid at its background
        state; Wood's speed takes K = k p_eq (no surface tension)."""
        g, s = self.ginfo, self.solver
        t = series["t"]
        bg = self.case.fluid.initial.background
        x0, x1 = (g.lo[0] + (self._probe_index(k) + 0.5) * g.dx[0] for k in (0, 1))
        t0, t1 = (reports.peak_time(t, series[f"fluid_p_probe{k}"]) for k in (0, 1))
        c0, c1 = (reports.pulse_centroid(t, series[f"fluid_p_probe{k}"], bg.pressure) for k in (0, 1))
        measured = (x1 - x0) / (c1 - c0) if c1 != c0 else math.nan
        peak = (x1 - x0) / (t1 - t0) if t1 != t0 else math.nan
        mat = self.case.fluid.materials[bg.material].resolve()
        rho = bg.density if bg.density is not None else density_from_pressure(mat, bg.pressure)
        c_l = float(np.sqrt(mat.sound_speed_squared_rp(rho, bg.pressure)))
        n = s.used
        act = s.active.numpy()[:n] != 0
        R0, pg0 = s.R0.numpy()[:n][act], s.pg0.numpy()[:n][act]
        V = s.share.numpy()[:n][act] * R0**3
        lq, k = self.liquid, self.cfg.polytropic_k
        K = V.sum() / (V / reports.bubble_stiffness(k, pg0, lq.sigma, R0)).sum()
        K_wood = V.sum() / (V / (k * (pg0 - 2.0 * lq.sigma / R0 + lq.pv))).sum()
        a = self.alpha_layer
        ref = reports.low_frequency_speed(a, rho, c_l, K)
        wood = reports.low_frequency_speed(a, rho, c_l, K_wood)
        return {"sound_speed": (float(measured), "m/s"), "reference_speed": (ref, "m/s"), "wood_speed": (wood, "m/s"),
                "void_fraction": (a, "1"), "sound_speed_error": ((measured - ref) / ref, "1"),
                "sound_speed_peak": (float(peak), "m/s"), "pulse_centroid_0": (c0, "s"), "pulse_centroid_1": (c1, "s")}

    def cloud_report(self) -> dict[str, tuple[float, str]]:
        """Per radial shell of the cloud (``shells`` of equal thickness out to cloud_radius about cloud_center):
        nuclei count, mean time of the collapse (first minimum of R after its largest maximum), its spread,
        and the mean peak gas pressure p_g0 (R0 / R_min)^(3k) at that minimum; fraction collapsed; against the
        isolated bubble (the ODE of reference_ode at p_enc = the reference drive, reference_drive()) of the mean R0,
        and (``*_interacting``, up to 1000 nuclei) against the same nuclei as interacting bubbles
        (interacting_reference, each driven as nuclei.reference_field says), with nuclei.retarded_reference also
        (``*_retarded``) with the interaction retarded by the travel time.  Shell 0 is the
        centre."""
        s, cfg = self.solver, self.cfg
        n = s.used
        pos, ext = s.pos.numpy()[:n], s.ext.numpy()[:n]
        R0, pg0 = s.R0.numpy()[:n], s.pg0.numpy()[:n]
        # radius of the seeded position is not stored: the nuclei barely move over a collapse, use the current one
        r = np.linalg.norm(pos - np.asarray(cfg.cloud_center), axis=1)
        rc = cfg.cloud_radius if cfg.cloud_radius > 0 else float(r.max()) * (1 + 1e-9)
        shell = np.minimum((r / rc * cfg.shells).astype(int), cfg.shells - 1)
        done = (ext[:, 4] != 0) & (ext[:, 2] > ext[:, 0])  # a minimum after the largest maximum (the collapse)
        p_peak = np.where(done, pg0 * (R0 / np.where(done, ext[:, 3], R0)) ** (3 * cfg.polytropic_k), np.nan)
        ref = self.reference_ode(float(R0.mean()), float(pg0.mean()))
        ref_p = float(pg0.mean() * (R0.mean() / ref[3]) ** (3 * cfg.polytropic_k))
        out = {"reference_collapse_time": (ref[2], "s"), "reference_peak_pressure": (ref_p, "Pa"),
               "reference_R_max": (ref[1], "m"), "collapsed_fraction": (float(done.mean()), "1")}
        act = s.active.numpy()[:n] != 0
        inter = self.interacting_reference(pos[act], R0[act], pg0[act]) if 0 < act.sum() <= 1000 else None
        ret = (self.interacting_reference(pos[act], R0[act], pg0[act], retarded=True)
               if cfg.retarded_reference and 0 < act.sum() <= RETARDED_MAX else None)
        for k in range(cfg.shells):
            m = (shell == k) & done
            cnt = float((shell == k).sum())
            out[f"shell{k}_count"] = (cnt, "1")
            out[f"shell{k}_collapse_time"] = (float(ext[m, 2].mean()) if m.any() else math.nan, "s")
            out[f"shell{k}_collapse_time_spread"] = (float(ext[m, 2].std()) if m.any() else math.nan, "s")
            out[f"shell{k}_peak_pressure"] = (float(np.nanmean(p_peak[m])) if m.any() else math.nan, "Pa")
            out[f"shell{k}_R_max"] = (float(ext[m, 1].mean()) if m.any() else math.nan, "m")
            # the same shell in the interacting-bubble models (gpucav/nuclei/cloud_reference.py)
            for tag, ref_ in (("interacting", inter), ("retarded", ret)):
                if ref_ is None:
                    continue
                mi = (shell[act] == k) & np.isfinite(ref_["t_min"])
                for key, col, unit in (("collapse_time", "t_min", "s"), ("peak_pressure", "p_peak", "Pa"),
                                       ("R_max", "R_max", "m")):
                    out[f"shell{k}_{key}_{tag}"] = (float(ref_[col][mi].mean()) if mi.any() else math.nan, unit)
        return out

    def reference_drive(self):
        """The p_inf(t) of the references: nuclei.reference_driving, else Case.driving (the far field's)."""
        return self.case.driving if self.cfg.reference_driving is None else self.cfg.reference_driving

    def interacting_reference(self, pos, R0, pg0, retarded: bool = False) -> dict[str, np.ndarray]:
        """The same nuclei as interacting spherical bubbles in an incompressible liquid (Keller-Miksis each, 1/r
        coupling, mirror images in the grid's walls and symmetry planes) under the reference drive, over the run;
        ``retarded``: each neighbour's pressure arriving a travel time d/c late (cloud_reference.retarded_cloud)."""
        lq, cfg, g = self.liquid, self.cfg, self.ginfo
        drv = self.reference_drive()
        mirrors = [(i // 2, (g.lo, g.hi)[i % 2][i // 2]) for i, code in enumerate(g.sides) if code in (1, 2)]
        L = cloud_reference.Liquid(lq.rho, lq.c, lq.mu, lq.sigma, lq.pv, cfg.polytropic_k)
        p, dp = (lambda t: driving_pressure(drv, t)), (lambda t: driving_pressure_rate(drv, t))
        if cfg.reference_field == ReferenceField.SPHERICAL_WAVE:  # each bubble: the incident wave at its distance
            r = np.linalg.norm(np.asarray(pos, float) - np.asarray(cfg.cloud_center), axis=1)
            p, dp = cloud_reference.spherical_wave_drive(p, dp, r, lq.c, self.case.time.t_end)
        model = cloud_reference.retarded_cloud if retarded else cloud_reference.interacting_cloud
        return model(pos, R0, pg0, L, p, dp, self.case.time.t_end, mirrors=mirrors)

    def reference_ode(self, R0: float, pg0: float) -> tuple[float, float, float, float]:
        """(t_Rmax, R_max, t_min, R_min) of gpucav.bubble's Keller-Herring/Miksis ODE at p_enc = the reference drive."""
        lq, cfg = self.liquid, self.cfg
        drv = self.reference_drive()
        prm = BubbleParams(R0, pg0, cfg.polytropic_k, lq.pv, lq.sigma, lq.mu, lq.rho, lq.c, 1.0, 1.0, 1.0)
        t_end = self.case.time.t_end

        def f(t, y):
            return [y[1], keller_herring_accel(y[0], y[1], driving_pressure(drv, max(t, 1e-300)), prm,
                                               dp_enc_dt=driving_pressure_rate(drv, t))]

        def turn(t, y):
            return y[1]

        sol = solve_ivp(f, (0.0, t_end), [R0, 0.0], method="Radau", rtol=1e-10, atol=[1e-15, 1e-9], events=turn)
        te, ye = sol.t_events[0], sol.y_events[0]
        mx = next(((t, y[0]) for t, y in zip(te, ye) if f(t, y)[1] < 0), (math.nan, math.nan))
        mn = next(((t, y[0]) for t, y in zip(te, ye) if t > mx[0] and f(t, y)[1] > 0), (math.nan, math.nan))
        return float(mx[0]), float(mx[1]), float(mn[0]), float(mn[1])

    def state_dict(self) -> dict[str, np.ndarray]:
        d = self.solver.host_state()
        d.update({"field": self.solver.field.numpy().copy(), "p_new": self.solver.p_new.numpy().copy(),
                  "counts": np.array([self.solver.used, int(self.solver.sampled), self.injected, self.cap_hits,
                                      self.removed]),
                  "last_dt": np.array(self._last_dt), "alpha_layer": np.array(self.alpha_layer),
                  "t_field": np.array([self.solver.t_next, self.solver.t_field]), "steps": np.array(self._steps),
                  "omega": self.solver.omega.numpy().copy(),
                  "mass0": np.array(math.nan if self.mass0 is None else self.mass0)})
        if self.conversion is not None:
            d.update({f"conversion/{k}": v for k, v in self.conversion.state_dict().items()})
        return d

    def load_state_dict(self, d: dict[str, np.ndarray]) -> None:
        s = self.solver
        s.load_host_state({k: d[k] for k in STATE_FIELDS})
        fld = np.asarray(d["field"])
        if fld.shape[0] < s.field.shape[0]:  # a checkpoint from before the radius-density row: zeros until the next deposit
            fld = np.concatenate([fld, np.zeros((s.field.shape[0] - fld.shape[0],) + fld.shape[1:])])
        s.assign_field(fld)
        s.p_new.assign(np.asarray(d["p_new"]))
        if "omega" in d:
            s.omega.assign(np.asarray(d["omega"]))
        used, sampled, self.injected, self.cap_hits, self.removed = (int(x) for x in d["counts"])
        s.used, s.sampled = used, bool(sampled)
        m0 = float(d["mass0"])
        self.mass0 = None if math.isnan(m0) else m0
        self._last_dt = float(d["last_dt"]) if "last_dt" in d else 0.0
        self._steps = int(d["steps"]) if "steps" in d else 0
        if "t_field" in d:
            s.t_next, s.t_field = (float(v) for v in np.asarray(d["t_field"]))
        self.alpha_layer = float(d["alpha_layer"]) if "alpha_layer" in d else math.nan
        if self.conversion is not None:
            self.conversion.load_state_dict({k[len("conversion/"):]: v for k, v in d.items() if k.startswith("conversion/")})
        s.prepare()  # widths, home cells and the max |R'|/R of max_dt, as the checkpointed run's last deposit left them

    def vtk_datasets(self, t: float) -> dict:
        import pyvista as pv  # noqa: PLC0415  (optional heavy dependency)

        s = self.solver
        act = s.active.numpy()[: s.used] != 0
        pts = s.pos.numpy()[: s.used][act]
        cloud = pv.PolyData(pts if len(pts) else np.zeros((0, 3)))
        if len(pts):
            cloud.point_data["R"] = s.R.numpy()[: s.used][act]
            cloud.point_data["velocity"] = s.vel.numpy()[: s.used][act]
            cloud.point_data["p_enc"] = s.p_new.numpy()[: s.used][act]
            cloud.point_data["id"] = s.ident.numpy()[: s.used][act]
        return {"nuclei": cloud}


def make_module(case, device) -> NucleiModule:
    return NucleiModule(case, device)


__all__ = ["NucleiModule", "make_module", "draw_radii", "seed_region"]
