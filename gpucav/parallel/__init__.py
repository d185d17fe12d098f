"""MPI domain decomposition (mpi4py): ranks, Cartesian blocks of a Grid, halo exchange, gathers.

A floor below the module packages (it imports gpucav.grid and gpucav.kernels only).  mpi4py is optional:
it is imported only when the process was started by an MPI launcher with more than one rank
(``mpirun -n N gpucav run CASE``), so that a plain run never initialises MPI.  Everything here is a
no-op for one rank.

Blocks.  The global grid's cells are split per axis into ``MPI.Compute_dims`` blocks of nearly equal
size (the first ``n mod p`` blocks get one cell more).  A block's padded face coordinates and MUSCL
slope weights are slices of the global grid's, so that every kernel sees, in a block, exactly the
numbers it sees in the one-rank run: ghost cells at an internal side are the neighbour's real cells.
With the state's halo exchanged once per boundary fill and dt a global minimum, a decomposed fluid run
is bitwise equal to the one-rank run.
"""
from __future__ import annotations

import functools
import itertools
import os
from dataclasses import dataclass, field

import numpy as np
import warp as wp

from ..grid import Grid
from ..kernels.parallel import halo_kernels_for
from ..schema import ConfigError

#: environment variables that MPI launchers set to the world size (MPICH/Hydra, Open MPI, Slurm's PMI)
_SIZE_VARS = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_SIZE")


def launched_size() -> int:
    """World size announced by the launcher's environment (1 when not started by mpirun/mpiexec)."""
    for var in _SIZE_VARS:
        v = os.environ.get(var)
        if v and v.isdigit():
            return int(v)
    return 1


class ParallelError(ConfigError):
    """A decomposition that cannot work (a ConfigError: the CLI turns it into exit code 2)."""


@functools.lru_cache(maxsize=None)
def world():
    """mpi4py's COMM_WORLD when launched with more than one rank, else None (no MPI initialisation)."""
    if launched_size() <= 1:
        return None
    try:
        from mpi4py import MPI  # optional dependency, imported only under an MPI launcher
    except ImportError as e:  # pragma: no cover - depends on the installation
        raise ParallelError("parallel: started by an MPI launcher but mpi4py is not installed "
                            "(pip install 'gpucav[mpi]')") from e
    comm = MPI.COMM_WORLD
    return comm if comm.Get_size() > 1 else None


def rank() -> int:
    c = world()
    return 0 if c is None else c.Get_rank()


def size() -> int:
    c = world()
    return 1 if c is None else c.Get_size()


def split_cells(n: int, parts: int) -> list[tuple[int, int]]:
    """[lo, hi) cell ranges of ``parts`` nearly equal blocks of n cells (the first n % parts get one more)."""
    base, extra = divmod(n, parts)
    out, lo = [], 0
    for p in range(parts):
        hi = lo + base + (1 if p < extra else 0)
        out.append((lo, hi))
        lo = hi
    return out


def choose_dims(cells: tuple[int, ...], nranks: int, halo: int) -> list[int]:
    """Blocks per axis: MPI's balanced factorisation, larger factors on the axes with more cells; every
    block needs at least ``halo`` cells per split axis so that its ghosts come from one neighbour."""
    dim = len(cells)
    factors = sorted(_balanced_factors(nranks, dim), reverse=True)
    order = sorted(range(dim), key=lambda a: -cells[a])
    dims = [1] * dim
    for a, f in zip(order, factors):
        dims[a] = f
    for a in range(dim):
        if dims[a] > 1 and cells[a] // dims[a] < halo:
            raise ParallelError(f"parallel: {nranks} ranks split axis {'xyz'[a]} ({cells[a]} cells) into "
                                f"{dims[a]} blocks of fewer than {halo} cells; use fewer ranks")
    return dims


def _balanced_factors(n: int, k: int) -> list[int]:
    """n as a product of k factors as equal as possible (what MPI_Dims_create does), without MPI."""
    primes, m, p = [], n, 2
    while p * p <= m:
        while m % p == 0:
            primes.append(p)
            m //= p
        p += 1
    if m > 1:
        primes.append(m)
    dims = [1] * k
    for q in sorted(primes, reverse=True):
        dims[dims.index(min(dims))] *= q
    return dims


