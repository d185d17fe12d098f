"""Gaussian kernel weights, sampling of the fluid at the nuclei, deterministic deposit, fluid sources."""

from typing import Any

import warp as wp

f64 = wp.float64

#: largest stencil half-width the kernels take (NucleiConfig.max_stencil's upper bound); AxisWeights (2 SCAP + 1
#: entries, 520 bytes of a thread's local memory) held sample_stencil's x weights until nuclei-cubin (the frozen
#: copy in tools/nuclei_stored_kernel.py still uses it)
SCAP = 32
AxisWeights = wp.types.vector(length=2 * SCAP + 1, dtype=f64)
#: x half-widths up to FASTX (NucleiConfig.max_stencil's default 6: stencils of up to 13 cells in x; the bench's
#: are 7) keep the sample's x weights in a local vector of 2 FASTX + 1 entries (XWeights, 104 bytes); wider ones
#: (a max_stencil above 6 only) evaluate them per cell
FASTX = 6
XWeights = wp.types.vector(length=2 * FASTX + 1, dtype=f64)


#: DepositRows.rec's rows before the kernel tables: Z_0 Z_1 Z_2, V, dV/dt, d^2V/dt^2, force (3), deposited radius
REC_HEAD = 8


@wp.struct
class DepositRows:
    """What the deposit gather reads of each nucleus, in gather order (nucleus t = the t-th of the sort by home
    cell; deposit_rows fills it), quantity-major (t fastest): geo[0..2, t] = home cell, geo[3..5, t] = stencil
    half-widths S_a; rec[0, t] = the normalisers' product Z_0 Z_1 Z_2, rec[1..3, t] = the deposited V, dV/dt,
    d^2V/dt^2, rec[4..6, t] = force, rec[7, t] = radius (3 V / 4 pi)^(1/3) (REC_HEAD = 8 rows), then the per-axis
    kernel values g_a(home_a - S_a + m) at rec[REC_HEAD + a width + m, t] (m = 0 .. 2 S_a).  Per (cell, nucleus)
    pair the gather then evaluates no exponential, power or half-width: the same numbers as computed per pair
    before (gauss is a function of the nucleus and the index only), summed in the same order, so the field is
    bitwise unchanged.  Layout (nuclei-cubin, 2026-12-25; before: wgt[t, a, m] and vec3 arrays,
    tools/nuclei_stored_kernel.py): the threads of a warp gather neighbouring cells, so at one step of their loops
    they read nuclei t within a few of each other, and mostly the same table column m: with t fastest each read
    of a warp falls on one or two cache lines instead of one line per nucleus (the tables' 168-byte rows)."""

    geo: wp.array2d(dtype=wp.int32)
    rec: wp.array2d(dtype=f64)
    width: int


def deposit_rows_alloc(rows: int, width: int, device) -> DepositRows:
    """A DepositRows of ``rows`` nuclei with kernel tables of ``width`` (>= 2 reach + 1) columns per axis:
    rows x (88 + 24 width) bytes (width 7: 256 B a nucleus, 2.56 GB for 10^7)."""
    d = DepositRows()
    d.geo = wp.empty((6, rows), dtype=wp.int32, device=device)
    d.rec = wp.empty((REC_HEAD + 3 * width, rows), dtype=f64, device=device)
    d.width = int(width)
    return d


