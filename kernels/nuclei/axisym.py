"""Nuclei on an axisymmetric (r-z) fluid grid: sampling, deposit, sources, confinement, self-influence.

The nuclei stay 3D points (x, y, z) with z along the symmetry axis; the grid's axis 0 is r = sqrt(x^2 + y^2)
(from r = 0, the axis) and its axis 1 is z.  The kernel of bubble b (centre (r_b, phi_b, z_b), width sigma_b) is
the azimuthal average of the 3D Gaussian exp(-|x - x_b|^2 / (2 sigma_b^2)): a ring.  Its share of an annular
cell (i, j) with centre (r_i, z_j) and volume 2 pi r_i dr dz is

    W_ij = w0(r_i) g(z_j) / (Z_r Z_z),   w0(r) = r exp(-(r - r_b)^2 / (2 sigma^2)) I0e(r r_b / sigma^2),
    g(z) = exp(-(z - z_b)^2 / (2 sigma^2)),   Z_r = sum_i w0(r_i),   Z_z = sum_j g(z_j),

(I0e(x) = exp(-x) I0(x); the azimuthal integral of exp(r r_b cos phi / sigma^2) is 2 pi I0), over the stencil
|i - home_r| <= S_r, |j - home_z| <= S_z, S = min(ceil(3 sigma / d), S_max) (the ratio taken 1e-12 relative low, as
in 3D: half_width).  So the weights sum to 1 per bubble
and the deposited volume sum_ij alpha_ij 2 pi r_i dr dz equals the bubble volume to round-off.  Radial vector
components (u_r, dp/dr, the drag reaction F . e_r, and the azimuthal vorticity) average with cos(phi - phi_b),
which turns I0 into I1: their weights are w1(r) = r exp(-(r - r_b)^2 / (2 sigma^2)) I1e(r r_b / sigma^2) over the
same Z_r (so a nucleus on the axis sees no radial velocity, as the 3D average of a diverging flow there).  No
fold at the axis (the ring formula covers r >= 0); stencil cells past the outer radius and past the axial faces
fold back by one mirror reflection as in 3D, the normal vector component flipping.

prepare_nuclei_rz tabulates each bubble's normalised weights w0 / Z_r, w1 / Z_r and g / Z_z over its stencil
(2 S_max + 1 columns), so sampling and deposit read them instead of re-evaluating the exponentials and Bessel
functions per cell.  I0e and I1e: the polynomial fits of Abramowitz & Stegun 9.8.1-9.8.4 (relative error < 2.2e-7; the weights are
renormalised, so the deposit stays exact).  Layouts: ``w``/``q``/``rhs`` as gpucav.kernels.fluid for a 2D grid
(v, 0, j + h, i + h); ``field[v, 0, j, i]`` (float64, interior) holds alpha, d alpha/dt, f_r, f_z (rows 4, 5 unused), the radius
density (row 6).
"""

import warp as wp

f64 = wp.float64