class BlockGrid(Grid):
    """The block [lo, hi) of a global Grid: same geometry, padded faces and slope weights sliced from it."""

    def __init__(self, parent: Grid, lo: tuple[int, ...], hi: tuple[int, ...]):
        self.parent, self.lo, self.hi = parent, tuple(lo), tuple(hi)
        faces = tuple(parent.faces[a][lo[a]: hi[a] + 1] for a in range(parent.dim))
        super().__init__(faces, parent.geometry, parent.halo, parent.device)

    def _pad(self, a: int) -> np.ndarray:
        if a >= self.dim:
            return np.array([0.0, 1.0])
        h = self.halo
        return self.parent.padded_faces[a][self.lo[a]: self.hi[a] + 2 * h + 1].copy()

    def slope_weights(self, a: int, periodic: bool = False) -> np.ndarray:
        if a >= self.dim:
            return np.ones(2)
        h = self.halo
        w = self.parent.slope_weights(a, periodic).reshape(-1, 2)
        return w[self.lo[a]: self.hi[a] + 2 * h].reshape(-1).copy()


@dataclass
class Decomposition:
    """This rank's block of a global grid and its neighbours; ``comm`` None means one rank (no-op)."""

    grid: Grid                      # the global grid
    periodic: tuple[bool, ...]      # per axis
    comm: object | None = None      # an mpi4py Cartcomm, or None
    dims: tuple[int, ...] = ()
    coords: tuple[int, ...] = ()
    lo: tuple[int, ...] = ()
    hi: tuple[int, ...] = ()
    neighbours: dict = field(default_factory=dict)  # (axis, side) -> rank (side 0 = low, 1 = high)
    blocks: list = field(default_factory=list)      # every rank's (lo, hi), by rank

    @classmethod
    def create(cls, grid: Grid, periodic: tuple[bool, ...], comm=None) -> "Decomposition":
        comm = world() if comm is None else comm
        dim = grid.dim
        if comm is None or comm.Get_size() == 1:
            return cls(grid, tuple(periodic), None, (1,) * dim, (0,) * dim, (0,) * dim, grid.cells,
                       {}, [((0,) * dim, grid.cells)])
        n = comm.Get_size()
        dims = choose_dims(grid.cells, n, grid.halo)
        cart = comm.Create_cart(dims, periods=list(periodic), reorder=False)
        coords = tuple(cart.Get_coords(cart.Get_rank()))
        ranges = [split_cells(grid.cells[a], dims[a]) for a in range(dim)]
        lo = tuple(ranges[a][coords[a]][0] for a in range(dim))
        hi = tuple(ranges[a][coords[a]][1] for a in range(dim))
        nb = {}
        for a in range(dim):
            src, dst = cart.Shift(a, 1)  # src: the low neighbour, dst: the high neighbour
            nb[(a, 0)], nb[(a, 1)] = src, dst
        blocks = []
        for r in range(n):
            c = cart.Get_coords(r)
            blocks.append((tuple(ranges[a][c[a]][0] for a in range(dim)),
                           tuple(ranges[a][c[a]][1] for a in range(dim))))
        return cls(grid, tuple(periodic), cart, tuple(dims), coords, lo, hi, nb, blocks)

    # ------------------------------------------------------------- queries
    @property
    def active(self) -> bool:
        return self.comm is not None

    @property
    def rank(self) -> int:
        return 0 if self.comm is None else self.comm.Get_rank()

    @property
    def size(self) -> int:
        return 1 if self.comm is None else self.comm.Get_size()

    def internal(self, axis: int, side: int) -> bool:
        """True when this side of the block faces another block (or this block across a periodic wrap)."""
        if self.comm is None:
            return False
        r = self.neighbours.get((axis, side))
        return r is not None and r >= 0 and (self.dims[axis] > 1)

    def block_grid(self) -> Grid:
        return self.grid if self.comm is None else BlockGrid(self.grid, self.lo, self.hi)

    def owns_global_cell(self, idx: tuple[int, ...]) -> bool:
        return all(self.lo[a] <= idx[a] < self.hi[a] for a in range(self.grid.dim))

    # ---------------------------------------------------------- reductions
    def allreduce(self, x: float, op: str):
        if self.comm is None:
            return x
        from_op = {"min": _mpi().MIN, "max": _mpi().MAX, "sum": _mpi().SUM}[op]
        return self.comm.allreduce(x, op=from_op)

    def allreduce_array(self, a: np.ndarray, op: str = "sum") -> np.ndarray:
        if self.comm is None:
            return a
        out = np.empty_like(a)
        self.comm.Allreduce(np.ascontiguousarray(a), out, op={"min": _mpi().MIN, "max": _mpi().MAX,
                                                               "sum": _mpi().SUM}[op])
        return out

    def gather_interior(self, local: np.ndarray, root: int | None = None) -> np.ndarray | None:
        """The global interior array (..., nk, nj, ni) from every rank's interior block (..., k, j, i):
        on every rank (root None) or on ``root`` only (None elsewhere)."""
        if self.comm is None:
            return local
        pieces = self.comm.allgather(local) if root is None else self.comm.gather(local, root=root)
        if pieces is None:
            return None
        lead = local.shape[:-3]
        n3 = tuple(self.grid.cells) + (1,) * (3 - self.grid.dim)
        out = np.empty(lead + (n3[2], n3[1], n3[0]), dtype=local.dtype)
        for (lo, hi), p in zip(self.blocks, pieces):
            out[(...,) + _box(lo, hi, self.grid.dim)] = p
        return out

    def local_interior(self, global_interior: np.ndarray) -> np.ndarray:
        """This rank's block of a global interior array (..., nk, nj, ni)."""
        if self.comm is None:
            return global_interior
        return global_interior[(...,) + _box(self.lo, self.hi, self.grid.dim)]


