"""Flux divergence with the non-conservative and axisymmetric terms, SSP-RK stage update, sources.

Per axis, with A_-/V, A_+/V the face areas over the cell volume (Cartesian: both 1/dx; axisymmetric
radial axis: r_-+ / (r_c dr), r_c = (r_- + r_+)/2) and u_f the face velocities of the Riemann solver:

    dq/dt                 += (A_- F_- - A_+ F_+) / V
    d alpha_m / dt        += alpha_m (A_+ u_f+ - A_- u_f-) / V
    d (alpha rho e)_m /dt -= alpha_m p (A_+ u_f+ - A_- u_f-) / V
    d (rho u_r) / dt      += p (A_+ - A_-) / V          (axisymmetric, radial axis: the hoop term p / r)

``update_stage`` is the split path's one kernel after the per-axis face-flux launches: it sums the
divergence of every axis from the stored face fluxes, adds an optional extra right-hand side (viscous
stresses, external sources), forms the SSP-RK stage q_out = a q0 + b (q1 + dt L), relaxes the cell
(relax.relax_cell) and writes both q_out and its primitives, so no separate combine, relaxation or
primitive launch follows.  The lean split path keeps one face-flux buffer for all axes: per axis but the
last, face fluxes then ``accumulate_axis`` into a right-hand-side array; the last axis's fluxes go straight
into ``update_stage_lean`` (NV + 1 + NV values per cell instead of D (NV + 1)).
"""

import warp as wp


