"""Boundary codes, the far-field pressure p_inf(t) and the halo-filling launches."""
from __future__ import annotations

import math

import numpy as np
import warp as wp
from scipy.interpolate import RegularGridInterpolator

from ..driving import driving_pressure
from ..kernels.fluid import jet_kernels_for
from ..verification.homann import homann_pressure
from .options import SIDES, Boundary, FarFieldPressure, Profile, wall_side

KIND_CODES = {Boundary.EXTRAPOLATION: 0, Boundary.WALL: 1, Boundary.SYMMETRY: 1, Boundary.AXIS: 1,
              Boundary.PERIODIC: 2, Boundary.FAR_FIELD: 3, Boundary.INFLOW: 4,
              Boundary.NO_SLIP_WALL: 5, Boundary.NOZZLE: 6}  # 6: kernels/fluid/jet.py, not fill_halo
PROFILE_CODES = {Profile.UNIFORM: 0, Profile.PARABOLIC: 1, Profile.TOP_HAT: 2, Profile.TANH: 3}


def p_inf(driving, t: float) -> float:
    """Far-field pressure [Pa] at time t [s] from gpucav.driving.DrivingPressure (None: 1 atm)."""
    if driving is None:
        return 101325.0
    return float(driving_pressure(driving, t))


class Boundaries:
    """Resolved boundary kinds of every side, and the launches that fill the primitive halo."""

    def __init__(self, solver, cfg, driving, inflow_prims: np.ndarray):
        self.solver, self.driving = solver, driving
        g = solver.grid
        self.sides = []
        par = getattr(solver, "par", None)
        #: MPI: sides of this block that face another block; their ghosts come from solver.halo, not from here
        self.internal = [SIDES[2 * ax + s] for ax in range(g.dim) for s in range(2) if par and par.internal(ax, s)]
        for ax in range(g.dim):
            for s in range(2):
                name = SIDES[2 * ax + s]
                if name not in self.internal:
                    self.sides.append((ax, s, name, cfg.kind(name), KIND_CODES[cfg.kind(name)]))
        real, dev = solver.real, solver.device
        self.inflow = wp.array(inflow_prims, dtype=real, device=dev)
        self.inflow_speed = real(cfg.inflow_speed)
        self.profile = PROFILE_CODES[cfg.inflow_profile]
        self.radius = real(cfg.inflow_radius if math.isfinite(cfg.inflow_radius) else 1e300 if real is wp.float64 else 1e30)
        self.wall_v = {}
        for ax, s, name, _kind, _code in self.sides:
            shape = self.transverse_shape(ax)
            self.wall_v[name] = wp.zeros(shape, dtype=real, device=dev)
        # radiation condition of the far field (kernels/fluid/boundary.py): origin, geometric factor
        # (spherical 1, cylindrical 1/2, plane 0) and per far-field side the memory V and its rate
        origin = cfg.far_field_origin
        self.geom = 0.0 if origin is None or g.dim == 1 else 0.5 if solver.cfg.geometry.value == "2d_planar" else 1.0
        o = [float(c) for c in (origin or ())] + [0.0] * 3
        self.origin = tuple(real(c) for c in o[:3])
        self.ff_memory, self.ff_rate = {}, {}
        for ax, s, name, kind, _code in self.sides:
            if kind == Boundary.FAR_FIELD and self.geom > 0:
                self.ff_memory[name] = wp.zeros(self.transverse_shape(ax), dtype=real, device=dev)
                self.ff_rate[name] = wp.zeros(self.transverse_shape(ax), dtype=real, device=dev)
        self._unused = wp.zeros((1, 1), dtype=real, device=dev)
        self.memory_time: float | None = None  # time of the accepted state the rates were taken from
        # far-field target pressure offsets p_target - p_inf(t) per face (Homann's outer flow); none: uniform p_inf
        self.p_offset = {}
        if cfg.far_field_pressure == FarFieldPressure.HOMANN:
            self.p_offset = self._homann_offsets(cfg, inflow_prims)
        self._nozzle_setup(cfg)
        # sliding no-slip walls: tangential wall velocity of each side (zero elsewhere; 0 = the plain mirror)
        zero = (real(0.0),) * 3
        self.slide = {name: zero for _a, _s, name, _k, _c in self.sides}
        for sw in cfg.sliding_walls:
            u = [float(v) for v in sw.velocity] + [0.0] * 3
            self.slide[sw.side] = tuple(real(v) for v in u[:3])
        self.quadratic_no_slip = bool(cfg.no_slip_second_order)
        if self.quadratic_no_slip:
            self.kj = jet_kernels_for(real)

    # ------------------------------------------------------------ nozzle / outer flow
    def _nozzle_setup(self, cfg) -> None:
        """Resolved nozzle parameters (kernels/fluid/jet.py): centre, theta, strain, disturbance modes."""
        sv, real = self.solver, self.solver.real
        nz = cfg.nozzle
        self.nozzle_sides = [name for _a, _s, name, kind, _c in self.sides if kind == Boundary.NOZZLE]
        if not self.nozzle_sides:
            return
        self.kj = jet_kernels_for(real)
        c = [float(x) for x in nz.center] + [0.0, 0.0]
        self.nozzle_center = (real(c[0]), real(c[1]))
        self.nozzle_theta = real(nz.theta if nz.theta > 0 else 1.0)
        R = cfg.inflow_radius
        U = abs(cfg.inflow_speed)
        omega = 2.0 * math.pi * nz.strouhal * U / (2.0 * R) if math.isfinite(R) and R > 0 else 0.0
        self.nozzle_long = (real(nz.longitudinal), real(omega))
        rng = np.random.default_rng(nz.seed)
        nmodes = nz.modes if (nz.azimuthal > 0 and sv.grid.dim == 3) else 0
        rows = [(m, rng.uniform(0, 2 * math.pi), omega * (1.0 + 0.25 * rng.uniform(-1, 1)), rng.uniform(0, 2 * math.pi))
                for m in range(1, nmodes + 1)]
        self.nozzle_modes = wp.array(np.array(rows or [(0.0, 0.0, 0.0, 0.0)], dtype=sv.np_real).reshape(-1, 4),
                                     dtype=real, device=sv.device)
        self.nozzle_nmodes = nmodes
        self.nozzle_az = real(nz.azimuthal)
        self.nozzle_strain = real(nz.strain)
        self.nozzle_ramp = float(nz.ramp)

    def _homann_offsets(self, cfg, inflow_prims: np.ndarray) -> dict:
        """Per far-field face: Homann's exact pressure minus p0 (gpucav.verification.homann), wall = wall side."""
        sv = self.solver
        g = sv.grid
        ws = wall_side(sv.cfg)
        wax, whi = divmod(SIDES.index(ws), 2)
        z_wall = g.faces[wax][-1 if whi else 0]
        n = sv.nmat
        m = cfg.inflow_state.material
        rho = float(inflow_prims[n + m])
        nu = float(sv.cfg.materials[m].viscosity) / rho
        a = float(cfg.nozzle.strain)
        out = {}
        for ax, s, name, kind, _code in self.sides:
            if kind != Boundary.FAR_FIELD:
                continue
            # face centres: the side's own coordinate fixed, the transverse ones at the interior centres
            coords = [g.centers(b) for b in range(g.dim)]
            coords[ax] = np.array([g.faces[ax][-1 if s else 0]])
            rr, zz = np.meshgrid(coords[0], coords[1], indexing="ij")
            dp = homann_pressure(rr, np.abs(zz - z_wall), a, nu, rho).reshape(-1)
            out[name] = wp.array(dp.reshape(self.transverse_shape(ax)).astype(sv.np_real), dtype=sv.real,
                                 device=sv.device)
        return out

    def set_wall_velocity(self, side: str, v, coords=None) -> None:
        """Moving-wall (piston) velocity of one wall side [m/s], positive towards the fluid (into the domain).

        ``v``: None or 0 (rigid wall), a scalar, or values at the side's interior cell centres in
        WallLoad order (2D: one value per centre along the wall; 3D: shape (n_a, n_b) over the two
        transverse axes in increasing axis order).  With ``coords`` (one array per transverse axis, the
        increasing points where ``v`` is given, e.g. the coating's surface particles), ``v`` is
        interpolated linearly to the cell centres (nearest edge value outside).  The ghost cells of that
        side then carry u_n = 2 v_wall - u_inner (kernels/fluid/boundary.py), so the face Riemann
        problem returns the wall velocity: the linearised (transpiration) form of a moving wall on the
        fixed face, valid while the wall moves much less than a cell.
        """
        ax, hi = divmod(SIDES.index(side), 2)
        arr = self.wall_v[side]
        if v is None:
            arr.zero_()
            return
        kind = next(k for a, s, name, k, _c in self.sides if name == side)
        g = self.solver.grid
        centres = [g.centers(a) for a in range(g.dim) if a != ax]
        vals = np.asarray(v, dtype=float)
        if coords is not None:
            vals = _interpolate_to(centres, [np.asarray(c, float) for c in coords], vals)
        elif vals.size == 1:
            vals = np.full([len(c) for c in centres], float(vals.reshape(-1)[0]))
        want = tuple(len(c) for c in centres)
        if vals.size != int(np.prod(want, dtype=int)) or (len(want) == 2 and vals.shape != want):
            raise ValueError(f"wall velocity on {side}: need {want} values (the wall cell centres), got {vals.shape}")
        if not np.all(np.isfinite(vals)):
            raise ValueError(f"wall velocity on {side}: non-finite values")
        if np.any(vals != 0.0) and kind not in (Boundary.WALL, Boundary.NO_SLIP_WALL):
            raise ValueError(f"wall velocity on {side}: the side is '{kind.value}', only a wall can move")
        # storage is (n_t1, n_t0): the later transverse axis first, hence the transpose in 3D;
        # towards the fluid is +axis on a low side and -axis on a high side
        grid_vals = vals.reshape(want).T if len(want) == 2 else vals.reshape(arr.shape)
        arr.assign(((-1.0 if hi else 1.0) * grid_vals).astype(self.solver.np_real))

    def time_dependent(self) -> str | None:
        """Why the ghost fills depend on the time (None: they do not): then a step needs its stage times on the
        host and the device clock (FluidSolver.advance_on_clock) is not used."""
        kind = getattr(self.driving, "kind", None)
        if kind is not None and kind.value != "constant" and any(k == Boundary.FAR_FIELD for *_x, k, _c in self.sides):
            return f"a far-field side with a '{kind.value}' driving pressure p_inf(t)"
        return None

    def transverse_shape(self, axis: int) -> tuple[int, int]:
        """(n_t1, n_t0) of a wall map normal to ``axis`` (interior cells of the other two axes)."""
        nk, nj, ni = self.solver.grid.interior_shape
        return {0: (nk, nj), 1: (nk, ni), 2: (nj, ni)}[axis]

    def fill(self, w, t: float, clock: bool = False, stage_c: float = 0.0, defer: bool = False):
        """Fill every ghost layer of the primitive array ``w`` for time t.

        ``defer`` (MPI, FluidSolver.halo_overlap): the physical sides are filled, the exchange with the
        neighbouring blocks is only started, and its gpucav.parallel.PendingHalo is returned (the caller's
        ``finish()`` completes it); otherwise, and on one rank, the fill is complete on return (None).

        ``clock`` (FluidSolver.step_on_clock): the stage time is the device clock's t + stage_c dt, and the
        radiation memory's step and rate storage follow it on the device (kernels/fluid/clock.py); every other
        side is time-independent then (time_dependent() is None).

        The far-field memory V (radiation condition) is advanced here, by forward Euler over the
        step from the latest time seen to t, with the rate taken from the state filled at that
        time: the solver fills t0 (accepted), the stage times, and t0 + dt (accepted) last, so V
        follows the accepted states once per step; fills at earlier times (RK3's middle stage) use
        V as it is.  Start a new trajectory (restart, hand-off) with reset_memory or load_memory."""
        sv = self.solver
        g, k = sv.grid, sv.k
        run = sv.launches.launch  # recorded launches, one per side and kernel (kernels/launch.py LaunchCache)
        pinf = sv.real(p_inf(self.driving, t))
        if self.ff_memory:
            last = self.memory_time
            dt_mem = 0.0 if last is None or t <= last else t - last
            store = last is None or t >= last
            for ax, s, name, _kind, _code in self.sides:
                if name in self.ff_memory:
                    off = self.p_offset.get(name)
                    run(("advance_far_field", name), k.advance_far_field, self.transverse_shape(ax),
                        device=sv.device,
                        inputs=[sv.mat, sv.nmat, g.dim, ax, s, g.halo, g.cells[ax], *g.halos, pinf,
                                sv.real(dt_mem), 1 if store else 0, sv.real(self.geom), *self.origin,
                                *sv.faces, *sv.centers, w, 0 if off is None else 1,
                                self._unused if off is None else off, sv.clock, 1 if clock else 0,
                                float(stage_c)],
                        outputs=[self.ff_memory[name], self.ff_rate[name]])
            if clock:  # the memory time lives in the clock (MEM_T) during a device-clock run
                run("clock_memory_time", k.clock_memory_time, 1, device=sv.device, inputs=[sv.clock, float(stage_c)])
            elif store:
                self.memory_time = t
        geom = sv.real(self.geom)
        for ax, s, name, _kind, code in self.sides:
            dims = list(g.interior_shape)
            dims[2 - ax] = g.halo
            if code == KIND_CODES[Boundary.NOZZLE]:
                kj = self.kj
                ramp = self.nozzle_ramp
                speed = self.inflow_speed if ramp <= 0 or t >= ramp else \
                    sv.real(float(self.inflow_speed) * math.sin(0.5 * math.pi * max(t, 0.0) / ramp) ** 2)
                run(("fill_nozzle_halo", name), kj.fill_nozzle_halo, tuple(dims), device=sv.device,
                    inputs=[sv.nmat, g.dim, ax, s, g.halo, g.cells[ax], *g.halos, self.inflow,
                            self.inflow_speed if clock else speed, self.profile, self.radius,
                            self.nozzle_theta, *self.nozzle_center, self.nozzle_strain, sv.real(t),
                            *self.nozzle_long, self.nozzle_az, self.nozzle_nmodes, self.nozzle_modes,
                            *sv.centers, sv.clock, 1 if clock else 0, float(stage_c), float(ramp)],
                    outputs=[w])
                continue
            off = self.p_offset.get(name)
            run(("fill_halo", name), k.fill_halo, tuple(dims), device=sv.device,
                inputs=[sv.mat, sv.nmat, g.dim, ax, s, code, g.halo, g.cells[ax], *g.halos, pinf,
                        self.inflow, self.inflow_speed, self.profile, self.radius,
                        *sv.centers, self.wall_v[name], *sv.faces, geom, *self.origin,
                        self.ff_memory.get(name, self._unused), 0 if off is None else 1,
                        self._unused if off is None else off, *self.slide[name]],
                outputs=[w])
        if self.quadratic_no_slip:
            for ax, s, name, kind, _code in self.sides:
                if kind == Boundary.NO_SLIP_WALL:
                    run(("no_slip_quadratic_ghost", name), self.kj.no_slip_quadratic_ghost,
                        self.transverse_shape(ax), device=sv.device,
                        inputs=[sv.nmat, g.dim, ax, s, g.halo, g.cells[ax], *g.halos], outputs=[w])
        if getattr(sv, "halo", None) is not None:  # MPI: the sides between blocks, after the physical ones
            if defer:
                return sv.halo.start(w)
            sv.halo.fill(w)
        return None

    def reset_memory(self) -> None:
        """Zero the far-field memory V (a new trajectory whose earlier history is unknown)."""
        for name in self.ff_memory:
            self.ff_memory[name].zero_()
            self.ff_rate[name].zero_()
        self.memory_time = None

    def memory_state(self) -> dict[str, np.ndarray]:
        """The far-field memory for a checkpoint (empty without a radiation condition)."""
        if not self.ff_memory:
            return {}
        d = {f"ff_memory_{n}": a.numpy().copy() for n, a in self.ff_memory.items()}
        d.update({f"ff_rate_{n}": a.numpy().copy() for n, a in self.ff_rate.items()})
        d["ff_time"] = np.array(np.nan if self.memory_time is None else self.memory_time)
        return d

    def load_memory(self, d: dict[str, np.ndarray]) -> None:
        """Restore memory_state(); a checkpoint without it (older, or plane far field) resets the memory."""
        if not self.ff_memory:
            return
        if "ff_time" not in d:
            self.reset_memory()
            return
        for n in self.ff_memory:
            self.ff_memory[n].assign(np.asarray(d[f"ff_memory_{n}"]))
            self.ff_rate[n].assign(np.asarray(d[f"ff_rate_{n}"]))
        tm = float(d["ff_time"])
        self.memory_time = None if math.isnan(tm) else tm


def _interpolate_to(centres: list[np.ndarray], coords: list[np.ndarray], vals: np.ndarray) -> np.ndarray:
    """Values given on the rectilinear points ``coords`` linearly interpolated to ``centres``."""
    if len(coords) != len(centres):
        raise ValueError(f"wall velocity: {len(coords)} coordinate arrays for a wall with {len(centres)} transverse axes")
    if not centres:
        return vals.reshape(-1)[:1]
    if len(centres) == 1:
        order = np.argsort(coords[0])
        return np.interp(centres[0], coords[0][order], vals.reshape(-1)[order])
    f = RegularGridInterpolator(tuple(coords), vals.reshape(len(coords[0]), len(coords[1])),
                                bounds_error=False, fill_value=None)
    a, b = np.meshgrid(np.clip(centres[0], coords[0][0], coords[0][-1]),
                       np.clip(centres[1], coords[1][0], coords[1][-1]), indexing="ij")
    return f(np.stack([a, b], axis=-1))