def _box(lo, hi, dim) -> tuple:
    """The (k, j, i) slices of the block [lo, hi) (axes beyond dim: the single cell)."""
    s = [slice(lo[a], hi[a]) if a < dim else slice(0, 1) for a in range(3)]
    return s[2], s[1], s[0]


@functools.lru_cache(maxsize=None)
def _mpi():
    from mpi4py import MPI  # only reached with an active communicator
    return MPI


class HaloExchange:
    """Fills the ghost layers of a padded 4D field (v, k, j, i) at the internal sides of a block from the
    neighbours' interior cells, one axis after the other over the whole padded transverse extent (so edge
    and corner ghosts come out right as well).  Host staging: packed on the device, sent as NumPy buffers
    (on the CPU the Warp buffers are the NumPy arrays, no copy).  ``fill`` blocks; ``start`` posts every message
    at once (faces, edges and corners to their own ranks, _direction_plan) and returns a PendingHalo whose
    ``finish()`` waits and unpacks: the same ghost values, bitwise."""

    def __init__(self, dec: Decomposition, block: Grid, nvar: int, real, device: str):
        self.dec, self.g, self.device, self.nvar, self.real = dec, block, device, nvar, real
        self.k = halo_kernels_for(real)
        self.np_real = np.float64 if real is wp.float64 else np.float32
        self.plan = []  # per axis: (axis, boxes) with send/recv boxes for both directions
        h = block.halo
        ext = block.extent  # padded (x, y, z)
        for a in range(block.dim):
            if not (dec.internal(a, 0) or dec.internal(a, 1)):
                continue
            n = block.cells[a]
            # boxes as (start per axis x,y,z; size per axis x,y,z)
            def box(start_a):
                st = [0, 0, 0]
                sz = list(ext)
                st[a], sz[a] = start_a, h
                return tuple(st), tuple(sz)
            send_lo, recv_lo = box(h), box(0)              # low interior slab, low ghosts
            send_hi, recv_hi = box(n), box(n + h)          # high interior slab, high ghosts
            shape = (nvar, box(0)[1][2], box(0)[1][1], box(0)[1][0])
            bufs = [wp.zeros(shape, dtype=real, device=device) for _ in range(2)]
            host = [np.empty(shape, dtype=self.np_real) for _ in range(2)]
            self.plan.append((a, send_lo, recv_lo, send_hi, recv_hi, bufs, host))

    def _pack(self, w, box, buf):
        (i0, j0, k0), (nx, ny, nz) = box
        wp.launch(self.k.pack_box, dim=(nz, ny, nx), device=self.device, inputs=[w, i0, j0, k0], outputs=[buf])

    def _unpack(self, buf, box, w, add=0):
        (i0, j0, k0), (nx, ny, nz) = box
        wp.launch(self.k.unpack_box, dim=(nz, ny, nx), device=self.device, inputs=[buf, i0, j0, k0, add],
                  outputs=[w])

    def fill(self, w) -> None:
        """Exchange the ghosts of ``w`` with the neighbours (every rank must call it, same order)."""
        if not self.plan:
            return
        dec = self.dec
        comm = dec.comm
        for a, send_lo, recv_lo, send_hi, recv_hi, bufs, host in self.plan:
            lo_nb, hi_nb = dec.neighbours[(a, 0)], dec.neighbours[(a, 1)]
            # up: my high interior slab -> the high neighbour's low ghosts, while the low neighbour's high slab
            # arrives in my low ghosts; down: the mirror image.  A missing neighbour is MPI.PROC_NULL (a no-op).
            for send_box, recv_box, dst, src, side in ((send_hi, recv_lo, hi_nb, lo_nb, 0),
                                                       (send_lo, recv_hi, lo_nb, hi_nb, 1)):
                self._pack(w, send_box, bufs[0])
                sendbuf = np.ascontiguousarray(bufs[0].numpy())  # a view on the CPU, a copy from CUDA
                comm.Sendrecv(sendbuf, dest=dst, sendtag=10 + a, recvbuf=host[1], source=src, recvtag=10 + a)
                if dec.internal(a, side):
                    bufs[1].assign(host[1])
                    self._unpack(bufs[1], recv_box, w)

    # ------------------------------------------------------------ overlapped
    def _direction_plan(self):
        """The messages of the nonblocking exchange (start / PendingHalo.finish), built on first use.

        The blocking ``fill`` sends each axis' slabs over the whole padded transverse extent, one axis after the
        other, so that edge and corner ghosts arrive through two or three hops.  That chain cannot be posted at
        once, so the nonblocking exchange sends each edge and corner directly: one message per direction d in
        {-1, 0, 1}^D (d != 0) whose non-zero entries all point at internal sides, from the rank at coords + d.
        Along the axes where d_a != 0 the box is the h ghost layers on that side; along the others it spans the
        interior plus the ghosts of the physical sides (never those of an internal side: another direction's
        message brings those).  Traced through the blocking chain, every ghost cell ends up holding the cell of
        the rank at coords + d_I (d_I: its directions toward internal sides) that this box names, and that cell
        is interior or a physical ghost there, filled before the exchange starts; so the boxes partition the
        ghosts that face another block, every message can be packed and posted at once, and w ends bitwise as
        the blocking fill leaves it (tests/test_mpi.py::test_overlapped_halo_equals_blocking checks the whole
        padded array, corners included; the viscous halo gradients read edge ghosts)."""
        if getattr(self, "_dirs", None) is not None:
            return self._dirs
        dec, g, h = self.dec, self.g, self.g.halo
        ext = g.extent
        dirs = []
        for d in itertools.product((-1, 0, 1), repeat=g.dim):
            if not any(d) or any(d[a] and not dec.internal(a, 0 if d[a] < 0 else 1) for a in range(g.dim)):
                continue
            recv_st, send_st, size = [0, 0, 0], [0, 0, 0], list(ext)
            for a in range(g.dim):
                n = g.cells[a]
                if d[a] < 0:
                    recv_st[a], send_st[a], size[a] = 0, h, h
                elif d[a] > 0:
                    recv_st[a], send_st[a], size[a] = n + h, n, h
                else:
                    lo = h if dec.internal(a, 0) else 0
                    hi = n + h if dec.internal(a, 1) else n + 2 * h
                    recv_st[a] = send_st[a] = lo
                    size[a] = hi - lo
            coords = [dec.coords[a] + d[a] for a in range(g.dim)]
            partner = dec.comm.Get_cart_rank(coords)  # periodic axes wrap; others are in range (internal sides)
            # the tag names the direction as its receiver sees it: mine is d; what I send the partner arrives from -d
            recv_tag = 200 + _direction_code(d)
            send_tag = 200 + _direction_code(tuple(-x for x in d))
            shape = (self.nvar, size[2], size[1], size[0])
            dirs.append(_Direction(partner, recv_tag, send_tag, (tuple(recv_st), tuple(size)),
                                   (tuple(send_st), tuple(size)), *self._buffers(shape)))
        self._dirs = dirs
        return dirs

    def _buffers(self, shape):
        """(device send, device receive, host send, host receive) buffers of one message: on the CPU the host
        buffers are the device arrays' NumPy views; on CUDA pinned host arrays, so that the copies are async."""
        dev_send = wp.zeros(shape, dtype=self.real, device=self.device)
        dev_recv = wp.zeros(shape, dtype=self.real, device=self.device)
        if not wp.get_device(self.device).is_cuda:
            return dev_send, dev_recv, dev_send, dev_recv
        host = [wp.zeros(shape, dtype=self.real, device="cpu", pinned=True) for _ in range(2)]
        return dev_send, dev_recv, host[0], host[1]

    def start(self, w) -> "PendingHalo":
        """Begin the exchange of ``w``'s ghosts at the internal sides (every rank must call it, same order): pack
        every message on the device, copy the buffers to the host, post the receives and sends, and return at
        once; ``finish()`` of the returned handle waits and unpacks.  Until then the ghosts behind internal
        sides hold their old values, and nothing may write the cells that are sent (interior slabs, physical
        ghosts).  On CUDA the device work launched before finish() runs while the messages travel."""
        dirs = self._direction_plan()
        if not dirs:
            return PendingHalo(self, w, [])
        for m in dirs:
            self._pack(w, m.send_box, m.dev_send)
        cuda = wp.get_device(self.device).is_cuda
        if cuda:
            for m in dirs:
                wp.copy(m.host_send, m.dev_send)
            wp.synchronize_device(self.device)  # the packed buffers are on the host before they are sent
        comm = self.dec.comm
        reqs = [comm.Irecv(m.host_recv.numpy(), source=m.partner, tag=m.recv_tag) for m in dirs]
        reqs += [comm.Isend(m.host_send.numpy(), dest=m.partner, tag=m.send_tag) for m in dirs]
        return PendingHalo(self, w, reqs)


