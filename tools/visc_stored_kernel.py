"""The viscous stress kernels as they were at c479577 (kernels/fluid/viscous.py there: 42c4ac0's stored cell
gradients, with e971a27's side kinds for periodic and MPI-internal sides, 70822ae's tidy), frozen 2026-12-25 as
the second baseline of tools/visc_kernel_bench.py (the first is tools/visc_legacy_kernel.py, b1e3326).  The
solver does not use it.  On an H100 at c479577 (17.7M-cell 3D jet, float32) its add_viscous_divergence took
7.8 ms a launch (192 registers a thread, no local memory, sm_90 cubin built through Warp's NVRTC: see
/work/notes/visc-fast.md) and viscous_cell_gradients 0.74 ms.

Arguments: viscous_cell_gradients(w, xf, yf, zf, hx, hy, hz, g) and add_viscous_divergence(w, visc, g, axisym,
nx, ny, nz, open_sides, wrap_sides, xf, yf, zf, hx, hy, hz, rhs), 4D arrays (variable, k, j, i).
"""
import warp as wp


def build(real, ns) -> None:
    NM, DIM = ns.N, ns.D  # compile-time material count and dimension
    Arr = wp.array4d(dtype=real)
    Vec = wp.array(dtype=real)
    vec3r = ns.vec3r
    mat33r = wp.types.matrix(shape=(3, 3), dtype=real)
    vec4r = wp.types.vector(length=4, dtype=real)
    DIM1 = DIM + 1  # momentum components and energy

    @wp.func
    def cell_mu(w: Arr, visc: Vec, k: int, j: int, i: int):
        mu = real(0.0)
        for m in range(NM):
            mu = mu + w[m, k, j, i] * visc[m]
        return mu

    @wp.func
    def center(f: Vec, c: int):
        return real(0.5) * (f[c] + f[c + 1])

    @wp.func
    def tangential_gradient(w: Arr, v: int, k: int, j: int, i: int, b: int, xf: Vec, yf: Vec, zf: Vec):
        """Central difference of variable v along axis b at cell (k, j, i)."""
        if b == 0:
            return (w[v, k, j, i + 1] - w[v, k, j, i - 1]) / (center(xf, i + 1) - center(xf, i - 1))
        if b == 1:
            return (w[v, k, j + 1, i] - w[v, k, j - 1, i]) / (center(yf, j + 1) - center(yf, j - 1))
        return (w[v, k + 1, j, i] - w[v, k - 1, j, i]) / (center(zf, k + 1) - center(zf, k - 1))

    @wp.kernel(module=ns.module, enable_backward=False)
    def viscous_cell_gradients(w: Arr, xf: Vec, yf: Vec, zf: Vec, hx: int, hy: int, hz: int, g: Arr):
        """g[c D + b] = du_c/dx_b by the central difference of ``tangential_gradient`` (c, b < D) of every
        interior cell (the ghost layers of g are never written nor read: a boundary face takes the interior
        neighbour's tangential gradient only)."""
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        for c in range(DIM):
            for b in range(DIM):
                g[c * DIM + b, k, j, i] = tangential_gradient(w, 2 * NM + c, k, j, i, b, xf, yf, zf)

    @wp.func
    def side_kind(open_sides: int, wrap_sides: int, bit: int):
        """The ghost cells behind block side ``bit`` (2 axis + side): 3 this block's periodic image (wrap_sides),
        2 another MPI block's halo copy (open_sides), 1 a physical side."""
        kind = 1
        if ((wrap_sides >> bit) & 1) != 0:
            kind = 3
        elif ((open_sides >> bit) & 1) != 0:
            kind = 2
        return kind

    @wp.func
    def face_stress(w: Arr, visc: Vec, g: Arr, axis: int, axisym: int, k: int, j: int, i: int,
                    dk: int, dj: int, di: int, lo_kind: int, hi_kind: int, wrap: int, xf: Vec, yf: Vec, zf: Vec):
        """(tau_a0, tau_a1, tau_a2) and (tau u)_a on the face between cell (k,j,i) - e_a and (k,j,i), with the
        cells' tangential gradients from ``viscous_cell_gradients`` (g; the viscosity of a ghost neighbour is
        needed too, so it is computed here).  ``lo_kind`` / ``hi_kind``: what the left / right cell is when it is
        a ghost (``side_kind``; 0 on an interior face): 1 behind a physical side (the interior cell's gradient
        only), 2 an MPI halo copy (its gradient from the halo values), 3 this block's periodic image ``wrap``
        cells along the axis (its stored gradient: the corner ghosts of a periodic side next to a wall are not
        periodic images)."""
        kl = k - dk
        jl = j - dj
        il = i - di
        mu = real(0.5) * (cell_mu(w, visc, kl, jl, il) + cell_mu(w, visc, k, j, i))
        dx = real(0.0)
        if axis == 0:
            dx = center(xf, i) - center(xf, i - 1)
        elif axis == 1:
            dx = center(yf, j) - center(yf, j - 1)
        else:
            dx = center(zf, k) - center(zf, k - 1)
        grad = mat33r()  # grad[i, b] = du_i / dx_b
        uf = vec3r()
        for c in range(DIM):
            v = 2 * NM + c
            uf[c] = real(0.5) * (w[v, kl, jl, il] + w[v, k, j, i])
            for b in range(DIM):
                # (the row before the branches: a closure constant first named inside an if becomes a branch
                # variable in Warp's codegen, undefined where the branch is not taken, and the loops over it stop
                # unrolling; with D = 1 that zeroed the stress)
                row = c * DIM + b
                if b == axis:
                    grad[c, b] = (w[v, k, j, i] - w[v, kl, jl, il]) / dx
                elif lo_kind == 1:  # behind a physical side: the interior cell's gradient only
                    grad[c, b] = g[row, k, j, i]
                elif hi_kind == 1:
                    grad[c, b] = g[row, kl, jl, il]
                else:  # both cells real (a halo or periodic ghost copies one): their mean
                    gl = g[row, kl, jl, il]
                    if lo_kind == 2:
                        gl = tangential_gradient(w, v, kl, jl, il, b, xf, yf, zf)
                    elif lo_kind == 3:
                        gl = g[row, kl + dk * wrap, jl + dj * wrap, il + di * wrap]
                    gr = g[row, k, j, i]
                    if hi_kind == 2:
                        gr = tangential_gradient(w, v, k, j, i, b, xf, yf, zf)
                    elif hi_kind == 3:
                        gr = g[row, k - dk * wrap, j - dj * wrap, i - di * wrap]
                    grad[c, b] = real(0.5) * (gl + gr)
        div = real(0.0)
        for c in range(DIM):
            div = div + grad[c, c]
        if axisym != 0 and axis == 1:
            div = div + uf[0] / center(xf, i)
        if axisym != 0 and axis == 0 and xf[i] > real(0.0):  # the hoop part u_r / r of div u at the r-face radius
            div = div + uf[0] / xf[i]
        tau = vec3r()
        work = real(0.0)
        for c in range(DIM):
            # grad[c, axis] and grad[axis, c] picked with compile-time indices (axis is a run-time argument here:
            # indexing the matrix with it would put it in local memory on CUDA unless this function is inlined)
            gca = grad[c, 0]
            gac = grad[0, c]
            for b in range(1, DIM):
                if b == axis:
                    gca = grad[c, b]
                    gac = grad[b, c]
            t = mu * (gca + gac)
            if c == axis:
                t = t - real(2.0) / real(3.0) * mu * div
            tau[c] = t
            work = work + t * uf[c]
        return tau, work

    @wp.kernel(module=ns.module, enable_backward=False)
    def add_viscous_divergence(w: Arr, visc: Vec, g: Arr, axisym: int, nx: int, ny: int, nz: int, open_sides: int,
                               wrap_sides: int,
                               xf: Vec, yf: Vec, zf: Vec, hx: int, hy: int, hz: int, rhs: Arr):
        """rhs += viscous stress divergence of every axis in turn (x, then the hoop term, then y, z: the order
        of the former one launch per axis) on interior cells; g from ``viscous_cell_gradients``."""
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        n = NM
        uz_z = DIM + 1  # row of du_z/dz in g (named here, outside the branches: see face_stress)
        acc = vec4r()  # rhs of rho u_0 .. rho u_{D-1}, E
        for d in range(DIM1):
            acc[d] = rhs[3 * n + d, k, j, i]
        for axis in range(DIM):
            di = 0
            dj = 0
            dk = 0
            c = i
            f0 = xf[i]
            f1 = xf[i + 1]
            h = hx
            ncell = nx
            if axis == 0:
                di = 1
            elif axis == 1:
                dj = 1
                c = j
                f0 = yf[j]
                f1 = yf[j + 1]
                h = hy
                ncell = ny
            else:
                dk = 1
                c = k
                f0 = zf[k]
                f1 = zf[k + 1]
                h = hz
                ncell = nz
            lo_kind = 0  # the first / last cell's outer neighbour (face_stress): 0 on interior faces
            hi_kind = 0
            if c == h:
                lo_kind = side_kind(open_sides, wrap_sides, 2 * axis)
            if c == h + ncell - 1:
                hi_kind = side_kind(open_sides, wrap_sides, 2 * axis + 1)
            tm, wm = face_stress(w, visc, g, axis, axisym, k, j, i, dk, dj, di, lo_kind, 0, ncell, xf, yf, zf)
            tp, wpl = face_stress(w, visc, g, axis, axisym, k + dk, j + dj, i + di, dk, dj, di, 0, hi_kind, ncell,
                                  xf, yf, zf)
            inv = real(1.0) / (f1 - f0)
            am = inv
            ap = inv
            radial = axisym != 0 and axis == 0
            if radial:
                rc = real(0.5) * (f0 + f1)
                am = f0 * inv / rc
                ap = f1 * inv / rc
            for d in range(DIM):
                acc[d] = acc[d] + ap * tp[d] - am * tm[d]
            acc[DIM] = acc[DIM] + ap * wpl - am * wm
            if radial:
                rc = real(0.5) * (f0 + f1)
                ur = w[2 * n, k, j, i]
                dur = g[0, k, j, i]  # tangential_gradient of u_r along r
                duz = g[uz_z, k, j, i]  # of u_z along z
                mu = cell_mu(w, visc, k, j, i)
                divc = dur + ur / rc + duz
                tt = real(2.0) * mu * ur / rc - real(2.0) / real(3.0) * mu * divc
                acc[0] = acc[0] - tt / rc
        for d in range(DIM1):
            rhs[3 * n + d, k, j, i] = acc[d]

    @wp.kernel(module=ns.module, enable_backward=False)
    def max_viscous_rate(w: Arr, visc: Vec, xf: Vec, yf: Vec, zf: Vec, hx: int, hy: int, hz: int, out: Vec):
        """out[0] = max over cells of nu / dx_min^2 (nu = mu_mix / rho), for dt <= 1 / (2 dim out)."""
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        rho = real(0.0)
        for m in range(NM):
            rho = rho + w[m, k, j, i] * w[NM + m, k, j, i]
        dx = xf[i + 1] - xf[i]
        if DIM > 1:
            dx = wp.min(dx, yf[j + 1] - yf[j])
        if DIM > 2:
            dx = wp.min(dx, zf[k + 1] - zf[k])
        wp.atomic_max(out, 0, cell_mu(w, visc, k, j, i) / rho / (dx * dx))

    ns.viscous_cell_gradients, ns.add_viscous_divergence = viscous_cell_gradients, add_viscous_divergence
    ns.max_viscous_rate = max_viscous_rate
    ns.GRADIENT_VALUES = DIM * DIM  # rows of viscous_cell_gradients' output
