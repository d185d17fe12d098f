# Frozen copy of kernels/fluid/riemann.py at baaa104 (before flux-flat): compute_face_flux with a run-time axis
# and 4D indices without nonneg, for tools/flux_kernel_bench.py (old and new kernels on the same card in the same
# call). Do not edit: it is the baseline of that comparison.
"""MUSCL reconstruction and HLLC / HLL / Rusanov face fluxes of the six-equation model.

Built per (float type, number of materials N, dimension D): N and D are compile-time constants
here, so every loop over materials, velocity components and variables is unrolled and the small
per-thread vectors live in registers (with run-time bounds they went to local memory, the main
cost of the flux evaluation on a GPU).

Reconstruction is on the primitives (alpha_m, rho_m, u, p), limited slopes per cell
(minmod / van Leer / MC, or first order); volume fractions use THINC where it is on.  The face
states are reconstructed once per face; a face whose reconstructed states are not admissible
(rho_m <= 0, alpha_m outside [0, 1], c^2 <= 0) falls back to first order.

Slopes use the cell-centre distances of the (possibly stretched) axis: with the undivided differences
a = q_i - q_{i-1}, b = q_{i+1} - q_i, the width dx_i and the centre distances d_-, d_+, the one-sided
slopes times dx_i are a' = a dx_i / d_-, b' = b dx_i / d_+ (the host precomputes the two weights per
cell, gpucav.grid.Grid.slope_weights); the limiter acts on a', b', the face values are
q_i -+ sigma dx_i / 2 at the faces x_i -+ dx_i / 2, and the bounds that keep a face value between the
neighbouring cell values stay 2|a|, 2|b| (MC; van Leer clipped to them).  On a uniform axis the weights
are exactly 1 and this is the index-based MUSCL bit for bit.

Every advected density psi (alpha_m, alpha_m rho_m, alpha_m rho_m e_m, rho u_t) has the
HLLC flux psi_K u_f with K the upwind side of the contact and
u_f = u_K (supersonic) or S* (S_K - u_K) / (S_K - S*) (star region); u_f is also the
face velocity of the non-conservative terms (alpha div u, alpha p div u).
"""

import warp as wp