def _direction_code(d: tuple[int, ...]) -> int:
    """A direction in {-1, 0, 1}^D as a number in [0, 27) (the message tag's offset)."""
    return sum((x + 1) * 3 ** a for a, x in enumerate(d))


@dataclass
class _Direction:
    """One message of the overlapped exchange: the partner rank, tags, boxes ((start), (size) per x, y, z)."""

    partner: int
    recv_tag: int
    send_tag: int
    recv_box: tuple
    send_box: tuple
    dev_send: object
    dev_recv: object
    host_send: object
    host_recv: object


class PendingHalo:
    """An exchange started by HaloExchange.start: ``finish()`` waits for every message and unpacks them in the
    plan's fixed order (the boxes are disjoint, so the order only keeps the launches reproducible)."""

    def __init__(self, ex: HaloExchange, w, requests: list):
        self.ex, self.w, self.requests, self.done = ex, w, requests, not requests

    def finish(self) -> None:
        if self.done:
            return
        _mpi().Request.Waitall(self.requests)
        ex, cuda = self.ex, wp.get_device(self.ex.device).is_cuda
        for m in ex._direction_plan():
            if cuda:
                wp.copy(m.dev_recv, m.host_recv)  # pinned -> device, in stream order before the unpack
            ex._unpack(m.dev_recv, m.recv_box, self.w)
        self.done = True


