"""The nuclei on several MPI ranks (``mpirun -n N gpucav run CASE``), bitwise equal to the one-rank run.

The fluid is split into Cartesian blocks (gpucav.parallel, gpucav/fluid/distributed.py); a nucleus lives on
the rank that owns its home cell (the cell its centre lies in, as ``prepare_nuclei`` finds it), keeping its
ident (its slot on one rank).  Per coupled step, in the loop's order:

* sample: every rank grows its block of p, u (fluid primitives, with the ghost layer at the grid's faces)
  and of the deposited void fraction by the largest stencil half-width + 1 (the gradients' neighbour) from
  whichever ranks hold those cells (gpucav.parallel.lagrange.gather_wide: several blocks away if the blocks
  are narrow) and samples its own nuclei from that wide array (kernels/nuclei/blocks.py);
* step: eq. 15/16 per nucleus as on one rank (same kernels); then nuclei whose home cell left the block
  move to its owner with their whole state and their last samples (``migrate``);
* deposit: ghost copies of the nuclei homed within the stencil reach of a block (what the deposit needs of
  them: position, width, normalisers, V, dV/dt, d2V/dt2, force, ident) come from their owners; each rank
  gathers into its own cells from its own and the ghost nuclei sorted by (home cell, ident).  One rank
  gathers in (home cell, slot) order and its slots are the idents, so every cell sums the same terms in
  the same order: the field is bitwise the one-rank field.

Everything else is per nucleus (the same arithmetic wherever the nucleus lives), integer sums or float
maxima (order-free).  Seeding and injection draw on every rank what one rank draws (same ids, same random
streams) and each rank keeps the nuclei it owns.  Host outputs (series rows, summary, VTK nuclei stream,
checkpoints) are computed on rank 0 by NucleiModule's own code from the whole state gathered by ident
(so a checkpoint is exactly a one-rank checkpoint: it restarts on any rank count, one included).

Not decomposed (a clear error): the r-z nuclei (ring kernels) and nucleus <-> resolved-gas conversion.
Host staging only: the exchanges go through NumPy buffers (mpi4py alltoall of pickled arrays).  What crosses
to the host per step: the active flags and home cells of the block's nuclei, the rows of the nuclei that
leave or are ghosts elsewhere, the arrivals, the sampling boxes other ranks need (the deposit's sort and the
slots a migration frees are handled on the device: kernels/nuclei/block_sort.py).
"""
from __future__ import annotations

import contextlib
import math
from types import SimpleNamespace

import numpy as np
import warp as wp

from .. import parallel
from ..contracts import BlowUp, add_source
from ..grid import Grid
from ..kernels.nuclei.block_sort import block_sort_kernels
from ..kernels.nuclei.blocks import block_kernels_for
from ..kernels.nuclei.projection import deposit_rows_alloc
from ..parallel import Decomposition
from ..parallel.lagrange import CellOwners, box_slices, exchange, gather_wide, inside, intersect, reach_box
from ..schema import ConfigError
from .adapter import SIDES, NucleiModule, broken_nucleus
from .options import NucleiReport
from .solver import STATE_FIELDS, GridInfo, NucleiSolver

#: per-nucleus arrays that move with a nucleus to its new owner: its state and its last samples (the step
#: and the deposit after the migration read them)
MOVING = STATE_FIELDS + ("p_new", "u_s", "gp_s", "om_s", "a_s")
#: what a ghost copy carries for the deposit, with its Warp type
DEPOSIT_TYPES = {"pos": wp.vec3d, "sigma": wp.float64, "home": wp.vec3i, "znorm": wp.vec3d, "vol": wp.float64,
                 "vrate": wp.float64, "force": wp.vec3d, "vacc": wp.float64, "ident": wp.int32}
DEPOSIT = tuple(DEPOSIT_TYPES)
EXT_DEFAULT = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e30)  # a fresh slot's extrema row (NucleiSolver.__init__)


class _Host:
    """A NumPy array behind the ``.numpy()`` of a Warp array (the adapter's host code reads arrays so)."""

    def __init__(self, a: np.ndarray):
        self.a = a

    def numpy(self) -> np.ndarray:
        return self.a


