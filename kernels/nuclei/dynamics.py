"""Radial dynamics (eq. 15, Keller-Herring/Miksis form) and motion (eq. 16-17) of the nuclei.

One thread per bubble integrates y = (R, dR/dt, x, u_b) over the flow step [t, t + dt]
with the embedded Dormand-Prince 5(4) pair and per-bubble step-size control.  The
encountered pressure is linear over the step (the secant between the samples at the two
ends, so dp_enc/dt is its slope); u_enc, grad p, vorticity and the mixture sound speed
are frozen at their end-of-step samples.
"""

import warp as wp

f64 = wp.float64


def build(real, ns, max_registers=None) -> None:
    """The kernels into ``ns``; ``max_registers`` (CUDA __maxnreg__ of step_nuclei) only for
    tools/nuclei_kernel_bench.py's variants, in a module of their own."""
    M = ns.module
    options = {} if max_registers is None else {"cuda_max_registers": int(max_registers)}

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
    def yscale(a: f64, d: Y):
        """a d: the first term of a Dormand-Prince stage sum."""
        r = Y()
        r.R = a * d.R
        r.Rd = a * d.Rd
        r.x = a * d.x
        r.v = a * d.v
        return r

    @wp.func(module=M)
    def yacc(acc: Y, a: f64, d: Y):
        """acc + a d: one more term of a stage sum, added left to right (the order of the former six-term axpy)."""
        r = Y()
        r.R = acc.R + a * d.R
        r.Rd = acc.Rd + a * d.Rd
        r.x = acc.x + a * d.x
        r.v = acc.v + a * d.v
        return r

    @wp.func(module=M)
    def ystage(y: Y, h: f64, acc: Y):
        """y + h acc: the stage state from its sum."""
        r = Y()
        r.R = y.R + h * acc.R
        r.Rd = y.Rd + h * acc.Rd
        r.x = y.x + h * acc.x
        r.v = y.v + h * acc.v
        return r

    @wp.func(module=M)
    def vmax(a: wp.vec3d):
        return wp.max(wp.abs(a[0]), wp.max(wp.abs(a[1]), wp.abs(a[2])))

    @wp.func(module=M)
    def step_one(b: int, pos: wp.array(dtype=wp.vec3d), vel: wp.array(dtype=wp.vec3d), R: wp.array(dtype=f64),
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
            # the stage sums, yn's sum and the error's sum are axpy's and the error's sums term by term in their
            # order (the zero-weight terms z k1 included): the same operations, bitwise.  k2 .. k5 are summed
            # into the k6 stage, yn's and the error's sums just before k6, so that k6 and k7 are evaluated with
            # k1, two partial sums and y live instead of k1 .. k6 (nuclei-cubin, 2026-12-25: 255 registers + 32
            # bytes of spill before on sm_90)
            acc = yscale(f64(0.2), k1)
            for _q in range(5):
                acc = yacc(acc, z, k1)
            k2 = deriv(ystage(y, hh, acc), s + f64(0.2) * hh, g0, r0, loc, L)
            acc = yacc(yscale(f64(3.0 / 40.0), k1), f64(9.0 / 40.0), k2)
            for _q in range(4):
                acc = yacc(acc, z, k1)
            k3 = deriv(ystage(y, hh, acc), s + f64(0.3) * hh, g0, r0, loc, L)
            acc = yacc(yacc(yscale(f64(44.0 / 45.0), k1), f64(-56.0 / 15.0), k2), f64(32.0 / 9.0), k3)
            for _q in range(3):
                acc = yacc(acc, z, k1)
            k4 = deriv(ystage(y, hh, acc), s + f64(0.8) * hh, g0, r0, loc, L)
            acc = yacc(yacc(yacc(yscale(f64(19372.0 / 6561.0), k1), f64(-25360.0 / 2187.0), k2),
                            f64(64448.0 / 6561.0), k3), f64(-212.0 / 729.0), k4)
            for _q in range(2):
                acc = yacc(acc, z, k1)
            k5 = deriv(ystage(y, hh, acc), s + f64(8.0 / 9.0) * hh, g0, r0, loc, L)
            acc = yacc(yacc(yacc(yacc(yscale(f64(9017.0 / 3168.0), k1), f64(-355.0 / 33.0), k2),
                                 f64(46732.0 / 5247.0), k3), f64(49.0 / 176.0), k4), f64(-5103.0 / 18656.0), k5)
            acc = yacc(acc, z, k1)
            # error = y5 - y4 with the classic coefficient differences
            e1 = f64(71.0 / 57600.0)
            e3 = f64(-71.0 / 16695.0)
            e4 = f64(71.0 / 1920.0)
            e5 = f64(-17253.0 / 339200.0)
            e6 = f64(22.0 / 525.0)
            e7 = f64(-1.0 / 40.0)
            sol = yacc(yacc(yacc(yscale(f64(35.0 / 384.0), k1), f64(500.0 / 1113.0), k3), f64(125.0 / 192.0), k4),
                       f64(-2187.0 / 6784.0), k5)
            err5 = yacc(yacc(yacc(yscale(e1, k1), e3, k3), e4, k4), e5, k5)
            k6 = deriv(ystage(y, hh, acc), s + hh, g0, r0, loc, L)
            yn = ystage(y, hh, yacc(yacc(sol, f64(11.0 / 84.0), k6), z, k1))
            err5 = yacc(err5, e6, k6)
            k7 = deriv(yn, s + hh, g0, r0, loc, L)
            err5 = yacc(err5, e7, k7)
            eR = hh * err5.R
            eRd = hh * err5.Rd
            ex = hh * err5.x
            ev = hh * err5.v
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

    @wp.kernel(module=M, enable_backward=False, **options)
    def step_nuclei(pos: wp.array(dtype=wp.vec3d), vel: wp.array(dtype=wp.vec3d), R: wp.array(dtype=f64),
                    Rd: wp.array(dtype=f64), Rdd: wp.array(dtype=f64), R0: wp.array(dtype=f64),
                    pg0: wp.array(dtype=f64), active: wp.array(dtype=wp.int32), hlast: wp.array(dtype=f64),
                    p_old: wp.array(dtype=f64), p_new: wp.array(dtype=f64), u_s: wp.array(dtype=wp.vec3d),
                    gp_s: wp.array(dtype=wp.vec3d), om_s: wp.array(dtype=wp.vec3d), a_s: wp.array(dtype=f64),
                    sigma: wp.array(dtype=f64), L: Liquid, t0: f64, dt: f64, rtol: f64, atol_r: f64, atol_v: f64, cap: int,
                    ext: wp.array2d(dtype=f64), counters: wp.array(dtype=wp.int32), substeps: wp.array(dtype=wp.int32),
                    omega: wp.array(dtype=f64)):
        """step_one of nucleus wp.tid() (the solver's launch)."""
        step_one(wp.tid(), pos, vel, R, Rd, Rdd, R0, pg0, active, hlast, p_old, p_new, u_s, gp_s, om_s, a_s, sigma,
                 L, t0, dt, rtol, atol_r, atol_v, cap, ext, counters, substeps, omega)

    @wp.kernel(module=M, enable_backward=False)
    def step_nuclei_sorted(order: wp.array(dtype=wp.int32), pos: wp.array(dtype=wp.vec3d),
                           vel: wp.array(dtype=wp.vec3d), R: wp.array(dtype=f64), Rd: wp.array(dtype=f64),
                           Rdd: wp.array(dtype=f64), R0: wp.array(dtype=f64), pg0: wp.array(dtype=f64),
                           active: wp.array(dtype=wp.int32), hlast: wp.array(dtype=f64), p_old: wp.array(dtype=f64),
                           p_new: wp.array(dtype=f64), u_s: wp.array(dtype=wp.vec3d), gp_s: wp.array(dtype=wp.vec3d),
                           om_s: wp.array(dtype=wp.vec3d), a_s: wp.array(dtype=f64), sigma: wp.array(dtype=f64),
                           L: Liquid, t0: f64, dt: f64, rtol: f64, atol_r: f64, atol_v: f64, cap: int,
                           ext: wp.array2d(dtype=f64), counters: wp.array(dtype=wp.int32),
                           substeps: wp.array(dtype=wp.int32), omega: wp.array(dtype=f64)):
        """step_nuclei with thread t stepping nucleus order[t]: each nucleus computes the same (step_one; the
        counters and omega are order-free integer adds and float maxima), so any permutation gives the same
        arrays bit for bit.  An order that groups nuclei of alike sub-step counts lets a warp's threads leave
        the sub-step loop together (tools/nuclei_kernel_bench.py times it with the last step's counts sorted)."""
        step_one(order[wp.tid()], pos, vel, R, Rd, Rdd, R0, pg0, active, hlast, p_old, p_new, u_s, gp_s, om_s, a_s,
                 sigma, L, t0, dt, rtol, atol_r, atol_v, cap, ext, counters, substeps, omega)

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
        if name not in ("real", "ns", "M", "max_registers", "options"):
            setattr(ns, name, obj)
