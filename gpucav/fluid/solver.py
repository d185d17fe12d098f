"""FluidSolver: SSP-RK time stepping of the six-equation pressure-relaxation model on a Grid.

One SSP-RK stage, split path (the default): ghost cells of the primitives -> one face-flux
launch per axis (each face evaluated once, stored) -> optional extra right-hand side (viscous
stresses, the external-source hook) -> one update launch that sums the divergence with the
non-conservative and axisymmetric terms, forms the stage, relaxes every cell to one pressure
(kernels/fluid/relax.py) and writes the new state and its primitives.  Fused path (set_path('fused'), no
viscosity or source): primitives -> ghost cells -> one launch doing all of it with each
face evaluated by both neighbours.  All choices (Riemann solver, limiter, scheme) are resolved to
integers once, here; the hot kernels are compiled per (material count, dimension).

Every stage writes into state_out (in place from the second stage on: a stage kernel reads only its own
cell of the previous stage, the stencil comes from the primitives), so no stage arrays are kept.  Split
variants (``set_path``, all bitwise equal): 'split' (one face-flux array per axis), 'split_lean' (one array
shared by the axes plus a summed right-hand side), 'split_x' (x-face fluxes only, the other axes evaluated in
the update) and 'pencil' (split_x with the last axis swept in segments, its faces evaluated once);
gpucav/fluid/memory.py lists the arrays of each.

MPI (fluid.halo_overlap, the default on several ranks): on the split paths each stage's halo exchange is posted
nonblocking after the physical ghosts are filled, the face fluxes whose stencils read no ghost of an internal
block side (every face of an axis without one, all but h faces next to each internal side otherwise; on split_x,
pencil and split_lean the x faces only) are launched, then the exchange is finished and the rim faces follow;
the stage's other work (viscous stresses, sources, the update) comes after.  On CUDA the launches are
asynchronous, so the host's wait for the messages overlaps the interior faces; the numbers are the blocking
exchange's, bit for bit.

Device clock (kernels/fluid/clock.py): ``advance_on_clock`` runs K steps with eq. 22 dt, its clip to the
stop times and t on the device, one host read per K steps (one CUDA graph on CUDA); the host arithmetic is
repeated there, so the dt sequence and states are the host loop's bit for bit.
"""
from __future__ import annotations

import logging

import numpy as np
import warp as wp

from ..contracts import SourceHook
from ..grid import Grid
from .. import parallel
from ..parallel import Decomposition, HaloExchange
from ..kernels.fluid import kernels_for, stage_kernels_for, viscous_kernels_for
from ..kernels.fluid.clock import BAD, BAD_DT, CFL, CLOCK_SIZE, DT, DT_MAX, MEM_T, STEPS, T, T_END, T_EVENT, TOL, VISC
from ..kernels.launch import LaunchCache, reduce_launch
from ..materials import MieGruneisen, material_table
from .boundaries import Boundaries
from .initial import initial_conserved, inflow_primitives
from .options import SIDES, Boundary, FluidConfig, Geometry, Limiter, Riemann, TimeScheme
from .state import FluidState

log = logging.getLogger(__name__)

LIMITER_CODES = {Limiter.FIRST_ORDER: 0, Limiter.MINMOD: 1, Limiter.VAN_LEER: 2, Limiter.MC: 3}
RIEMANN_CODES = {Riemann.HLLC: 0, Riemann.HLL: 1, Riemann.RUSANOV: 2}
# SSP-RK (Gottlieb & Shu 1998) as stages q_s = a q0 + b (q_{s-1} + dt L(q_{s-1})), with the stage time offsets
#: stage paths (FluidSolver.set_path; gpucav bench fluid times each)
PATHS = ("fused", "split", "split_lean", "split_x", "pencil")
RK_TABLES = {TimeScheme.SSP_RK2: ((0.0, 1.0, 0.0), (0.5, 0.5, 1.0)),
             TimeScheme.SSP_RK3: ((0.0, 1.0, 0.0), (0.75, 0.25, 1.0), (1.0 / 3.0, 2.0 / 3.0, 0.5))}