def build(real, ns) -> None:
    vec3r = ns.vec3r
    Arr = wp.array4d(dtype=real)
    Mat = wp.array2d(dtype=real)
    Vec = wp.array(dtype=real)
    phase_rhoe, phase_c2, side_cell, axis_offsets = ns.phase_rhoe, ns.phase_c2, ns.side_cell, ns.axis_offsets
    N, D = ns.N, ns.D
    NV = 3 * N + D + 1  # conserved variables
    NP = 2 * N + D + 1  # primitives
    NF = NV + 1  # fluxes + face velocity
    PI = 2 * N + D  # index of p among the primitives
    vecF = wp.types.vector(length=NF, dtype=real)
    vecP = wp.types.vector(length=NP, dtype=real)
    vecM = wp.types.vector(length=N, dtype=real)
    ns.vecF, ns.vecP, ns.vecM, ns.NV, ns.NP, ns.NF = vecF, vecP, vecM, NV, NP, NF

    @wp.func
    def limited_slope(a: real, b: real, wa: real, wb: real, lim: int):
        """Limited slope times the cell width from the backward and forward differences a, b and their
        centre-distance weights wa = dx / d_-, wb = dx / d_+ (1 on a uniform axis)."""
        zero = real(0.0)
        one = real(1.0)
        if lim == 0 or a * b <= zero:
            return zero
        sa = a * wa
        sb = b * wb
        if lim == 1:  # minmod
            if wp.abs(sa) < wp.abs(sb):
                return sa
            return sb
        if lim == 2:  # van Leer
            h = real(2.0) * sa * sb / (sa + sb)
            if wa == one and wb == one:
                return h
            bound = real(2.0) * wp.min(wp.abs(a), wp.abs(b))  # face values within the neighbours' range
            if wp.abs(h) > bound:
                if h < zero:
                    return -bound
                return bound
            return h
        s = real(1.0)  # MC: minmod(2a, 2b, (a'+b')/2)
        if a < zero:
            s = real(-1.0)
        return s * wp.min(wp.min(real(2.0) * wp.abs(a), real(2.0) * wp.abs(b)), real(0.5) * wp.abs(sa + sb))

    @wp.func
    def thinc_face(am: real, a0: real, ap: real, beta: real, cb: real, sb: real, tb: real, right_face: int):
        """THINC value of a volume fraction at the right (right_face = 1) or left face of the middle cell.

        In a cell with a monotone jump (a_min < a0 < a_max) the profile is
        a(X) = a_min + D/2 (1 + theta tanh(beta X - s)), X in [0, 1], whose cell average a0 fixes
        tanh s = (cosh beta - B) / sinh beta with B = exp(theta beta (2 C - 1)), C = (a0 - a_min) / D
        (Xiao et al. 2005; Shyue & Xiao 2014).  Face values:
        right a_min + D/2 (1 + theta tanh(beta - s)), left a_min + D/2 (1 - theta tanh s).
        Non-monotone or nearly uniform stencils keep the cell average.  cb, sb, tb: cosh, sinh, tanh of beta.
        """
        lo = wp.min(am, ap)
        d = wp.max(am, ap) - lo
        if d < real(1.0e-6) or (a0 - am) * (ap - a0) <= real(0.0):
            return a0
        theta = real(1.0)
        if ap < am:
            theta = real(-1.0)
        c = wp.min(wp.max((a0 - lo) / d, real(1.0e-12)), real(1.0) - real(1.0e-12))
        b = wp.exp(theta * beta * (real(2.0) * c - real(1.0)))
        ts = (cb - b) / sb
        if right_face == 1:
            return lo + real(0.5) * d * (real(1.0) + theta * (tb - ts) / (real(1.0) - tb * ts))
        return lo + real(0.5) * d * (real(1.0) - theta * ts)

    @wp.func
    def hll(fl: real, fr: real, ul: real, ur: real, sl: real, sr: real):
        """HLL flux (S_R F_L - S_L F_R + S_L S_R (U_R - U_L)) / (S_R - S_L), upwinded when supersonic."""
        if sl >= real(0.0):
            return fl
        if sr <= real(0.0):
            return fr
        return (sr * fl - sl * fr + sl * sr * (ur - ul)) / (sr - sl)

    @wp.func
    def face_flux(w: Arr, mat: Mat, sw: Vec, c: int, axis: int, i: int, j: int, k: int, di: int, dj: int, dk: int,
                  limiter: int, riemann: int, low_mach: int, beta: real):
        """Fluxes of every conserved variable (entries 0 .. NV-1) and the face velocity u_f (entry NV)
        on the face between cells (i,j,k) - e_axis and (i,j,k); c is the index of (i,j,k) along ``axis``
        and sw that axis's slope weights (sw[2c], sw[2c+1]: dx_c / d_-, dx_c / d_+ of padded cell c)."""
        f = vecF()
        zero = real(0.0)
        one = real(1.0)
        tiny = real(1.0e-30)
        # the four-cell stencil of every primitive, read once
        s0 = vecP()
        s1 = vecP()
        s2 = vecP()
        s3 = vecP()
        for v in range(NP):
            s0[v] = w[v, k - 2 * dk, j - 2 * dj, i - 2 * di]
            s1[v] = w[v, k - dk, j - dj, i - di]
            s2[v] = w[v, k, j, i]
            s3[v] = w[v, k + dk, j + dj, i + di]
        # limited reconstruction (THINC for the volume fractions where on)
        L = vecP()
        R = vecP()
        thinc = beta > zero and limiter != 0
        cb = one
        sb = one
        tb = zero
        if thinc:
            cb = wp.cosh(beta)
            sb = wp.sinh(beta)
            tb = wp.tanh(beta)
        wlm = sw[2 * c - 2]  # left cell c - 1
        wlp = sw[2 * c - 1]
        wrm = sw[2 * c]  # right cell c
        wrp = sw[2 * c + 1]
        for v in range(NP):
            if v < N and thinc:
                L[v] = thinc_face(s0[v], s1[v], s2[v], beta, cb, sb, tb, 1)
                R[v] = thinc_face(s1[v], s2[v], s3[v], beta, cb, sb, tb, 0)
            else:
                L[v] = s1[v] + real(0.5) * limited_slope(s1[v] - s0[v], s2[v] - s1[v], wlm, wlp, limiter)
                R[v] = s2[v] - real(0.5) * limited_slope(s2[v] - s1[v], s3[v] - s2[v], wrm, wrp, limiter)
        # admissibility of the reconstruction, else first order on this face
        c2l = vecM()
        c2r = vecM()
        bad = bool(False)
        for m in range(N):
            al = L[m]
            ar = R[m]
            rl = L[N + m]
            rr = R[N + m]
            if al < zero or ar < zero or al > one or ar > one or rl <= zero or rr <= zero:
                bad = True
            else:
                c2l[m] = phase_c2(mat, m, rl, L[PI])
                c2r[m] = phase_c2(mat, m, rr, R[PI])
                if c2l[m] <= zero or c2r[m] <= zero:
                    bad = True
        if bad:
            L = s1
            R = s2
            for m in range(N):
                c2l[m] = phase_c2(mat, m, L[N + m], L[PI])
                c2r[m] = phase_c2(mat, m, R[N + m], R[PI])
        pl = L[PI]
        pr = R[PI]
        # mixture density, internal energy and frozen sound speed on both sides
        rhol = zero
        rhor = zero
        rel = zero
        rer = zero
        rc2l = zero
        rc2r = zero
        ml = vecM()  # rho_m e_m on each side
        mr = vecM()
        for m in range(N):
            al = L[m]
            ar = R[m]
            rl = L[N + m]
            rr = R[N + m]
            ml[m] = phase_rhoe(mat, m, rl, pl)
            mr[m] = phase_rhoe(mat, m, rr, pr)
            rhol += al * rl
            rhor += ar * rr
            rel += al * ml[m]
            rer += ar * mr[m]
            rc2l += al * rl * wp.max(c2l[m], zero)
            rc2r += ar * rr * wp.max(c2r[m], zero)
        cl = wp.sqrt(wp.max(rc2l / rhol, tiny))
        cr = wp.sqrt(wp.max(rc2r / rhor, tiny))
        ul = vec3r(zero, zero, zero)
        ur = vec3r(zero, zero, zero)
        for d in range(D):
            ul[d] = L[2 * N + d]
            ur[d] = R[2 * N + d]
        # Thornber et al. (2008): scale the velocity jump by z = min(1, M), on single-phase faces only:
        # both sides hold the same material at alpha > 1 - 1e-6.  On a face touching a mixture the
        # velocity-jump (acoustic) term of p* is what damps the light phase against the heavy one; there
        # z ~ |u| / c_frozen ~ 0.01 removed it, the gas in the bubble rang at up to M ~ 1.4 and the
        # relaxation turned that into heat (r-z Rayleigh collapse: gas 140x its adiabatic energy, the
        # collapse +14% behind Keller-Herring at 1 us on 40^2, +23% on 80^2; tools/rayleigh_lag_study.py).
        lm_face = bool(False)
        if low_mach != 0:
            for m in range(N):
                if L[m] > one - real(1.0e-6) and R[m] > one - real(1.0e-6):
                    lm_face = True
        if lm_face:
            z = wp.min(real(1.0), wp.max(wp.length(ul) / cl, wp.length(ur) / cr))
            mean = real(0.5) * (ul + ur)
            jump = real(0.5) * z * (ul - ur)
            ul = mean + jump
            ur = mean - jump
        nrm = vec3r(zero, zero, zero)
        if axis == 0:
            nrm = vec3r(one, zero, zero)
        elif axis == 1:
            nrm = vec3r(zero, one, zero)
        else:
            nrm = vec3r(zero, zero, one)
        unl = wp.dot(ul, nrm)
        unr = wp.dot(ur, nrm)
        el = rel + real(0.5) * rhol * wp.dot(ul, ul)
        er = rer + real(0.5) * rhor * wp.dot(ur, ur)
        sl = wp.min(unl - cl, unr - cr)
        sr = wp.max(unl + cl, unr + cr)
        if riemann == 2:  # Rusanov: symmetric bounds
            smax = wp.max(wp.abs(unl) + cl, wp.abs(unr) + cr)
            sl = -smax
            sr = smax
        ss = (pr - pl + rhol * unl * (sl - unl) - rhor * unr * (sr - unr)) / (rhol * (sl - unl) - rhor * (sr - unr))
        if riemann == 0:
            # HLLC: upwind side K of the contact, u_f, normal-momentum and energy fluxes
            left = ss >= zero
            sk = sr
            rk = rhor
            uk = unr
            pk = pr
            ek = er
            if left:
                sk = sl
                rk = rhol
                uk = unl
                pk = pl
                ek = el
            uf = uk
            fmn = rk * uk * uk + pk
            fe = (ek + pk) * uk
            if sl < zero and sr > zero:
                rstar = rk * (sk - uk) / (sk - ss)
                uf = ss * (sk - uk) / (sk - ss)
                estar = rstar * (ek / rk + (ss - uk) * (ss + pk / (rk * (sk - uk))))
                fmn = fmn + sk * (rstar * ss - rk * uk)
                fe = fe + sk * (estar - ek)
            for m in range(N):
                ak = R[m]
                rmk = R[N + m]
                emk = mr[m]
                if left:
                    ak = L[m]
                    rmk = L[N + m]
                    emk = ml[m]
                f[m] = ak * uf
                f[N + m] = ak * rmk * uf
                f[2 * N + m] = ak * emk * uf
            for d in range(D):
                if d == axis:
                    f[3 * N + d] = fmn
                elif left:
                    f[3 * N + d] = rhol * ul[d] * uf
                else:
                    f[3 * N + d] = rhor * ur[d] * uf
            f[3 * N + D] = fe
            f[NV] = uf
        else:
            # HLL / Rusanov on every variable; u_f is the HLL flux of a unit density
            for m in range(N):
                al = L[m]
                ar = R[m]
                rl = L[N + m]
                rr = R[N + m]
                f[m] = hll(al * unl, ar * unr, al, ar, sl, sr)
                f[N + m] = hll(al * rl * unl, ar * rr * unr, al * rl, ar * rr, sl, sr)
                fl = al * ml[m]
                fr = ar * mr[m]
                f[2 * N + m] = hll(fl * unl, fr * unr, fl, fr, sl, sr)
            for d in range(D):
                fl = rhol * ul[d] * unl
                fr = rhor * ur[d] * unr
                if d == axis:
                    fl = fl + pl
                    fr = fr + pr
                f[3 * N + d] = hll(fl, fr, rhol * ul[d], rhor * ur[d], sl, sr)
            f[3 * N + D] = hll((el + pl) * unl, (er + pr) * unr, el, er, sl, sr)
            f[NV] = hll(unl, unr, real(1.0), real(1.0), sl, sr)
        return f

    @wp.kernel(module=ns.module, enable_backward=False)
    def compute_face_flux(w: Arr, mat: Mat, sw: Vec, axis: int, hx: int, hy: int, hz: int,
                          limiter: int, riemann: int, low_mach: int, beta: real, flux: Arr):
        """flux[v, face] for every conserved v and flux[NV, face] = face velocity u_f, faces normal to ``axis``
        (sw: that axis's slope weights).

        The face indexed (i,j,k) separates cells (i,j,k) - e_axis and (i,j,k).
        """
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        di, dj, dk = axis_offsets(axis)
        c = i
        if axis == 1:
            c = j
        elif axis == 2:
            c = k
        f = face_flux(w, mat, sw, c, axis, i, j, k, di, dj, dk, limiter, riemann, low_mach, beta)
        for v in range(NF):
            flux[v, k, j, i] = f[v]

    @wp.kernel(module=ns.module, enable_backward=False)
    def accumulate_wall_face_loads(w: Arr, mat: Mat, sw: Vec, axis: int, face: int, hx: int, hy: int, hz: int,
                                   limiter: int, riemann: int, low_mach: int, beta: real, dt: real, p_ref: real,
                                   clock: wp.array(dtype=wp.float64), use_clock: int,
                                   p_wall: wp.array2d(dtype=real), peak: wp.array2d(dtype=real),
                                   impulse: wp.array2d(dtype=real)):
        """Wall map from the wall face itself (index ``face`` along ``axis``, ghosts filled): the face's
        normal-momentum flux, i.e. the pressure the scheme applies to the wall (p* of the Riemann problem
        between the first cell and its mirror; plus rho* v_wall^2 on a moving wall);
        p_wall = that, peak = max(peak, p_wall), impulse += (p_wall - p_ref) dt (use_clock: the device
        clock's dt, nothing on an idle step)."""
        if use_clock != 0:
            if clock[1] <= wp.float64(0.0):
                return
        dts = dt
        if use_clock != 0:
            dts = real(clock[1])
        t1, t0 = wp.tid()
        i, j, k = side_cell(axis, face, t0, t1, hx, hy, hz)
        di, dj, dk = axis_offsets(axis)
        f = face_flux(w, mat, sw, face, axis, i, j, k, di, dj, dk, limiter, riemann, low_mach, beta)
        p = f[3 * N]
        for d in range(D):
            if d == axis:
                p = f[3 * N + d]
        p_wall[t1, t0] = p
        peak[t1, t0] = wp.max(peak[t1, t0], p)
        impulse[t1, t0] = impulse[t1, t0] + (p - p_ref) * dts

    ns.accumulate_wall_face_loads = accumulate_wall_face_loads
    ns.thinc_face, ns.limited_slope, ns.hll = thinc_face, limited_slope, hll
    ns.compute_face_flux, ns.face_flux = compute_face_flux, face_flux
