"""The 3D nuclei kernels as they were at e53e756 = b61c743 (kernels/nuclei/projection.py and dynamics.py there: 0477374's
sample_differences + sample_fluid_sorted, d12e238's deposit_rows / deposit_gather_near, the Dormand-Prince
step_nuclei), frozen 2026-12-25 (helper nuclei-cubin) as the baseline of tools/nuclei_kernel_bench.py.  The
solver does not use it.  Each build function is the file's ``build`` verbatim (renamed); the module-level
DepositRows struct and deposit_rows_alloc are copied too (kernels/nuclei/projection.py packs the rows since
nuclei-cubin); SCAP / AxisWeights come from projection.py (unchanged).
On an H100 at 7fd63e6 (256^3 float32, 1e6 nuclei; before 44533bf / 0477374): sampling 13.4 ms, deposit gather
10.7 ms, radial step 3.8 ms, deposit rows 1.0 ms a step.  sm_90 cubin of this copy (tools/nuclei_cubin_report.py
--stored): sample_fluid_sorted 120 registers and a 520-byte frame, step_nuclei 255 registers + 32 bytes of spill.
"""
import functools
from types import SimpleNamespace
from typing import Any

import warp as wp

from gpucav.kernels.nuclei.projection import SCAP, AxisWeights  # noqa: F401  (used by the copies)

f64 = wp.float64


@wp.struct
class DepositRows:
    """What the deposit gather reads of each nucleus, in gather order (row t = the t-th nucleus of the sort by home
    cell; deposit_rows fills it): home cell, stencil half-widths S_a, the per-axis kernel values
    wgt[t, a, m] = g_a(home_a - S_a + m) (m = 0 .. 2 S_a), the normalisers' product Z_0 Z_1 Z_2, the deposited
    V, dV/dt, d^2V/dt^2, force and radius (3 V / 4 pi)^(1/3).  Per (cell, nucleus) pair the gather then evaluates
    no exponential, power or half-width: the same numbers as computed per pair before (gauss is a function of the
    nucleus and the index only), summed in the same order, so the field is bitwise unchanged."""

    home: wp.array(dtype=wp.vec3i)
    span: wp.array(dtype=wp.vec3i)
    wgt: wp.array3d(dtype=f64)
    zprod: wp.array(dtype=f64)
    vol: wp.array(dtype=f64)
    vrate: wp.array(dtype=f64)
    vacc: wp.array(dtype=f64)
    force: wp.array(dtype=wp.vec3d)
    rdep: wp.array(dtype=f64)


def deposit_rows_alloc(rows: int, width: int, device) -> DepositRows:
    """A DepositRows of ``rows`` nuclei with kernel tables of ``width`` (>= 2 reach + 1) columns per axis:
    rows x (88 + 24 width) bytes (width 7: 256 B a nucleus, 2.56 GB for 10^7)."""
    d = DepositRows()
    z = lambda dt, shape=rows: wp.empty(shape, dtype=dt, device=device)  # noqa: E731
    d.home, d.span, d.wgt, d.zprod = z(wp.vec3i), z(wp.vec3i), z(f64, (rows, 3, width)), z(f64)
    d.vol, d.vrate, d.vacc, d.force, d.rdep = z(f64), z(f64), z(f64), z(wp.vec3d), z(f64)
    return d


@functools.lru_cache(maxsize=None)
def kernels_for(real) -> SimpleNamespace:
    """The frozen kernels for fluid arrays of one float type, in a Warp module of their own."""
    ns = SimpleNamespace(real=real, module=f"gpucav_nuclei_stored_{real.__name__}", NFIELD=7)
    _build_projection(real, ns)
    _build_dynamics(real, ns)
    return ns


