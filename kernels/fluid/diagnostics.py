"""Time-step limit (eq. 22), state checks and wall-load maps."""

import warp as wp


def build(real, ns) -> None:
    Arr = wp.array4d(dtype=real)
    Mat = wp.array2d(dtype=real)
    Vec = wp.array(dtype=real)
    side_cell, cell_rho_c = ns.side_cell, ns.cell_rho_c

    @wp.func
    def interior_cell(c: int, nx: int, ny: int, hx: int, hy: int, hz: int):
        """(i, j, k) of flat interior index c (i fastest, as the 3D launches' (kk, jj, ii))."""
        row = c / nx
        return c - row * nx + hx, row % ny + hy, row / ny + hz

    @wp.kernel(module=ns.module, enable_backward=False)
    def max_signal_rate(w: Arr, mat: Mat, nmat: int, dim: int, xf: Vec, yf: Vec, zf: Vec,
                        hx: int, hy: int, hz: int, nx: int, ny: int, ncell: int, out: Vec):
        """out[0] = max(out[0], max over cells of (|u| + c) / dx_min,cell), so that eq. 22 gives dt = CFL / out[0].

        Launch dim (blocks, B) with block_dim B (``gpucav.kernels.launch.reduce_launch``): thread (b, l) takes flat interior cell
        b B + l (cells past ``ncell`` contribute 0, below every rate), the block's maximum (wp.tile_max) goes
        to out[0] with one atomic_max from lane 0 instead of one per cell (until b61c743: one per cell, a
        compare-and-swap loop on CUDA; tools/step_stored_kernels.py).  A maximum is exact and Warp's float max
        and tile_max both skip NaN (fmax), so out[0] is the same bit for bit."""
        b, lane = wp.tid()
        cell = b * wp.block_dim() + lane
        rate = real(0.0)
        if cell < ncell:
            i, j, k = interior_cell(cell, nx, ny, hx, hy, hz)
            n = nmat
            rho, c = cell_rho_c(w, mat, nmat, dim, i, j, k)
            u2 = real(0.0)
            for d in range(dim):
                u = w[2 * n + d, k, j, i]
                u2 = u2 + u * u
            dx = xf[i + 1] - xf[i]
            if dim > 1:
                dx = wp.min(dx, yf[j + 1] - yf[j])
            if dim > 2:
                dx = wp.min(dx, zf[k + 1] - zf[k])
            rate = (wp.sqrt(u2) + c) / dx
        top = wp.tile_max(wp.tile(rate))
        if lane == 0:
            wp.atomic_max(out, 0, top[0])

    @wp.kernel(module=ns.module, enable_backward=False)
    def find_bad_cell(q: Arr, w: Arr, nmat: int, dim: int, hx: int, hy: int, hz: int,
                      bad: wp.array(dtype=wp.int32)):
        """bad[0] = smallest flat interior index (k, j, i row-major) with a NaN/Inf or a negative partial density.

        bad[1], bad[2] hold the interior extents ny, nx used to flatten the index (set by the host)."""
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        n = nmat
        ok = bool(True)
        for v in range(3 * n + dim + 1):
            if not wp.isfinite(q[v, k, j, i]):
                ok = False
        for m in range(n):
            if q[n + m, k, j, i] < real(0.0):
                ok = False
        if not wp.isfinite(w[2 * n + dim, k, j, i]):
            ok = False
        if not ok:
            wp.atomic_min(bad, 0, (kk * bad[1] + jj) * bad[2] + ii)

    @wp.kernel(module=ns.module, enable_backward=False)
    def accumulate_wall_loads(w: Arr, nmat: int, dim: int, axis: int, cell: int, hx: int, hy: int, hz: int,
                              dt: real, p_ref: real, clock: wp.array(dtype=wp.float64), use_clock: int,
                              p_wall: wp.array2d(dtype=real),
                              peak: wp.array2d(dtype=real), impulse: wp.array2d(dtype=real)):
        """Wall map of the first cell next to the wall (index ``cell`` along ``axis``):
        p_wall = p, peak = max(peak, p), impulse += (p - p_ref) dt (use_clock: the device clock's dt)."""
        if use_clock != 0:
            if clock[1] <= wp.float64(0.0):
                return
        dts = dt
        if use_clock != 0:
            dts = real(clock[1])
        t1, t0 = wp.tid()
        i, j, k = side_cell(axis, cell, t0, t1, hx, hy, hz)
        p = w[2 * nmat + dim, k, j, i]
        p_wall[t1, t0] = p
        peak[t1, t0] = wp.max(peak[t1, t0], p)
        impulse[t1, t0] = impulse[t1, t0] + (p - p_ref) * dts

    ns.interior_cell = interior_cell
    ns.max_signal_rate, ns.find_bad_cell, ns.accumulate_wall_loads = max_signal_rate, find_bad_cell, accumulate_wall_loads
