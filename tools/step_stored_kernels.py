"""The time-step limit kernels as they were at b61c743 (frozen 2026-12-25, step-fast), the baseline of
tools/step_kernel_bench.py; the solver does not use them.

* ``max_signal_rate`` (kernels/fluid/diagnostics.py there; common module: material count and dimension run-time
  arguments): one ``wp.atomic_max`` per cell on ``out[0]``;
* ``max_viscous_rate`` (kernels/fluid/viscous.py there; N and D compile-time): the same pattern;
* ``update_stage`` (kernels/fluid/update.py there, the split path's stage update): every component of the
  extra right-hand side read (``use_extra`` 0 / 1), also the 3N that viscosity leaves at zero.  Only the kernel
  is frozen: its helpers (add_stored_axis, relaxed_stage, primitives_of, ...) are the stage module's, unchanged
  since.  h100 b61c743: 1.55 ms a launch on the 17.7M-cell jet (float32), 240 B a cell to move at 2.7 TB/s.

Warp's float atomic_max on CUDA is a compare-and-swap loop (warp/native/builtin.h), so every cell whose rate
exceeds the value it read spins on the one address; on an H100 (17.7M-cell 3D jet, float32, b61c743)
max_signal_rate took 1.017 ms and max_viscous_rate 0.560 ms a launch (tools/kernel_profile.py).

Launch: dim = the interior shape (nk, nj, ni), ``out`` zeroed first, as the solver did:
max_signal_rate(w, mat, nmat, dim, xf, yf, zf, hx, hy, hz, out), max_viscous_rate(w, visc, xf, yf, zf, hx, hy,
hz, out).  ``build_signal(real, ns)`` needs ``ns.cell_rho_c`` (kernels_for(real)); ``build_viscous(real, ns)``
needs ``ns.N``, ``ns.D``; ``build_update(real, ns)`` a copy of the stage namespace (stage_kernels_for) with its
own ``module``; update_stage's arguments are listed at the kernel.
"""
import warp as wp


def build_signal(real, ns) -> None:
    Arr = wp.array4d(dtype=real)
    Mat = wp.array2d(dtype=real)
    Vec = wp.array(dtype=real)
    cell_rho_c = ns.cell_rho_c

    @wp.kernel(module=ns.module, enable_backward=False)
    def max_signal_rate(w: Arr, mat: Mat, nmat: int, dim: int, xf: Vec, yf: Vec, zf: Vec,
                        hx: int, hy: int, hz: int, out: Vec):
        """out[0] = max over cells of (|u| + c) / dx_min,cell, so that eq. 22 gives dt = CFL / out[0]."""
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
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
        wp.atomic_max(out, 0, (wp.sqrt(u2) + c) / dx)

    ns.max_signal_rate = max_signal_rate


def build_viscous(real, ns) -> None:
    NM, DIM = ns.N, ns.D
    Vec = wp.array(dtype=real)

    @wp.kernel(module=ns.module, enable_backward=False)
    def max_viscous_rate(w: wp.array4d(dtype=real), visc: Vec, xf: Vec, yf: Vec, zf: Vec, hx: int, hy: int, hz: int,
                         out: Vec):
        """out[0] = max over cells of nu / dx_min^2 (nu = mu_mix / rho), for dt <= 1 / (2 dim out)."""
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        rho = real(0.0)
        mu = real(0.0)
        for m in range(NM):
            rho = rho + w[m, k, j, i] * w[NM + m, k, j, i]
            mu = mu + w[m, k, j, i] * visc[m]
        dx = xf[i + 1] - xf[i]
        if DIM > 1:
            dx = wp.min(dx, yf[j + 1] - yf[j])
        if DIM > 2:
            dx = wp.min(dx, zf[k + 1] - zf[k])
        wp.atomic_max(out, 0, mu / rho / (dx * dx))

    ns.max_viscous_rate = max_viscous_rate


def build_update(real, ns, max_registers=None, swap_jk=False) -> None:
    """The frozen update_stage into ``ns``; two knobs for tools/step_kernel_bench.py's candidates, neither
    changing a cell's arithmetic: ``max_registers`` (CUDA __maxnreg__: 64 would give 4 blocks of 256 a SM instead
    of 3 at 72 registers), ``swap_jk`` (launch dim (nj, nk, ni) instead of (nk, nj, ni): the far neighbour re-read
    from cache is then fy[j+1], nk ni cells later, instead of fz[k+1], nj ni cells later)."""
    Arr = wp.array4d(dtype=real)
    Mat = wp.array2d(dtype=real)
    Vec = wp.array(dtype=real)
    Clock = wp.array(dtype=wp.float64)
    N, D, NV, NP = ns.N, ns.D, ns.NV, ns.NP
    vecF = ns.vecF
    primitives_of, clock_dt = ns.primitives_of, ns.clock_dt
    cell_alpha, add_stored_axis, relaxed_stage = ns.cell_alpha, ns.add_stored_axis, ns.relaxed_stage
    SWAP = 1 if swap_jk else 0
    options = {} if max_registers is None else {"cuda_max_registers": int(max_registers)}

    @wp.kernel(module=ns.module, enable_backward=False, **options)
    def update_stage(w: Arr, fx: Arr, fy: Arr, fz: Arr, q0: Arr, q1: Arr, extra: Arr, use_extra: int, mat: Mat,
                     xf: Vec, yf: Vec, zf: Vec, axisymmetric: int, hx: int, hy: int, hz: int, a: real, b: real,
                     dt: real, alpha_min: real, iters: int, tol: real, eps: real, clock: Clock, use_clock: int,
                     q_out: Arr, counters: wp.array(dtype=wp.int32)):
        """q_out = relax(a q0 + b (q1 + dt (L + extra))), L from the face fluxes fx, fy, fz of q1; w <- prim(q_out).

        w holds the primitives of q1 on entry (only this cell's alpha and p are read, before the write); q_out
        may be q1 (each cell reads its own q1 before writing).  use_clock: dt = clock[DT] (kernels/fluid/clock.py),
        nothing done on an idle step (dt 0)."""
        if use_clock != 0:
            if clock[1] <= wp.float64(0.0):
                return
        dts = clock_dt(dt, clock, use_clock)
        t0, t1, ii = wp.tid()
        kk = t0
        jj = t1
        if SWAP != 0:
            kk = t1
            jj = t0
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
        if use_extra != 0:
            for v in range(NV):
                rhs[v] = rhs[v] + extra[v, k, j, i]
        qv = relaxed_stage(q0, q1, rhs, i, j, k, a, b, dts, mat, alpha_min, iters, tol, eps, q_out, counters)
        wv = primitives_of(qv, mat)
        for v in range(NP):
            w[v, k, j, i] = wv[v]

    ns.update_stage = update_stage