def _build_projection(real, ns) -> None:
    M = ns.module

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
    def wval(w: wp.array4d(dtype=Any), v: int, i: int, j: int, k: int, h: wp.vec3i):
        """w[v] at cell (k, j, i) + h, as float64 (w of the fluid's type, or the MPI block's float64 wide array)."""
        return f64(w[v, k + h[2], j + h[1], i + h[0]])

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
        kh = k + h[2]
        jh = j + h[1]
        ih = i + h[0]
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
        # the normalised x weights g_x / Z_x of the stencil's indices, once per nucleus (in a local vector: the
        # innermost loop's weight, the one evaluated per cell before); the y and z ones per row / plane as before
        # (the products take them in the order of the per-cell evaluation: g_x / Z_x * (g_y / Z_y) * (g_z / Z_z))
        x0 = hc[0] - sx
        wx = AxisWeights()
        for m in range(2 * sx + 1):
            wx[m] = gauss(x0 + m, lo[0], dx[0], x[0], sig) / z[0]
        tx = f64(2.0) * dx[0]
        ty = f64(2.0) * dx[1]
        tz = f64(2.0) * dx[2]
        for kk in range(hc[2] - sz, hc[2] + sz + 1):
            ez = gauss(kk, lo[2], dx[2], x[2], sig) / z[2]
            k = fold(kk, n[2])
            s2 = fold_sign(kk, n[2])
            for jj in range(hc[1] - sy, hc[1] + sy + 1):
                ey = gauss(jj, lo[1], dx[1], x[1], sig) / z[1]
                j = fold(jj, n[1])
                s1 = fold_sign(jj, n[1])
                for ii in range(x0, hc[0] + sx + 1):
                    e = wx[ii - x0] * ey * ez
                    i = fold(ii, n[0])
                    s0 = fold_sign(ii, n[0])
                    p += e * wval(w, ip, i, j, k, h)
                    al += e * wval(wa, ia, i, j, k, ha)
                    u[0] = u[0] + e * s0 * wval(w, iu, i, j, k, h)
                    u[1] = u[1] + e * s1 * wval(w, iu + 1, i, j, k, h)
                    u[2] = u[2] + e * s2 * wval(w, iu + 2, i, j, k, h)
                    # central differences of p and the vorticity (dw/dy - dv/dz, du/dz - dw/dx, dv/dx - du/dy)
                    # of the cell, precomputed per cell (cell_differences: the same expressions)
                    gp[0] = gp[0] + e * s0 * dd[0, k + hd[2], j + hd[1], i + hd[0]] / tx
                    gp[1] = gp[1] + e * s1 * dd[1, k + hd[2], j + hd[1], i + hd[0]] / ty
                    gp[2] = gp[2] + e * s2 * dd[2, k + hd[2], j + hd[1], i + hd[0]] / tz
                    om[0] = om[0] + e * s1 * s2 * dd[3, k + hd[2], j + hd[1], i + hd[0]]
                    om[1] = om[1] + e * s0 * s2 * dd[4, k + hd[2], j + hd[1], i + hd[0]]
                    om[2] = om[2] + e * s0 * s1 * dd[5, k + hd[2], j + hd[1], i + hd[0]]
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

    @wp.kernel(module=M, enable_backward=False)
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
        t = wp.tid()
        b = order[t]
        if active[b] == 0:
            return
        x = pos[b]
        sig = sigma[b]
        hb = home[b]
        z = znorm[b]
        sp = wp.vec3i(0, 0, 0)
        for a in range(3):
            s = half_width(sig, dx[a], smax)
            sp[a] = s
            for m in range(2 * s + 1):
                rows.wgt[t, a, m] = gauss(hb[a] - s + m, lo[a], dx[a], x[a], sig)
        rows.home[t] = hb
        rows.span[t] = sp
        rows.zprod[t] = z[0] * z[1] * z[2]
        v = vol[b]
        rows.vol[t] = v
        rows.vrate[t] = vrate[b]
        rows.vacc[t] = vacc[b]
        rows.force[t] = force[b]
        rows.rdep[t] = deposited_radius(v)

    @wp.func(module=M)
    def axis_share(wgt: wp.array3d(dtype=f64), t: int, ax: int, c: int, hb: int, s: int, n: int):
        """Sum of g over the stencil indices of one axis that fold onto cell c (c itself and its mirrors), from
        row t's kernel table (column m: index hb - s + m)."""
        acc = f64(0.0)
        if c >= hb - s and c <= hb + s:
            acc += wgt[t, ax, c - hb + s]
        m = -1 - c
        if m >= hb - s and m <= hb + s:
            acc += wgt[t, ax, m - hb + s]
        m = 2 * n - 1 - c
        if m >= hb - s and m <= hb + s:
            acc += wgt[t, ax, m - hb + s]
        return acc

    @wp.func(module=M)
    def gather_one(t: int, gk: int, gj: int, gi: int, rows: DepositRows, n: wp.vec3i, cvol: f64, a: f64, ar: f64,
                   aa: f64, rr: f64, fo: wp.vec3d):
        """Row t's term of the gather into the whole grid's cell (gk, gj, gi), added to the sums (a, ar, aa,
        rr, fo) (gather_cell and gather_cell_rows: one expression for every gather)."""
        hb = rows.home[t]
        sp = rows.span[t]
        gx = axis_share(rows.wgt, t, 0, gi, hb[0], sp[0], n[0])
        if gx > f64(0.0):
            gy = axis_share(rows.wgt, t, 1, gj, hb[1], sp[1], n[1])
            gz = axis_share(rows.wgt, t, 2, gk, hb[2], sp[2], n[2])
            e = gx * gy * gz / rows.zprod[t] / cvol
            a += e * rows.vol[t]
            ar += e * rows.vrate[t]
            aa += e * rows.vacc[t]
            fo = fo + e * rows.force[t]
            rr += e * rows.rdep[t]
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
                for t in range(lb[row + i0], lb[row + i1 + 1]):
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

    for name, obj in list(locals().items()):
        if name not in ("real", "ns", "M"):
            setattr(ns, name, obj)
    ns.DepositRows, ns.SCAP = DepositRows, SCAP