class _Slots:
    """Host-only stand-in of a NucleiSolver with ``m`` fresh slots: NucleiSolver.add's own arithmetic
    (symmetry-plane shares, gas pressure) runs on it, so injected nuclei are made exactly as on one rank."""

    def __init__(self, solver: "DistributedNucleiSolver", m: int):
        self.grid, self.liquid, self.used, self.capacity = solver.grid, solver.liquid, 0, m
        self.h = solver.blank(m)

    def host_state(self) -> dict[str, np.ndarray]:
        return {k: v.copy() for k, v in self.h.items()}

    def load_host_state(self, h: dict[str, np.ndarray]) -> None:
        self.h.update(h)


class DistributedNucleiSolver(NucleiSolver):
    """NucleiSolver for the nuclei homed in one block: slots [0, count) hold them (any order), ``used`` is the
    global number of nuclei made so far (the next ident), the deposited ``field`` covers the block's cells."""

    def __init__(self, cfg, liquid, grid: GridInfo, dec: Decomposition, *, capacity: int, real=wp.float64,
                 device: str = "cpu"):
        blo, bhi = tuple(int(x) for x in dec.lo), tuple(int(x) for x in dec.hi)
        dx = grid.dx
        block = GridInfo(tuple(grid.lo[a] + blo[a] * dx[a] for a in range(3)),
                         tuple(grid.lo[a] + bhi[a] * dx[a] for a in range(3)),
                         tuple(bhi[a] - blo[a] for a in range(3)), grid.halos, grid.sides)
        super().__init__(cfg, liquid, block, capacity=capacity, real=real, device=device)  # block-sized field
        # the kernels see the whole grid (global indices, its faces and sides); source() launches on the block
        self.block_info, self.grid = block, grid
        self._lo, self._dx = wp.vec3d(*grid.lo), wp.vec3d(*grid.dx)
        self._hi, self._n, self._h = wp.vec3d(*grid.hi), wp.vec3i(*grid.cells), wp.vec3i(*grid.halos)
        self._sides = wp.vec2i(sum(code << (2 * i) for i, code in enumerate(grid.sides)), 0)
        self.dec, self.owners, self.box = dec, CellOwners(dec), (blo, bhi)
        self.kb, self.ks = block_kernels_for(real), block_sort_kernels()
        self._buf, self._buf_rows = {}, 0  # the deposit's device work arrays
        self._ranges = None  # the deposit's start/end per cell of the reach box (zeroed in place each deposit)
        self._block_rows = None  # the gather's DepositRows (rows, table width, row count), grown on demand
        self.count = 0  # slots in use on this rank
        self.broken_total = 0  # broken radii over all ranks in the last step
        self._proto = {name: getattr(self, name).numpy()[:0].copy() for name in MOVING}

    # ------------------------------------------------------------- slots
    def blank(self, m: int) -> dict[str, np.ndarray]:
        """Fresh-slot values of every moving array for m nuclei."""
        out = {name: np.zeros((m,) + p.shape[1:], dtype=p.dtype) for name, p in self._proto.items()}
        out["ext"][:] = EXT_DEFAULT
        return out

    def read(self, names=MOVING, n: int | None = None) -> dict[str, np.ndarray]:
        n = self.count if n is None else n
        return {name: getattr(self, name)[:n].numpy().copy() for name in names}  # n rows cross, not capacity

    def write(self, rec: dict[str, np.ndarray], start: int) -> None:
        m = len(rec["R"])
        if m == 0:
            return
        if start + m > self.capacity:
            raise ValueError(f"nuclei: capacity {self.capacity} exceeded on rank {self.dec.rank} "
                             f"({start} + {m}); raise nuclei.capacity")
        for name in MOVING:
            getattr(self, name)[start: start + m].assign(np.ascontiguousarray(rec[name], dtype=self._proto[name].dtype))

    def home_of(self, pos: np.ndarray) -> np.ndarray:
        """Home cells (i, j, k) of positions, as prepare_nuclei computes them (floor, then clamp)."""
        g = self.grid
        pos = np.asarray(pos, dtype=np.float64).reshape(-1, 3)
        return np.stack([np.clip(np.floor((pos[:, a] - g.lo[a]) / g.dx[a]), 0, g.cells[a] - 1).astype(np.int64)
                         for a in range(3)], axis=1)

    def take(self, rec: dict[str, np.ndarray]) -> None:
        """Keep the nuclei of ``rec`` (every rank is given the same) whose home cell this block owns."""
        if len(rec["R"]) == 0:
            return
        mine = self.owners(self.home_of(rec["pos"])) == self.dec.rank
        self.write({k: v[mine] for k, v in rec.items()}, self.count)
        self.count += int(mine.sum())

    def add(self, pos, R0, vel, p_eq) -> None:
        """NucleiSolver.add on every rank alike: the next idents, kept by the owner of the home cell."""
        m = len(R0)
        if m == 0:
            return
        if self.used + m > self.capacity:
            raise ValueError(f"nuclei: capacity {self.capacity} exceeded ({self.used} + {m}); raise nuclei.capacity")
        slots = _Slots(self, m)
        NucleiSolver.add(slots, pos, R0, vel, p_eq)
        rec = slots.h
        rec["ident"] = (rec["ident"] + self.used).astype(rec["ident"].dtype)
        self.used += m
        self.take(rec)
        self.migrate()  # the device's home cells decide (the host's floor agrees; this makes sure)

    def _take(self, name: str, where) -> wp.array:
        """Rows ``where`` (a device int32 array) of the per-nucleus array ``name``, on the device."""
        src = getattr(self, name)
        m = where.shape[0]
        if src.ndim == 2:
            dst = wp.empty((m, src.shape[1]), dtype=src.dtype, device=self.device)
            wp.launch(self.ks.take_rows2d, dim=dst.shape, device=self.device, inputs=[where, src], outputs=[dst])
        else:
            dst = wp.empty(m, dtype=src.dtype, device=self.device)
            wp.launch(self.ks.take[src.dtype], dim=m, device=self.device, inputs=[where, src], outputs=[dst])
        return dst

    def _index(self, idx: np.ndarray) -> wp.array:
        return wp.array(np.ascontiguousarray(idx, dtype=np.int32), dtype=wp.int32, device=self.device)

    def migrate(self) -> None:
        """Active nuclei whose home cell left the block move to its owner (collective).  Only their rows cross
        to the host; the slots they leave are filled on the device with the last stayers, arrivals go after."""
        self.prepare()
        n = self.count
        act = self.active[:n].numpy() != 0
        home = self.home[:n].numpy()
        away = act & ~inside(home, self.box)
        idx = np.flatnonzero(away)
        out = {}
        if len(idx):
            where = self._index(idx)
            rec = {name: self._take(name, where).numpy() for name in MOVING}
            dest = self.owners(home[idx])
            for r in np.unique(dest):
                pick = dest == r
                out[int(r)] = {k: v[pick] for k, v in rec.items()}
        arrivals = [g for g in exchange(self.dec, out) if g is not None]
        if not out and not arrivals:
            return
        keep = n - len(idx)
        holes = idx[idx < keep]
        movers = np.flatnonzero(~away[keep:]) + keep  # stayers beyond the kept range fill the holes
        if len(holes):
            src, dst = self._index(movers), self._index(holes)
            for name in MOVING:
                rows, arr = self._take(name, src), getattr(self, name)
                if arr.ndim == 2:
                    wp.launch(self.ks.put_rows2d, dim=rows.shape, device=self.device, inputs=[dst, rows], outputs=[arr])
                else:
                    wp.launch(self.ks.put[arr.dtype], dim=len(holes), device=self.device, inputs=[dst, rows],
                              outputs=[arr])
        new = {k: np.concatenate([a[k] for a in arrivals]) for k in MOVING} if arrivals else self.blank(0)
        m = keep + len(new["R"])
        self.write(new, keep)
        if m < n:
            self.write(self.blank(n - m), m)
        self.count = m
        self.prepare()

    # -------------------------------------------------------- reductions
    def global_reach(self) -> int:
        """The largest stencil half-width over every rank's nuclei (from the last prepare)."""
        return int(self.dec.allreduce(int(self.maxima.numpy()[0]), "max"))

    def max_dt(self) -> float:
        """The smallest of every rank's NucleiSolver.max_dt: its limits fall with maxima over the nuclei (or
        cells), so the minimum over ranks is the limit of the global maxima, exactly the one-rank value."""
        return float(self.dec.allreduce(super().max_dt(), "min"))

    def take_counters(self) -> tuple[int, int]:
        hits, gone = super().take_counters()
        tot = self.dec.allreduce_array(np.array([hits, gone, self.broken], dtype=np.int64), "sum")
        self.broken_total, self.broken = int(tot[2]), 0  # the module raises the BlowUp (collectively)
        return int(tot[0]), int(tot[1])

    # -------------------------------------------------------- operations
    def _wide(self, w, nmat: int, width: int):
        """(p, u, alpha) on this block grown by ``width`` cells, from the ranks that hold them: (array, box).
        Each rank copies to the host only the boxes that others (and itself) need."""
        dec, blo, h = self.dec, self.box[0], self.grid.halos
        iu = 2 * nmat  # rows iu .. iu + 2 are u, iu + 3 is p (gpucav.kernels.fluid layout)

        def piece(box):
            shape = tuple(box[1][a] - box[0][a] for a in (2, 1, 0))
            out = np.zeros((5,) + shape, dtype=np.float64)
            padded = tuple(slice(box[0][a] - blo[a] + h[a], box[1][a] - blo[a] + h[a]) for a in (2, 1, 0))
            prim = wp.clone(w[(slice(iu, iu + 4),) + padded]).numpy()
            out[0], out[1:4] = prim[3], prim[0:3]
            inner = intersect(box, self.box)  # the deposited field has no ghost layer (the kernels never read one)
            if inner is not None:
                out[(4,) + box_slices(inner, box[0])] = wp.clone(self.field[(0,) + box_slices(inner, blo)]).numpy()
            return out

        return gather_wide(dec, piece, 5, width, ghost=1)

    def sample(self, w, nmat: int, dt: float = 0.0) -> None:
        """NucleiSolver.sample for this block's nuclei, from the wide (p, u, alpha) array (collective)."""
        self.prepare()
        c = self.cfg
        wide, box = self._wide(w, nmat, self.global_reach() + 1)
        wide = wp.array(wide, dtype=wp.float64, device=self.device)
        off = wp.vec3i(*(-box[0][a] for a in range(3)))
        dd = wp.zeros((6,) + tuple(wide.shape[1:]), dtype=wp.float64, device=self.device)
        wp.launch(self.kb.wide_differences, dim=tuple(max(x - 2, 0) for x in wide.shape[1:]), device=self.device,
                  inputs=[wide, self._dx], outputs=[dd])
        wp.launch(self.kb.sample_fluid_block, dim=self.capacity, device=self.device,
                  inputs=[wide, dd, self.pos, self.active, self.sigma, self.home, self.znorm, self._lo, self._dx,
                          self._n, off, int(c.max_stencil)],
                  outputs=[self.p_new, self.u_s, self.gp_s, self.om_s, self.a_s])
        self._correct_sample(dt)

    def step(self, t: float, dt: float) -> None:
        super().step(t, dt)
        self.migrate()

    def _rows(self, idx: np.ndarray) -> dict[str, np.ndarray]:
        """The deposit data of local slots ``idx``, gathered on the device (only these rows go to the host)."""
        dev, m = self.device, len(idx)
        where = wp.array(np.ascontiguousarray(idx, dtype=np.int32), dtype=wp.int32, device=dev)
        out = {}
        for name, dt in DEPOSIT_TYPES.items():
            dst = wp.empty(m, dtype=dt, device=dev)
            wp.launch(self.ks.take[dt], dim=m, device=dev, inputs=[where, getattr(self, name)], outputs=[dst])
            out[name] = dst.numpy()
        return out

    def _buffers(self, m: int) -> dict:
        """Device work arrays of the deposit for m rows (grown on demand, kept between steps)."""
        if m > self._buf_rows:
            rows = max(m, 2 * self._buf_rows, 16)
            dev = self.device
            self._buf = {name: wp.empty(rows, dtype=dt, device=dev) for name, dt in DEPOSIT_TYPES.items()}
            self._buf["active"] = wp.empty(rows, dtype=wp.int32, device=dev)
            self._buf.update({name: wp.empty(2 * rows, dtype=wp.int32, device=dev)
                              for name in ("keys", "values", "keys2", "values2")})
            self._buf_rows = rows
        return self._buf

    def deposit(self) -> None:
        """NucleiSolver.deposit into this block's cells from its own and the ghost nuclei (collective): own rows
        and the ghosts received go into one device list, sorted by ident, then stably by home cell (two radix
        sorts), and the gather walks each cell's nuclei in that order."""
        k, ks, dev = self.k, self.ks, self.device
        self.prepare()
        wp.launch(k.bubble_sources, dim=self.capacity, device=dev,
                  inputs=[self.R, self.Rd, self.vel, self.share, self.active, self.u_s, self.om_s, self.L],
                  outputs=[self.vol, self.vrate, self.force])
        wp.launch(k.volume_acceleration, dim=self.capacity, device=dev,
                  inputs=[self.R, self.Rd, self.Rdd, self.share, self.active], outputs=[self.vacc])
        self.t_field = self.t_next
        reach = self.global_reach()
        n, cells = self.count, self.grid.cells
        act = self.active[:n].numpy() != 0
        home = self.home[:n].numpy()
        out = {}
        for r, block in enumerate(self.owners.blocks):
            if r != self.dec.rank:
                pick = np.flatnonzero(act & inside(home, reach_box(block, reach, cells)))
                if len(pick):
                    out[r] = self._rows(pick)
        ghosts = [g for g in exchange(self.dec, out) if g is not None]
        g = sum(len(x["ident"]) for x in ghosts)
        m = n + g
        buf = self._buffers(m)
        for name in DEPOSIT + ("active",):
            if n:
                wp.copy(buf[name], getattr(self, name), 0, 0, n)
            if g:
                rows = (np.ones(g, dtype=np.int32) if name == "active"
                        else np.concatenate([x[name] for x in ghosts]))
                buf[name][n:m].assign(np.ascontiguousarray(rows))
        elo, ehi = reach_box(self.box, reach, cells)
        en = tuple(ehi[a] - elo[a] for a in range(3))
        ncell = en[0] * en[1] * en[2]
        if self._ranges is None or self._ranges[0].shape[0] != ncell + 1:  # made again only when the reach box changes
            self._ranges = tuple(wp.zeros(ncell + 1, dtype=wp.int32, device=dev) for _ in range(2))
        else:
            for a in self._ranges:
                a.zero_()
        start, end = self._ranges
        if m:
            wp.launch(ks.ident_keys, dim=m, device=dev, inputs=[buf["ident"], buf["active"]],
                      outputs=[buf["keys"], buf["values"]])
            wp.utils.radix_sort_pairs(buf["keys"], buf["values"], m)
            wp.launch(ks.cell_keys, dim=m, device=dev,
                      inputs=[buf["values"], buf["home"], buf["active"], wp.vec3i(*elo), wp.vec3i(*en)],
                      outputs=[buf["keys2"], buf["values2"]])
            wp.utils.radix_sort_pairs(buf["keys2"], buf["values2"], m)
            wp.launch(k.cell_ranges, dim=m, device=dev, inputs=[buf["keys2"], m], outputs=[start, end])
        # the gather's rows in (home cell, ident) order: the one-rank deposit_rows kernel over the own + ghost rows
        width = 2 * reach + 1
        if self._block_rows is None or self._block_rows[1] < width or self._block_rows[2] < self._buf_rows:
            self._block_rows = (deposit_rows_alloc(self._buf_rows, width, dev), width, self._buf_rows)
        rows = self._block_rows[0]
        if m:
            wp.launch(k.deposit_rows, dim=m, device=dev,
                      inputs=[buf["values2"], buf["active"], buf["pos"], buf["sigma"], buf["home"], buf["znorm"],
                              buf["vol"], buf["vrate"], buf["vacc"], buf["force"], self._lo, self._dx,
                              int(self.cfg.max_stencil), rows])
        nx, ny, nz = self.block_info.cells
        wp.launch(self.kb.deposit_gather_block, dim=(nz, ny, nx), device=dev,
                  inputs=[start, end, rows, self._dx, self._n, reach, wp.vec3i(*self.box[0]), wp.vec3i(*elo),
                          wp.vec3i(*en)],
                  outputs=[self.field])

    def source(self, view, q, w, t: float, rhs) -> None:
        """NucleiSolver.source on this block's cells (its q, w, rhs and field)."""
        whole, self.grid = self.grid, self.block_info
        try:
            super().source(view, q, w, t, rhs)
        finally:
            self.grid = whole

    # ------------------------------------------------------------ gathers
    def gathered(self, with_field: bool) -> SimpleNamespace | None:
        """The whole state on rank 0, shaped like a one-rank NucleiSolver (slot = ident); None elsewhere.
        Collective."""
        dec = self.dec
        pieces = [self.read()] if dec.comm is None else dec.comm.gather(self.read(), root=0)
        field = dec.gather_interior(np.ascontiguousarray(self.field.numpy()), root=0) if with_field else None
        omega = dec.allreduce(float(self.omega.numpy()[0]), "max")
        if dec.rank != 0:
            return None
        whole = self.blank(self.capacity)
        seen = np.zeros(self.used, dtype=np.int64)
        for p in pieces:
            ids = p["ident"].astype(np.int64)
            seen[ids] += 1
            for name in MOVING:
                whole[name][ids] = p[name]
        if not np.all(seen == 1):
            raise RuntimeError(f"nuclei: the ranks hold {int((seen == 0).sum())} nuclei too few and "
                               f"{int((seen > 1).sum())} twice (a migration lost track)")
        hv = SimpleNamespace(**{name: _Host(a) for name, a in whole.items()})
        hv.field = _Host(field)
        hv.used, hv.capacity, hv.sampled = self.used, self.capacity, self.sampled
        hv.t_next, hv.t_field, hv.omega = self.t_next, self.t_field, _Host(np.array([omega]))
        hv.cell_count = int(np.prod(self.grid.cells))
        hv.host_state = lambda: {name: whole[name].copy() for name in STATE_FIELDS}
        return hv


