"""Nozzle inflow ghost cells and the wall-shear map (a Warp module of their own, compiled on first use).

Nozzle (boundary kind 6, gpucav.fluid.options.Boundary.NOZZLE): the velocity is prescribed on the boundary
face, u_face(x, t), and every ghost layer is the reflection of its mirror cell through it,

    u_ghost = 2 u_face - u_mirror      (all components),

so a no-slip plate is u_face = 0 and the viscous face gradient (u_inner - u_ghost) / dx sees the face value.
With s the distance from the orifice centre (c0, c1) on the face (the two transverse axes in increasing
order; one in 2D), the normal component into the domain is

    u_n = U [shape(s) + disturbance(s, t)],
    shape: uniform 1 | parabolic max(1 - s^2 / R^2, 0) | top hat (s <= R) |
           tanh (1 + tanh(R / (4 theta) (R / s - s / R))) / 2,

(Michalke & Hermann, JFM 114, 1982: 1 on the axis, momentum thickness -> theta for R >> theta), the disturbance

    A_l sin(omega_l t) shape  +  4 shape (1 - shape) A_a sum_m cos(m phi + phase_m) sin(omega_m t + psi_m)

(longitudinal: the whole jet pulses and the shear layer rolls up into rings; azimuthal, 3D only, phi the
angle about the centre: confined to the shear layer, seeds the streamwise vortices), and the tangential
components are u_t = a (x_t - c_t) (an outer stagnation-point flow of strain a: Homann in r-z and 3D).
Ghost pressure and, outside the orifice (shape < 1/2), the material and densities are mirrored (a wall);
inside, alpha and rho are the prescribed inflow state.

Wall shear: at each face of the mapped wall side, with u1, u2 the tangential velocity of the first two cells
and h1 < h2 their centres' distances from the wall (no slip: u = 0 on it), the quadratic through the three
points gives the wall-normal gradient

    du/dn = (u1 h2^2 - u2 h1^2) / (h1 h2 (h2 - h1))       (second order; exact for u = b1 n + b2 n^2),

and tau_w = mu1 du/dn with the first cell's mixture viscosity mu = sum_m alpha_m mu_m (eq. 11): the stress
the fluid exerts on the wall along each transverse axis.  Maps: the components, |tau_w|, its running
maximum and int |tau_w|^2 dt (the RMS map is its root over the elapsed time).
"""

import warp as wp