def build(real, ns) -> None:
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
        s = 1.0
        if i < 0 or i >= n:
            s = -1.0
        return f64(s)

    @wp.func(module=M)
    def bessel_i0e(x: f64):
        """exp(-x) I0(x), x >= 0 (A&S 9.8.1, 9.8.2)."""
        if x <= f64(3.75):
            t = x / f64(3.75)
            t2 = t * t
            i0 = f64(1.0) + t2 * (f64(3.5156229) + t2 * (f64(3.0899424) + t2 * (f64(1.2067492) + t2 * (
                f64(0.2659732) + t2 * (f64(0.0360768) + t2 * f64(0.0045813))))))
            return i0 * wp.exp(-x)
        t = f64(3.75) / x
        s = f64(0.39894228) + t * (f64(0.01328592) + t * (f64(0.00225319) + t * (f64(-0.00157565) + t * (
            f64(0.00916281) + t * (f64(-0.02057706) + t * (f64(0.02635537) + t * (f64(-0.01647633)
                                                                                   + t * f64(0.00392377))))))))
        return s / wp.sqrt(x)

    @wp.func(module=M)
    def bessel_i1e(x: f64):
        """exp(-x) I1(x), x >= 0 (A&S 9.8.3, 9.8.4)."""
        if x <= f64(3.75):
            t = x / f64(3.75)
            t2 = t * t
            i1 = x * (f64(0.5) + t2 * (f64(0.87890594) + t2 * (f64(0.51498869) + t2 * (f64(0.15084934) + t2 * (
                f64(0.02658733) + t2 * (f64(0.00301532) + t2 * f64(0.00032411)))))))
            return i1 * wp.exp(-x)
        t = f64(3.75) / x
        s = f64(0.39894228) + t * (f64(-0.03988024) + t * (f64(-0.00362018) + t * (f64(0.00163801) + t * (
            f64(-0.01031555) + t * (f64(0.02282967) + t * (f64(-0.02895312) + t * (f64(0.01787654)
                                                                                    + t * f64(-0.00420059))))))))
        return s / wp.sqrt(x)

    @wp.func(module=M)
    def ring_w0(i: int, r0: f64, dr: f64, rb: f64, sig: f64):
        """Scalar radial weight of stencil index i (unfolded: its own centre, also past the outer radius)."""
        r = r0 + (f64(i) + f64(0.5)) * dr
        d = r - rb
        return r * wp.exp(-d * d / (f64(2.0) * sig * sig)) * bessel_i0e(r * rb / (sig * sig))

    @wp.func(module=M)
    def ring_w1(i: int, r0: f64, dr: f64, rb: f64, sig: f64):
        """Radial-vector weight of stencil index i (the I1 twin of ring_w0)."""
        r = r0 + (f64(i) + f64(0.5)) * dr
        d = r - rb
        return r * wp.exp(-d * d / (f64(2.0) * sig * sig)) * bessel_i1e(r * rb / (sig * sig))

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
        """(3 v / 4 pi)^(1/3) of a deposited volume (projection.deposited_radius)."""
        r = f64(0.0)
        if v > f64(0.0):
            r = wp.pow(f64(0.238732414637843) * v, f64(1.0) / f64(3.0))
        return r

    @wp.func(module=M)
    def radius_of(x: wp.vec3d):
        return wp.sqrt(x[0] * x[0] + x[1] * x[1])

    @wp.kernel(module=M, enable_backward=False)
    def prepare_nuclei_rz(pos: wp.array(dtype=wp.vec3d), R: wp.array(dtype=f64), Rd: wp.array(dtype=f64),
                          active: wp.array(dtype=wp.int32), lo: wp.vec3d, dx: wp.vec3d, n: wp.vec3i,
                          factor: f64, smax: int,
                          sigma: wp.array(dtype=f64), home: wp.array(dtype=wp.vec3i), znorm: wp.array(dtype=wp.vec3d),
                          keys: wp.array(dtype=wp.int32), values: wp.array(dtype=wp.int32),
                          maxima: wp.array(dtype=wp.int32), rate: wp.array(dtype=f64),
                          w0: wp.array2d(dtype=f64), w1: wp.array2d(dtype=f64), wz: wp.array2d(dtype=f64)):
        """sigma_b = factor max(sqrt(dr dz), R_b); home cell (i_r, j_z, 0); normalisers (Z_r, Z_z, 0); sort key
        j_z n_r + i_r (n_r n_z when inactive); maxima[0] = largest stencil half-width; rate[0] = max |R'| / R; and
        the bubble's normalised weight tables over its stencil, column m for index home - S + m:
        w0 = ring_w0 / Z_r, w1 = ring_w1 / Z_r (0 where the index is below the axis), wz = g / Z_z."""
        b = wp.tid()
        ncell = n[0] * n[1]
        values[b] = b
        if active[b] == 0:
            keys[b] = ncell
            return
        x = pos[b]
        rb = radius_of(x)
        sig = factor * wp.max(wp.sqrt(dx[0] * dx[1]), R[b])
        sigma[b] = sig
        ir = wp.clamp(int(wp.floor((rb - lo[0]) / dx[0])), 0, n[0] - 1)
        jz = wp.clamp(int(wp.floor((x[2] - lo[1]) / dx[1])), 0, n[1] - 1)
        sr = half_width(sig, dx[0], smax)
        sz = half_width(sig, dx[1], smax)
        wp.atomic_max(maxima, 0, wp.max(sr, sz))
        zr = f64(0.0)
        for m in range(2 * sr + 1):
            i = ir - sr + m
            a = f64(0.0)
            c = f64(0.0)
            if i >= 0:
                a = ring_w0(i, lo[0], dx[0], rb, sig)
                c = ring_w1(i, lo[0], dx[0], rb, sig)
            w0[b, m] = a
            w1[b, m] = c
            zr += a
        zz = f64(0.0)
        for m in range(2 * sz + 1):
            g = gauss(jz - sz + m, lo[1], dx[1], x[2], sig)
            wz[b, m] = g
            zz += g
        for m in range(2 * sr + 1):
            w0[b, m] = w0[b, m] / zr
            w1[b, m] = w1[b, m] / zr
        for m in range(2 * sz + 1):
            wz[b, m] = wz[b, m] / zz
        home[b] = wp.vec3i(ir, jz, 0)
        znorm[b] = wp.vec3d(zr, zz, f64(0.0))
        keys[b] = jz * n[0] + ir
        wp.atomic_max(rate, 0, wp.abs(Rd[b]) / R[b])

    @wp.func(module=M)
    def wv(w: wp.array4d(dtype=real), v: int, i: int, j: int, h: wp.vec3i):
        return f64(w[v, 0, j + h[1], i + h[0]])

    @wp.kernel(module=M, enable_backward=False)
    def sample_fluid_rz(w: wp.array4d(dtype=real), field: wp.array4d(dtype=f64), pos: wp.array(dtype=wp.vec3d),
                        active: wp.array(dtype=wp.int32), sigma: wp.array(dtype=f64), home: wp.array(dtype=wp.vec3i),
                        w0: wp.array2d(dtype=f64), w1: wp.array2d(dtype=f64), wz: wp.array2d(dtype=f64),
                        R: wp.array(dtype=f64), ip: int, iu: int, lo: wp.vec3d,
                        dx: wp.vec3d, n: wp.vec3i, h: wp.vec3i, smax: int,
                        p_s: wp.array(dtype=f64), u_s: wp.array(dtype=wp.vec3d), gp_s: wp.array(dtype=wp.vec3d),
                        om_s: wp.array(dtype=wp.vec3d), a_s: wp.array(dtype=f64)):
        """Ring-weighted averages (module docstring) of p, u, grad p, vorticity and void fraction, turned into 3D
        vectors at the bubble's azimuth: u = u_r e_r + u_z e_z, grad p likewise, omega = omega_theta e_theta
        (omega_theta = du_r/dz - du_z/dr).  Central differences read the ghost cells (axis mirror included).

        a_s is stored as (sampled alpha) - (own ring void) + (own void of the 3D point kernel,
        R^3 / (6 sqrt(pi) sigma^3)): step_nuclei subtracts the latter for the mixture sound speed, so what it
        keeps is the void fraction of the other bubbles."""
        b = wp.tid()
        if active[b] == 0:
            return
        x = pos[b]
        rb = radius_of(x)
        sig = sigma[b]
        hc = home[b]
        sr = half_width(sig, dx[0], smax)
        sz = half_width(sig, dx[1], smax)
        p = f64(0.0)
        al = f64(0.0)
        own = f64(0.0)
        ur = f64(0.0)
        uz = f64(0.0)
        gr = f64(0.0)
        gz = f64(0.0)
        ot = f64(0.0)
        vb = f64(4.0) / f64(3.0) * f64(3.141592653589793) * R[b] * R[b] * R[b]
        for mz in range(2 * sz + 1):
            jj = hc[1] - sz + mz
            ez = wz[b, mz]
            j = fold(jj, n[1])
            s1 = fold_sign(jj, n[1])
            for mr in range(2 * sr + 1):
                ii = hc[0] - sr + mr
                if ii >= 0:
                    e0 = w0[b, mr] * ez
                    e1 = w1[b, mr] * ez
                    i = fold(ii, n[0])
                    s0 = fold_sign(ii, n[0])
                    rc = lo[0] + (f64(i) + f64(0.5)) * dx[0]
                    vol = f64(2.0) * f64(3.141592653589793) * rc * dx[0] * dx[1]
                    p += e0 * wv(w, ip, i, j, h)
                    al += e0 * field[0, 0, j, i]
                    own += e0 * e0 * vb / vol
                    ur += e1 * s0 * wv(w, iu, i, j, h)
                    uz += e0 * s1 * wv(w, iu + 1, i, j, h)
                    gr += e1 * s0 * (wv(w, ip, i + 1, j, h) - wv(w, ip, i - 1, j, h)) / (f64(2.0) * dx[0])
                    gz += e0 * s1 * (wv(w, ip, i, j + 1, h) - wv(w, ip, i, j - 1, h)) / (f64(2.0) * dx[1])
                    durdz = (wv(w, iu, i, j + 1, h) - wv(w, iu, i, j - 1, h)) / (f64(2.0) * dx[1])
                    duzdr = (wv(w, iu + 1, i + 1, j, h) - wv(w, iu + 1, i - 1, j, h)) / (f64(2.0) * dx[0])
                    ot += e1 * s0 * s1 * (durdz - duzdr)
        c = f64(1.0)
        s = f64(0.0)
        if rb > f64(0.0):
            c = x[0] / rb
            s = x[1] / rb
        p_s[b] = p
        u_s[b] = wp.vec3d(ur * c, ur * s, uz)
        gp_s[b] = wp.vec3d(gr * c, gr * s, gz)
        om_s[b] = wp.vec3d(-ot * s, ot * c, f64(0.0))
        point = R[b] * R[b] * R[b] / (f64(6.0) * f64(1.7724538509055159) * sig * sig * sig)
        a_s[b] = al - own + point

    @wp.func(module=M)
    def ring_self_kernel(rb: f64, sig: f64):
        """Mean of 1 / |x - y| over two independent ring kernels of the same bubble (module docstring of
        correct_pressure_rz): (1 / pi) int_0^pi f(2 r_b sin(phi / 2)) dphi, f(m) = erf(m / (2 sigma)) / m,
        f(0) = 1 / (sigma sqrt(pi)); 64-point midpoint rule (the integrand is smooth)."""
        acc = f64(0.0)
        nq = 64
        for q in range(nq):
            ph = (f64(q) + f64(0.5)) * f64(3.141592653589793) / f64(nq)
            m = f64(2.0) * rb * wp.sin(f64(0.5) * ph)
            v = f64(1.0) / (sig * f64(1.7724538509055159))
            if m > f64(1e-6) * sig:
                v = wp.erf(m / (f64(2.0) * sig)) / m
            acc += v
        return acc / f64(nq)

    @wp.kernel(module=M, enable_backward=False)
    def correct_pressure_rz(p_s: wp.array(dtype=f64), pos: wp.array(dtype=wp.vec3d), R: wp.array(dtype=f64),
                            Rd: wp.array(dtype=f64), Rdd: wp.array(dtype=f64), sigma: wp.array(dtype=f64),
                            active: wp.array(dtype=wp.int32), rho: f64, c: f64, dt: f64, lag: f64, on: int,
                            pself: wp.array(dtype=f64)):
        """p_enc = sampled p - the bubble's own deposited near field, the ring version of the 3D correction:
        a volume source Q(t) spread over the ring kernel and sampled back with it raises the incompressible
        pressure by rho Q' <1 / (4 pi |x - y|)> = rho (R^2 R'' + 2 R R'^2) <1 / |x - y|>; for two Gaussians of
        width sigma whose centres are m apart <1 / |x - y|> = erf(m / (2 sigma)) / m, and on a ring of radius r_b
        the centres sit m = 2 r_b sin(phi / 2) apart for a uniform relative azimuth phi (ring_self_kernel; the 3D
        value 1 / (sigma sqrt(pi)) at r_b = 0).  Relaxed over lag sigma / c as in 3D."""
        b = wp.tid()
        if active[b] == 0 or on == 0:
            return
        r = R[b]
        sig = sigma[b]
        inc = rho * (r * r * Rdd[b] + f64(2.0) * r * Rd[b] * Rd[b]) * ring_self_kernel(radius_of(pos[b]), sig)
        tau = lag * sig / c
        ps = pself[b] + (inc - pself[b]) * (f64(1.0) - wp.exp(-dt / tau))
        if lag <= f64(0.0):
            ps = inc
        pself[b] = ps
        p_s[b] = p_s[b] - ps

    @wp.func(module=M)
    def table_share(tab: wp.array2d(dtype=f64), b: int, c: int, hb: int, s: int, n: int, axial: int, vec: int):
        """Sum of a bubble's tabulated weights (column m: index hb - s + m) over the stencil indices that fold onto
        cell c: c itself, its mirror past the upper face and, on the axial axis, its mirror past the lower face
        (no fold at the axis: there the table holds 0 below r = 0); with ``vec`` the mirrored indices count with a
        minus sign (the normal vector component flips)."""
        sg = f64(1.0)
        if vec != 0:
            sg = f64(-1.0)
        acc = f64(0.0)
        m = c - (hb - s)
        if m >= 0 and m <= 2 * s:
            acc += tab[b, m]
        m = 2 * n - 1 - c - (hb - s)
        if m >= 0 and m <= 2 * s:
            acc += sg * tab[b, m]
        if axial != 0:
            m = -1 - c - (hb - s)
            if m >= 0 and m <= 2 * s:
                acc += sg * tab[b, m]
        return acc

    @wp.kernel(module=M, enable_backward=False)
    def deposit_gather_rz(order: wp.array(dtype=wp.int32), start: wp.array(dtype=wp.int32),
                          end: wp.array(dtype=wp.int32), pos: wp.array(dtype=wp.vec3d), sigma: wp.array(dtype=f64),
                          home: wp.array(dtype=wp.vec3i), w0: wp.array2d(dtype=f64), w1: wp.array2d(dtype=f64),
                          wz: wp.array2d(dtype=f64), vol: wp.array(dtype=f64), vrate: wp.array(dtype=f64),
                          force: wp.array(dtype=wp.vec3d), lo: wp.vec3d, dx: wp.vec3d, n: wp.vec3i, smax: int,
                          reach: int, field: wp.array4d(dtype=f64)):
        """field at annular cell (j, i) = sum over the bubbles homed within +-reach cells, in (cell, sorted index)
        order, of V W_ij, dV/dt W_ij, (F . e_r) W1_ij, F_z W_ij and (row 6) R W_ij over the cell volume
        2 pi r_i dr dz (fixed-order gather, no atomics: bitwise repeatable)."""
        j, i = wp.tid()
        rc = lo[0] + (f64(i) + f64(0.5)) * dx[0]
        cvol = f64(2.0) * f64(3.141592653589793) * rc * dx[0] * dx[1]
        a = f64(0.0)
        ar = f64(0.0)
        fr = f64(0.0)
        fz = f64(0.0)
        rr = f64(0.0)
        for jj in range(wp.max(j - reach, 0), wp.min(j + reach, n[1] - 1) + 1):
            for ii in range(wp.max(i - reach, 0), wp.min(i + reach, n[0] - 1) + 1):
                cell = jj * n[0] + ii
                for t in range(start[cell], end[cell]):
                    b = order[t]
                    sig = sigma[b]
                    hb = home[b]
                    sr = half_width(sig, dx[0], smax)
                    g0 = table_share(w0, b, i, hb[0], sr, n[0], 0, 0)
                    g1 = table_share(w1, b, i, hb[0], sr, n[0], 0, 1)
                    if g0 != f64(0.0) or g1 != f64(0.0):
                        sz = half_width(sig, dx[1], smax)
                        ez = table_share(wz, b, j, hb[1], sz, n[1], 1, 0) / cvol
                        ezs = table_share(wz, b, j, hb[1], sz, n[1], 1, 1) / cvol
                        a += g0 * ez * vol[b]
                        ar += g0 * ez * vrate[b]
                        rr += g0 * ez * deposited_radius(vol[b])
                        x = pos[b]
                        rb = radius_of(x)
                        f = force[b]
                        c = f64(1.0)
                        s = f64(0.0)
                        if rb > f64(0.0):
                            c = x[0] / rb
                            s = x[1] / rb
                        fr += g1 * ez * (f[0] * c + f[1] * s)
                        fz += g0 * ezs * f[2]
        field[0, 0, j, i] = a
        field[1, 0, j, i] = ar
        field[2, 0, j, i] = fr
        field[3, 0, j, i] = fz
        field[4, 0, j, i] = f64(0.0)
        field[6, 0, j, i] = rr

    @wp.kernel(module=M, enable_backward=False)
    def add_mixture_sources_rz(q: wp.array4d(dtype=real), w: wp.array4d(dtype=real), field: wp.array4d(dtype=f64),
                               nmat: int, h: wp.vec3i, alpha_max: f64, rhs: wp.array4d(dtype=real)):
        """The 3D two-way sources (projection.add_mixture_sources) on an r-z grid: theta = (d alpha/dt)/(1 - alpha)
        compresses the liquid materials, the force density (f_r, f_z) enters the two momenta and f . u the energy
        (per unit volume, like every r-z conserved variable)."""
        j, i = wp.tid()
        jp = j + h[1]
        ip_ = i + h[0]
        al = wp.min(field[0, 0, j, i], alpha_max)
        th = field[1, 0, j, i] / (f64(1.0) - al)
        p = f64(w[2 * nmat + 2, 0, jp, ip_])
        for m in range(nmat):
            rhs[nmat + m, 0, jp, ip_] = rhs[nmat + m, 0, jp, ip_] + real(th * f64(q[nmat + m, 0, jp, ip_]))
            rhs[2 * nmat + m, 0, jp, ip_] = rhs[2 * nmat + m, 0, jp, ip_] + real(
                th * (f64(q[2 * nmat + m, 0, jp, ip_]) + f64(q[m, 0, jp, ip_]) * p))
        pw = f64(0.0)
        for d in range(2):
            fd = field[2 + d, 0, j, i]
            rhs[3 * nmat + d, 0, jp, ip_] = rhs[3 * nmat + d, 0, jp, ip_] + real(
                th * f64(q[3 * nmat + d, 0, jp, ip_]) + fd)
            pw += fd * f64(w[2 * nmat + d, 0, jp, ip_])
        rhs[3 * nmat + 2, 0, jp, ip_] = rhs[3 * nmat + 2, 0, jp, ip_] + real(
            th * (f64(q[3 * nmat + 2, 0, jp, ip_]) + p) + pw)

    @wp.kernel(module=M, enable_backward=False)
    def confine_nuclei_rz(pos: wp.array(dtype=wp.vec3d), vel: wp.array(dtype=wp.vec3d), R: wp.array(dtype=f64),
                          active: wp.array(dtype=wp.int32), lo: wp.vec3d, hi: wp.vec3d, sides: wp.vec2i,
                          counters: wp.array(dtype=wp.int32)):
        """Axial faces z = lo[1], hi[1] (codes of the grid's y_lo, y_hi) and the outer radius r = hi[0] (x_hi):
        a wall or symmetry side keeps the bubble >= R inside and reflects its normal velocity; an open side removes
        it (counters[1]).  The axis is no boundary for a 3D point.  ``sides`` packs 2 bits per grid side (x_lo,
        x_hi, y_lo, y_hi, ...): 0 open, 1 wall, 2 symmetry."""
        b = wp.tid()
        if active[b] == 0:
            return
        x = pos[b]
        v = vel[b]
        r = R[b]
        gone = int(0)
        for sd in range(2):
            code = (sides[0] >> (2 * (2 + sd))) & 3
            sign = f64(1.0)
            face = lo[1]
            if sd == 1:
                sign = f64(-1.0)
                face = hi[1]
            dist = sign * (x[2] - face)
            if code != 0 and dist < r:
                x[2] = face + sign * r
                if sign * v[2] < f64(0.0):
                    v[2] = -v[2]
            if code == 0 and dist < f64(0.0):
                gone = 1
        code = (sides[0] >> 2) & 3
        rb = radius_of(x)
        if rb > hi[0] - r and code != 0 and rb > f64(0.0):
            c = x[0] / rb
            s = x[1] / rb
            x[0] = (hi[0] - r) * c
            x[1] = (hi[0] - r) * s
            vr = v[0] * c + v[1] * s
            if vr > f64(0.0):
                v[0] = v[0] - f64(2.0) * vr * c
                v[1] = v[1] - f64(2.0) * vr * s
        if code == 0 and rb > hi[0]:
            gone = 1
        pos[b] = x
        vel[b] = v
        if gone != 0:
            active[b] = 0
            wp.atomic_add(counters, 1, 1)

    for name, obj in list(locals().items()):
        if name not in ("real", "ns", "M"):
            setattr(ns, name, obj)
