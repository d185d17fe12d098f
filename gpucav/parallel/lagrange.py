"""Lagrangian items (the nuclei) on a block decomposition: owners of cells, all-to-all record exchange,
and the wide ghost box a kernel stencil wider than the fluid halo needs.

Everything works on global cell indices and every rank's block (``Decomposition.blocks``), so a rank can
work out, without communication, which rank owns a cell and which part of its data another rank needs;
the data then moves in one ``alltoall`` (mpi4py, pickled NumPy arrays, host staged).  That also covers a
stencil that reaches past the next block (a neighbour's neighbour: narrow blocks, wide kernels).

Boxes are (lo, hi) tuples of global cell indices per axis in (x, y, z) order, hi exclusive; arrays are
(v, z, y, x) as everywhere in the fluid.  One rank: every function is the trivial no-op.
"""
from __future__ import annotations

import numpy as np

from . import Decomposition


def _box3(lo, hi, dim: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """A (lo, hi) box of ``dim`` axes padded to 3 (the single cell [0, 1) on the missing axes)."""
    return (tuple(int(x) for x in lo) + (0,) * (3 - dim), tuple(int(x) for x in hi) + (1,) * (3 - dim))


def intersect(a, b):
    """The common part of two boxes, or None."""
    lo = tuple(max(x, y) for x, y in zip(a[0], b[0]))
    hi = tuple(min(x, y) for x, y in zip(a[1], b[1]))
    return None if any(h <= l for l, h in zip(lo, hi)) else (lo, hi)


def box_slices(box, origin) -> tuple[slice, slice, slice]:
    """(z, y, x) slices of ``box`` in an array whose first cell is the global index ``origin``."""
    return tuple(slice(box[0][a] - origin[a], box[1][a] - origin[a]) for a in (2, 1, 0))


class CellOwners:
    """Which rank owns a global cell: the blocks' cut positions per axis and the rank of each block."""

    def __init__(self, dec: Decomposition):
        self.dec = dec
        dim = dec.grid.dim
        self.blocks = [_box3(lo, hi, dim) for lo, hi in dec.blocks]
        self.cuts = [np.array(sorted({b[0][a] for b in self.blocks})) for a in range(3)]
        table = np.full(tuple(len(c) for c in self.cuts), -1, dtype=np.int64)
        for r, b in enumerate(self.blocks):
            table[tuple(int(np.searchsorted(self.cuts[a], b[0][a])) for a in range(3))] = r
        self.table = table

    def __call__(self, cells: np.ndarray) -> np.ndarray:
        """Owner rank of every row (i, j, k) of ``cells`` (global indices inside the grid)."""
        cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
        idx = tuple(np.searchsorted(self.cuts[a], cells[:, a], side="right") - 1 for a in range(3))
        return self.table[idx]


def inside(cells: np.ndarray, box) -> np.ndarray:
    """Rows (i, j, k) of ``cells`` that lie in ``box``."""
    cells = np.asarray(cells).reshape(-1, 3)
    return np.all((cells >= np.asarray(box[0])) & (cells < np.asarray(box[1])), axis=1)


def reach_box(box, reach: int, cells: tuple[int, int, int]):
    """``box`` grown by ``reach`` cells on every side, clipped to the grid [0, cells)."""
    return (tuple(max(box[0][a] - reach, 0) for a in range(3)),
            tuple(min(box[1][a] + reach, cells[a]) for a in range(3)))


def exchange(dec: Decomposition, outgoing: dict[int, object]) -> list:
    """Send ``outgoing[r]`` to rank r (missing: nothing) and return what every rank sent here, in rank order
    (None where it sent nothing).  Collective: every rank calls it, the same number of times."""
    if dec.comm is None:
        return [outgoing.get(0)]
    return dec.comm.alltoall([outgoing.get(r) for r in range(dec.size)])


def provided_box(dec: Decomposition, rank: int, ghost: int):
    """The cells whose values ``rank`` holds for the others: its block, grown by ``ghost`` cells at the
    sides on the grid's faces (the ghost layer that its boundary fill computed).  Over all ranks these
    boxes tile [-ghost, n + ghost) of every axis of the grid."""
    dim = dec.grid.dim
    lo, hi = _box3(*dec.blocks[rank], dim)
    n = tuple(dec.grid.cells) + (1,) * (3 - dim)
    g = [ghost if a < dim else 0 for a in range(3)]
    return (tuple(lo[a] - (g[a] if lo[a] == 0 else 0) for a in range(3)),
            tuple(hi[a] + (g[a] if hi[a] == n[a] else 0) for a in range(3)))


def wide_box(dec: Decomposition, rank: int, width: int, ghost: int):
    """``rank``'s block grown by ``width`` cells, clipped to the grid plus its ``ghost`` layer."""
    dim = dec.grid.dim
    lo, hi = _box3(*dec.blocks[rank], dim)
    n = tuple(dec.grid.cells) + (1,) * (3 - dim)
    return (tuple(max(lo[a] - width, -ghost) if a < dim else 0 for a in range(3)),
            tuple(min(hi[a] + width, n[a] + ghost) if a < dim else 1 for a in range(3)))


def gather_wide(dec: Decomposition, piece, nvar: int, width: int, ghost: int = 1, dtype=np.float64):
    """This rank's block grown by ``width`` cells, (nvar, z, y, x), from every rank's data: ``piece(box)``
    returns this rank's values (nvar, z, y, x) on a box inside its ``provided_box``, and is asked only for
    the parts some rank's wide box needs (on a GPU: small device-to-host copies).  Returns (array, box);
    cells outside the grid and its ghost layer are 0.  Collective."""
    me = dec.rank
    mine = provided_box(dec, me, ghost)
    out = {}
    for r in range(dec.size):
        part = intersect(mine, wide_box(dec, r, width, ghost))
        if part is not None:
            out[r] = (part, np.ascontiguousarray(piece(part), dtype=dtype))
    want = wide_box(dec, me, width, ghost)
    shape = tuple(want[1][a] - want[0][a] for a in (2, 1, 0))
    wide = np.zeros((nvar,) + shape, dtype=dtype)
    for got in exchange(dec, out):
        if got is not None:
            box, values = got
            wide[(slice(None),) + box_slices(box, want[0])] = values
    return wide, want


__all__ = ["CellOwners", "box_slices", "exchange", "gather_wide", "inside", "intersect", "provided_box",
           "reach_box", "wide_box"]