def build(real, ns) -> None:
    Arr = wp.array4d(dtype=real)
    Mat = wp.array2d(dtype=real)
    Vec = wp.array(dtype=real)
    Clock = wp.array(dtype=wp.float64)
    N, D, NV, NP = ns.N, ns.D, ns.NV, ns.NP
    vecF, vecM = ns.vecF, ns.vecM
    relax_cell, primitives_of, clock_dt = ns.relax_cell, ns.primitives_of, ns.clock_dt

    @wp.func
    def cell_alpha(w: Arr, i: int, j: int, k: int):
        """The volume fractions of one cell's primitives."""
        alpha = vecM()
        for m in range(N):
            alpha[m] = w[m, k, j, i]
        return alpha

    @wp.func
    def face_metric(faces: Vec, c: int, radial: int):
        """(A_-/V, A_+/V) of cell c along an axis with face coordinates ``faces``."""
        f0 = faces[c]
        f1 = faces[c + 1]
        inv = real(1.0) / (f1 - f0)
        am = inv
        ap = inv
        if radial != 0:
            rc = real(0.5) * (f0 + f1)
            am = f0 * inv / rc
            ap = f1 * inv / rc
        return am, ap

    @wp.func
    def add_face_terms(rhs: vecF, fm: vecF, fp: vecF, am: real, ap: real, radial: int, alpha: vecM, p: real):
        """rhs plus one axis's divergence and non-conservative terms from its low (fm) and high (fp) face fluxes."""
        for v in range(NV):
            rhs[v] = rhs[v] + am * fm[v] - ap * fp[v]
        div = ap * fp[NV] - am * fm[NV]
        for m in range(N):
            rhs[m] = rhs[m] + alpha[m] * div
            rhs[2 * N + m] = rhs[2 * N + m] - alpha[m] * p * div
        if radial != 0:
            rhs[3 * N] = rhs[3 * N] + p * (ap - am)
        return rhs

    @wp.func
    def add_stored_axis(rhs: vecF, flux: Arr, faces: Vec, c: int, i: int, j: int, k: int, di: int, dj: int, dk: int,
                        radial: int, alpha: vecM, p: real):
        """add_face_terms with the face fluxes read from ``flux`` (faces (i,j,k) and (i,j,k) + e)."""
        am, ap = face_metric(faces, c, radial)
        fm = vecF()
        fp = vecF()
        for v in range(NV + 1):
            fm[v] = flux[v, k, j, i]
            fp[v] = flux[v, k + dk, j + dj, i + di]
        return add_face_terms(rhs, fm, fp, am, ap, radial, alpha, p)

    @wp.func
    def relaxed_stage(q0: Arr, q1: Arr, rhs: vecF, i: int, j: int, k: int, a: real, b: real, dt: real, mat: Mat,
                      alpha_min: real, iters: int, tol: real, eps: real, q_out: Arr,
                      counters: wp.array(dtype=wp.int32)):
        """q_out[cell] = relax(a q0 + b (q1 + dt rhs)); returns the relaxed vector."""
        qv = vecF()
        for v in range(NV):
            qv[v] = a * q0[v, k, j, i] + b * (q1[v, k, j, i] + dt * rhs[v])
        qv = relax_cell(qv, mat, alpha_min, iters, tol, eps, counters)
        for v in range(NV):
            q_out[v, k, j, i] = qv[v]
        return qv

    @wp.kernel(module=ns.module, enable_backward=False)
    def update_stage(w: Arr, fx: Arr, fy: Arr, fz: Arr, q0: Arr, q1: Arr, extra: Arr, extra_from: int, mat: Mat,
                     xf: Vec, yf: Vec, zf: Vec, axisymmetric: int, hx: int, hy: int, hz: int, a: real, b: real,
                     dt: real, alpha_min: real, iters: int, tol: real, eps: real, clock: Clock, use_clock: int,
                     q_out: Arr, counters: wp.array(dtype=wp.int32)):
        """q_out = relax(a q0 + b (q1 + dt (L + extra))), L from the face fluxes fx, fy, fz of q1; w <- prim(q_out).

        w holds the primitives of q1 on entry (only this cell's alpha and p are read, before the write); q_out
        may be q1 (each cell reads its own q1 before writing).  use_clock: dt = clock[DT] (kernels/fluid/clock.py),
        nothing done on an idle step (dt 0).  Only the rows v >= extra_from of ``extra`` are read, extra_from one
        of 0 (all), NV (none) and 3N (viscosity without a source: the rows below 3N are zero); until b61c743 a
        0 / 1 flag that read all NV rows (tools/step_stored_kernels.py).  Skipping a +0 row is exact: L's rows
        are sums that start from +0, and such a sum is never -0 in round-to-nearest, so adding +0 changed no bit."""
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
            rhs = add_stored_axis(rhs, fy, yf, j, i, j, k, 0, 1, 0, 0, alpha, p)
        if D > 2:
            rhs = add_stored_axis(rhs, fz, zf, k, i, j, k, 0, 0, 1, 0, alpha, p)
        if extra_from < NV:  # extra_from is 0, 3N or NV: two uniform branches (a per-row test costs registers)
            for v in range(3 * N, NV):
                rhs[v] = rhs[v] + extra[v, k, j, i]
            if extra_from == 0:
                for v in range(3 * N):
                    rhs[v] = rhs[v] + extra[v, k, j, i]
        qv = relaxed_stage(q0, q1, rhs, i, j, k, a, b, dts, mat, alpha_min, iters, tol, eps, q_out, counters)
        wv = primitives_of(qv, mat)
        for v in range(NP):
            w[v, k, j, i] = wv[v]

    @wp.func
    def add_stored_axis_of(rhs: vecF, flux: Arr, faces: Vec, axis: int, i: int, j: int, k: int, axisymmetric: int,
                           alpha: vecM, p: real):
        """add_stored_axis for axis 0, 1 or 2 (the radial flag on axis 0 only, as in update_stage)."""
        if axis == 0:
            return add_stored_axis(rhs, flux, faces, i, i, j, k, 1, 0, 0, axisymmetric, alpha, p)
        if axis == 1:
            return add_stored_axis(rhs, flux, faces, j, i, j, k, 0, 1, 0, 0, alpha, p)
        return add_stored_axis(rhs, flux, faces, k, i, j, k, 0, 0, 1, 0, alpha, p)

    @wp.kernel(module=ns.module, enable_backward=False)
    def accumulate_axis(w: Arr, flux: Arr, faces: Vec, axis: int, first: int, axisymmetric: int, hx: int, hy: int,
                        hz: int, clock: Clock, use_clock: int, acc: Arr):
        """Lean split path: acc (+)= one axis's divergence and non-conservative terms from its stored face
        fluxes (first != 0: acc starts from zero), in update_stage's order, so the sum is the same bit for bit."""
        if use_clock != 0:
            if clock[1] <= wp.float64(0.0):
                return
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        alpha = cell_alpha(w, i, j, k)
        p = w[2 * N + D, k, j, i]
        rhs = vecF()
        if first == 0:
            for v in range(NV):
                rhs[v] = acc[v, k, j, i]
        rhs = add_stored_axis_of(rhs, flux, faces, axis, i, j, k, axisymmetric, alpha, p)
        for v in range(NV):
            acc[v, k, j, i] = rhs[v]

    @wp.kernel(module=ns.module, enable_backward=False)
    def update_stage_lean(w: Arr, flux: Arr, axis: int, acc: Arr, q0: Arr, q1: Arr, extra: Arr, use_extra: int,
                          mat: Mat, faces: Vec, axisymmetric: int, hx: int, hy: int, hz: int, a: real, b: real,
                          dt: real, alpha_min: real, iters: int, tol: real, eps: real, clock: Clock, use_clock: int,
                          q_out: Arr, counters: wp.array(dtype=wp.int32)):
        """update_stage with the other axes' terms summed in acc (accumulate_axis) and the last axis's face
        fluxes in ``flux``: one face-flux buffer for all axes instead of one per axis."""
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
        for v in range(NV):
            rhs[v] = acc[v, k, j, i]
        rhs = add_stored_axis_of(rhs, flux, faces, axis, i, j, k, axisymmetric, alpha, p)
        if use_extra != 0:
            for v in range(NV):
                rhs[v] = rhs[v] + extra[v, k, j, i]
        qv = relaxed_stage(q0, q1, rhs, i, j, k, a, b, dts, mat, alpha_min, iters, tol, eps, q_out, counters)
        wv = primitives_of(qv, mat)
        for v in range(NP):
            w[v, k, j, i] = wv[v]

    ns.accumulate_axis, ns.update_stage_lean = accumulate_axis, update_stage_lean
    ns.face_metric, ns.add_face_terms, ns.update_stage = face_metric, add_face_terms, update_stage
    ns.relaxed_stage, ns.cell_alpha, ns.add_stored_axis = relaxed_stage, cell_alpha, add_stored_axis


def build_common(real, ns) -> None:
    """Kernels independent of the material count (in the generic family)."""
    Arr = wp.array4d(dtype=real)

    @wp.kernel(module=ns.module, enable_backward=False)
    def add_source(src: Arr, scale: real, nvar: int, hx: int, hy: int, hz: int, rhs: Arr):
        """rhs += scale * src on interior cells (the hook for external sources, e.g. nuclei)."""
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        for v in range(nvar):
            rhs[v, k, j, i] = rhs[v, k, j, i] + scale * src[v, k, j, i]

    ns.add_source = add_source
