"""The nuclei's sampling and deposit on one block of an MPI decomposition (gpucav/nuclei/distributed.py).

The same discrete operations as ``sample_fluid`` and ``deposit_gather`` of projection.py, term for term
and in the same order, so that a block computes bitwise what the whole grid computes; they differ only
in where the numbers sit:

* indices stay global (kernel weights, folds at the grid's faces and the per-axis normalisers see the
  whole grid's lo, dx and cell counts); ``off`` turns a global cell index into an index of a local array;
* ``sample_fluid_block`` reads p, u and the deposited void fraction from one ``wide`` array
  (v = 0 p, 1..3 u, 4 alpha) that covers the block grown by the stencil reach + 1 (the gradient's
  neighbour), filled from the neighbouring blocks (gpucav.parallel.lagrange.gather_wide);
* ``deposit_gather_block`` gathers into the block's own cells from the owned and ghost nuclei, given
  already sorted by (home cell, ident) with ``start``/``end`` per cell of the block grown by the reach:
  the one-rank order, since one rank's slots are its idents.

Helper functions (fold, gauss, half_width, axis_share, deposited_radius) are projection.py's own.
"""
from __future__ import annotations

import functools
from types import SimpleNamespace

import warp as wp

from . import kernels_for

f64 = wp.float64