def build(real, ns) -> None:
    Arr = wp.array4d(dtype=real)
    Vec = wp.array(dtype=real)
    Map = wp.array2d(dtype=real)

    @wp.func
    def transverse_axes(axis: int):
        """The two axes other than ``axis``, in increasing order."""
        b0 = 1
        b1 = 2
        if axis == 1:
            b0 = 0
        elif axis == 2:
            b0 = 0
            b1 = 1
        return b0, b1

    @wp.func
    def coord(b: int, i: int, j: int, k: int, xc: Vec, yc: Vec, zc: Vec):
        if b == 0:
            return xc[i]
        if b == 1:
            return yc[j]
        return zc[k]

    @wp.kernel(module=ns.module, enable_backward=False)
    def fill_nozzle_halo(nmat: int, dim: int, axis: int, side: int, halo: int, ncell: int, hx: int, hy: int, hz: int,
                         inflow: Vec, speed_in: real, profile: int, radius: real, theta: real, c0: real, c1: real,
                         strain: real, t_in: real, a_long: real, omega_long: real, a_az: real, nmodes: int,
                         modes: Map, xc: Vec, yc: Vec, zc: Vec, clock: wp.array(dtype=wp.float64), use_clock: int,
                         stage_c: wp.float64, ramp: wp.float64, w: Arr):
        """Ghost layers of a nozzle side (module docstring); ``modes`` rows (m, phase_m, omega_m, psi_m).
        use_clock: the time is the device clock's t + stage_c dt, and the face speed follows the start-up
        ramp there, speed sin^2(pi t / (2 ramp)) for t < ramp, in the host's float64 arithmetic."""
        t = t_in
        speed = speed_in
        if use_clock != 0:
            tt = clock[0] + stage_c * clock[1]
            t = real(tt)
            if ramp > wp.float64(0.0) and tt < ramp:
                sn = wp.sin(wp.float64(0.5) * wp.float64(3.141592653589793) * wp.max(tt, wp.float64(0.0)) / ramp)
                speed = real(wp.float64(speed) * (sn * sn))
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        g = ii
        if axis == 1:
            g = jj
        elif axis == 2:
            g = kk
        ghost = halo - 1 - g
        mirror = halo + g
        sgn = real(-1.0)
        if side == 1:
            ghost = halo + ncell + g
            mirror = halo + ncell - 1 - g
            sgn = real(1.0)
        gi = i
        gj = j
        gk = k
        si = i
        sj = j
        sk = k
        if axis == 0:
            gi = ghost
            si = mirror
        elif axis == 1:
            gj = ghost
            sj = mirror
        else:
            gk = ghost
            sk = mirror
        b0, b1 = transverse_axes(axis)
        d0 = coord(b0, i, j, k, xc, yc, zc) - c0
        d1 = real(0.0)
        if dim > 2:
            d1 = coord(b1, i, j, k, xc, yc, zc) - c1
        s = wp.sqrt(d0 * d0 + d1 * d1)
        shape = real(1.0)
        if profile == 1:
            shape = wp.max(real(1.0) - s * s / (radius * radius), real(0.0))
        elif profile == 2:
            if s > radius:
                shape = real(0.0)
        elif profile == 3:
            if s > real(1e-3) * radius:
                shape = real(0.5) * (real(1.0) + wp.tanh(radius / (real(4.0) * theta) * (radius / s - s / radius)))
        amp = a_long * wp.sin(omega_long * t) * shape
        if nmodes > 0:
            phi = wp.atan2(d1, d0)
            acc = real(0.0)
            for q in range(nmodes):
                acc = acc + wp.cos(modes[q, 0] * phi + modes[q, 1]) * wp.sin(modes[q, 2] * t + modes[q, 3])
            amp = amp + real(4.0) * shape * (real(1.0) - shape) * a_az * acc
        n = nmat
        for v in range(2 * n + dim + 1):
            w[v, gk, gj, gi] = w[v, sk, sj, si]
        if shape >= real(0.5):
            for v in range(2 * n):
                w[v, gk, gj, gi] = inflow[v]
        un = -sgn * speed * (shape + amp)
        w[2 * n + axis, gk, gj, gi] = real(2.0) * un - w[2 * n + axis, sk, sj, si]
        w[2 * n + b0, gk, gj, gi] = real(2.0) * strain * d0 - w[2 * n + b0, sk, sj, si]
        if dim > 2:
            w[2 * n + b1, gk, gj, gi] = real(2.0) * strain * d1 - w[2 * n + b1, sk, sj, si]

    cell_index = ns.side_cell  # the (i, j, k) of a wall-side cell, shared with the main fluid module (eos.py)

    @wp.kernel(module=ns.module, enable_backward=False)
    def accumulate_wall_shear(w: Arr, visc: Vec, nmat: int, dim: int, axis: int, side: int, halo: int, ncell: int,
                              hx: int, hy: int, hz: int, xc: Vec, yc: Vec, zc: Vec, xf: Vec, yf: Vec, zf: Vec,
                              dt: real, clock: wp.array(dtype=wp.float64), use_clock: int,
                              tau0: Map, tau1: Map, tau_abs: Map, peak: Map, sumsq: Map):
        """Wall-shear maps of one wall side, per face (t1, t0) (module docstring); use_clock: dt from the
        device clock (kernels/fluid/clock.py), nothing on an idle step."""
        if use_clock != 0:
            if clock[1] <= wp.float64(0.0):
                return
        dts = dt
        if use_clock != 0:
            dts = real(clock[1])
        t1, t0 = wp.tid()
        first = halo
        second = halo + 1
        f = halo
        if side == 1:
            first = halo + ncell - 1
            second = halo + ncell - 2
            f = halo + ncell
        i1, j1, k1 = cell_index(axis, first, t0, t1, hx, hy, hz)
        i2, j2, k2 = cell_index(axis, second, t0, t1, hx, hy, hz)
        xw = xf[f]
        if axis == 1:
            xw = yf[f]
        elif axis == 2:
            xw = zf[f]
        h1 = wp.abs(coord(axis, i1, j1, k1, xc, yc, zc) - xw)
        h2 = wp.abs(coord(axis, i2, j2, k2, xc, yc, zc) - xw)
        n = nmat
        mu = real(0.0)
        for m in range(n):
            mu = mu + w[m, k1, j1, i1] * visc[m]
        b0, b1 = transverse_axes(axis)
        den = h1 * h2 * (h2 - h1)
        u1 = w[2 * n + b0, k1, j1, i1]
        u2 = w[2 * n + b0, k2, j2, i2]
        s0 = mu * (u1 * h2 * h2 - u2 * h1 * h1) / den
        s1 = real(0.0)
        if dim > 2:
            u1 = w[2 * n + b1, k1, j1, i1]
            u2 = w[2 * n + b1, k2, j2, i2]
            s1 = mu * (u1 * h2 * h2 - u2 * h1 * h1) / den
        a = wp.sqrt(s0 * s0 + s1 * s1)
        tau0[t1, t0] = s0
        tau1[t1, t0] = s1
        tau_abs[t1, t0] = a
        peak[t1, t0] = wp.max(peak[t1, t0], a)
        sumsq[t1, t0] = sumsq[t1, t0] + a * a * dts

    @wp.kernel(module=ns.module, enable_backward=False)
    def no_slip_quadratic_ghost(nmat: int, dim: int, axis: int, side: int, halo: int, ncell: int,
                                hx: int, hy: int, hz: int, w: Arr):
        """Second-order no-slip ghost (after fill_halo's mirror): the first ghost layer's tangential velocity
        u_g = -2 u1 + u2 / 3, the quadratic through u = 0 on the wall and the first two cells (uniform
        spacing), so that the viscous wall-face gradient (u1 - u_g) / dx = (9 u1 - u2) / (3 dx) is second
        order (the mirror's 2 u1 / dx is first order: its error is -u'' dx / 2)."""
        t1, t0 = wp.tid()
        g = halo - 1
        c1 = halo
        c2 = halo + 1
        if side == 1:
            g = halo + ncell
            c1 = halo + ncell - 1
            c2 = halo + ncell - 2
        ig, jg, kg = cell_index(axis, g, t0, t1, hx, hy, hz)
        i1, j1, k1 = cell_index(axis, c1, t0, t1, hx, hy, hz)
        i2, j2, k2 = cell_index(axis, c2, t0, t1, hx, hy, hz)
        n = nmat
        for d in range(dim):
            if d != axis:
                w[2 * n + d, kg, jg, ig] = real(-2.0) * w[2 * n + d, k1, j1, i1] + w[2 * n + d, k2, j2, i2] / real(3.0)

    ns.fill_nozzle_halo, ns.accumulate_wall_shear = fill_nozzle_halo, accumulate_wall_shear
    ns.no_slip_quadratic_ghost = no_slip_quadratic_ghost