class DistributedNucleiModule(NucleiModule):
    """NucleiModule with its nuclei spread over the blocks of an MPI decomposition (module docstring)."""

    def __init__(self, case, device):
        if case.fluid.geometry.value != "3d":
            raise ConfigError("nuclei: on several MPI ranks only on a 3D grid (the r-z ring kernels are not "
                              "decomposed yet); run this case on one rank")
        if case.nuclei.conversion is not None:
            raise ConfigError("nuclei.conversion: not supported on several MPI ranks yet; run this case on one rank")
        super().__init__(case, device)  # seeds through DistributedNucleiSolver.add: each rank keeps its own

    def make_solver(self, capacity: int, real, device: str) -> "DistributedNucleiSolver":
        """This rank's block of the fluid grid's decomposition (the fluid's, checked in couple) and its solver."""
        grid = Grid.from_axes(self.case.fluid.axes, self.case.fluid.geometry.value)
        periodic = tuple(self.case.fluid.boundaries.kind(SIDES[2 * a]).value == "periodic" for a in range(grid.dim))
        self.dec = Decomposition.create(grid, periodic)
        return DistributedNucleiSolver(self.cfg, self.liquid, self.ginfo, self.dec, capacity=capacity, real=real,
                                       device=device)

    @property
    def root(self) -> bool:
        return self.dec.rank == 0

    def couple(self, fluid) -> None:
        view = getattr(fluid, "solver", fluid)
        g = getattr(view, "global_grid", view.grid)
        par = getattr(view, "par", None)
        if tuple(g.halos) != tuple(self.ginfo.halos) or tuple(g.cells) != tuple(self.ginfo.cells):
            raise ValueError("nuclei: the fluid grid differs from the one the nuclei were built for")
        blocks = (tuple(par.lo), tuple(par.hi)) if par is not None else ((0,) * len(g.cells), tuple(g.cells))
        if blocks != (tuple(self.dec.lo), tuple(self.dec.hi)):
            raise ValueError("nuclei: the fluid's blocks differ from the nuclei's")
        self.view = view
        if self.cfg.two_way:
            add_source(view, self.solver.source)

    # ----------------------------------------------------- whole-state views on rank 0
    @contextlib.contextmanager
    def _showing(self, solver, view):
        """NucleiModule's host code reads ``self.solver`` (and ``self.view``): show it the whole state."""
        mine = self.solver, self.view
        self.solver, self.view = solver, (view if view is not None else self.view)
        try:
            yield
        finally:
            self.solver, self.view = mine

    def _whole_fluid(self):
        """The fluid's primitives on the whole grid (rank 0; None elsewhere), for the liquid mass. Collective."""
        v = self.view
        local = np.ascontiguousarray(v.block_grid.interior(v.w.numpy()))
        interior = self.dec.gather_interior(local, root=0)
        if not self.root:
            return None
        g = v.global_grid
        pad = np.zeros(interior.shape[:1] + g.array_shape, dtype=interior.dtype)
        g.interior(pad)[...] = interior
        return SimpleNamespace(grid=g, w=_Host(pad), nmat=v.nmat)

    def _on_root(self, fn, *, field: bool = False, fluid: bool = False):
        """fn() on rank 0 with the whole state shown, its result sent to every rank. Collective."""
        hv = self.solver.gathered(field)
        wv = self._whole_fluid() if fluid else None
        out = None
        if self.root:
            with self._showing(hv, wv):
                out = fn()
        return out if self.dec.comm is None else self.dec.comm.bcast(out, root=0)

    # --------------------------------------------------------------- the loop
    def step(self, t: float, dt: float) -> None:
        super().step(t, dt)
        broken = self.solver.broken_total
        if broken:  # every rank raises the same BlowUp (the runner writes blowup.h5 collectively)
            at, what = self._on_root(lambda: broken_nucleus(self.solver, self.ginfo, broken))
            raise BlowUp("nuclei", self._steps, t + dt, at, what)

    def deposit(self, fluid=None) -> None:
        if self.cfg.two_way:
            self.solver.deposit()
            if self.cfg.report == NucleiReport.SOUND_SPEED and math.isnan(self.alpha_layer):
                field = self.dec.gather_interior(np.ascontiguousarray(self.solver.field.numpy()))
                i0, i1 = sorted(self._probe_index(k) for k in (0, 1))
                self.alpha_layer = float(field[0][:, :, i0: i1 + 1].mean())

    # -------------------------------------------------------------- outputs
    def sample(self, t: float) -> dict[str, float]:
        mass = self.view is not None and self.cfg.two_way and int(np.prod(self.ginfo.cells)) <= 2_000_000
        return self._on_root(lambda: NucleiModule.sample(self, t), field=self.cfg.two_way, fluid=mass)

    def summary(self, series):
        return self._on_root(lambda: NucleiModule.summary(self, series))

    def vtk_datasets(self, t: float) -> dict:
        """The nuclei stream from rank 0 only (one polydata of every nucleus, as on one rank)."""
        hv = self.solver.gathered(False)
        if not self.root:
            return {}
        with self._showing(hv, None):
            return NucleiModule.vtk_datasets(self, t)

    def state_dict(self) -> dict[str, np.ndarray]:
        """A one-rank checkpoint of the whole nuclei state (rank 0 writes it into the index file)."""
        hv = self.solver.gathered(True)
        if not self.root:
            return {}
        with self._showing(hv, None):
            return NucleiModule.state_dict(self)

    def load_state_dict(self, d: dict[str, np.ndarray]) -> None:
        """Any nuclei checkpoint (one-rank, or gathered from any rank count): keep the nuclei homed here."""
        s = self.solver
        used = int(np.asarray(d["counts"])[0])
        mine = np.flatnonzero(s.owners(s.home_of(np.asarray(d["pos"])[:used])) == self.dec.rank)
        local = dict(d)
        fresh = s.blank(s.capacity)
        for name in STATE_FIELDS + ("p_new",):
            fresh[name][: len(mine)] = np.asarray(d[name])[mine]
            local[name] = fresh[name]
        local["field"] = np.ascontiguousarray(self.dec.local_interior(np.asarray(d["field"])))
        super().load_state_dict(local)
        s.count = len(mine)
        for name in ("u_s", "gp_s", "om_s", "a_s"):  # the next sample sets them (as on one rank after a restart)
            getattr(s, name).zero_()
        s.migrate()  # the device's home cells decide (the host's floor agrees; this makes sure)


def make_module(case, device):
    """NucleiModule on one rank, DistributedNucleiModule under an MPI launcher with several ranks."""
    return DistributedNucleiModule(case, device) if parallel.size() > 1 else NucleiModule(case, device)


__all__ = ["DistributedNucleiModule", "DistributedNucleiSolver", "make_module"]