@functools.lru_cache(maxsize=None)
def block_kernels_for(real) -> SimpleNamespace:
    base = kernels_for(real)
    ns = SimpleNamespace(real=real, module=f"gpucav_nuclei_blocks_{real.__name__}")
    M = ns.module
    fold, fold_sign, gauss, half_width, axis_share = (base.fold, base.fold_sign, base.gauss, base.half_width,
                                                      base.axis_share)
    deposited_radius = base.deposited_radius

    @wp.func(module=M)
    def wv(wide: wp.array4d(dtype=f64), v: int, i: int, j: int, k: int, off: wp.vec3i):
        return wide[v, k + off[2], j + off[1], i + off[0]]

    @wp.kernel(module=M, enable_backward=False)
    def sample_fluid_block(wide: wp.array4d(dtype=f64), pos: wp.array(dtype=wp.vec3d),
                           active: wp.array(dtype=wp.int32), sigma: wp.array(dtype=f64),
                           home: wp.array(dtype=wp.vec3i), znorm: wp.array(dtype=wp.vec3d), lo: wp.vec3d,
                           dx: wp.vec3d, n: wp.vec3i, off: wp.vec3i, smax: int,
                           p_s: wp.array(dtype=f64), u_s: wp.array(dtype=wp.vec3d), gp_s: wp.array(dtype=wp.vec3d),
                           om_s: wp.array(dtype=wp.vec3d), a_s: wp.array(dtype=f64)):
        """projection.sample_fluid with p = wide[0], u = wide[1..3], alpha = wide[4] at global index + off."""
        b = wp.tid()
        if active[b] == 0:
            return
        x = pos[b]
        sig = sigma[b]
        hc = home[b]
        z = znorm[b]
        sx = half_width(sig, dx[0], smax)
        sy = half_width(sig, dx[1], smax)
        sz = half_width(sig, dx[2], smax)
        p = f64(0.0)
        al = f64(0.0)
        u = wp.vec3d(f64(0.0), f64(0.0), f64(0.0))
        gp = wp.vec3d(f64(0.0), f64(0.0), f64(0.0))
        om = wp.vec3d(f64(0.0), f64(0.0), f64(0.0))
        for kk in range(hc[2] - sz, hc[2] + sz + 1):
            ez = gauss(kk, lo[2], dx[2], x[2], sig) / z[2]
            k = fold(kk, n[2])
            s2 = fold_sign(kk, n[2])
            for jj in range(hc[1] - sy, hc[1] + sy + 1):
                ey = gauss(jj, lo[1], dx[1], x[1], sig) / z[1]
                j = fold(jj, n[1])
                s1 = fold_sign(jj, n[1])
                for ii in range(hc[0] - sx, hc[0] + sx + 1):
                    e = gauss(ii, lo[0], dx[0], x[0], sig) / z[0] * ey * ez
                    i = fold(ii, n[0])
                    s0 = fold_sign(ii, n[0])
                    p += e * wv(wide, 0, i, j, k, off)
                    al += e * wv(wide, 4, i, j, k, off)
                    sg = wp.vec3d(s0, s1, s2)
                    for d in range(3):
                        u[d] = u[d] + e * sg[d] * wv(wide, 1 + d, i, j, k, off)
                    gp[0] = gp[0] + e * s0 * (wv(wide, 0, i + 1, j, k, off) - wv(wide, 0, i - 1, j, k, off)) / (f64(2.0) * dx[0])
                    gp[1] = gp[1] + e * s1 * (wv(wide, 0, i, j + 1, k, off) - wv(wide, 0, i, j - 1, k, off)) / (f64(2.0) * dx[1])
                    gp[2] = gp[2] + e * s2 * (wv(wide, 0, i, j, k + 1, off) - wv(wide, 0, i, j, k - 1, off)) / (f64(2.0) * dx[2])
                    dwdy = (wv(wide, 3, i, j + 1, k, off) - wv(wide, 3, i, j - 1, k, off)) / (f64(2.0) * dx[1])
                    dvdz = (wv(wide, 2, i, j, k + 1, off) - wv(wide, 2, i, j, k - 1, off)) / (f64(2.0) * dx[2])
                    dudz = (wv(wide, 1, i, j, k + 1, off) - wv(wide, 1, i, j, k - 1, off)) / (f64(2.0) * dx[2])
                    dwdx = (wv(wide, 3, i + 1, j, k, off) - wv(wide, 3, i - 1, j, k, off)) / (f64(2.0) * dx[0])
                    dvdx = (wv(wide, 2, i + 1, j, k, off) - wv(wide, 2, i - 1, j, k, off)) / (f64(2.0) * dx[0])
                    dudy = (wv(wide, 1, i, j + 1, k, off) - wv(wide, 1, i, j - 1, k, off)) / (f64(2.0) * dx[1])
                    om[0] = om[0] + e * s1 * s2 * (dwdy - dvdz)
                    om[1] = om[1] + e * s0 * s2 * (dudz - dwdx)
                    om[2] = om[2] + e * s0 * s1 * (dvdx - dudy)
        p_s[b] = p
        u_s[b] = u
        gp_s[b] = gp
        om_s[b] = om
        a_s[b] = al

    @wp.kernel(module=M, enable_backward=False)
    def deposit_gather_block(start: wp.array(dtype=wp.int32), end: wp.array(dtype=wp.int32),
                             pos: wp.array(dtype=wp.vec3d), sigma: wp.array(dtype=f64),
                             home: wp.array(dtype=wp.vec3i), znorm: wp.array(dtype=wp.vec3d),
                             vol: wp.array(dtype=f64), vrate: wp.array(dtype=f64), force: wp.array(dtype=wp.vec3d),
                             vacc: wp.array(dtype=f64), lo: wp.vec3d, dx: wp.vec3d, n: wp.vec3i, smax: int,
                             reach: int, blo: wp.vec3i, elo: wp.vec3i, en: wp.vec3i, field: wp.array4d(dtype=f64)):
        """projection.deposit_gather for the block cell (k, j, i) = global (k, j, i) + blo; the nuclei are
        sorted by home cell, then ident, and start/end index the cells of the box [elo, elo + en)."""
        k, j, i = wp.tid()
        gk = k + blo[2]
        gj = j + blo[1]
        gi = i + blo[0]
        cvol = dx[0] * dx[1] * dx[2]
        a = f64(0.0)
        ar = f64(0.0)
        aa = f64(0.0)
        rr = f64(0.0)
        fo = wp.vec3d(f64(0.0), f64(0.0), f64(0.0))
        for kk in range(wp.max(gk - reach, 0), wp.min(gk + reach, n[2] - 1) + 1):
            for jj in range(wp.max(gj - reach, 0), wp.min(gj + reach, n[1] - 1) + 1):
                for ii in range(wp.max(gi - reach, 0), wp.min(gi + reach, n[0] - 1) + 1):
                    c = ((kk - elo[2]) * en[1] + (jj - elo[1])) * en[0] + (ii - elo[0])
                    for b in range(start[c], end[c]):
                        x = pos[b]
                        sig = sigma[b]
                        hb = home[b]
                        z = znorm[b]
                        gx = axis_share(gi, hb[0], half_width(sig, dx[0], smax), n[0], lo[0], dx[0], x[0], sig)
                        if gx > f64(0.0):
                            gy = axis_share(gj, hb[1], half_width(sig, dx[1], smax), n[1], lo[1], dx[1], x[1], sig)
                            gz = axis_share(gk, hb[2], half_width(sig, dx[2], smax), n[2], lo[2], dx[2], x[2], sig)
                            e = gx * gy * gz / (z[0] * z[1] * z[2]) / cvol
                            a += e * vol[b]
                            ar += e * vrate[b]
                            aa += e * vacc[b]
                            fo = fo + e * force[b]
                            rr += e * deposited_radius(vol[b])
        field[0, k, j, i] = a
        field[1, k, j, i] = ar
        field[2, k, j, i] = fo[0]
        field[3, k, j, i] = fo[1]
        field[4, k, j, i] = fo[2]
        field[5, k, j, i] = aa
        field[6, k, j, i] = rr

    ns.sample_fluid_block, ns.deposit_gather_block = sample_fluid_block, deposit_gather_block
    return ns


__all__ = ["block_kernels_for"]