def _build_dynamics(real, ns) -> None:
    M = ns.module

    @wp.struct
    class Liquid:
        rho: f64  # liquid density [kg/m^3]
        c: f64  # liquid sound speed [m/s]
        mu: f64  # viscosity [Pa s]
        sigma: f64  # surface tension [N/m]
        pv: f64  # vapour pressure inside the bubble [Pa]
        k: f64  # polytropic exponent [-]
        lift: f64  # lift coefficient C_L [-]
        g: wp.vec3d  # gravity [m/s^2]
        move: int  # 1: integrate eq. 16
        mix: int  # 1: eq. 15's c is the local Wood mixture speed; 0: the liquid's c (NucleiConfig.sound_speed)

    @wp.struct
    class Local:
        p0: f64  # p_enc at the step start [Pa]
        dpdt: f64  # its slope over the step [Pa/s]
        u: wp.vec3d  # u_enc [m/s]
        gp: wp.vec3d  # grad p [Pa/m]
        om: wp.vec3d  # vorticity [1/s]
        c: f64  # mixture sound speed [m/s]

    @wp.func(module=M)
    def radial_accel(R: f64, Rd: f64, pg0: f64, R0: f64, pe: f64, dpe: f64, slip2: f64, c: f64, L: Liquid):
        """R'' of (1 - R'/c) R R'' + 3/2 (1 - R'/3c) R'^2 = (1 + R'/c)(p_B - p_enc)/rho
        + R/(rho c) d(p_B - p_enc)/dt + |u_enc - u_b|^2/4, solved exactly for R'' (viscous dp_B/dt holds R'')."""
        pg = pg0 * wp.pow(R0 / R, f64(3.0) * L.k)
        pB = pg + L.pv - f64(2.0) * L.sigma / R - f64(4.0) * L.mu * Rd / R
        dpB = -f64(3.0) * L.k * pg * Rd / R + f64(2.0) * L.sigma * Rd / (R * R) + f64(4.0) * L.mu * Rd * Rd / (R * R)
        lhs = (f64(1.0) - Rd / c) * R + f64(4.0) * L.mu / (L.rho * c)
        rhs = ((f64(1.0) + Rd / c) * (pB - pe) / L.rho - f64(1.5) * (f64(1.0) - Rd / (f64(3.0) * c)) * Rd * Rd
               + R / (L.rho * c) * (dpB - dpe) + f64(0.25) * slip2)
        return rhs / lhs

    @wp.func(module=M)
    def drag_rate(R: f64, slip: f64, L: Liquid):
        """(3/4) C_D |w| / R of eq. 17 (C_D = 24/Re (1 + 0.197 Re^0.63 + 2.6e-4 Re^1.38), Re = 2 rho R |w| / mu),
        written as 9 mu / (rho R^2) (1 + ...) so that it stays finite at zero slip."""
        if L.mu <= f64(0.0):
            return f64(0.0)
        re = f64(2.0) * L.rho * R * slip / L.mu
        return f64(9.0) * L.mu / (L.rho * R * R) * (f64(1.0) + f64(0.197) * wp.pow(re, f64(0.63))
                                                     + f64(2.6e-4) * wp.pow(re, f64(1.38)))

    @wp.func(module=M)
    def motion_accel(R: f64, Rd: f64, v: wp.vec3d, loc: Local, L: Liquid):
        """du_b/dt of eq. 16 for a massless bubble (added mass 1/2): -3 grad p / rho - 2 g (buoyancy, written
        explicitly: the fluid carries no hydrostatic gradient) + (3/4) C_D/R |w| w + 3 C_L w x omega + 3 R'/R w."""
        wv = loc.u - v
        kd = drag_rate(R, wp.length(wv), L)
        return (-f64(3.0) / L.rho * loc.gp - f64(2.0) * L.g + kd * wv + f64(3.0) * L.lift * wp.cross(wv, loc.om)
                + f64(3.0) * Rd / R * wv)

    @wp.struct
    class Y:
        R: f64
        Rd: f64
        x: wp.vec3d
        v: wp.vec3d

    @wp.func(module=M)
    def deriv(y: Y, s: f64, pg0: f64, R0: f64, loc: Local, L: Liquid):
        """dy/ds at time s from the step start."""
        d = Y()
        d.R = y.Rd
        wv = loc.u - y.v
        d.Rd = radial_accel(y.R, y.Rd, pg0, R0, loc.p0 + loc.dpdt * s, loc.dpdt, wp.dot(wv, wv), loc.c, L)
        if L.move != 0:
            d.x = y.v
            d.v = motion_accel(y.R, y.Rd, y.v, loc, L)
        else:
            d.x = wp.vec3d(f64(0.0), f64(0.0), f64(0.0))
            d.v = wp.vec3d(f64(0.0), f64(0.0), f64(0.0))
        return d

    @wp.func(module=M)
    def axpy(y: Y, h: f64, d1: Y, a1: f64, d2: Y, a2: f64, d3: Y, a3: f64, d4: Y, a4: f64, d5: Y, a5: f64,
             d6: Y, a6: f64):
        """y + h sum a_i d_i."""
        r = Y()
        r.R = y.R + h * (a1 * d1.R + a2 * d2.R + a3 * d3.R + a4 * d4.R + a5 * d5.R + a6 * d6.R)
        r.Rd = y.Rd + h * (a1 * d1.Rd + a2 * d2.Rd + a3 * d3.Rd + a4 * d4.Rd + a5 * d5.Rd + a6 * d6.Rd)
        r.x = y.x + h * (a1 * d1.x + a2 * d2.x + a3 * d3.x + a4 * d4.x + a5 * d5.x + a6 * d6.x)
        r.v = y.v + h * (a1 * d1.v + a2 * d2.v + a3 * d3.v + a4 * d4.v + a5 * d5.v + a6 * d6.v)
        return r

    @wp.func(module=M)
    def vmax(a: wp.vec3d):
        return wp.max(wp.abs(a[0]), wp.max(wp.abs(a[1]), wp.abs(a[2])))

    @wp.kernel(module=M, enable_backward=False)
    def step_nuclei(pos: wp.array(dtype=wp.vec3d), vel: wp.array(dtype=wp.vec3d), R: wp.array(dtype=f64),
                    Rd: wp.array(dtype=f64), Rdd: wp.array(dtype=f64), R0: wp.array(dtype=f64),
                    pg0: wp.array(dtype=f64), active: wp.array(dtype=wp.int32), hlast: wp.array(dtype=f64),
                    p_old: wp.array(dtype=f64), p_new: wp.array(dtype=f64), u_s: wp.array(dtype=wp.vec3d),
                    gp_s: wp.array(dtype=wp.vec3d), om_s: wp.array(dtype=wp.vec3d), a_s: wp.array(dtype=f64),
                    sigma: wp.array(dtype=f64), L: Liquid, t0: f64, dt: f64, rtol: f64, atol_r: f64, atol_v: f64, cap: int,
                    ext: wp.array2d(dtype=f64), counters: wp.array(dtype=wp.int32), substeps: wp.array(dtype=wp.int32),
                    omega: wp.array(dtype=f64)):
        """Dormand-Prince 5(4) from t0 to t0 + dt, error norm max over components of |err| / (atol + rtol |y|)
        (R, dR/dt with atol_r and atol_r/h... see NucleiSolver); after ``cap`` tries the rest of the interval
        is taken in 8 uncontrolled steps and counters[0] counts the bubble; counters[2] counts bubbles left with
        a non-finite or non-positive radius.  ext[b] = (t, R) of the largest
        maximum so far, (t, R) of the first minimum after it (t = 0: none yet), 1 once a maximum was seen, the
        number of minima, and the smallest R / R0."""
        b = wp.tid()
        if active[b] == 0:
            return
        loc = Local()
        loc.p0 = p_old[b]
        loc.dpdt = (p_new[b] - p_old[b]) / dt
        loc.u = u_s[b]
        loc.gp = gp_s[b]
        loc.om = om_s[b]
        # mixture sound speed (Wood): 1/(rho_m c_m^2) = (1 - a)/(rho c^2) + a/(k p), rho_m = (1 - a) rho
        # the bubble's own void, sampled back with its own Gaussian, V / (8 pi^1.5 sigma^3), is not its medium
        r = R[b]
        sg = sigma[b]
        own = r * r * r / (f64(6.0) * wp.sqrt(f64(3.141592653589793)) * sg * sg * sg)
        al = wp.clamp(a_s[b] - own, f64(0.0), f64(0.5))
        pm = wp.max(p_new[b], f64(1.0))
        inv = (f64(1.0) - al) / (L.rho * L.c * L.c) + al / (L.k * pm)
        loc.c = f64(1.0) / wp.sqrt((f64(1.0) - al) * L.rho * inv)
        if L.mix == 0:  # two-way: the other nuclei's compliance is on the grid already (and Wood's c -> 0 in tension)
            loc.c = L.c
        y = Y()
        y.R = R[b]
        y.Rd = Rd[b]
        y.x = pos[b]
        y.v = vel[b]
        r0 = R0[b]
        g0 = pg0[b]
        s = f64(0.0)
        h = wp.min(hlast[b], dt)
        if h <= f64(0.0):
            h = dt
        k1 = deriv(y, s, g0, r0, loc, L)
        tries = int(0)
        forced = int(0)
        z = f64(0.0)
        while s < dt:
            hh = wp.min(h, dt - s)
            if forced != 0:
                # the uncontrolled rest: steps of dt / 8 whatever h shrank to (h can be ~0.2^cap dt by now, and a
                # broken (NaN) nucleus would otherwise creep through the interval forever)
                hh = wp.min(dt - s, f64(0.125) * dt)
            k2 = deriv(axpy(y, hh, k1, f64(0.2), k1, z, k1, z, k1, z, k1, z, k1, z), s + f64(0.2) * hh, g0, r0, loc, L)
            k3 = deriv(axpy(y, hh, k1, f64(3.0 / 40.0), k2, f64(9.0 / 40.0), k1, z, k1, z, k1, z, k1, z),
                       s + f64(0.3) * hh, g0, r0, loc, L)
            k4 = deriv(axpy(y, hh, k1, f64(44.0 / 45.0), k2, f64(-56.0 / 15.0), k3, f64(32.0 / 9.0), k1, z, k1, z, k1, z),
                       s + f64(0.8) * hh, g0, r0, loc, L)
            k5 = deriv(axpy(y, hh, k1, f64(19372.0 / 6561.0), k2, f64(-25360.0 / 2187.0), k3, f64(64448.0 / 6561.0),
                            k4, f64(-212.0 / 729.0), k1, z, k1, z), s + f64(8.0 / 9.0) * hh, g0, r0, loc, L)
            k6 = deriv(axpy(y, hh, k1, f64(9017.0 / 3168.0), k2, f64(-355.0 / 33.0), k3, f64(46732.0 / 5247.0),
                            k4, f64(49.0 / 176.0), k5, f64(-5103.0 / 18656.0), k1, z), s + hh, g0, r0, loc, L)
            yn = axpy(y, hh, k1, f64(35.0 / 384.0), k3, f64(500.0 / 1113.0), k4, f64(125.0 / 192.0),
                      k5, f64(-2187.0 / 6784.0), k6, f64(11.0 / 84.0), k1, z)
            k7 = deriv(yn, s + hh, g0, r0, loc, L)
            # error = y5 - y4 with the classic coefficient differences
            e1 = f64(71.0 / 57600.0)
            e3 = f64(-71.0 / 16695.0)
            e4 = f64(71.0 / 1920.0)
            e5 = f64(-17253.0 / 339200.0)
            e6 = f64(22.0 / 525.0)
            e7 = f64(-1.0 / 40.0)
            eR = hh * (e1 * k1.R + e3 * k3.R + e4 * k4.R + e5 * k5.R + e6 * k6.R + e7 * k7.R)
            eRd = hh * (e1 * k1.Rd + e3 * k3.Rd + e4 * k4.Rd + e5 * k5.Rd + e6 * k6.Rd + e7 * k7.Rd)
            ex = hh * (e1 * k1.x + e3 * k3.x + e4 * k4.x + e5 * k5.x + e6 * k6.x + e7 * k7.x)
            ev = hh * (e1 * k1.v + e3 * k3.v + e4 * k4.v + e5 * k5.v + e6 * k6.v + e7 * k7.v)
            sR = atol_r + rtol * wp.max(wp.abs(y.R), wp.abs(yn.R))
            # wall speed scale: its own size or the speed that moves R by its tolerance over the sub-step
            sRd = rtol * wp.max(wp.abs(y.Rd), wp.abs(yn.Rd)) + sR / hh
            err = wp.max(wp.abs(eR) / sR, wp.abs(eRd) / sRd)
            err = wp.max(err, vmax(ex) / (atol_r + rtol * y.R))
            err = wp.max(err, vmax(ev) / (atol_v + rtol * wp.length(y.v)))
            ok = err <= f64(1.0) and yn.R > f64(0.0) and wp.isfinite(yn.Rd)
            if forced != 0:
                ok = True
            tries += 1
            if ok:
                tn = t0 + s + hh
                # the largest maximum so far, then the first minimum after it (the collapse; a later, larger
                # maximum starts over): R' changes sign; t by linear R' interpolation.  A wobble before the main
                # growth (a minimum before any maximum, or a small early maximum) does not hide the collapse.
                if y.Rd > f64(0.0) and yn.Rd <= f64(0.0):
                    th = hh * y.Rd / (y.Rd - yn.Rd)
                    rm = y.R + f64(0.5) * y.Rd * th
                    if ext[b, 4] == f64(0.0) or rm > ext[b, 1]:
                        ext[b, 0] = t0 + s + th
                        ext[b, 1] = rm
                        ext[b, 2] = f64(0.0)
                        ext[b, 3] = f64(0.0)
                        ext[b, 4] = f64(1.0)
                if y.Rd < f64(0.0) and yn.Rd >= f64(0.0):
                    th = hh * y.Rd / (y.Rd - yn.Rd)
                    if ext[b, 2] == f64(0.0) and ext[b, 4] != f64(0.0):
                        ext[b, 2] = t0 + s + th
                        ext[b, 3] = y.R + f64(0.5) * y.Rd * th
                    ext[b, 5] = ext[b, 5] + f64(1.0)
                    ext[b, 6] = wp.min(ext[b, 6], yn.R / r0)
                s = s + hh
                y = yn
                k1 = k7
                if tn >= t0 + dt:
                    s = dt
            fac = f64(5.0)
            if err > f64(0.0):
                fac = wp.clamp(f64(0.9) * wp.pow(err, f64(-0.2)), f64(0.2), f64(5.0))
            if not (yn.R > f64(0.0)) or not wp.isfinite(yn.Rd):
                fac = f64(0.2)
            if forced == 0:
                h = hh * fac
            if tries >= cap and forced == 0 and s < dt:
                forced = 1
                wp.atomic_add(counters, 0, 1)
        if not (y.R > f64(0.0)) or not wp.isfinite(y.R) or not wp.isfinite(y.Rd):
            wp.atomic_add(counters, 2, 1)  # a broken nucleus: the adapter stops the run (BlowUp)
        R[b] = y.R
        Rd[b] = y.Rd
        pos[b] = y.x
        vel[b] = y.v
        Rdd[b] = k1.Rd
        if forced == 0:
            hlast[b] = h
        substeps[b] = tries
        # omega_c^2 = 3 (k p_g + alpha rho c^2) / (rho R^2): the in-phase oscillation of the bubbles and the liquid
        # that they compress (the upper cut-off of the bubbly-liquid stop band; alpha the sampled void fraction,
        # own share included); the lagged explicit coupling must resolve it (NucleiSolver.max_dt); float max:
        # order-independent
        pgas = g0 * wp.pow(r0 / y.R, f64(3.0) * L.k)
        alc = wp.clamp(a_s[b], f64(0.0), f64(0.5))
        om2 = f64(3.0) * (L.k * pgas + alc * L.rho * L.c * L.c) / (L.rho * y.R * y.R)
        wp.atomic_max(omega, 0, wp.sqrt(om2))

    @wp.kernel(module=M, enable_backward=False)
    def confine_nuclei(pos: wp.array(dtype=wp.vec3d), vel: wp.array(dtype=wp.vec3d), R: wp.array(dtype=f64),
                       active: wp.array(dtype=wp.int32), lo: wp.vec3d, hi: wp.vec3d, sides: wp.vec2i,
                       onplane: wp.array(dtype=wp.int32), counters: wp.array(dtype=wp.int32)):
        """Keep each bubble >= R from a wall (reflecting its normal velocity), mirror it back across a symmetry
        plane (bubbles on the plane stay on it), remove it past an open side.  ``sides`` packs one code per side
        (x_lo, x_hi, y_lo, ... in 2 bits each): 0 open, 1 wall, 2 symmetry.  counters[1] counts removals."""
        b = wp.tid()
        if active[b] == 0:
            return
        x = pos[b]
        v = vel[b]
        r = R[b]
        gone = int(0)
        for a in range(3):
            for sd in range(2):
                code = (sides[0] >> (2 * (2 * a + sd))) & 3
                sign = f64(1.0)
                face = lo[a]
                if sd == 1:
                    sign = f64(-1.0)
                    face = hi[a]
                dist = sign * (x[a] - face)
                pinned = (onplane[b] >> (2 * a + sd)) & 1
                if code == 1 and dist < r:
                    x[a] = face + sign * r
                    if sign * v[a] < f64(0.0):
                        v[a] = -v[a]
                if code == 2 and pinned != 0:
                    x[a] = face
                    v[a] = f64(0.0)
                elif code == 2 and dist < f64(0.0):
                    x[a] = face + sign * (-dist)
                    v[a] = -v[a]
                if code == 0 and dist < f64(0.0):
                    gone = 1
        pos[b] = x
        vel[b] = v
        if gone != 0:
            active[b] = 0
            wp.atomic_add(counters, 1, 1)

    @wp.kernel(module=M, enable_backward=False)
    def bubble_sources(R: wp.array(dtype=f64), Rd: wp.array(dtype=f64), vel: wp.array(dtype=wp.vec3d),
                       share: wp.array(dtype=f64), active: wp.array(dtype=wp.int32), u_s: wp.array(dtype=wp.vec3d),
                       om_s: wp.array(dtype=wp.vec3d), L: Liquid,
                       vol: wp.array(dtype=f64), vrate: wp.array(dtype=f64), force: wp.array(dtype=wp.vec3d)):
        """What each bubble deposits (times its share of the domain): V, dV/dt, and the reaction on the liquid
        of its drag and lift, -(1/2) rho V ((3/4) C_D/R |w| w + 3 C_L w x omega) * 2/... i.e. minus the force the
        liquid puts on the bubble through those two terms of eq. 16 (added mass 1/2 rho V)."""
        b = wp.tid()
        if active[b] == 0:
            vol[b] = f64(0.0)
            vrate[b] = f64(0.0)
            force[b] = wp.vec3d(f64(0.0), f64(0.0), f64(0.0))
            return
        r = R[b]
        sh = share[b]
        v = f64(4.0) / f64(3.0) * f64(3.141592653589793) * r * r * r
        vol[b] = sh * v
        vrate[b] = sh * f64(4.0) * f64(3.141592653589793) * r * r * Rd[b]
        wv = u_s[b] - vel[b]
        acc = drag_rate(r, wp.length(wv), L) * wv + f64(3.0) * L.lift * wp.cross(wv, om_s[b])
        force[b] = -sh * f64(0.5) * L.rho * v * acc

    @wp.kernel(module=M, enable_backward=False)
    def volume_acceleration(R: wp.array(dtype=f64), Rd: wp.array(dtype=f64), Rdd: wp.array(dtype=f64),
                            share: wp.array(dtype=f64), active: wp.array(dtype=wp.int32), vacc: wp.array(dtype=f64)):
        """d^2V/dt^2 = 4 pi (2 R R'^2 + R^2 R'') times the bubble's share: the slope of its volume rate, with which
        the fluid's stages extrapolate the deposited rate over the next flow step (NucleiSolver.source)."""
        b = wp.tid()
        if active[b] == 0:
            vacc[b] = f64(0.0)
            return
        r = R[b]
        vacc[b] = share[b] * f64(4.0) * f64(3.141592653589793) * (f64(2.0) * r * Rd[b] * Rd[b] + r * r * Rdd[b])

    @wp.kernel(module=M, enable_backward=False)
    def correct_pressure(p_s: wp.array(dtype=f64), R: wp.array(dtype=f64), Rd: wp.array(dtype=f64),
                         Rdd: wp.array(dtype=f64), sigma: wp.array(dtype=f64), active: wp.array(dtype=wp.int32),
                         rho: f64, c: f64, dt: f64, lag: f64, on: int, wrate: int, dxr: f64,
                         pself: wp.array(dtype=f64)):
        """p_enc = sampled p - the bubble's own deposited near field.  A volume source Q(t) = 4 pi R^2 R' spread
        with a Gaussian of width sigma raises the incompressible pressure at x by rho Q' (G * 1/(4 pi r))(x);
        averaged again with the same Gaussian it is rho (R^2 R'' + 2 R R'^2) / (sigma sqrt(pi))
        (the mean of 1/|x - y| over two independent Gaussians is 2 / (sqrt(2 pi) sigma sqrt 2) ... = 1/(sigma sqrt(pi))).
        ``wrate`` (nuclei.self_correction_width_rate): also the term of the kernel width's rate.  The potential of
        the smoothed source is -Q erf(r / (sqrt 2 sigma)) / (4 pi r); where sigma = kernel_width R (R > dx_ref) its
        time derivative holds -Q sigma' d/dsigma of it, whose mean over the sampling Gaussian is
        -Q sigma' / (8 pi sqrt(pi) sigma^2): with sigma' / sigma = R' / R the bracket becomes R^2 R'' + 1.5 R R'^2
        (gpucav/nuclei/pockets.py smoothed_field holds the same term)."""
        b = wp.tid()
        if active[b] == 0 or on == 0:
            return
        r = R[b]
        inc = rho * (r * r * Rdd[b] + f64(2.0) * r * Rd[b] * Rd[b]) / (sigma[b] * f64(1.7724538509055159))
        if wrate != 0 and r > dxr:
            inc = rho * (r * r * Rdd[b] + f64(1.5) * r * Rd[b] * Rd[b]) / (sigma[b] * f64(1.7724538509055159))
        # the grid builds this field up over the acoustic time of the kernel, tau = lag sigma / c: relax to it
        tau = lag * sigma[b] / c
        ps = pself[b] + (inc - pself[b]) * (f64(1.0) - wp.exp(-dt / tau))
        if lag <= f64(0.0):
            ps = inc
        pself[b] = ps
        p_s[b] = p_s[b] - ps

    for name, obj in list(locals().items()):
        if name not in ("real", "ns", "M"):
            setattr(ns, name, obj)
