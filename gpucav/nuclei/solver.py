"""NucleiSolver: device state of the tracked nuclei and their sample / step / deposit / source operations.

Works on arrays and option sections (no Case).  Per coupled step (gpucav.simulation):

    sample(view)  kernel-weighted p, u, grad p, vorticity, void fraction at every nucleus from the fluid at
                  t + dt; p_enc = that p minus the bubble's own deposited near field (self_correction)
    step(t, dt)   eq. 15 + eq. 16 per nucleus with adaptive Dormand-Prince sub-steps, p_enc linear between
                  the samples at t and t + dt (so dp_enc/dt, the Keller-Miksis term, is the secant slope)
    deposit()     void fraction, its rate and the drag/lift reaction on the grid (fixed-order gather)
    source(...)   the fluid's SourceHook: the deposited field as volumetric sources (kernels/nuclei/projection.py);
                  while the field is the last deposit's, it reads the field (and q, w) only in the deposit's
                  near cells, bitwise the full-grid kernel (tests/test_nuclei_sources_near.py)

Determinism: the deposit sorts the nuclei by home cell (Warp's radix sort, stable) and each cell sums its
neighbours' nuclei in (cell, sorted position) order; the only atomics are integer counters and float
maxima, which do not depend on the order.  So a run repeats bitwise on one device for any count that fits
(the sort keys are int32: up to 2^31 - 1 cells; capacity up to 10^9 slots).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import warp as wp

from ..kernels.nuclei import NFIELD, kernels_for
from ..kernels.nuclei.projection import SCAP, deposit_rows_alloc
from .options import NucleiConfig, StepLimit

SIDE_CODES = {"wall": 1, "no_slip_wall": 1, "nozzle": 1, "symmetry": 2}  # nozzle: the plate (and orifice) reflect
STATE_FIELDS = ("pos", "vel", "R", "Rd", "Rdd", "R0", "pg0", "share", "active", "ident", "onplane", "hlast",
                "p_old", "ext", "pself")


@dataclass
class GridInfo:
    """What the nuclei need of a uniform 3D fluid grid."""

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    cells: tuple[int, int, int]
    halos: tuple[int, int, int]
    sides: tuple[int, ...]  # code per side x_lo, x_hi, y_lo, y_hi, z_lo, z_hi: 0 open, 1 wall, 2 symmetry

    @property
    def dx(self) -> tuple[float, float, float]:
        return tuple((b - a) / n for a, b, n in zip(self.lo, self.hi, self.cells))

    @classmethod
    def from_grid(cls, grid, side_kinds: dict[str, str]) -> "GridInfo":
        lo = tuple(float(grid.faces[a][0]) for a in range(3))
        hi = tuple(float(grid.faces[a][-1]) for a in range(3))
        names = ("x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi")
        return cls(lo, hi, tuple(grid.cells), tuple(grid.halos), tuple(SIDE_CODES.get(side_kinds[s], 0) for s in names))


@dataclass(frozen=True)
class LiquidProps:
    rho: float
    c: float
    mu: float
    sigma: float
    pv: float


class NucleiSolver:
    """Nuclei state (float64 device arrays of ``capacity`` slots) and the kernels that advance it."""

    def __init__(self, cfg: NucleiConfig, liquid: LiquidProps, grid: GridInfo, *, capacity: int,
                 real=wp.float64, device: str = "cpu"):
        self.cfg, self.liquid, self.grid, self.device = cfg, liquid, grid, device
        self.capacity = max(int(capacity), 1)
        if not 1 <= int(cfg.max_stencil) <= SCAP:
            raise ValueError(f"nuclei.max_stencil = {cfg.max_stencil}: the kernels take 1 .. {SCAP}")
        self.k = kernels_for(real)
        n, dev = self.capacity, device
        f64, v3 = wp.float64, wp.vec3d
        z = lambda dt=f64, shape=n: wp.zeros(shape, dtype=dt, device=dev)  # noqa: E731
        self.pos, self.vel = z(v3), z(v3)
        self.R, self.Rd, self.Rdd, self.R0, self.pg0, self.share = z(), z(), z(), z(), z(), z()
        self.active, self.ident, self.onplane = z(wp.int32), z(wp.int32), z(wp.int32)
        self.hlast, self.p_old, self.p_new, self.pself = z(), z(), z(), z()
        self.ext = wp.array(np.tile([0, 0, 0, 0, 0, 0, 1e30], (n, 1)).astype(np.float64), dtype=f64, device=dev)
        self.u_s, self.gp_s, self.om_s, self.a_s = z(v3), z(v3), z(v3), z()
        self.sigma, self.home, self.znorm = z(), z(wp.vec3i), z(v3)
        self.vol, self.vrate, self.force, self.vacc = z(), z(), z(v3), z()
        self.keys, self.order = z(wp.int32, 2 * n), z(wp.int32, 2 * n)
        nx, ny, nz = grid.cells
        self.cell_count = nx * ny * nz
        self.start, self.end = z(wp.int32, self.cell_count + 1), z(wp.int32, self.cell_count + 1)
        self.field = wp.zeros((NFIELD, nz, ny, nx), dtype=f64, device=dev)
        self.maxima = z(wp.int32, 1)
        self._near = self._lb = None  # deposit's grid masks (cells near a nucleus) and row bounds (first call)
        # the field is the last deposit's (NucleiSolver.deposit), so outside _near[0] it is +0 in every row: source
        # then reads the field (and q, w) only near the nuclei (add_mixture_sources_near; bitwise the full kernel).  False until a deposit, after a field is loaded
        # (assign_field), and in the subclasses whose deposit makes no mask (r-z, MPI blocks)
        self._field_clean = False
        self.near_kernels = True  # False: always the full-grid source kernel (A/B tests and timings)
        self.gather_rows, self._gather_width = None, 0  # the deposit's per-nucleus rows in gather order
        self._diffs = None  # the sample's per-cell differences (cell_differences)
        self.rate = z(f64, 1)
        self.omega = z(f64, 1)  # largest coupled oscillation frequency omega_c after the last step [1/s]
        self.grid_rates = z(f64, 3)  # step_limit 'grid': max |alpha'|, max |alpha''|, max 4 pi rho_R / (1 - alpha)
        self.limits = (math.inf, math.inf)  # the last max_dt's two limits (void or volume change, coupling) [s]
        self.counters = z(wp.int32, 3)  # sub-step cap hits, removals, broken radii (non-finite or <= 0)
        self.broken = 0  # broken radii in the last step (take_counters)
        self.substeps = z(wp.int32)
        self.used = 0  # slots filled so far (slots are never reused: ids stay in order)
        self.t_next = 0.0  # end of the last step [s]
        self.t_field = 0.0  # time the deposited field belongs to (the last deposit) [s]
        self.sampled = False  # p_old holds a sample
        self.cap_hit_bubbles = 0  # total over the run of (bubble, flow step) pairs that hit max_substeps
        L = self.k.Liquid()
        L.rho, L.c, L.mu, L.sigma, L.pv = liquid.rho, liquid.c, liquid.mu, liquid.sigma, liquid.pv
        L.k, L.lift, L.g, L.move = cfg.polytropic_k, cfg.lift_coefficient, wp.vec3d(*cfg.gravity), int(cfg.move)
        L.mix = int(cfg.sound_speed.value == "mixture")
        self.L = L
        g = grid
        self._lo, self._dx = wp.vec3d(*g.lo), wp.vec3d(*g.dx)
        self._hi, self._n, self._h = wp.vec3d(*g.hi), wp.vec3i(*g.cells), wp.vec3i(*g.halos)
        packed = sum(code << (2 * i) for i, code in enumerate(g.sides))
        self._sides = wp.vec2i(packed, 0)

    # -------------------------------------------------------------- seeding
    def add(self, pos: np.ndarray, R0: np.ndarray, vel: np.ndarray, p_eq: np.ndarray) -> None:
        """Put nuclei in the next free slots, at rest radially, in equilibrium with p_eq at R0:
        p_gas0 = p_eq + 2 sigma / R0 - p_v.  A nucleus whose centre lies on a symmetry plane is shared with
        its image(s): it deposits share = 2^-(planes) of its volume (the images fill the rest by folding)."""
        m = len(R0)
        if m == 0:
            return
        if self.used + m > self.capacity:
            raise ValueError(f"nuclei: capacity {self.capacity} exceeded ({self.used} + {m}); raise nuclei.capacity")
        sl = slice(self.used, self.used + m)
        pos = np.asarray(pos, dtype=np.float64).reshape(m, 3)
        R0 = np.asarray(R0, dtype=np.float64)
        onplane = np.zeros(m, dtype=np.int32)
        tol = 1e-9 * min(self.grid.dx)
        for i, code in enumerate(self.grid.sides):
            a, sd = divmod(i, 2)
            face = (self.grid.lo, self.grid.hi)[sd][a]
            if code == 2:
                onplane |= (np.abs(pos[:, a] - face) <= tol).astype(np.int32) << i
        share = 0.5 ** np.array([bin(int(x)).count("1") for x in onplane], dtype=np.float64)
        lq = self.liquid
        pg0 = np.asarray(p_eq, dtype=np.float64) + 2.0 * lq.sigma / R0 - lq.pv
        h = self.host_state()
        h["pos"][sl], h["vel"][sl], h["R"][sl], h["Rd"][sl], h["Rdd"][sl] = pos, vel, R0, 0.0, 0.0
        h["R0"][sl], h["pg0"][sl], h["share"][sl], h["active"][sl] = R0, pg0, share, 1
        h["ident"][sl], h["onplane"][sl], h["hlast"][sl] = np.arange(self.used, self.used + m), onplane, 0.0
        # a nucleus added between a sample and its step (inflow injection) has no sample yet: until the next one it
        # sees its equilibrium pressure and moves with the liquid (no slip), instead of p_enc = 0 and u = 0
        p_eq, vel = np.broadcast_to(np.asarray(p_eq, dtype=np.float64), (m,)), np.asarray(vel).reshape(m, 3)
        h["p_old"][sl] = p_eq
        if "p_new" in h:  # a host stand-in that carries the sampled arrays too (the MPI injection)
            h["p_new"][sl], h["u_s"][sl] = p_eq, vel
        else:
            self._presample(sl, p_eq, vel)
        self.used += m
        self.load_host_state(h)

    def _presample(self, sl: slice, p_eq: np.ndarray, vel: np.ndarray) -> None:
        for name, val in (("p_new", p_eq), ("u_s", vel)):
            arr = getattr(self, name)
            a = arr.numpy().copy()
            a[sl] = val
            arr.assign(a)

    def host_state(self) -> dict[str, np.ndarray]:
        return {name: getattr(self, name).numpy().copy() for name in STATE_FIELDS}

    def load_host_state(self, h: dict[str, np.ndarray]) -> None:
        for name in STATE_FIELDS:
            arr = getattr(self, name)
            arr.assign(np.ascontiguousarray(h[name], dtype=arr.numpy().dtype))

    # ------------------------------------------------------------ operations
    def prepare(self) -> None:
        """Kernel widths, home cells, normalisers, sort keys; maxima / rate reductions."""
        c, k = self.cfg, self.k
        self.maxima.zero_()
        self.rate.zero_()
        wp.launch(k.prepare_nuclei, dim=self.capacity, device=self.device,
                  inputs=[self.pos, self.R, self.Rd, self.active, self._lo, self._dx, self._n,
                          float(c.kernel_width), int(c.max_stencil)],
                  outputs=[self.sigma, self.home, self.znorm, self.keys, self.order, self.maxima, self.rate])

    def sample(self, w, nmat: int, dt: float = 0.0) -> None:
        """Sample the fluid primitives ``w`` (padded, gpucav.kernels.fluid layout) at every nucleus; ``dt`` is the
        flow step that led to them (the self-correction relaxes over it)."""
        self.prepare()
        k, c = self.k, self.cfg
        # threads in home-cell order (each nucleus samples the same; on a GPU a warp's reads of the fluid then
        # fall on neighbouring cells instead of 32 random ones)
        wp.utils.radix_sort_pairs(self.keys, self.order, self.capacity)
        dd = self.cell_differences(w, nmat)
        wp.launch(k.sample_fluid_sorted, dim=self.capacity, device=self.device,
                  inputs=[self.order, w, self.field, dd, self.pos, self.active, self.sigma, self.home, self.znorm,
                          2 * nmat + 3, 2 * nmat, self._lo, self._dx, self._n, self._h, int(c.max_stencil)],
                  outputs=[self.p_new, self.u_s, self.gp_s, self.om_s, self.a_s])
        self._correct_sample(dt)

    def cell_differences(self, w, nmat: int):
        """The sample's per-cell differences of p and vorticity (projection.sample_differences) of the fluid
        primitives ``w``, on every interior cell: 6 float64 rows shaped like w (256^3: 0.84 GB), made once."""
        shape = (6,) + tuple(w.shape[1:])
        if self._diffs is None or tuple(self._diffs.shape) != shape:
            self._diffs = wp.zeros(shape, dtype=wp.float64, device=self.device)
        nx, ny, nz = self.grid.cells
        wp.launch(self.k.sample_differences, dim=(nz, ny, nx), device=self.device,
                  inputs=[w, 2 * nmat + 3, 2 * nmat, self._h, self._dx], outputs=[self._diffs])
        return self._diffs

    def _correct_sample(self, dt: float) -> None:
        """After a sample: the self-influence correction of p_enc (relaxing over the flow step dt), and on the
        first sample p_old = p_new."""
        c = self.cfg
        wp.launch(self.k.correct_pressure, dim=self.capacity, device=self.device,
                  inputs=[self.p_new, self.R, self.Rd, self.Rdd, self.sigma, self.active, float(self.liquid.rho),
                          float(self.liquid.c), float(dt), float(c.correction_lag), int(c.self_correction and c.two_way),
                          int(c.self_correction_width_rate), float(np.prod(self.grid.dx) ** (1.0 / 3.0))],
                  outputs=[self.pself])
        if not self.sampled:
            wp.copy(self.p_old, self.p_new)
            self.sampled = True

    def step(self, t: float, dt: float) -> None:
        """Advance every active nucleus from t to t + dt (sample first)."""
        k, c = self.k, self.cfg
        self.omega.zero_()
        wp.launch(k.step_nuclei, dim=self.capacity, device=self.device,
                  inputs=[self.pos, self.vel, self.R, self.Rd, self.Rdd, self.R0, self.pg0, self.active, self.hlast,
                          self.p_old, self.p_new, self.u_s, self.gp_s, self.om_s, self.a_s, self.sigma, self.L, float(t),
                          float(dt), float(c.rtol), float(c.atol_radius), float(c.atol_velocity), int(c.max_substeps)],
                  outputs=[self.ext, self.counters, self.substeps, self.omega])
        wp.launch(k.confine_nuclei, dim=self.capacity, device=self.device,
                  inputs=[self.pos, self.vel, self.R, self.active, self._lo, self._hi, self._sides, self.onplane],
                  outputs=[self.counters])
        wp.copy(self.p_old, self.p_new)
        self.t_next = t + dt

    def deposit(self) -> None:
        """field <- void fraction, its rate and its slope and the force density on the liquid (fixed-order gather),
        at the end of the last step."""
        k = self.k
        self.prepare()
        wp.launch(k.bubble_sources, dim=self.capacity, device=self.device,
                  inputs=[self.R, self.Rd, self.vel, self.share, self.active, self.u_s, self.om_s, self.L],
                  outputs=[self.vol, self.vrate, self.force])
        wp.launch(k.volume_acceleration, dim=self.capacity, device=self.device,
                  inputs=[self.R, self.Rd, self.Rdd, self.share, self.active], outputs=[self.vacc])
        self.t_field = self.t_next
        wp.utils.radix_sort_pairs(self.keys, self.order, self.capacity)
        self.start.zero_()
        self.end.zero_()
        wp.launch(k.cell_ranges, dim=self.capacity, device=self.device,
                  inputs=[self.keys, self.capacity], outputs=[self.start, self.end])
        reach = int(self.maxima.numpy()[0])
        nx, ny, nz = self.grid.cells
        # lb[c] = nuclei homed in cells below c (exclusive scan of the counts): a row of cells' nuclei at once;
        # which cells have a nucleus homed within +-reach (x from lb, then two 1D dilations): the gather runs
        # there only, the other cells get its zeros.  Bitwise deposit_gather's field, without its
        # (2 reach + 1)^3 cell lookups per cell (an empty cell's were the fixed, grid-sized cost of the deposit)
        if self._near is None:
            self._near = [wp.empty((nz, ny, nx), dtype=wp.uint8, device=self.device) for _ in range(2)]
            self._lb = [wp.empty(self.cell_count + 1, dtype=wp.int32, device=self.device) for _ in range(2)]
        (na, nb), (cnt, lb) = self._near, self._lb
        dim = (nz, ny, nx)
        wp.launch(k.cell_counts, dim=self.cell_count + 1, device=self.device, inputs=[self.start, self.end],
                  outputs=[cnt])
        wp.utils.array_scan(cnt, lb, inclusive=False)
        wp.launch(k.near_mark_x, dim=dim, device=self.device, inputs=[lb, self._n, reach], outputs=[na])
        wp.launch(k.near_dilate, dim=dim, device=self.device, inputs=[na, self._n, reach, 1], outputs=[nb])
        wp.launch(k.near_dilate, dim=dim, device=self.device, inputs=[nb, self._n, reach, 2], outputs=[na])
        rows = self.fill_gather_rows(reach)
        wp.launch(k.deposit_gather_near, dim=dim, device=self.device,
                  inputs=[na, lb, rows, self._dx, self._n, reach], outputs=[self.field])
        self._field_clean = True  # na is this field's mask: +0 in every row outside it

    def assign_field(self, fld) -> None:
        """field <- fld (a checkpoint's): no deposit's mask goes with it, so the full-grid kernels run until the
        next deposit."""
        self.field.assign(fld)
        self._field_clean = False

    def _near_mask(self):
        """The last deposit's mask of cells near a nucleus, outside which the field is +0 in every row, or None when
        the field is not that deposit's (or near_kernels is off)."""
        return self._near[0] if self.near_kernels and self._field_clean else None

    def fill_gather_rows(self, reach: int):
        """The gather's per-nucleus rows (projection.DepositRows) in sorted order (after the deposit's sort):
        kernel tables of 2 reach + 1 columns per axis, the array grown when the reach grows
        (capacity x (88 + 24 (2 reach + 1)) bytes: reach 3, 256 B a nucleus)."""
        width = 2 * reach + 1
        if self.gather_rows is None or width > self._gather_width:
            self.gather_rows, self._gather_width = deposit_rows_alloc(self.capacity, width, self.device), width
        wp.launch(self.k.deposit_rows, dim=self.capacity, device=self.device,
                  inputs=[self.order, self.active, self.pos, self.sigma, self.home, self.znorm, self.vol, self.vrate,
                          self.vacc, self.force, self._lo, self._dx, int(self.cfg.max_stencil), self.gather_rows])
        return self.gather_rows

    def source(self, view, q, w, t: float, rhs) -> None:
        """gpucav.contracts.SourceHook: the deposited field as sources of the fluid's stage."""
        nx, ny, nz = self.grid.cells
        tau = max(float(t) - self.t_field, 0.0)  # the stage's time since the deposit (extrapolates the rate)
        args = [q, w, self.field, view.nmat, self._h, float(self.cfg.alpha_max), tau]
        near = self._near_mask()
        if near is None:
            wp.launch(self.k.add_mixture_sources, dim=(nz, ny, nx), device=self.device, inputs=args, outputs=[rhs])
        else:  # the same rhs bit for bit, without reading q, w and the field where it is +0 (the kernel's docstring)
            wp.launch(self.k.add_mixture_sources_near, dim=(nz, ny, nx), device=self.device, inputs=[near] + args,
                      outputs=[rhs])

    def max_dt(self) -> float:
        """The flow step the two-way coupling allows (``limits`` keeps its two parts).  The bubbles respond to the
        pressure of the step they are in, the fluid to their volume rate of the step before (held, or in 3D
        extrapolated with its slope), a lag that drives the in-phase bubble-liquid oscillation unstable when the
        flow step does not resolve it (observed at omega_c dt ~ 0.86, alpha = 1e-3, cases/nuclei_sound_speed.py).

        step_limit 'grid' (default).  Linearised, bubble b obeys V_b'' = -omega_b^2 V_b - (4 pi R_b / rho) p and
        the liquid p' = rho c^2 alpha' / (1 - alpha), alpha = sum_b V_b W_b: the explicit (lagged) part is the
        liquid feedback, a matrix whose eigenvalues are bounded (Gershgorin, by columns) by
        omega_g^2 = 4 pi c^2 max_x rho_R(x) / (1 - alpha), rho_R = sum_b R_b W_b the deposited radius density.  For
        a uniform monodisperse cloud it is the issue-11 term 3 alpha c^2 / R^2; a bubble's own gas stiffness
        omega_b (k p_g / rho R^2) is not in it, since the per-bubble adaptive sub-steps integrate it with the
        pressure given (with omega_b dt >> 1 the lagged step is quasi-static and, for a given omega_g dt, more stable:
        tools/nuclei_coupling_stability.py), and a collapsing bubble (R -> 0) adds R_b -> 0 to rho_R.  dt <= coupling_cfl / omega_g.
        Second, the void change per step, max_x (|alpha'| dt + |alpha''| dt^2 / 2) <= max_void_change: the rate
        held or extrapolated over the step makes the liquid's volume change err by up to that change (rho c^2
        times it in pressure), and keeps the source factor theta dt of the explicit stages small.  A sub-grid
        bubble's collapse changes alpha on the grid by ~(R / sigma)^3 and does not stop the flow.

        step_limit 'bubble' (issue 11): dt <= max_volume_change R / (3 |R'|) (from the last prepare) and
        dt <= coupling_cfl / omega_c, omega_c^2 = 3 (k p_g + alpha rho c^2) / (rho R^2) (from the last step),
        maxima over every bubble."""
        c = self.cfg
        if c.step_limit == StepLimit.BUBBLE:
            r = self._global_max(float(self.rate.numpy()[0]))
            om = self._global_max(float(self.omega.numpy()[0]))
            dv = c.max_volume_change / (3.0 * r) if r > 0 else math.inf
        else:
            self.grid_rates.zero_()
            f = self.field
            # (the full grid: a near-cell, block-reduced variant gave the same bits but no gain, 0.53 -> 0.55 ms on
            # an H200 at 1e6 nuclei and 256^3, 3830efd, slower on the CPU; removed)
            wp.launch(self.k.field_step_rates, dim=tuple(f.shape[1:]), device=self.device,
                      inputs=[f, float(c.alpha_max)], outputs=[self.grid_rates])
            a1, a2, kr = (self._global_max(float(v)) for v in self.grid_rates.numpy())
            om = self.liquid.c * math.sqrt(kr)
            # |alpha'| dt + |alpha''| dt^2 / 2 = C, the positive root (written without cancellation)
            C = c.max_void_change
            q = a1 + math.sqrt(a1 * a1 + 2.0 * a2 * C)
            dv = 2.0 * C / q if q > 0 else math.inf
        dc = c.coupling_cfl / om if om > 0 else math.inf
        self.limits = (dv, dc)
        return min(dv, dc)

    def _global_max(self, x: float) -> float:
        """x, or its maximum over the ranks where the solver holds one block of an MPI decomposition (``dec``, as
        gpucav/nuclei/distributed.py's solver does): every rank must take the same step."""
        dec = getattr(self, "dec", None)
        return float(dec.allreduce(x, "max")) if dec is not None else x

    def take_counters(self) -> tuple[int, int]:
        """(sub-step cap hits, removals) since the last call."""
        cnt = self.counters.numpy().copy()
        self.counters.zero_()
        self.broken = int(cnt[2])
        return int(cnt[0]), int(cnt[1])


__all__ = ["NucleiSolver", "GridInfo", "LiquidProps"]
