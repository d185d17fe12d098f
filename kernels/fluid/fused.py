"""One-launch SSP-RK stage: fluxes of all faces of a cell, stage combination and relaxation fused.

For every interior cell: along each axis the fluxes of its two faces (riemann.face_flux, evaluated
identically by both neighbours, so the scheme stays conservative), the same divergence and
non-conservative terms as the split path (update.add_face_terms), then q_out = a q0 + b (q1 + dt L)
and the pressure relaxation (relax.relax_cell), all in registers: one read of the stencil's
primitives, of q0 and q1, one write of q_out.  Every face is evaluated twice, so this pays where
memory traffic costs more than arithmetic (the CPU); it is used when there is no viscosity and no
external source.  ``update_stage_xflux`` is the x-flux split path's update: stored x-face fluxes, the other
axes evaluated in place (one face-flux array, no summed right-hand side: the fewest bytes per cell of the
paths that store fluxes).
"""
import warp as wp


def build(real, ns) -> None:
    Arr = wp.array4d(dtype=real)
    Mat = wp.array2d(dtype=real)
    Vec = wp.array(dtype=real)
    N, D = ns.N, ns.D
    vecF, vecM = ns.vecF, ns.vecM
    face_flux, face_metric, add_face_terms, relaxed_stage = ns.face_flux, ns.face_metric, ns.add_face_terms, ns.relaxed_stage
    cell_alpha, clock_dt, add_stored_axis = ns.cell_alpha, ns.clock_dt, ns.add_stored_axis
    NV = ns.NV
    Clock = wp.array(dtype=wp.float64)

    @wp.func
    def add_computed_axis(rhs: vecF, w: Arr, mat: Mat, faces: Vec, sw: Vec, c: int, axis: int, i: int, j: int, k: int,
                          di: int, dj: int, dk: int, radial: int, alpha: vecM, p: real, limiter: int, riemann: int,
                          low_mach: int, beta: real):
        am, ap = face_metric(faces, c, radial)
        fm = face_flux(w, mat, sw, c, axis, i, j, k, di, dj, dk, limiter, riemann, low_mach, beta)
        fp = face_flux(w, mat, sw, c + 1, axis, i + di, j + dj, k + dk, di, dj, dk, limiter, riemann, low_mach, beta)
        return add_face_terms(rhs, fm, fp, am, ap, radial, alpha, p)

    @wp.kernel(module=ns.module, enable_backward=False)
    def advance_stage(w: Arr, q0: Arr, q1: Arr, mat: Mat, xf: Vec, yf: Vec, zf: Vec, sx: Vec, sy: Vec, sz: Vec,
                      axisymmetric: int,
                      hx: int, hy: int, hz: int, limiter: int, riemann: int, low_mach: int, beta: real, a: real,
                      b: real, dt: real, alpha_min: real, iters: int, tol: real, eps: real, clock: Clock,
                      use_clock: int, q_out: Arr, counters: wp.array(dtype=wp.int32)):
        """q_out = relax(a q0 + b (q1 + dt L(q1))) with L from the primitives w of q1 (ghosts filled);
        xf, yf, zf: padded faces, sx, sy, sz: slope weights of each axis.  q_out may be q1 (each cell reads
        only its own q1).  use_clock: dt = clock[DT], nothing done on an idle step (kernels/fluid/clock.py)."""
        if use_clock != 0:
            if clock[1] <= wp.float64(0.0):
                return
        dts = clock_dt(dt, clock, use_clock)
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        alpha = cell_alpha(w, i, j, k)
        p = w[2 * N + D, k, j, i]
        rhs = vecF()
        rhs = add_computed_axis(rhs, w, mat, xf, sx, i, 0, i, j, k, 1, 0, 0, axisymmetric, alpha, p, limiter, riemann,
                                low_mach, beta)
        if D > 1:
            rhs = add_computed_axis(rhs, w, mat, yf, sy, j, 1, i, j, k, 0, 1, 0, 0, alpha, p, limiter, riemann,
                                    low_mach, beta)
        if D > 2:
            rhs = add_computed_axis(rhs, w, mat, zf, sz, k, 2, i, j, k, 0, 0, 1, 0, alpha, p, limiter, riemann,
                                    low_mach, beta)
        relaxed_stage(q0, q1, rhs, i, j, k, a, b, dts, mat, alpha_min, iters, tol, eps, q_out, counters)

    @wp.kernel(module=ns.module, enable_backward=False)
    def update_stage_xflux(w: Arr, fx: Arr, q0: Arr, q1: Arr, extra: Arr, use_extra: int, mat: Mat, xf: Vec, yf: Vec,
                           zf: Vec, sy: Vec, sz: Vec, axisymmetric: int, hx: int, hy: int, hz: int, limiter: int,
                           riemann: int, low_mach: int, beta: real, a: real, b: real, dt: real, alpha_min: real,
                           iters: int, tol: real, eps: real, clock: Clock, use_clock: int, q_out: Arr,
                           counters: wp.array(dtype=wp.int32)):
        """The x-flux split path (least memory with stored fluxes): q_out = relax(a q0 + b (q1 + dt (L + extra)))
        with the x faces' fluxes read from fx and the y and z faces evaluated here (by both neighbours, as in
        advance_stage), summed in update_stage's order.  w is only read (the primitives of q_out follow in a
        separate launch), so neighbours' stencils stay intact."""
        if use_clock != 0:
            if clock[1] <= wp.float64(0.0):
                return
        dts = clock_dt(dt, clock, use_clock)
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        alpha = cell_alpha(w, i, j, k)
        p = w[2 * N + D, k, j, i]
        rhs = vecF()
        rhs = add_stored_axis(rhs, fx, xf, i, i, j, k, 1, 0, 0, axisymmetric, alpha, p)
        if D > 1:
            rhs = add_computed_axis(rhs, w, mat, yf, sy, j, 1, i, j, k, 0, 1, 0, 0, alpha, p, limiter, riemann,
                                    low_mach, beta)
        if D > 2:
            rhs = add_computed_axis(rhs, w, mat, zf, sz, k, 2, i, j, k, 0, 0, 1, 0, alpha, p, limiter, riemann,
                                    low_mach, beta)
        if use_extra != 0:
            for v in range(NV):
                rhs[v] = rhs[v] + extra[v, k, j, i]
        relaxed_stage(q0, q1, rhs, i, j, k, a, b, dts, mat, alpha_min, iters, tol, eps, q_out, counters)

    @wp.kernel(module=ns.module, enable_backward=False)
    def update_stage_pencil(w: Arr, fx: Arr, q0: Arr, q1: Arr, extra: Arr, use_extra: int, mat: Mat, xf: Vec,
                            yf: Vec, zf: Vec, sy: Vec, sz: Vec, axisymmetric: int, hx: int, hy: int, hz: int,
                            seg: int, nlast: int, limiter: int, riemann: int, low_mach: int, beta: real, a: real,
                            b: real, dt: real, alpha_min: real, iters: int, tol: real, eps: real, clock: Clock,
                            use_clock: int, q_out: Arr, counters: wp.array(dtype=wp.int32)):
        """update_stage_xflux with the last axis swept in segments of ``seg`` cells by one thread: each face of
        that axis is evaluated once inside a segment (the high face of a cell is the low face of the next,
        carried in registers; one extra face per segment), the middle axis (3D) by both neighbours, x read from
        fx; summed in update_stage's order.  Launch (segments, n_middle or 1, n_x); w is only read."""
        if use_clock != 0:
            if clock[1] <= wp.float64(0.0):
                return
        dts = clock_dt(dt, clock, use_clock)
        sg, mid, ii = wp.tid()
        i = ii + hx
        j = mid + hy
        k = hz
        start = sg * seg
        stop = wp.min(start + seg, nlast)
        lf = yf
        lw = sy
        if D == 3:
            lf = zf
            lw = sz
        c0 = start + hy
        if D == 3:
            c0 = start + hz
        di = 0
        dj = 1
        dk = 0
        if D == 3:
            dj = 0
            dk = 1
        if D == 3:
            k = c0
        else:
            j = c0
        fm = face_flux(w, mat, lw, c0, D - 1, i, j, k, di, dj, dk, limiter, riemann, low_mach, beta)
        for n in range(start, stop):
            c = n + hy
            if D == 3:
                c = n + hz
                k = c
            else:
                j = c
            fp = face_flux(w, mat, lw, c + 1, D - 1, i + di, j + dj, k + dk, di, dj, dk, limiter, riemann, low_mach,
                           beta)
            alpha = cell_alpha(w, i, j, k)
            p = w[2 * N + D, k, j, i]
            rhs = vecF()
            rhs = add_stored_axis(rhs, fx, xf, i, i, j, k, 1, 0, 0, axisymmetric, alpha, p)
            if D == 3:
                rhs = add_computed_axis(rhs, w, mat, yf, sy, j, 1, i, j, k, 0, 1, 0, 0, alpha, p, limiter, riemann,
                                        low_mach, beta)
            am, ap = face_metric(lf, c, 0)
            rhs = add_face_terms(rhs, fm, fp, am, ap, 0, alpha, p)
            if use_extra != 0:
                for v in range(NV):
                    rhs[v] = rhs[v] + extra[v, k, j, i]
            relaxed_stage(q0, q1, rhs, i, j, k, a, b, dts, mat, alpha_min, iters, tol, eps, q_out, counters)
            fm = fp

    ns.advance_stage, ns.update_stage_xflux, ns.update_stage_pencil = advance_stage, update_stage_xflux, update_stage_pencil