class FluidSolver:
    """Advances FluidState objects; owns the work arrays (primitives, fluxes, RHS, stages).

    Satisfies gpucav.contracts.FluidView (grid, device, real, nmat, dim, nvar, nprim, w, mat, source):
    the read view that coupled modules (nuclei, particles) use; ``source`` is their
    gpucav.contracts.SourceHook.
    """

    def __init__(self, cfg: FluidConfig, *, grid: Grid | None = None, materials: list[MieGruneisen] | None = None,
                 precision: str = "float64", driving=None, device: str = "cpu", decomposition=None):
        self.cfg = cfg
        self.device = device
        #: the recorded launches of the hot call sites (kernels/launch.py; GPUCAV_RECORDED_LAUNCHES=0: plain wp.launch)
        self.launches = LaunchCache()
        self.real = wp.float64 if precision == "float64" else wp.float32
        self.np_real = np.float64 if precision == "float64" else np.float32
        #: MPI: gpucav.parallel.Decomposition of the global grid (None: one rank); self.grid is then this
        #: rank's block (gpucav.parallel.BlockGrid) and global_grid the whole grid
        #: (built here when the process is one of several MPI ranks and none is given)
        if decomposition is None and parallel.size() > 1:
            whole = grid or Grid.from_axes(cfg.axes, cfg.geometry.value, device=device)
            decomposition = Decomposition.create(whole, tuple(cfg.boundaries.kind(SIDES[2 * a]) == Boundary.PERIODIC
                                                             for a in range(whole.dim)))
        self.par = decomposition if decomposition is not None and decomposition.active else None
        self.global_grid = self.par.grid if self.par else (grid or Grid.from_axes(cfg.axes, cfg.geometry.value,
                                                                                   device=device))
        self.grid = self.par.block_grid() if self.par else self.global_grid
        self.block_grid = self.grid  # the grid of this rank's arrays (self.grid may be shown the whole grid)
        g = self.grid
        self.mats = materials or [m.resolve() for m in cfg.materials]
        self.nmat = len(self.mats)
        self.dim = g.dim
        self.nvar = 3 * self.nmat + g.dim + 1
        self.nprim = 2 * self.nmat + g.dim + 1
        self.k = kernels_for(self.real)
        if self.nmat > self.k.MAX_MATERIALS:
            raise ValueError(f"fluid.materials: at most {self.k.MAX_MATERIALS} materials, got {self.nmat}")
        self.ks = stage_kernels_for(self.real, self.nmat, self.dim, cfg.relaxation_energy)
        dev, real = device, self.real
        self.mat = wp.array(material_table(self.mats), dtype=real, device=dev)
        self.faces = tuple(wp.array(g.padded_faces[a], dtype=real, device=dev) for a in range(3))
        periodic = [cfg.boundaries.kind(SIDES[2 * a]) == Boundary.PERIODIC for a in range(g.dim)] + [False] * 3
        # MUSCL slope weights from the cell-centre distances of each axis (gpucav.grid.Grid.slope_weights)
        self.slope_weights = tuple(wp.array(g.slope_weights(a, periodic[a]), dtype=real, device=dev)
                                   for a in range(3))
        self.centers = tuple(wp.array(0.5 * (g.padded_faces[a][1:] + g.padded_faces[a][:-1]), dtype=real, device=dev)
                             for a in range(3))
        shp = g.array_shape
        self.w = wp.zeros((self.nprim,) + shp, dtype=real, device=dev)
        self._rhs = None  # extra right-hand side (viscosity, sources), allocated on first use
        self._rhs_low_dirty = False  # rows < 3N of self._rhs may be non-zero (a source wrote them)
        self.extra_from = 0  # first row of self._rhs that the last _extra_rhs filled (update_stage's extra_from)
        self._visc_grad = None  # viscous: per-cell tangential velocity gradients, allocated on first use
        self._fluxes = None  # face fluxes per axis for the split path, allocated on first use
        self._acc = None  # lean split path: the summed divergence of all axes but the last, allocated on first use
        # (no stage arrays: every SSP-RK stage is written into state_out, in place from the second stage on; the
        # stage kernels read only their own cell of the previous stage, the stencil comes from self.w)
        self.counters = wp.zeros(len(self.k.COUNTERS), dtype=wp.int32, device=dev)
        self._rate = wp.zeros(1, dtype=real, device=dev)
        self._nu_rate = wp.zeros(1, dtype=real, device=dev)
        #: the device clock (kernels/fluid/clock.py): t, dt, stop times, CFL, steps taken, blow-up flag (float64)
        self.clock = wp.zeros(CLOCK_SIZE, dtype=wp.float64, device=dev)
        self.dt_history = wp.zeros(16, dtype=wp.float64, device=dev)  # the dt of every step of one device-clock run
        self.last_dts: list[float] = []  # the dt of each step of the latest advance_on_clock
        self._graphs: dict = {}  # CUDA graphs of K device-clock steps, by (input array, spare array, K)
        self._graph_refused = False  # a capture failed once: device-clock runs launch step by step
        self._bad = wp.zeros(3, dtype=wp.int32, device=dev)
        self.limiter = LIMITER_CODES[cfg.limiter]
        self.riemann = RIEMANN_CODES[cfg.riemann]
        self.low_mach = 1 if cfg.low_mach else 0
        self.thinc_beta = cfg.thinc_beta if cfg.thinc else 0.0
        # the Newton tolerance cannot be below what the float type resolves
        self.relax_tolerance = max(cfg.relax_tolerance, 50.0 * float(np.finfo(self.np_real).eps))
        self.axisymmetric = 1 if cfg.geometry == Geometry.AXISYMMETRIC else 0
        self.rk = RK_TABLES[cfg.time_scheme]
        # MPI: the ghosts at the sides between blocks come from the neighbours after the physical sides are filled
        self.halo = HaloExchange(self.par, g, self.nprim, real, dev) if self.par else None
        #: MPI, split paths: each stage's exchange is started without waiting (HaloExchange.start) and the face
        #: fluxes whose stencils read no ghost of an internal side are computed before it is finished
        #: (_fluxes_around_exchange); False: the blocking exchange, then every face.  The same numbers either way
        self.halo_overlap = bool(cfg.halo_overlap) and self.halo is not None
        self.boundaries = Boundaries(self, cfg.boundaries, driving, inflow_primitives(cfg, self.mats))
        self.viscous = bool(cfg.viscous)
        self.kv = viscous_kernels_for(self.real, self.nmat, self.dim) if self.viscous else None
        # viscous: block sides whose ghost cells copy real cells, where the face stress averages both cells'
        # tangential gradients as in the interior (bit 2 axis + side): another MPI block (open_sides: from the
        # halo values) or this block's own periodic image (wrap_sides: its stored gradient); physical sides
        # take the interior cell's only
        self.open_sides = self.wrap_sides = 0
        for a in range(g.dim):
            for side in (0, 1):
                if self.par is not None and self.par.internal(a, side):
                    self.open_sides |= 1 << (2 * a + side)
                elif periodic[a]:
                    self.wrap_sides |= 1 << (2 * a + side)
        self.visc = wp.array(np.array([m.viscosity for m in cfg.materials], dtype=self.np_real), dtype=real, device=dev)
        # optional external sources (nuclei hook), a gpucav.contracts.SourceHook: source(solver, q, w, t, rhs)
        # adds into rhs once per RK stage (split path; setting it turns the fused path off)
        self.source: SourceHook | None = None
        # one fused launch per stage (fluxes + combination + relaxation) unless viscosity or a source needs
        # the extra RHS (bitwise the same result as split on the CPU).  Default: split everywhere.  On CUDA the
        # fused kernel's per-cell recomputation of the face fluxes made a 256^3 two-material step ~2x slower
        # (gpucav bench fluid on an H200 and an H100, 2026-12-14); on this project's CPU (Warp's CPU backend,
        # 2026-12-17, float64) split took 36 / 186 ms a step against fused 103 / 272 ms on r-z 128^2 / 3D 32^3,
        # and the same within 3 % on 24^2 / 200 cells.
        self.use_fused = False
        #: which split path (bench fluid times them): 'split' (one face-flux array per axis), 'split_lean' (one
        #: face-flux array shared by the axes plus the summed right-hand side: NV + 1 + NV values per cell instead
        #: of D (NV + 1)) or 'split_x' (stored x-face fluxes only, the other axes evaluated in the update by both
        #: neighbours: NV + 1 values) or 'pencil' (split_x with the last axis swept by one thread per segment of
        #: pencil_segment cells: its faces evaluated once); all four give the same result bit for bit
        self.split_variant = "split"
        self.pencil_segment = 16
        # a split grid that would not fit the card's free memory takes the pencil path (fewest bytes of the
        # stored-flux paths, same result); free memory is read before the two states are allocated
        dv = wp.get_device(dev)
        if dv.is_cuda and dv.free_memory:
            itemsize = np.dtype(self.np_real).itemsize
            need = self.values_per_cell("split") * itemsize * int(np.prod(shp))
            if need > 0.9 * (dv.free_memory + self.w.capacity):
                self.split_variant = "pencil"
                log.info("fluid: the split path needs %.1f GB of %.1f GB free: pencil path (%d values per cell)",
                         need / 1e9, dv.free_memory / 1e9, self.values_per_cell("pencil"))

    @property
    def fused(self) -> bool:
        return self.use_fused and not self.viscous and self.source is None

    @property
    def rhs(self):
        if self._rhs is None:
            self._rhs = wp.zeros((self.nvar,) + self.grid.array_shape, dtype=self.real, device=self.device)
        return self._rhs

    @property
    def visc_grad(self):
        """Viscous scratch (kernels/fluid/viscous.py viscous_cell_gradients): du_c/dx_b (c, b < D) of every
        interior cell, D^2 values per padded cell (the ghost layers unused)."""
        if self._visc_grad is None:
            self._visc_grad = wp.zeros((self.kv.GRADIENT_VALUES,) + self.grid.array_shape, dtype=self.real,
                                       device=self.device)
        return self._visc_grad

    def _visc_flat(self):
        """The viscous kernels' arguments after the faces and halos (kernels/fluid/viscous.py reads flat arrays
        at v * plane + k sz + j sy + i, int32): sy, sz, plane, and flat views of w, visc_grad and rhs, kept
        while the arrays stay."""
        key = (self.w.ptr, self.visc_grad.ptr, self.rhs.ptr)
        if getattr(self, "_visc_flat_key", None) != key:
            ex = self.grid.extent
            sy, sz = ex[0], ex[0] * ex[1]
            plane = sz * ex[2]
            if max(self.nprim, self.nvar, self.kv.GRADIENT_VALUES) * plane >= 2 ** 31:
                raise ValueError(f"viscous kernels index flat arrays with int32: {plane} padded cells are too many")
            self._visc_flat_args = (sy, sz, plane, self.w.flatten(), self.visc_grad.flatten(), self.rhs.flatten())
            self._visc_flat_key = key
        return self._visc_flat_args

    @property
    def path(self) -> str:
        """The stage path steps take now (one of PATHS)."""
        return "fused" if self.fused else (self.split_variant if self.dim > 1 else "split")

    def values_per_cell(self, path: str | None = None) -> int:
        """Grid-array values per padded cell of a path (default: the current one): two states, the primitives,
        the face-flux arrays and the summed right-hand side of split_lean (gpucav/fluid/memory.py measures the
        live arrays; the extra right-hand side of viscosity / sources adds nvar, viscosity's cell gradients
        D^2 more)."""
        path = self.path if path is None else path
        nv, d = self.nvar, self.dim
        flux = {"fused": 0, "split": d * (nv + 1), "split_lean": (nv + 1) + (nv if d > 1 else 0),
                "split_x": nv + 1, "pencil": nv + 1}[path if d > 1 or path == "fused" else "split"]
        # viscous: the extra right-hand side and the cells' velocity gradients (viscous_cell_gradients: D^2)
        return 2 * nv + self.nprim + flux + (nv + d * d if self.viscous else 0)

    @property
    def lean(self) -> bool:
        return self.split_variant == "split_lean"

    @lean.setter
    def lean(self, on: bool) -> None:
        self.split_variant = "split_lean" if on else "split"

    def set_path(self, path: str) -> None:
        """Choose the stage path (PATHS; fused: only without viscosity or a source hook, a split variant
        otherwise)."""
        if path not in PATHS:
            raise ValueError(f"fluid: stage path must be one of {', '.join(PATHS)}, got {path!r}")
        self.use_fused = path == "fused"
        self.split_variant = "split" if path == "fused" else path

    @property
    def fluxes(self):
        """Face fluxes (nvar + 1 entries: fluxes and the face velocity) of every axis, split path (the lean path:
        one buffer, shared by the axes)."""
        n = self.dim if self.split_variant == "split" else 1
        if self._fluxes is None or len(self._fluxes) < n:
            self._fluxes = [wp.zeros((self.nvar + 1,) + self.grid.array_shape, dtype=self.real, device=self.device)
                            for _ in range(n)]
        elif len(self._fluxes) > n:
            self._fluxes = self._fluxes[:n]
        return self._fluxes

    @property
    def acc(self):
        """Lean split path: the right-hand side summed over all axes but the last."""
        if self._acc is None:
            self._acc = wp.zeros((self.nvar,) + self.grid.array_shape, dtype=self.real, device=self.device)
        return self._acc

    # ---------------------------------------------------------------- setup
    def new_state(self) -> FluidState:
        return FluidState.zeros(self.nvar, self.grid.array_shape, self.real, self.device)

    def initial_state(self) -> FluidState:
        """The case's initial condition, relaxed to one pressure per cell."""
        q = initial_conserved(self.cfg, self.global_grid, self.mats)
        return self.state_from_interior(self.par.local_interior(q) if self.par else q)

    def state_from_interior(self, q_interior: np.ndarray, t: float = 0.0) -> FluidState:
        pad = np.zeros((self.nvar,) + self.grid.array_shape, dtype=self.np_real)
        self.grid.interior(pad)[...] = q_interior
        st = FluidState(wp.array(pad, dtype=self.real, device=self.device), t=t)
        self.relax(st.q)
        self.update_primitives(st.q, t)
        return st

    # ------------------------------------------------------------ operators
    def relax(self, q) -> None:
        g = self.grid
        self.launches.launch("relax", self.ks.relax_pressure, g.interior_shape, device=self.device,
                  inputs=[self.mat, self.real(self.cfg.alpha_min), self.cfg.relax_iterations,
                          self.real(self.relax_tolerance), self.real(np.finfo(self.np_real).eps), *g.halos],
                  outputs=[q, self.counters])

    def update_primitives(self, q, t: float, clock: bool = False, stage_c: float = 0.0, defer: bool = False):
        """self.w = primitives of q, ghost cells filled for time t (clock: not on an idle device-clock step, and
        the ghost fill at the clock's t + stage_c dt).  ``defer``: Boundaries.fill's (MPI: returns the pending
        exchange, None otherwise)."""
        g = self.grid
        self.launches.launch("primitives", self.ks.compute_primitives, g.interior_shape, device=self.device,
                  inputs=[q, self.mat, *g.halos, self.clock, 1 if clock else 0], outputs=[self.w])
        return self.boundaries.fill(self.w, t, clock, stage_c, defer=defer)

    def _extra_rhs(self, q, t: float, inner_gradients_done: bool = False) -> bool:
        """self.rhs = viscous stresses + external sources of q (primitives in self.w); False when there are none.
        ``inner_gradients_done``: the viscous cell gradients away from internal block sides are in place already
        (launched while the MPI exchange travelled, _fluxes_around_exchange)."""
        if not self.viscous and self.source is None:
            return False
        g, k, dev = self.grid, self.k, self.device
        if self.source is None:
            # viscosity alone adds to the momentum and energy rows (3N ..) only: the rows below stay zero (as
            # allocated, or zeroed after the last source), and update_stage skips them (extra_from), so only the
            # rows 3N .. are zeroed and read (the other paths read all rows: the same zeros)
            if self._rhs_low_dirty:
                self.rhs.zero_()
                self._rhs_low_dirty = False
            else:
                self.rhs[3 * self.nmat:].zero_()
            self.extra_from = 3 * self.nmat
        else:
            self.rhs.zero_()
            self._rhs_low_dirty = True  # a source may write any row
            self.extra_from = 0
        if self.viscous:
            # the cells' velocity gradients once (and the ghosts' behind MPI-internal sides), then every axis's
            # stress divergence in one launch from them (until 2026-12-25 one launch per axis recomputed both
            # cells' gradients on each face: the same operations in the same order, bitwise the same on the CPU)
            self.viscous_rhs(self.rhs, inner_done=inner_gradients_done)
        if self.source is not None:
            self.source(self, q, self.w, t, self.rhs)
        return True

    def viscous_rhs(self, rhs, kv=None, inner_done: bool = False) -> None:
        """rhs += the viscous stress divergence of the primitives in self.w (ghosts filled); ``kv``: another
        build of kernels/fluid/viscous.py with the same arguments (tools/visc_kernel_bench.py's variants);
        ``inner_done``: viscous_gradient_boxes' inner box has its gradients already, only the rims are launched."""
        kv = self.kv if kv is None else kv
        g, dev = self.grid, self.device
        sy, sz, plane, w, grad, flat_rhs = self._visc_flat()
        if rhs is not self.rhs:
            flat_rhs = rhs.flatten()
        geo = (*self.faces, *g.halos)
        if inner_done:
            for box in self.viscous_gradient_boxes()[1]:
                self._cell_gradients(kv, box)
        else:
            self.launches.launch("viscous_cell_gradients", kv.viscous_cell_gradients, g.interior_shape, device=dev,
                      inputs=[w, *geo, sy, sz, plane], outputs=[grad])
        for a in range(g.dim):
            for side in (0, 1):
                if (self.open_sides >> (2 * a + side)) & 1 and not (self.wrap_sides >> (2 * a + side)) & 1:
                    ghost = g.halos[a] - 1 if side == 0 else g.halos[a] + g.cells[a]
                    shape = list(g.interior_shape)
                    shape[2 - a] = 1
                    self.launches.launch(("viscous_halo_gradients", a, side), kv.viscous_halo_gradients, tuple(shape), device=dev,
                              inputs=[w, *self.faces, a, ghost, *g.halos, sy, sz, plane], outputs=[grad])
        cells = (tuple(g.cells) + (1, 1, 1))[:3]
        self.launches.launch("add_viscous_divergence", kv.add_viscous_divergence, g.interior_shape, device=dev,
                  inputs=[w, self.visc, grad, self.axisymmetric, *cells, self.open_sides, self.wrap_sides, *geo,
                          sy, sz, plane],
                  outputs=[flat_rhs])

    def viscous_gradient_boxes(self) -> tuple:
        """(inner, rims) boxes of interior cells ((first x, y, z), (count x, y, z)) for the viscous cell gradients
        around an MPI exchange: the central differences reach one cell each way, so the inner box (one cell off
        every internal block side) reads no ghost of one and can go before the exchange is finished; the rims
        are the one-cell slabs along internal sides over the whole transverse interior (the slabs of two axes
        share their edge cells, computed twice after the exchange from the same values)."""
        g, par = self.grid, self.par
        n = (tuple(g.cells) + (1, 1, 1))[:3]
        first, count, rims = [0, 0, 0], list(n), []
        for a in range(g.dim):
            low, high = par.internal(a, 0), par.internal(a, 1)
            first[a] = 1 if low else 0
            count[a] = max(0, n[a] - first[a] - (1 if high else 0))
            for on, start in ((low, 0), (high, n[a] - 1)):
                if on:
                    st, ct = [0, 0, 0], list(n)
                    st[a], ct[a] = start, 1
                    rims.append((tuple(st), tuple(ct)))
        return (tuple(first), tuple(count)), rims

    def _cell_gradients(self, kv, box) -> None:
        """viscous_cell_gradients over a box of interior cells (its halo arguments are only the launch's index
        offset, so a shifted offset and a smaller launch compute exactly those cells' gradients)."""
        (fx, fy, fz), (cx, cy, cz) = box
        if cx * cy * cz == 0:
            return
        g = self.grid
        sy, sz, plane, w, grad, _rhs = self._visc_flat()
        hx, hy, hz = g.halos
        self.launches.launch(("viscous_cell_gradients", box), kv.viscous_cell_gradients, (cz, cy, cx), device=self.device,
                  inputs=[w, *self.faces, hx + fx, hy + fy, hz + fz, sy, sz, plane], outputs=[grad])

    def face_fluxes(self) -> list:
        """self.fluxes[axis] = face fluxes and face velocities of the primitives in self.w (ghosts filled)."""
        fl = self.fluxes if self.split_variant == "split" else [wp.zeros_like(self.fluxes[0]) for _ in range(self.dim)]
        for ax in range(self.dim):
            self._axis_fluxes(ax, fl[ax])
        return fl

    def _axis_fluxes(self, ax: int, out, first: int = 0, count: int | None = None) -> None:
        """out = the fluxes of the faces normal to ``ax`` (all of them, or ``count`` faces from face ``first``
        along ax: compute_face_flux uses its halo arguments only as the launch's index offset, so a shifted
        offset and a shorter launch evaluate exactly those faces, with the same numbers)."""
        g, real = self.grid, self.real
        dims = list(g.interior_shape)
        dims[2 - ax] += 1
        offset = list(g.halos)
        if count is not None:
            dims[2 - ax] = count
            offset[ax] += first
        self.launches.launch(("face_flux", ax, first, count), self.ks.compute_face_flux[ax], tuple(dims), device=self.device,  # one kernel per axis
                  inputs=[self.w, self.mat, self.slope_weights[ax], *offset, self.limiter, self.riemann,
                          self.low_mach, real(self.thinc_beta)],
                  outputs=[out])

    def _fluxes_around_exchange(self, axes: list, bufs: list, pending) -> bool:
        """bufs[n] = the face fluxes of axes[n]; with an exchange pending (MPI overlap), the faces whose stencil
        (h cells each way, h = the halo) reads no ghost of an internal block side first, then
        ``pending.finish()``, then the h rim faces next to each internal side.  Along an axis without internal
        sides that is every face, and the stencils of one axis' faces read cells along that axis only, so the
        ghosts of the other axes' internal sides never enter; each face is computed once, from the same cells.
        Viscous: the inner box's cell gradients go before the finish too (returns True: _extra_rhs then
        launches only the rims)."""
        if pending is None:
            for ax, buf in zip(axes, bufs):
                self._axis_fluxes(ax, buf)
            return False
        g, par, h = self.grid, self.par, self.grid.halo
        rim = []
        for ax, buf in zip(axes, bufs):
            nface = g.cells[ax] + 1  # face f (0 .. n) separates interior cells f - 1 and f
            lo = h if par.internal(ax, 0) else 0  # faces < h reach the low ghosts
            hi = nface - h if par.internal(ax, 1) else nface  # faces > n - h reach the high ghosts
            if hi > lo:
                self._axis_fluxes(ax, buf, lo, hi - lo)
                rim += [(ax, buf, 0, lo), (ax, buf, hi, nface - hi)]
            else:  # a block of fewer than 2 h cells: every face reads a ghost
                rim.append((ax, buf, 0, nface))
        if self.viscous:
            self._cell_gradients(self.kv, self.viscous_gradient_boxes()[0])
        pending.finish()
        for ax, buf, first, count in rim:
            if count > 0:
                self._axis_fluxes(ax, buf, first, count)
        return self.viscous

    def _split_stage(self, q0, q1, out, t: float, a: float, b: float, dt: float, clock: bool = False,
                     pending=None) -> None:
        """out = stage of q1 (primitives of q1 in self.w, ghosts filled, or the MPI exchange ``pending``: then
        finished once the faces that need no halo are computed); self.w <- primitives of out (interior)."""
        g, ks, dev, real = self.grid, self.ks, self.device, self.real
        if self.dim > 1 and self.split_variant == "split_lean":
            self._lean_stage(q0, q1, out, t, a, b, dt, clock, pending)
            return
        if self.dim > 1 and self.split_variant in ("split_x", "pencil"):
            self._xflux_stage(q0, q1, out, t, a, b, dt, clock, pending)
            return
        fl = self.fluxes
        inner = self._fluxes_around_exchange(list(range(self.dim)), fl, pending)
        extra = self._extra_rhs(q1, t, inner)
        fx, fy, fz = (fl + [fl[0]] * 3)[:3]
        self.launches.launch("update_stage", ks.update_stage, g.interior_shape, device=dev,
                  inputs=[self.w, fx, fy, fz, q0, q1, self.rhs if extra else fx,
                          self.extra_from if extra else self.nvar, self.mat,
                          *self.faces, self.axisymmetric, *g.halos, real(a), real(b), real(dt),
                          real(self.cfg.alpha_min), self.cfg.relax_iterations, real(self.relax_tolerance),
                          real(np.finfo(self.np_real).eps), self.clock, 1 if clock else 0],
                  outputs=[out, self.counters])

    def _xflux_stage(self, q0, q1, out, t: float, a: float, b: float, dt: float, clock: bool, pending=None) -> None:
        """_split_stage with only the x-face fluxes stored (update_stage_xflux), then the primitives of out (MPI
        overlap: only the x faces can go before the exchange is finished; the update evaluates the others)."""
        g, ks, dev, real = self.grid, self.ks, self.device, self.real
        flux, cl = self.fluxes[0], 1 if clock else 0
        inner = self._fluxes_around_exchange([0], [flux], pending)
        extra = self._extra_rhs(q1, t, inner)
        if self.split_variant == "pencil":
            nk, nj, ni = g.interior_shape
            last = nk if self.dim == 3 else nj
            seg = self.pencil_segment
            dims = ((last + seg - 1) // seg, nj if self.dim == 3 else 1, ni)
            self.launches.launch("update_stage_pencil", ks.update_stage_pencil, dims, device=dev,
                      inputs=[self.w, flux, q0, q1, self.rhs if extra else flux, 1 if extra else 0, self.mat,
                              *self.faces, self.slope_weights[1], self.slope_weights[2], self.axisymmetric, *g.halos,
                              seg, last, self.limiter, self.riemann, self.low_mach, real(self.thinc_beta), real(a),
                              real(b), real(dt), real(self.cfg.alpha_min), self.cfg.relax_iterations,
                              real(self.relax_tolerance), real(np.finfo(self.np_real).eps), self.clock, cl],
                      outputs=[out, self.counters])
        else:
            self.launches.launch("update_stage_xflux", ks.update_stage_xflux, g.interior_shape, device=dev,
                      inputs=[self.w, flux, q0, q1, self.rhs if extra else flux, 1 if extra else 0, self.mat,
                              *self.faces, self.slope_weights[1], self.slope_weights[2], self.axisymmetric, *g.halos,
                              self.limiter, self.riemann, self.low_mach, real(self.thinc_beta), real(a), real(b),
                              real(dt), real(self.cfg.alpha_min), self.cfg.relax_iterations,
                              real(self.relax_tolerance), real(np.finfo(self.np_real).eps), self.clock, cl],
                      outputs=[out, self.counters])
        self.launches.launch("primitives_xflux", ks.compute_primitives, g.interior_shape, device=dev,
                  inputs=[out, self.mat, *g.halos, self.clock, cl], outputs=[self.w])

    def _lean_stage(self, q0, q1, out, t: float, a: float, b: float, dt: float, clock: bool, pending=None) -> None:
        """_split_stage with one face-flux buffer: axes 0 .. D-2 summed into self.acc, the last axis in the update
        (MPI overlap: the x faces before the exchange is finished; the buffer is reused by the next axis)."""
        g, ks, dev, real = self.grid, self.ks, self.device, self.real
        flux, acc, cl = self.fluxes[0], self.acc, 1 if clock else 0
        inner = False
        for ax in range(self.dim - 1):
            if ax == 0:
                inner = self._fluxes_around_exchange([0], [flux], pending)
            else:
                self._axis_fluxes(ax, flux)
            self.launches.launch(("accumulate_axis", ax), ks.accumulate_axis, g.interior_shape, device=dev,
                      inputs=[self.w, flux, self.faces[ax], ax, 1 if ax == 0 else 0, self.axisymmetric, *g.halos,
                              self.clock, cl],
                      outputs=[acc])
        last = self.dim - 1
        self._axis_fluxes(last, flux)
        extra = self._extra_rhs(q1, t, inner)
        self.launches.launch("update_stage_lean", ks.update_stage_lean, g.interior_shape, device=dev,
                  inputs=[self.w, flux, last, acc, q0, q1, self.rhs if extra else flux, 1 if extra else 0, self.mat,
                          self.faces[last], self.axisymmetric, *g.halos, real(a), real(b), real(dt),
                          real(self.cfg.alpha_min), self.cfg.relax_iterations, real(self.relax_tolerance),
                          real(np.finfo(self.np_real).eps), self.clock, cl],
                  outputs=[out, self.counters])

    def step(self, state_in: FluidState, state_out: FluidState, dt: float, clock: bool = False) -> None:
        """Advance state_in by dt into state_out (SSP-RK, relaxation after each stage); self.w follows state_out.

        ``clock``: the kernels take dt from the device clock (self.clock, set by clock_set_dt) and do nothing on
        an idle step; state_out.t and .step are then left to advance_on_clock.  The ghost fills then take the stage
        time t + c dt from the clock where they depend on it (radiation memory, nozzle); the rest must not
        (clock_blocker)."""
        g, ks, dev, real = self.grid, self.ks, self.device, self.real
        t0 = state_in.t
        prev = state_in.q
        fused = self.fused
        for s, (a, b, c) in enumerate(self.rk):
            out = state_out.q  # every stage into state_out (in place after the first)
            if fused:
                self.update_primitives(prev, t0 + c * dt, clock, c)
                self.launches.launch("advance_stage", ks.advance_stage, g.interior_shape, device=dev,
                          inputs=[self.w, state_in.q, prev, self.mat, *self.faces, *self.slope_weights,
                                  self.axisymmetric, *g.halos,
                                  self.limiter, self.riemann, self.low_mach, real(self.thinc_beta), real(a), real(b),
                                  real(dt), real(self.cfg.alpha_min), self.cfg.relax_iterations,
                                  real(self.relax_tolerance), real(np.finfo(self.np_real).eps), self.clock,
                                  1 if clock else 0],
                          outputs=[out, self.counters])
            else:
                # MPI with halo_overlap: the exchange is only started here and finished inside the stage
                overlap = self.halo_overlap
                if s == 0:
                    pending = self.update_primitives(prev, t0, clock, 0.0, defer=overlap)
                else:
                    pending = self.boundaries.fill(self.w, t0 + c * dt, clock, c, defer=overlap)
                self._split_stage(state_in.q, prev, out, t0 + c * dt, a, b, dt, clock, pending)
            prev = out
        if not clock:
            state_out.t = t0 + dt
            state_out.step = state_in.step + 1
        if fused:
            self.update_primitives(state_out.q, t0 + dt, clock, 1.0)
        else:
            self.boundaries.fill(self.w, t0 + dt, clock, 1.0)

    def _signal_rates(self) -> None:
        """self._rate = max (|u| + c) / dx, self._nu_rate = max nu / dx^2 (viscous) over the current primitives."""
        g = self.grid
        # one atomic max a block of cells, not one a cell (kernels/launch.py reduce_launch; bitwise the same maximum)
        dims, bd, extents = reduce_launch(g.interior_shape, self.device)
        self._rate.zero_()
        self.launches.launch("max_signal_rate", self.k.max_signal_rate, dims, block_dim=bd, device=self.device,
                  inputs=[self.w, self.mat, self.nmat, self.dim, *self.faces, *g.halos, *extents],
                  outputs=[self._rate])
        if self.viscous:
            self._nu_rate.zero_()
            self.launches.launch("max_viscous_rate", self.kv.max_viscous_rate, dims, block_dim=bd, device=self.device,
                      inputs=[self.w, self.visc, *self.faces, *g.halos, *extents], outputs=[self._nu_rate])

    def max_dt(self, cfl: float) -> float:
        """Eq. 22 on the current primitives: dt = CFL min_cells dx_min / (|u| + c) (and the viscous limit)."""
        self._signal_rates()
        rate = float(self._rate.numpy()[0])
        if self.par:  # the largest signal rate of all blocks (a max is exact: every rank takes the same dt)
            rate = self.par.allreduce(rate, "max")
        dt = cfl / rate if rate > 0 else float("inf")
        if self.viscous:  # explicit diffusion: nu dt / dx^2 <= cfl / (2 D)
            nu = float(self._nu_rate.numpy()[0])
            if self.par:
                nu = self.par.allreduce(nu, "max")
            if nu > 0:
                dt = min(dt, cfl / (2.0 * self.dim * nu))
        return dt

    # ---------------------------------------------------------- device clock
    def clock_blocker(self) -> str | None:
        """Why this solver cannot keep dt and t on the device (None: it can): the host path stays for these."""
        if self.par:
            return "several MPI ranks (the global dt is an allreduce on the host)"
        if self.source is not None:
            return "an external source hook (a coupled module steps with the host's dt)"
        return self.boundaries.time_dependent()

    def step_on_clock(self, state_in: FluidState, state_out: FluidState) -> None:
        """One step with dt from the device clock (eq. 22 reduction -> clock_set_dt -> stages -> clock_advance);
        an idle step (dt 0: the stop time reached, an event due, a bad dt) leaves state, w and counters alone."""
        self._signal_rates()
        self.launches.launch("clock_set_dt", self.k.clock_set_dt, 1, device=self.device, inputs=[self._rate, self._nu_rate],
                  outputs=[self.clock])
        self.step(state_in, state_out, 0.0, clock=True)
        self.launches.launch("clock_advance", self.k.clock_advance, 1, device=self.device, inputs=[self.clock, self.dt_history])

    def advance_on_clock(self, state: FluidState, spare: FluidState, *, t: float, t_end: float, t_event: float,
                         dt_max: float, tol: float, cfl: float, max_steps: int, graph_steps: int,
                         run_idle: bool = False, graph: bool = True, after_step=None, after_key=()):
        """Up to min(graph_steps, max_steps) steps with dt on the device and one host read at the end.

        The stop rule and the dt are the host loop's (gpucav/simulation.py, kernels/fluid/clock.py): steps end
        at t_end - tol or once t_event <= t + tol.  On CUDA with graph_steps > 1 (and ``graph``) the steps run as
        one CUDA graph (captured once per buffer order and K); elsewhere as a loop, which on the CPU stops at the first idle
        step unless ``run_idle`` (tests: idle steps must change nothing).  Returns (state, spare, steps,
        bad_dt): the buffers swapped after an odd number of steps; bad_dt the offending dt, or None; the steps'
        dt values are in ``last_dts`` (for stand-alone modules that replay them).  ``after_step()`` launches
        device work after every step (wall maps, with the clock's dt; captured in the graph too), ``after_key``
        names the arrays it uses (a new key captures a new graph).
        """
        if self.clock_blocker() is not None:
            raise ValueError(f"fluid: device clock not available: {self.clock_blocker()}")
        k = max(1, min(int(graph_steps), int(max_steps)))
        c = np.zeros(CLOCK_SIZE)
        c[T], c[T_END], c[T_EVENT], c[DT_MAX], c[TOL], c[CFL] = t, t_end, t_event, dt_max, tol, cfl
        c[VISC] = 2.0 * self.dim if self.viscous else 0.0
        mem = self.boundaries.memory_time
        c[MEM_T] = np.nan if mem is None else mem
        self.clock.assign(c)
        if self.dt_history.shape[0] < k:
            self.dt_history = wp.zeros(k, dtype=wp.float64, device=self.device)
            self._graphs.clear()
        cuda = wp.get_device(self.device).is_cuda
        if not self.fused:  # lazily allocated arrays exist before any capture
            self.fluxes
            if self.path == "split_lean":
                self.acc
        if self.viscous or self.source is not None:
            self.rhs
        if self.viscous:
            self._visc_flat()  # visc_grad and the kernels' flat views, made outside the capture
        key = (state.q.ptr, spare.q.ptr, k, tuple(after_key))
        if cuda and graph and k > 1 and not self._graph_refused and key not in self._graphs:
            try:  # nothing runs while a graph is captured, so a refused capture leaves the state as it was
                with wp.ScopedCapture(device=self.device) as cap:
                    a, b = state, spare
                    for _ in range(k):
                        self.step_on_clock(a, b)
                        if after_step is not None:
                            after_step()
                        a, b = b, a
                self._graphs[key] = cap.graph
            except Exception as e:  # a driver / Warp that will not capture: the same steps as plain launches
                self._graph_refused = True
                log.warning("fluid: CUDA graph capture failed (%s: %s); running the device-clock steps as "
                            "separate launches (set fluid.graph_steps=1 to skip the attempt)", type(e).__name__, e)
        if cuda and graph and k > 1 and key in self._graphs:
            wp.capture_launch(self._graphs[key])
        else:
            a, b = state, spare
            for _ in range(k):
                self.step_on_clock(a, b)
                if after_step is not None:
                    after_step()
                a, b = b, a
                if not cuda and not run_idle and self.clock.numpy()[DT] <= 0.0:
                    break
        c = self.clock.numpy()
        n = int(c[STEPS])
        self.last_dts = [float(x) for x in self.dt_history.numpy()[:n]]
        if self.boundaries.ff_memory:
            self.boundaries.memory_time = None if np.isnan(c[MEM_T]) else float(c[MEM_T])
        if n % 2:
            state, spare = spare, state
        state.t = float(c[T])
        state.step = spare.step + n if n % 2 else state.step + n
        return state, spare, n, (float(c[BAD_DT]) if c[BAD] != 0.0 else None)

    def find_bad_cell(self, q) -> tuple[int, int, int] | None:
        """(i, j, k) interior index of the first non-finite / negative-density cell, or None."""
        g = self.grid
        nk, nj, ni = g.interior_shape
        big = np.iinfo(np.int32).max
        self._bad.assign(np.array([big, nj, ni], dtype=np.int32))
        self.launches.launch("find_bad_cell", self.k.find_bad_cell, g.interior_shape, device=self.device,
                  inputs=[q, self.w, self.nmat, self.dim, *g.halos], outputs=[self._bad])
        flat = int(self._bad.numpy()[0])
        if self.par:  # collective: every rank learns of a bad cell anywhere (global index, the smallest)
            lo = list(self.par.lo) + [0] * (3 - self.dim)
            kk, rem = divmod(flat, nj * ni)
            jj, ii = divmod(rem, ni)
            gidx = (ii + lo[0], jj + lo[1], kk + lo[2]) if flat != big else None
            found = [c for c in self.par.comm.allgather(gidx) if c is not None]
            return min(found, key=lambda c: (c[2], c[1], c[0])) if found else None
        if flat == big:
            return None
        kk, rem = divmod(flat, nj * ni)
        jj, ii = divmod(rem, ni)
        return ii, jj, kk

    def counter_values(self) -> dict[str, int]:
        counts = self.counters.numpy().astype(np.int64)
        if self.par:  # sums of integers: exact in any order
            counts = self.par.allreduce_array(counts, "sum")
        return dict(zip(self.k.COUNTERS, (int(x) for x in counts)))

    # ----------------------------------------------------------- host views
    def primitives_numpy(self) -> dict[str, np.ndarray]:
        """Interior primitives of the current state: alpha (N,...), rho (N,...), u (D,...), p, rho_mix."""
        w = self.block_grid.interior(self.w.numpy())
        if self.par:  # collective: the whole grid's primitives on every rank
            w = self.par.gather_interior(np.ascontiguousarray(w))
        n, d = self.nmat, self.dim
        alpha, rho = w[:n], w[n:2 * n]
        return {"alpha": alpha, "rho": rho, "u": w[2 * n:2 * n + d], "p": w[2 * n + d],
                "rho_mix": (alpha * rho).sum(axis=0)}

    def totals(self, state: FluidState) -> np.ndarray:
        """Volume integrals of every conserved variable over the interior (float64 on the host)."""
        q = self.block_grid.interior(state.q.numpy()).astype(np.float64)
        if self.par:  # collective: summed over the whole grid in the one-rank order
            q = self.par.gather_interior(np.ascontiguousarray(q))
        vol = self.global_grid.cell_volumes()
        return np.array([(q[v] * vol).sum() for v in range(self.nvar)])


__all__ = ["FluidSolver", "LIMITER_CODES", "PATHS", "RIEMANN_CODES", "RK_TABLES"]


def advance(solver: FluidSolver, state: FluidState, t_end: float, cfl: float, *, max_steps: int = 10**7,
            spare: FluidState | None = None) -> FluidState:
    """Stand-alone loop (tests, tools): step ``state`` to t_end with eq. 22 steps; returns the final state."""
    other = spare or solver.new_state()
    steps = 0
    while state.t < t_end * (1 - 1e-14) and steps < max_steps:
        dt = min(solver.max_dt(cfl), t_end - state.t)
        solver.step(state, other, dt)
        state, other = other, state
        steps += 1
    return state
