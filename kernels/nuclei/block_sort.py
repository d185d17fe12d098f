"""Device-side helpers of the nuclei on MPI blocks (gpucav/nuclei/distributed.py): row gathers and scatters by
index (ghost rows, migrating nuclei, filling the slots they leave) and the two sort keys that order a block's own and ghost nuclei by (home cell, ident) with two stable radix sorts.

Pass 1 sorts the rows by ident (``ident_keys``), pass 2 stably by home cell in the block grown by the reach
(``cell_keys``), so that each cell's nuclei follow in ident order: one rank's (cell, slot) order, since one
rank's slots are its idents.  Rows with ``active`` 0 get the largest keys (they sort last and no cell holds
them).
"""
from __future__ import annotations

import functools
from types import SimpleNamespace

import warp as wp

f64 = wp.float64
LAST = 2147483647  # the pass-1 key of an inactive row


@functools.lru_cache(maxsize=None)
def block_sort_kernels() -> SimpleNamespace:
    ns = SimpleNamespace(module="gpucav_nuclei_block_sort", LAST=LAST)
    M = ns.module

    @wp.kernel(module=M, enable_backward=False)
    def take_f64(idx: wp.array(dtype=wp.int32), src: wp.array(dtype=f64), dst: wp.array(dtype=f64)):
        """dst[t] = src[idx[t]] (and so for the other row types below)."""
        t = wp.tid()
        dst[t] = src[idx[t]]

    @wp.kernel(module=M, enable_backward=False)
    def take_vec3d(idx: wp.array(dtype=wp.int32), src: wp.array(dtype=wp.vec3d), dst: wp.array(dtype=wp.vec3d)):
        t = wp.tid()
        dst[t] = src[idx[t]]

    @wp.kernel(module=M, enable_backward=False)
    def take_vec3i(idx: wp.array(dtype=wp.int32), src: wp.array(dtype=wp.vec3i), dst: wp.array(dtype=wp.vec3i)):
        t = wp.tid()
        dst[t] = src[idx[t]]

    @wp.kernel(module=M, enable_backward=False)
    def take_i32(idx: wp.array(dtype=wp.int32), src: wp.array(dtype=wp.int32), dst: wp.array(dtype=wp.int32)):
        t = wp.tid()
        dst[t] = src[idx[t]]

    @wp.kernel(module=M, enable_backward=False)
    def take_rows2d(idx: wp.array(dtype=wp.int32), src: wp.array2d(dtype=f64), dst: wp.array2d(dtype=f64)):
        """dst[t, c] = src[idx[t], c] (launch over dst's shape)."""
        t, c = wp.tid()
        dst[t, c] = src[idx[t], c]

    @wp.kernel(module=M, enable_backward=False)
    def put_f64(idx: wp.array(dtype=wp.int32), src: wp.array(dtype=f64), dst: wp.array(dtype=f64)):
        """dst[idx[t]] = src[t] (and so for the other row types below; idx without repeats)."""
        t = wp.tid()
        dst[idx[t]] = src[t]

    @wp.kernel(module=M, enable_backward=False)
    def put_vec3d(idx: wp.array(dtype=wp.int32), src: wp.array(dtype=wp.vec3d), dst: wp.array(dtype=wp.vec3d)):
        t = wp.tid()
        dst[idx[t]] = src[t]

    @wp.kernel(module=M, enable_backward=False)
    def put_vec3i(idx: wp.array(dtype=wp.int32), src: wp.array(dtype=wp.vec3i), dst: wp.array(dtype=wp.vec3i)):
        t = wp.tid()
        dst[idx[t]] = src[t]

    @wp.kernel(module=M, enable_backward=False)
    def put_i32(idx: wp.array(dtype=wp.int32), src: wp.array(dtype=wp.int32), dst: wp.array(dtype=wp.int32)):
        t = wp.tid()
        dst[idx[t]] = src[t]

    @wp.kernel(module=M, enable_backward=False)
    def put_rows2d(idx: wp.array(dtype=wp.int32), src: wp.array2d(dtype=f64), dst: wp.array2d(dtype=f64)):
        t, c = wp.tid()
        dst[idx[t], c] = src[t, c]

    ns.take = {wp.float64: take_f64, wp.vec3d: take_vec3d, wp.vec3i: take_vec3i, wp.int32: take_i32}
    ns.put = {wp.float64: put_f64, wp.vec3d: put_vec3d, wp.vec3i: put_vec3i, wp.int32: put_i32}
    ns.take_rows2d, ns.put_rows2d = take_rows2d, put_rows2d

    @wp.kernel(module=M, enable_backward=False)
    def ident_keys(ident: wp.array(dtype=wp.int32), active: wp.array(dtype=wp.int32), keys: wp.array(dtype=wp.int32),
                   values: wp.array(dtype=wp.int32)):
        """Pass 1: key = ident (LAST when inactive), value = row."""
        t = wp.tid()
        values[t] = t
        keys[t] = LAST
        if active[t] != 0:
            keys[t] = ident[t]

    @wp.kernel(module=M, enable_backward=False)
    def cell_keys(rows: wp.array(dtype=wp.int32), home: wp.array(dtype=wp.vec3i), active: wp.array(dtype=wp.int32),
                  elo: wp.vec3i, en: wp.vec3i, keys: wp.array(dtype=wp.int32), values: wp.array(dtype=wp.int32)):
        """Pass 2 (rows in ident order): key = home cell's index in the box [elo, elo + en) (the cell count when
        inactive), value = row."""
        t = wp.tid()
        b = rows[t]
        values[t] = b
        keys[t] = en[0] * en[1] * en[2]
        if active[b] != 0:
            h = home[b]
            keys[t] = ((h[2] - elo[2]) * en[1] + (h[1] - elo[1])) * en[0] + (h[0] - elo[0])

    ns.ident_keys, ns.cell_keys = ident_keys, cell_keys
    return ns


__all__ = ["block_sort_kernels", "LAST"]