def build(real, ns, max_registers=None) -> None:
    """The kernels into ``ns``; ``max_registers`` (CUDA __maxnreg__ of sample_fluid_sorted) only for
    tools/nuclei_kernel_bench.py's variants, in a module of their own."""
    M = ns.module
    options = {} if max_registers is None else {"cuda_max_registers": int(max_registers)}

    @wp.func(module=M)
    def fold(i: int, n: int):
        """Mirror index i into [0, n): one reflection about the face it crossed, then clamp."""
        r = i
        if r < 0:
            r = -1 - r
        if r >= n:
            r = 2 * n - 1 - r
        return wp.clamp(r, 0, n - 1)

    @wp.func(module=M)
    def fold_sign(i: int, n: int):
        """-1 if index i lies beyond a mirror (a vector component normal to it flips), else 1."""
        s = 1.0
        if i < 0 or i >= n:
            s = -1.0
        return f64(s)

    @wp.func(module=M)
    def gauss(i: int, lo: f64, dx: f64, x: f64, sig: f64):
        d = lo + (f64(i) + f64(0.5)) * dx - x
        return wp.exp(-d * d / (f64(2.0) * sig * sig))

    @wp.func(module=M)
    def half_width(sig: f64, dx: f64, smax: int):
        """S = ceil(3 sigma / dx), capped at smax; the ratio is taken 1e-12 (relative) low, so that round-off just
        above an integer does not add a cell (3 sigma / dx = 3 (1 + 6e-16) gave S = 4 for sigma = dx)."""
        return wp.min(int(wp.ceil(f64(3.0) * sig / dx * f64(0.999999999999))), smax)

    @wp.func(module=M)
    def deposited_radius(v: f64):
        """(3 v / 4 pi)^(1/3): the radius of a deposited volume v = share V (share^(1/3) R for a nucleus on
        symmetry planes, which overstates its radius density there by share^(-2/3) <= 4: on the safe side of the
        step limit); from the volume so that every gather (also the MPI block one) needs no extra input."""
        r = f64(0.0)
        if v > f64(0.0):
            r = wp.pow(f64(0.238732414637843) * v, f64(1.0) / f64(3.0))
        return r

    @wp.kernel(module=M, enable_backward=False)
    def field_step_rates(field: wp.array4d(dtype=f64), alpha_max: f64, out: wp.array(dtype=f64)):
        """Order-free float maxima over the interior cells (3D or r-z layout) for NucleiSolver.max_dt:
        out[0] = max |d alpha/dt|, out[1] = max |d^2 alpha/dt^2|, out[2] = max 4 pi rho_R / (1 - alpha), rho_R
        the radius density (row 6), alpha clipped at alpha_max as in the sources (out preset to 0)."""
        k, j, i = wp.tid()
        wp.atomic_max(out, 0, wp.abs(field[1, k, j, i]))
        wp.atomic_max(out, 1, wp.abs(field[5, k, j, i]))
        al = wp.min(wp.max(field[0, k, j, i], f64(0.0)), alpha_max)
        wp.atomic_max(out, 2, f64(4.0) * f64(3.141592653589793) * field[6, k, j, i] / (f64(1.0) - al))

    @wp.kernel(module=M, enable_backward=False)
    def prepare_nuclei(pos: wp.array(dtype=wp.vec3d), R: wp.array(dtype=f64), Rd: wp.array(dtype=f64),
                       active: wp.array(dtype=wp.int32), lo: wp.vec3d, dx: wp.vec3d, n: wp.vec3i,
                       factor: f64, smax: int,
                       sigma: wp.array(dtype=f64), home: wp.array(dtype=wp.vec3i), znorm: wp.array(dtype=wp.vec3d),
                       keys: wp.array(dtype=wp.int32), values: wp.array(dtype=wp.int32),
                       maxima: wp.array(dtype=wp.int32), rate: wp.array(dtype=f64)):
        """sigma_b = factor max(dx_ref, R_b); home cell; per-axis normalisers Z_a; sort key = home cell (or
        the cell count when inactive, so inactive bubbles sort last); maxima[0] = largest stencil half-width
        (int atomic max: order-independent); rate[0] = max |dR/dt| / R (float max: order-independent)."""
        b = wp.tid()
        ncell = n[0] * n[1] * n[2]
        values[b] = b
        if active[b] == 0:
            keys[b] = ncell
            return
        x = pos[b]
        # dx_ref = (dx dy dz)^(1/3): on cubic cells dx (1 + ~1e-15), which half_width's 1e-12 keeps from adding a cell
        dxr = wp.pow(dx[0] * dx[1] * dx[2], f64(1.0) / f64(3.0))
        sig = factor * wp.max(dxr, R[b])
        sigma[b] = sig
        hc = wp.vec3i(0, 0, 0)
        z = wp.vec3d(f64(0.0), f64(0.0), f64(0.0))
        for a in range(3):
            ia = wp.clamp(int(wp.floor((x[a] - lo[a]) / dx[a])), 0, n[a] - 1)
            hc[a] = ia
            s = half_width(sig, dx[a], smax)
            wp.atomic_max(maxima, 0, s)
            acc = f64(0.0)
            for i in range(ia - s, ia + s + 1):
                acc += gauss(i, lo[a], dx[a], x[a], sig)
            z[a] = acc
        home[b] = hc
        znorm[b] = z
        keys[b] = (hc[2] * n[1] + hc[1]) * n[0] + hc[0]
        wp.atomic_max(rate, 0, wp.abs(Rd[b]) / R[b])

    @wp.func(module=M)
    def nonneg(x: int):
        """x, which is never negative here: wp.max(x, 0) tells nvcc so, and it drops Warp's negative-index wrap of
        each array index (three instructions a read instead of one)."""
        return wp.max(x, 0)

    @wp.func(module=M)
    def wval(w: wp.array4d(dtype=Any), v: int, i: int, j: int, k: int, h: wp.vec3i):
        """w[v] at cell (k, j, i) + h, as float64 (w of the fluid's type, or the MPI block's float64 wide array)."""
        return f64(w[v, nonneg(k + h[2]), nonneg(j + h[1]), nonneg(i + h[0])])

    @wp.func(module=M)
    def cell_differences(w: wp.array4d(dtype=Any), ip: int, iu: int, i: int, j: int, k: int, h: wp.vec3i,
                         dx: wp.vec3d, dd: wp.array4d(dtype=f64)):
        """dd[:, k + h, j + h, i + h] of cell (k, j, i) of w (offset h): the central differences of p = w[ip] along
        x, y, z (not yet over 2 dx: the sample divides its weighted term by 2 dx) and the vorticity
        (dw/dy - dv/dz, du/dz - dw/dx, dv/dx - du/dy) of u = w[iu..iu+2]: what sample_stencil's per-cell terms
        took of the cell's neighbours, in the same expressions, computed once per cell instead of once per
        (cell, nucleus) pair."""
        tx = f64(2.0) * dx[0]
        ty = f64(2.0) * dx[1]
        tz = f64(2.0) * dx[2]
        kh = nonneg(k + h[2])
        jh = nonneg(j + h[1])
        ih = nonneg(i + h[0])
        dd[0, kh, jh, ih] = wval(w, ip, i + 1, j, k, h) - wval(w, ip, i - 1, j, k, h)
        dd[1, kh, jh, ih] = wval(w, ip, i, j + 1, k, h) - wval(w, ip, i, j - 1, k, h)
        dd[2, kh, jh, ih] = wval(w, ip, i, j, k + 1, h) - wval(w, ip, i, j, k - 1, h)
        dwdy = (wval(w, iu + 2, i, j + 1, k, h) - wval(w, iu + 2, i, j - 1, k, h)) / ty
        dvdz = (wval(w, iu + 1, i, j, k + 1, h) - wval(w, iu + 1, i, j, k - 1, h)) / tz
        dudz = (wval(w, iu, i, j, k + 1, h) - wval(w, iu, i, j, k - 1, h)) / tz
        dwdx = (wval(w, iu + 2, i + 1, j, k, h) - wval(w, iu + 2, i - 1, j, k, h)) / tx
        dvdx = (wval(w, iu + 1, i + 1, j, k, h) - wval(w, iu + 1, i - 1, j, k, h)) / tx
        dudy = (wval(w, iu, i, j + 1, k, h) - wval(w, iu, i, j - 1, k, h)) / ty
        dd[3, kh, jh, ih] = dwdy - dvdz
        dd[4, kh, jh, ih] = dudz - dwdx
        dd[5, kh, jh, ih] = dvdx - dudy

    @wp.kernel(module=M, enable_backward=False)
    def sample_differences(w: wp.array4d(dtype=real), ip: int, iu: int, h: wp.vec3i, dx: wp.vec3d,
                           dd: wp.array4d(dtype=f64)):
        """cell_differences of every interior cell (launch over the interior; dd shaped like w: 6 rows)."""
        k, j, i = wp.tid()
        cell_differences(w, ip, iu, i, j, k, h, dx, dd)

    @wp.func(module=M)
    def sample_cell(e: f64, ii: int, j: int, k: int, s1: f64, s2: f64, w: wp.array4d(dtype=Any), ip: int, iu: int,
                    h: wp.vec3i, wa: wp.array4d(dtype=f64), ia: int, ha: wp.vec3i, dd: wp.array4d(dtype=f64),
                    hd: wp.vec3i, n: wp.vec3i, tx: f64, ty: f64, tz: f64, p: f64, al: f64, u: wp.vec3d,
                    gp: wp.vec3d, om: wp.vec3d):
        """Stencil cell ii (unfolded x index) of row (k, j) (folded, signs s1, s2) with weight e, added to the
        sums (p, al, u, gp, om): the per-cell term of sample_stencil, one expression for both of its loops."""
        i = fold(ii, n[0])
        s0 = fold_sign(ii, n[0])
        xw = nonneg(i + h[0])
        yw = nonneg(j + h[1])
        zw = nonneg(k + h[2])
        xd = nonneg(i + hd[0])
        yd = nonneg(j + hd[1])
        zd = nonneg(k + hd[2])
        p += e * f64(w[ip, zw, yw, xw])
        al += e * wa[ia, nonneg(k + ha[2]), nonneg(j + ha[1]), nonneg(i + ha[0])]
        u[0] = u[0] + e * s0 * f64(w[iu, zw, yw, xw])
        u[1] = u[1] + e * s1 * f64(w[iu + 1, zw, yw, xw])
        u[2] = u[2] + e * s2 * f64(w[iu + 2, zw, yw, xw])
        # central differences of p and the vorticity (dw/dy - dv/dz, du/dz - dw/dx, dv/dx - du/dy) of the cell,
        # precomputed per cell (cell_differences: the same expressions)
        gp[0] = gp[0] + e * s0 * dd[0, zd, yd, xd] / tx
        gp[1] = gp[1] + e * s1 * dd[1, zd, yd, xd] / ty
        gp[2] = gp[2] + e * s2 * dd[2, zd, yd, xd] / tz
        om[0] = om[0] + e * s1 * s2 * dd[3, zd, yd, xd]
        om[1] = om[1] + e * s0 * s2 * dd[4, zd, yd, xd]
        om[2] = om[2] + e * s0 * s1 * dd[5, zd, yd, xd]
        return p, al, u, gp, om

    @wp.func(module=M)
    def sample_stencil(b: int, w: wp.array4d(dtype=Any), ip: int, iu: int, h: wp.vec3i, wa: wp.array4d(dtype=f64),
                       ia: int, ha: wp.vec3i, dd: wp.array4d(dtype=f64), hd: wp.vec3i,
                       pos: wp.array(dtype=wp.vec3d), active: wp.array(dtype=wp.int32),
                       sigma: wp.array(dtype=f64), home: wp.array(dtype=wp.vec3i), znorm: wp.array(dtype=wp.vec3d),
                       lo: wp.vec3d, dx: wp.vec3d, n: wp.vec3i, smax: int,
                       p_s: wp.array(dtype=f64), u_s: wp.array(dtype=wp.vec3d), gp_s: wp.array(dtype=wp.vec3d),
                       om_s: wp.array(dtype=wp.vec3d), a_s: wp.array(dtype=f64)):
        """The sampling of bubble b (sample_fluid and the MPI block's sample_fluid_block, so that both compute it
        term for term in the same order): p = w[ip], u = w[iu..iu+2] at the folded cell (k, j, i) + h, the void
        fraction wa[ia] at (k, j, i) + ha, the cell's differences (cell_differences) dd[0..5] at (k, j, i) + hd;
        cell indices global (whole-grid lo, dx, n).  Per stencil cell it reads 11 values and divides 3 times, and
        evaluates no exponential (the x weights are computed once, y and z per row): the same numbers in the same
        order as the per-cell form (23 reads, 9 divisions, an exp per cell), bitwise.
        The x weights sit in a local vector of 2 FASTX + 1 entries (XWeights) when the x half-width is at most
        FASTX (every stencil of the default max_stencil), else each is evaluated per cell, the same expression
        (nuclei-cubin, 2026-12-25: the 2 SCAP + 1 entries of the vector before were 520 bytes of local memory a
        thread and 65 local stores of its zero fill a nucleus).
        A summation by parts (the difference weights (W_{i-1} - W_{i+1}) / 2 dx on p, u instead of central
        differences of p, u under W) would read 5 values a cell, with other round-off and care at the folds."""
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
        # the normalised x weights g_x / Z_x of the stencil's indices, once per nucleus (the innermost loop's
        # weight, the one evaluated per cell before); the y and z ones per row / plane as before (the products
        # take them in the order of the per-cell evaluation: g_x / Z_x * (g_y / Z_y) * (g_z / Z_z))
        x0 = hc[0] - sx
        tx = f64(2.0) * dx[0]
        ty = f64(2.0) * dx[1]
        tz = f64(2.0) * dx[2]
        fast = sx <= FASTX
        wr = XWeights()
        if fast:
            for m in range(2 * sx + 1):
                wr[m] = gauss(x0 + m, lo[0], dx[0], x[0], sig) / z[0]
        for kk in range(hc[2] - sz, hc[2] + sz + 1):
            ez = gauss(kk, lo[2], dx[2], x[2], sig) / z[2]
            k = fold(kk, n[2])
            s2 = fold_sign(kk, n[2])
            for jj in range(hc[1] - sy, hc[1] + sy + 1):
                ey = gauss(jj, lo[1], dx[1], x[1], sig) / z[1]
                j = fold(jj, n[1])
                s1 = fold_sign(jj, n[1])
                for m in range(2 * sx + 1):
                    ex = f64(0.0)
                    if fast:
                        ex = wr[m]
                    else:
                        ex = gauss(x0 + m, lo[0], dx[0], x[0], sig) / z[0]
                    e = ex * ey * ez
                    p, al, u, gp, om = sample_cell(e, x0 + m, j, k, s1, s2, w, ip, iu, h, wa, ia, ha, dd, hd, n,
                                                   tx, ty, tz, p, al, u, gp, om)
        p_s[b] = p
        u_s[b] = u
        gp_s[b] = gp
        om_s[b] = om
        a_s[b] = al

    @wp.kernel(module=M, enable_backward=False)
    def sample_fluid(w: wp.array4d(dtype=real), field: wp.array4d(dtype=f64), dd: wp.array4d(dtype=f64),
                     pos: wp.array(dtype=wp.vec3d),
                     active: wp.array(dtype=wp.int32), sigma: wp.array(dtype=f64), home: wp.array(dtype=wp.vec3i),
                     znorm: wp.array(dtype=wp.vec3d), ip: int, iu: int, lo: wp.vec3d, dx: wp.vec3d, n: wp.vec3i,
                     h: wp.vec3i, smax: int,
                     p_s: wp.array(dtype=f64), u_s: wp.array(dtype=wp.vec3d), gp_s: wp.array(dtype=wp.vec3d),
                     om_s: wp.array(dtype=wp.vec3d), a_s: wp.array(dtype=f64)):
        """Kernel-weighted averages over the bubble's stencil (folded at the faces): p, u, grad p (central
        differences), vorticity, void fraction (the deposited field's row 0).  Normal components flip across a
        mirror; vorticity is a pseudovector, so its component d flips with the mirrors of the other two axes."""
        sample_stencil(wp.tid(), w, ip, iu, h, field, 0, wp.vec3i(0, 0, 0), dd, h, pos, active, sigma, home, znorm,
                       lo, dx, n, smax, p_s, u_s, gp_s, om_s, a_s)

    @wp.kernel(module=M, enable_backward=False, **options)
    def sample_fluid_sorted(order: wp.array(dtype=wp.int32), w: wp.array4d(dtype=real), field: wp.array4d(dtype=f64),
                            dd: wp.array4d(dtype=f64), pos: wp.array(dtype=wp.vec3d), active: wp.array(dtype=wp.int32),
                            sigma: wp.array(dtype=f64), home: wp.array(dtype=wp.vec3i),
                            znorm: wp.array(dtype=wp.vec3d), ip: int, iu: int, lo: wp.vec3d, dx: wp.vec3d,
                            n: wp.vec3i, h: wp.vec3i, smax: int,
                            p_s: wp.array(dtype=f64), u_s: wp.array(dtype=wp.vec3d), gp_s: wp.array(dtype=wp.vec3d),
                            om_s: wp.array(dtype=wp.vec3d), a_s: wp.array(dtype=f64)):
        """sample_fluid with thread t sampling nucleus order[t] (the nuclei sorted by home cell): each nucleus
        computes the same (sample_stencil), neighbouring threads read neighbouring cells."""
        sample_stencil(order[wp.tid()], w, ip, iu, h, field, 0, wp.vec3i(0, 0, 0), dd, h, pos, active, sigma, home,
                       znorm, lo, dx, n, smax, p_s, u_s, gp_s, om_s, a_s)

    @wp.kernel(module=M, enable_backward=False)
    def cell_ranges(keys: wp.array(dtype=wp.int32), count: int, start: wp.array(dtype=wp.int32),
                    end: wp.array(dtype=wp.int32)):
        """start[c]/end[c]: the slice of the sorted keys that holds cell c (cells must be preset to 0/0)."""
        t = wp.tid()
        c = keys[t]
        if t == 0 or keys[t - 1] != c:
            start[c] = t
        if t == count - 1 or keys[t + 1] != c:
            end[c] = t + 1

    @wp.kernel(module=M, enable_backward=False)
    def deposit_rows(order: wp.array(dtype=wp.int32), active: wp.array(dtype=wp.int32),
                     pos: wp.array(dtype=wp.vec3d), sigma: wp.array(dtype=f64), home: wp.array(dtype=wp.vec3i),
                     znorm: wp.array(dtype=wp.vec3d), vol: wp.array(dtype=f64), vrate: wp.array(dtype=f64),
                     vacc: wp.array(dtype=f64), force: wp.array(dtype=wp.vec3d), lo: wp.vec3d, dx: wp.vec3d,
                     smax: int, rows: DepositRows):
        """Row t of the gather's DepositRows from nucleus order[t] (the sort by home cell; skipped when inactive):
        what the gather's per-pair terms took of it, computed once (the one-rank deposit and the MPI block's, on
        its own + ghost rows, launch this kernel alike)."""
        t = nonneg(wp.tid())
        b = nonneg(order[t])
        if active[b] == 0:
            return
        x = pos[b]
        sig = sigma[b]
        hb = home[b]
        z = znorm[b]
        for a in range(3):
            s = half_width(sig, dx[a], smax)
            rows.geo[a, t] = hb[a]
            rows.geo[3 + a, t] = s
            col = REC_HEAD + a * rows.width
            for m in range(2 * s + 1):
                rows.rec[nonneg(col + m), t] = gauss(hb[a] - s + m, lo[a], dx[a], x[a], sig)
        rows.rec[0, t] = z[0] * z[1] * z[2]
        v = vol[b]
        rows.rec[1, t] = v
        rows.rec[2, t] = vrate[b]
        rows.rec[3, t] = vacc[b]
        fb = force[b]
        rows.rec[4, t] = fb[0]
        rows.rec[5, t] = fb[1]
        rows.rec[6, t] = fb[2]
        rows.rec[7, t] = deposited_radius(v)

    @wp.func(module=M)
    def axis_share(rec: wp.array2d(dtype=f64), t: int, col: int, c: int, hb: int, s: int, n: int):
        """Sum of g over the stencil indices of one axis that fold onto cell c (c itself and its mirrors), from
        nucleus t's kernel table of that axis (rec[col + m, t]: index hb - s + m)."""
        acc = f64(0.0)
        if c >= hb - s and c <= hb + s:
            acc += rec[nonneg(col + c - hb + s), t]
        m = -1 - c
        if m >= hb - s and m <= hb + s:
            acc += rec[nonneg(col + m - hb + s), t]
        m = 2 * n - 1 - c
        if m >= hb - s and m <= hb + s:
            acc += rec[nonneg(col + m - hb + s), t]
        return acc

    @wp.func(module=M)
    def gather_one(t: int, gk: int, gj: int, gi: int, rows: DepositRows, n: wp.vec3i, cvol: f64, a: f64, ar: f64,
                   aa: f64, rr: f64, fo: wp.vec3d):
        """Row t's term of the gather into the whole grid's cell (gk, gj, gi), added to the sums (a, ar, aa,
        rr, fo) (gather_cell and gather_cell_rows: one expression for every gather)."""
        r = nonneg(t)
        gx = axis_share(rows.rec, r, REC_HEAD, gi, rows.geo[0, r], rows.geo[3, r], n[0])
        if gx > f64(0.0):
            gy = axis_share(rows.rec, r, REC_HEAD + rows.width, gj, rows.geo[1, r], rows.geo[4, r], n[1])
            gz = axis_share(rows.rec, r, REC_HEAD + 2 * rows.width, gk, rows.geo[2, r], rows.geo[5, r], n[2])
            e = gx * gy * gz / rows.rec[0, r] / cvol
            a += e * rows.rec[1, r]
            ar += e * rows.rec[2, r]
            aa += e * rows.rec[3, r]
            fo = fo + e * wp.vec3d(rows.rec[4, r], rows.rec[5, r], rows.rec[6, r])
            rr += e * rows.rec[7, r]
        return a, ar, aa, rr, fo

    @wp.func(module=M)
    def store_cell(field: wp.array4d(dtype=f64), k: int, j: int, i: int, a: f64, ar: f64, fo: wp.vec3d, aa: f64,
                   rr: f64):
        """The gathered sums of one cell into the field rows (V, dV/dt, F, d^2V/dt^2, R)."""
        field[0, k, j, i] = a
        field[1, k, j, i] = ar
        field[2, k, j, i] = fo[0]
        field[3, k, j, i] = fo[1]
        field[4, k, j, i] = fo[2]
        field[5, k, j, i] = aa
        field[6, k, j, i] = rr

    @wp.func(module=M)
    def gather_cell(k: int, j: int, i: int, blo: wp.vec3i, start: wp.array(dtype=wp.int32),
                    end: wp.array(dtype=wp.int32), elo: wp.vec3i, en: wp.vec3i, rows: DepositRows, dx: wp.vec3d,
                    n: wp.vec3i, reach: int, field: wp.array4d(dtype=f64)):
        """The gather into field[:, k, j, i], the cell (k, j, i) + blo of the whole grid (deposit_gather and the
        MPI block's deposit_gather_block, so that both compute it term for term in the same order): start[c]/end[c]
        slice the rows (nuclei sorted by home cell) homed in cell c of the box [elo, elo + en)."""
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
                    for t in range(start[c], end[c]):
                        a, ar, aa, rr, fo = gather_one(t, gk, gj, gi, rows, n, cvol, a, ar, aa, rr, fo)
        store_cell(field, k, j, i, a, ar, fo, aa, rr)

    @wp.func(module=M)
    def gather_cell_rows(k: int, j: int, i: int, lb: wp.array(dtype=wp.int32), rows: DepositRows, dx: wp.vec3d,
                         n: wp.vec3i, reach: int, field: wp.array4d(dtype=f64)):
        """gather_cell on the whole grid with the sorted nuclei of a row of cells taken at once: lb[c] = how many
        sorted keys are below cell c, so the nuclei homed in cells c0..c1 of one x row are the rows
        lb[c0] .. lb[c1 + 1] - 1, in (cell, sorted position) order -- gather_cell's nuclei in gather_cell's
        order, with (2 reach + 1)^2 lookups instead of (2 reach + 1)^3."""
        cvol = dx[0] * dx[1] * dx[2]
        a = f64(0.0)
        ar = f64(0.0)
        aa = f64(0.0)
        rr = f64(0.0)
        fo = wp.vec3d(f64(0.0), f64(0.0), f64(0.0))
        i0 = wp.max(i - reach, 0)
        i1 = wp.min(i + reach, n[0] - 1)
        for kk in range(wp.max(k - reach, 0), wp.min(k + reach, n[2] - 1) + 1):
            for jj in range(wp.max(j - reach, 0), wp.min(j + reach, n[1] - 1) + 1):
                row = (kk * n[1] + jj) * n[0]
                for t in range(lb[nonneg(row + i0)], lb[nonneg(row + i1 + 1)]):
                    a, ar, aa, rr, fo = gather_one(t, k, j, i, rows, n, cvol, a, ar, aa, rr, fo)
        store_cell(field, k, j, i, a, ar, fo, aa, rr)

    @wp.kernel(module=M, enable_backward=False)
    def deposit_gather(start: wp.array(dtype=wp.int32), end: wp.array(dtype=wp.int32), rows: DepositRows,
                       dx: wp.vec3d, n: wp.vec3i, reach: int, field: wp.array4d(dtype=f64)):
        """field at cell c = sum over the bubbles homed within +-reach cells of c, in (cell, sorted index)
        order, of (V, dV/dt, F, d^2V/dt^2, R) times the bubble's folded weight at c, over the cell volume.  A
        fixed-order gather: no atomics, the result does not depend on thread scheduling."""
        k, j, i = wp.tid()
        zero = wp.vec3i(0, 0, 0)
        gather_cell(k, j, i, zero, start, end, zero, n, rows, dx, n, reach, field)

    @wp.kernel(module=M, enable_backward=False)
    def cell_counts(start: wp.array(dtype=wp.int32), end: wp.array(dtype=wp.int32), cnt: wp.array(dtype=wp.int32)):
        """cnt[c] = end[c] - start[c], the nuclei homed in cell c (cell_ranges' slices, preset 0/0); its exclusive
        scan is gather_cell_rows' lb."""
        c = wp.tid()
        cnt[c] = end[c] - start[c]

    @wp.kernel(module=M, enable_backward=False)
    def near_mark_x(lb: wp.array(dtype=wp.int32), n: wp.vec3i, reach: int, near: wp.array3d(dtype=wp.uint8)):
        """near[k, j, i] = 1 if a cell (k, j, i') with |i' - i| <= reach (clamped to the grid) homes a nucleus,
        else 0 (lb: cell_counts' exclusive scan): the x pass of the +-reach box test of deposit_gather_near."""
        k, j, i = wp.tid()
        row = (k * n[1] + j) * n[0]
        hit = int(0)
        if lb[row + wp.min(i + reach, n[0] - 1) + 1] > lb[row + wp.max(i - reach, 0)]:
            hit = 1
        near[k, j, i] = wp.uint8(hit)

    @wp.kernel(module=M, enable_backward=False)
    def near_dilate(src: wp.array3d(dtype=wp.uint8), n: wp.vec3i, reach: int, axis: int,
                    near: wp.array3d(dtype=wp.uint8)):
        """near = src dilated by +-reach cells (clamped) along axis 1 (y) or 2 (z): the other passes of the box test."""
        k, j, i = wp.tid()
        hit = int(0)
        if axis == 1:
            for jj in range(wp.max(j - reach, 0), wp.min(j + reach, n[1] - 1) + 1):
                if src[k, jj, i] != wp.uint8(0):
                    hit = 1
        else:
            for kk in range(wp.max(k - reach, 0), wp.min(k + reach, n[2] - 1) + 1):
                if src[kk, j, i] != wp.uint8(0):
                    hit = 1
        near[k, j, i] = wp.uint8(hit)

    @wp.kernel(module=M, enable_backward=False)
    def deposit_gather_near(near: wp.array3d(dtype=wp.uint8), lb: wp.array(dtype=wp.int32), rows: DepositRows,
                            dx: wp.vec3d, n: wp.vec3i, reach: int, field: wp.array4d(dtype=f64)):
        """deposit_gather, bitwise: gather_cell_rows where near[k, j, i] says that some nucleus is homed within the
        cell's +-reach box, and zeros elsewhere (there the gather meets no nucleus and writes exactly these
        zeros, +0.0), without the (2 reach + 1)^3 cell lookups of deposit_gather's every cell."""
        k, j, i = wp.tid()
        if near[k, j, i] == wp.uint8(0):
            for v in range(7):
                field[v, k, j, i] = f64(0.0)
            return
        gather_cell_rows(k, j, i, lb, rows, dx, n, reach, field)

    @wp.func(module=M)
    def mixture_sources_cell(q: wp.array4d(dtype=real), w: wp.array4d(dtype=real), field: wp.array4d(dtype=f64),
                             nmat: int, h: wp.vec3i, alpha_max: f64, tau: f64, rhs: wp.array4d(dtype=real), k: int,
                             j: int, i: int):
        """add_mixture_sources' terms of interior cell (k, j, i) (add_mixture_sources and add_mixture_sources_near:
        one expression for both)."""
        kp = k + h[2]
        jp = j + h[1]
        ip_ = i + h[0]
        al = wp.min(field[0, k, j, i], alpha_max)
        th = (field[1, k, j, i] + tau * field[5, k, j, i]) / (f64(1.0) - al)
        p = f64(w[2 * nmat + 3, kp, jp, ip_])
        for m in range(nmat):
            rhs[nmat + m, kp, jp, ip_] = rhs[nmat + m, kp, jp, ip_] + real(th * f64(q[nmat + m, kp, jp, ip_]))
            rhs[2 * nmat + m, kp, jp, ip_] = rhs[2 * nmat + m, kp, jp, ip_] + real(
                th * (f64(q[2 * nmat + m, kp, jp, ip_]) + f64(q[m, kp, jp, ip_]) * p))
        pw = f64(0.0)
        for d in range(3):
            fd = field[2 + d, k, j, i]
            rhs[3 * nmat + d, kp, jp, ip_] = rhs[3 * nmat + d, kp, jp, ip_] + real(
                th * f64(q[3 * nmat + d, kp, jp, ip_]) + fd)
            pw += fd * f64(w[2 * nmat + d, kp, jp, ip_])
        rhs[3 * nmat + 3, kp, jp, ip_] = rhs[3 * nmat + 3, kp, jp, ip_] + real(
            th * (f64(q[3 * nmat + 3, kp, jp, ip_]) + p) + pw)

    @wp.kernel(module=M, enable_backward=False)
    def add_mixture_sources(q: wp.array4d(dtype=real), w: wp.array4d(dtype=real), field: wp.array4d(dtype=f64),
                            nmat: int, h: wp.vec3i, alpha_max: f64, tau: f64, rhs: wp.array4d(dtype=real)):
        """Two-way sources (source form of the volume-averaged liquid equations): theta = (d alpha/dt) / (1 - alpha)
        compresses every liquid material (partial densities, energies with their p dV work, momentum, total
        energy); the force density F the bubbles put on the liquid enters the momentum and its power F.u the
        total energy.  Volume fractions of the fluid's materials are left alone.  The rate is the deposited one
        extrapolated to the stage, d alpha/dt + tau d^2 alpha/dt^2, tau = stage time - deposit time: the flow step
        sees the bubbles' volume rate of its own time, not that of its start (the hold lags it by dt / 2, which
        fed energy into the bubbles' oscillation: a bubbly layer's attenuation came out ~40 1/m low at 2.5 f0)."""
        k, j, i = wp.tid()
        mixture_sources_cell(q, w, field, nmat, h, alpha_max, tau, rhs, k, j, i)

    @wp.func(module=M)
    def negative_zero(x: real):
        """x is -0.0 (x == 0 and 1 / x = -inf)."""
        r = int(0)
        if x == real(0.0):
            if real(1.0) / x < real(0.0):
                r = 1
        return r

    @wp.kernel(module=M, enable_backward=False)
    def add_mixture_sources_near(near: wp.array3d(dtype=wp.uint8), q: wp.array4d(dtype=real),
                                 w: wp.array4d(dtype=real), field: wp.array4d(dtype=f64), nmat: int, h: wp.vec3i,
                                 alpha_max: f64, tau: f64, rhs: wp.array4d(dtype=real)):
        """add_mixture_sources, bitwise for a finite fluid state, reading the field, q and w only in the cells of
        ``near`` (the last deposit's mask: outside it that deposit wrote +0 to every field row; NucleiSolver.source
        launches this while the field is that deposit's, NucleiSolver._field_clean) and in cells where a row it adds
        to holds -0.  Why it is exact: with the field +0 (and tau >= 0) theta = (+0 + tau (+0)) / (1 - 0) = +0, so
        for finite q and w the partial density and energy terms are +-0, and the momentum and total energy terms
        (+-0) + (+0) = +0 (their force and power parts are +0); x + (+-0) = x for every x but -0, and -0 + (+0) =
        +0.  So such a cell keeps its rhs unless a row holds -0, and there the full terms run.  (Only a non-finite q
        or w in such a cell, a fluid already broken there, makes a difference: the full terms add 0 x inf = NaN to
        rhs, this leaves rhs alone.)  Saves the field's 48 bytes, q's and w's
        reads and the rhs write in the cells away from the nuclei (at 1e6 nuclei on the bench's 256^3 grid ~86 %
        of the cells)."""
        k, j, i = wp.tid()
        if near[k, j, i] == wp.uint8(0):
            kp = nonneg(k + h[2])
            jp = nonneg(j + h[1])
            ip_ = nonneg(i + h[0])
            neg = int(0)
            for v in range(nmat, 3 * nmat + 4):
                neg += negative_zero(rhs[v, kp, jp, ip_])
            if neg == 0:
                return
        mixture_sources_cell(q, w, field, nmat, h, alpha_max, tau, rhs, k, j, i)

    for name, obj in list(locals().items()):
        if name not in ("real", "ns", "M", "max_registers", "options"):
            setattr(ns, name, obj)
    ns.DepositRows, ns.SCAP, ns.REC_HEAD = DepositRows, SCAP, REC_HEAD
