"""The nuclei's sampling and deposit on one block of an MPI decomposition (gpucav/nuclei/distributed.py).

The same discrete operations as the one-rank sample and deposit of projection.py, term for term and in
the same order, so that a block computes bitwise what the whole grid
computes; they differ only in where the numbers sit:

* indices stay global (kernel weights, folds at the grid's faces and the per-axis normalisers see the
  whole grid's lo, dx and cell counts); ``off`` turns a global cell index into an index of a local array;
* ``sample_fluid_block`` reads p, u and the deposited void fraction from one ``wide`` array
  (v = 0 p, 1..3 u, 4 alpha) that covers the block grown by the stencil reach + 1 (the gradient's
  neighbour), filled from the neighbouring blocks (gpucav.parallel.lagrange.gather_wide), and the cell
  differences ``dd`` that ``wide_differences`` makes of it (projection's ``cell_differences``, on every wide cell
  with both neighbours in the wide box);
* ``deposit_gather_block`` gathers into the block's own cells from the owned and ghost nuclei, given
  as projection's DepositRows sorted by (home cell, ident) (projection's ``deposit_rows``, the one-rank
  kernel) with ``start``/``end`` per cell of the block grown by the reach: the one-rank order, since one
  rank's slots are its idents.

``sample_fluid_block`` calls projection.py's ``sample_stencil``, the per-nucleus sampler of the one-rank
``sample_fluid_sorted``; ``deposit_gather_block`` calls ``gather_cell``, whose per-nucleus term is the
``gather_one`` that the one-rank deposit (``deposit_gather_near`` / ``gather_cell_rows``) also calls.  So a
change of the per-nucleus arithmetic lands in both; the loops over the cells' nuclei are two (per cell here,
per row of cells on one rank) and must keep summing in the same order (tests/test_mpi_nuclei.py is bitwise).
"""
from __future__ import annotations

import functools
from types import SimpleNamespace

import warp as wp

from . import kernels_for
from .projection import DepositRows

f64 = wp.float64


@functools.lru_cache(maxsize=None)
def block_kernels_for(real) -> SimpleNamespace:
    base = kernels_for(real)
    ns = SimpleNamespace(real=real, module=f"gpucav_nuclei_blocks_{real.__name__}")
    M = ns.module
    sample_stencil, gather_cell, cell_differences = base.sample_stencil, base.gather_cell, base.cell_differences

    @wp.kernel(module=M, enable_backward=False)
    def sample_fluid_block(wide: wp.array4d(dtype=f64), dd: wp.array4d(dtype=f64), pos: wp.array(dtype=wp.vec3d),
                           active: wp.array(dtype=wp.int32), sigma: wp.array(dtype=f64),
                           home: wp.array(dtype=wp.vec3i), znorm: wp.array(dtype=wp.vec3d), lo: wp.vec3d,
                           dx: wp.vec3d, n: wp.vec3i, off: wp.vec3i, smax: int,
                           p_s: wp.array(dtype=f64), u_s: wp.array(dtype=wp.vec3d), gp_s: wp.array(dtype=wp.vec3d),
                           om_s: wp.array(dtype=wp.vec3d), a_s: wp.array(dtype=f64)):
        """projection.sample_fluid with p = wide[0], u = wide[1..3], alpha = wide[4] and the cell differences dd (of
        wide, wide_differences) at global index + off."""
        sample_stencil(wp.tid(), wide, 0, 1, off, wide, 4, off, dd, off, pos, active, sigma, home, znorm, lo, dx, n,
                       smax, p_s, u_s, gp_s, om_s, a_s)

    @wp.kernel(module=M, enable_backward=False)
    def wide_differences(wide: wp.array4d(dtype=f64), dx: wp.vec3d, dd: wp.array4d(dtype=f64)):
        """projection.cell_differences of the wide array's cells that have both neighbours in it (launch over its
        shape less 2 per axis: the sample reads cells within the reach, one inside the wide box's edge)."""
        k, j, i = wp.tid()
        cell_differences(wide, 0, 1, i + 1, j + 1, k + 1, wp.vec3i(0, 0, 0), dx, dd)

    @wp.kernel(module=M, enable_backward=False)
    def deposit_gather_block(start: wp.array(dtype=wp.int32), end: wp.array(dtype=wp.int32),
                             rows: DepositRows, dx: wp.vec3d, n: wp.vec3i, reach: int, blo: wp.vec3i,
                             elo: wp.vec3i, en: wp.vec3i, field: wp.array4d(dtype=f64)):
        """projection.deposit_gather for the block cell (k, j, i) = global (k, j, i) + blo; the rows (projection's
        deposit_rows of the own and ghost nuclei) are sorted by home cell, then ident, and start/end index the
        cells of the box [elo, elo + en)."""
        k, j, i = wp.tid()
        gather_cell(k, j, i, blo, start, end, elo, en, rows, dx, n, reach, field)

    ns.sample_fluid_block, ns.deposit_gather_block = sample_fluid_block, deposit_gather_block
    ns.wide_differences = wide_differences
    return ns


__all__ = ["block_kernels_for"]