def fill_interior_blocks(dec: Decomposition, parts: list[tuple[tuple, tuple, np.ndarray]]) -> np.ndarray:
    """This rank's interior (..., k, j, i) assembled from pieces (lo, hi, array) of any decomposition that
    together cover the global grid (a restart on another rank count); raises if a cell is left uncovered."""
    dim = dec.grid.dim
    lead = parts[0][2].shape[:-3]
    n = [dec.hi[a] - dec.lo[a] if a < dim else 1 for a in range(3)]
    out = np.empty(lead + (n[2], n[1], n[0]), dtype=parts[0][2].dtype)
    covered = np.zeros((n[2], n[1], n[0]), dtype=bool)
    for plo, phi, arr in parts:
        lo = [max(plo[a], dec.lo[a]) if a < dim else 0 for a in range(3)]
        hi = [min(phi[a], dec.hi[a]) if a < dim else 1 for a in range(3)]
        if any(hi[a] <= lo[a] for a in range(3)):
            continue
        src = tuple(slice(lo[a] - (plo[a] if a < dim else 0), hi[a] - (plo[a] if a < dim else 0)) for a in (2, 1, 0))
        dst = tuple(slice(lo[a] - (dec.lo[a] if a < dim else 0), hi[a] - (dec.lo[a] if a < dim else 0))
                    for a in (2, 1, 0))
        out[(...,) + dst] = arr[(...,) + src]
        covered[dst] = True
    ok = bool(covered.all())
    if dec.comm is not None:  # collective, so that every rank raises (none is left waiting in the next call)
        ok = bool(dec.comm.allreduce(int(ok), op=_mpi().MIN))
    if not ok:
        raise ParallelError("restart: the checkpoint pieces do not cover every rank's block")
    return out


def whole_from_pieces(grid: Grid, pieces: list[dict], dtype) -> np.ndarray:
    """A one-rank padded state (v, k, j, i) from the ``block_pieces`` of an MPI checkpoint (ghosts zero)."""
    dim = grid.dim
    whole = Decomposition(grid, (False,) * dim, None, (1,) * dim, (0,) * dim, (0,) * dim, grid.cells)
    parts = [(tuple(int(x) for x in p["block_lo"]), tuple(int(x) for x in p["block_hi"]), p["block_q"])
             for p in pieces]
    interior = fill_interior_blocks(whole, parts)
    pad = np.zeros(interior.shape[:1] + grid.array_shape, dtype=dtype)
    grid.interior(pad)[...] = interior
    return pad


__all__ = ["whole_from_pieces", "BlockGrid", "Decomposition", "HaloExchange", "ParallelError", "PendingHalo", "choose_dims", "fill_interior_blocks",
           "launched_size", "rank", "size", "split_cells", "world"]
