"""Newtonian viscous stresses with the mixture viscosity of eq. 11, mu = sum_m alpha_m mu_m.

For faces normal to ``axis`` (a) the stress tau_ai = mu_f (du_i/dx_a + du_a/dx_i) - 2/3 mu_f delta_ai div u is
built from the normal difference (u_R - u_L) / (x_R - x_L) and the tangential central differences of the
two neighbours averaged (only the interior neighbour's on a boundary face, whose outer neighbour is a ghost
without tangential neighbours); mu_f is the mean of the two cell viscosities.  The update is

    d (rho u_i)/dt += (A_+ tau_ai,+ - A_- tau_ai,-) / V,     d E/dt += (A_+ (tau u)_a,+ - A_- (tau u)_a,-) / V,

and on the radial axis of an axisymmetric grid also d (rho u_r)/dt -= tau_tt / r_c with the hoop stress
tau_tt = 2 mu u_r / r - 2/3 mu div u (div u = du_r/dr + u_r/r + du_z/dz).  Each face is evaluated
identically from both sides, so momentum and energy stay conservative.

Built per (float type, material count N, dimension D) with N and D compile-time constants
(``viscous_kernels_for`` in __init__.py): the loops over materials, components and axes unroll.

Two launches per RK stage: ``viscous_cell_gradients`` stores the central differences du_c/dx_b of every
interior cell (D^2 values, FluidSolver.visc_grad), then one ``add_viscous_divergence`` adds the stresses of every
axis from them, in the order of the former one launch per axis (x faces, the hoop term, y, z), accumulated in
registers (since 42c4ac0).  On an MPI-internal block side ``viscous_halo_gradients`` also stores the ghost
layer's tangential differences from the halo values.

GPU shape (2026-12-25, visc-fast; the c479577 kernels are frozen in tools/visc_stored_kernel.py).  That
add_viscous_divergence took 7.8 ms a launch on an H100 (17.7M cells, float32), 10x the face-flux kernel of one
axis.  Its sm_90 cubin (built through Warp's NVRTC on a CPU machine) had no local memory but 192 registers a
thread (1 block of 256 per SM) and 222 global loads: every 4D access ``w[v, k, j, i]`` is four negative-index
wraps and four 64-bit stride products in Warp, the MPI-halo branch inlined a second tangential difference, and
all 6 tangential entries of a face were formed where 4 are used.  Now:

* the arrays are passed flat (1D views, FluidSolver._visc_flat) and each value is read at
  ``v * plane + cell + offset`` (cell = k sz + j sy + i; int32, FluidSolver checks the size), one wrap and one
  product per read;
* the cell's own viscosity, velocity and 9 gradients are read once; per face only the other cell's values
  (its mu, its velocity and the 2 (D - 1) tangential gradients the stress uses);
* the side rules are selects, not branches: a physical side takes the cell's own gradient, a periodic side the
  image's (an index shift), an MPI side the ghost's, which ``viscous_halo_gradients`` stored before;
* the axis, the face side and the component are compile-time constants (``wp.static``) everywhere;
* each face's stress is added to the accumulator as soon as it is evaluated;
* every flat index goes through ``nonneg`` (Warp's negative-index wrap dropped).

sm_90 (tools/visc_cubin_report.py), float32, 1 material, 3D: 64 registers (4 blocks per SM), 0 bytes of local
memory, 1856 instructions, 78 global loads; viscous_cell_gradients 32 registers, 30 loads.

Every stored or accumulated value still comes from the same floating-point operations in the same order, so
CPU results are bitwise the same as the former kernels (tests/test_fluid_viscous_gradients.py against
tools/visc_legacy_kernel.py and tools/visc_stored_kernel.py).
"""
import warp as wp


def build(real, ns, max_registers=None) -> None:
    """The viscous kernels into ``ns``; ``max_registers`` (CUDA __maxnreg__ of add_viscous_divergence) only for
    tools/visc_kernel_bench.py's variants."""
    NM, DIM = ns.N, ns.D  # compile-time material count and dimension
    Vec = wp.array(dtype=real)
    vec3r = ns.vec3r
    vec4r = wp.types.vector(length=4, dtype=real)
    vecgr = wp.types.vector(length=DIM * DIM, dtype=real)  # a cell's gradients, row c D + b = du_c/dx_b
    DIM1 = DIM + 1  # momentum components and energy
    UROW = 2 * NM  # first velocity row of w
    options = {} if max_registers is None else {"cuda_max_registers": int(max_registers)}

    @wp.func
    def nonneg(x: int):
        """x, which is never negative here: saying so (a max with 0, one instruction) lets nvcc drop the
        negative-index wrap Warp puts on every array read (three instructions; 1856 instead of 2008 SASS
        instructions in add_viscous_divergence on sm_90, float32 3D)."""
        return wp.max(x, 0)

    @wp.func
    def cell_mu(w: Vec, visc: Vec, cell: int, plane: int):
        mu = real(0.0)
        for m in range(NM):
            mu = mu + w[nonneg(m * plane + cell)] * visc[m]
        return mu

    @wp.func
    def center(f: Vec, c: int):
        return real(0.5) * (f[c] + f[c + 1])

    @wp.func
    def difference_span(f: Vec, c: int):
        """x_{c+1} - x_{c-1} between cell centres: the central difference's denominator."""
        return center(f, c + 1) - center(f, c - 1)

    @wp.func
    def difference_spans(xf: Vec, yf: Vec, zf: Vec, i: int, j: int, k: int):
        """The central differences' denominators of cell (k, j, i) along each axis (unused axes 0)."""
        span = vec3r()
        span[0] = difference_span(xf, i)
        if wp.static(DIM > 1):
            span[1] = difference_span(yf, j)
        if wp.static(DIM > 2):
            span[2] = difference_span(zf, k)
        return span

    @wp.func
    def central_difference(w: Vec, row: int, s: int, span: real):
        """(w[cell + s] - w[cell - s]) / span, row = v plane + cell (the former tangential_gradient)."""
        return (w[nonneg(row + s)] - w[nonneg(row - s)]) / span

    @wp.kernel(module=ns.module, enable_backward=False)
    def viscous_cell_gradients(w: Vec, xf: Vec, yf: Vec, zf: Vec, hx: int, hy: int, hz: int, sy: int, sz: int,
                               plane: int, g: Vec):
        """g[(c D + b) plane + cell] = du_c/dx_b by the central difference (c, b < D) of every interior cell
        (flat arrays; the ghost layers of g are written only by viscous_halo_gradients)."""
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        cell = k * sz + j * sy + i
        stride = wp.vec3i(1, sy, sz)
        span = difference_spans(xf, yf, zf, i, j, k)
        out = vecgr()
        for c in range(DIM):
            for b in range(DIM):
                out[c * DIM + b] = central_difference(w, (UROW + c) * plane + cell, stride[b], span[b])
        for r in range(DIM * DIM):
            g[nonneg(r * plane + cell)] = out[r]

    @wp.kernel(module=ns.module, enable_backward=False)
    def viscous_halo_gradients(w: Vec, xf: Vec, yf: Vec, zf: Vec, axis: int, ghost: int, hx: int, hy: int, hz: int,
                               sy: int, sz: int, plane: int, g: Vec):
        """The tangential rows (b != axis) of g on the ghost layer ``ghost`` (index along ``axis``) behind an
        MPI-internal block side, from the halo values: the far block's cells, whose gradients the face stress
        averages there as in the interior.  Launched over the side (the axis' extent 1)."""
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        if axis == 0:
            i = ghost
        elif axis == 1:
            j = ghost
        else:
            k = ghost
        cell = k * sz + j * sy + i
        stride = wp.vec3i(1, sy, sz)
        span = difference_spans(xf, yf, zf, i, j, k)
        for c in range(DIM):
            for b in range(DIM):
                row = c * DIM + b  # (named before the branch: see add_viscous_divergence)
                vrow = (UROW + c) * plane + cell
                if b != axis:
                    g[nonneg(row * plane + cell)] = central_difference(w, vrow, stride[b], span[b])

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

    @wp.kernel(module=ns.module, enable_backward=False, **options)
    def add_viscous_divergence(w: Vec, visc: Vec, g: Vec, axisym: int, nx: int, ny: int, nz: int, open_sides: int,
                               wrap_sides: int, xf: Vec, yf: Vec, zf: Vec, hx: int, hy: int, hz: int, sy: int,
                               sz: int, plane: int, rhs: Vec):
        """rhs += viscous stress divergence of every axis in turn (x, then the hoop term, then y, z: the order
        of the former one launch per axis) on interior cells; g from ``viscous_cell_gradients`` (and
        ``viscous_halo_gradients`` on MPI-internal sides); flat arrays (value v of cell at v plane + cell).

        The face between cells L and R normal to a: mu_f = (mu_L + mu_R) / 2, u_f = (u_L + u_R) / 2,
        n_c = (u_c,R - u_c,L) / dx (= grad[c, a]) and the tangential entries grad[c, b] (b != a) as the mean of
        both cells' stored gradients, except where one of them is a ghost: behind a physical side (side_kind 1)
        the interior cell's own, behind a periodic side (3) the image's ``ncell`` cells along a, behind an MPI
        side (2) the ghost's (viscous_halo_gradients).  Only grad[c, c] (div u) and grad[a, c] (tau) enter."""
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        n = NM
        cell = k * sz + j * sy + i
        stride = wp.vec3i(1, sy, sz)
        index = wp.vec3i(i, j, k)
        halo = wp.vec3i(hx, hy, hz)
        cells = wp.vec3i(nx, ny, nz)
        # the cell's own values, read once
        mu_c = cell_mu(w, visc, cell, plane)
        u_c = vec3r()
        for c in range(DIM):
            u_c[c] = w[nonneg((UROW + c) * plane + cell)]
        g_c = vecgr()
        for r in range(DIM * DIM):
            g_c[r] = g[nonneg(r * plane + cell)]
        acc = vec4r()  # rhs of rho u_0 .. rho u_{D-1}, E
        for d in range(DIM1):
            acc[d] = rhs[nonneg((3 * n + d) * plane + cell)]
        for axis in range(DIM):
            s = stride[axis]
            ca = index[axis]
            h = halo[axis]
            ncell = cells[axis]
            # face coordinates f0 (minus face), f1 (plus face) and the centre distances across both faces
            if wp.static(axis == 0):
                f0 = xf[i]
                f1 = xf[i + 1]
                dxm = center(xf, i) - center(xf, i - 1)
                dxp = center(xf, i + 1) - center(xf, i)
            elif wp.static(axis == 1):
                f0 = yf[j]
                f1 = yf[j + 1]
                dxm = center(yf, j) - center(yf, j - 1)
                dxp = center(yf, j + 1) - center(yf, j)
            else:
                f0 = zf[k]
                f1 = zf[k + 1]
                dxm = center(zf, k) - center(zf, k - 1)
                dxp = center(zf, k + 1) - center(zf, k)
            lo_kind = 0  # the first / last cell's outer neighbour: 0 on interior faces
            hi_kind = 0
            if ca == h:
                lo_kind = side_kind(open_sides, wrap_sides, 2 * axis)
            if ca == h + ncell - 1:
                hi_kind = side_kind(open_sides, wrap_sides, 2 * axis + 1)
            inv = real(1.0) / (f1 - f0)
            am = inv
            ap = inv
            if wp.static(axis == 0):
                if axisym != 0:
                    rc = real(0.5) * (f0 + f1)
                    am = f0 * inv / rc
                    ap = f1 * inv / rc
            # 1: the plus face (cell | cell + e_a), then 0: the minus face (cell - e_a | cell), each added to acc as
            # soon as it is evaluated: acc + ap tau_+ - am tau_- in two steps, the same two roundings as one
            # expression, with one face's values live at a time (64 registers instead of 78 on sm_90, float32 3D)
            for side in range(1, -1, -1):
                if wp.static(side == 0):
                    other = cell - s
                    kind = lo_kind
                    dx = dxm
                    rf = f0
                else:
                    other = cell + s
                    kind = hi_kind
                    dx = dxp
                    rf = f1
                # the other cell's gradients are read at ``source``: itself, or its periodic image
                source = other
                if wp.static(side == 0):
                    source = wp.where(kind == 3, other + ncell * s, other)
                else:
                    source = wp.where(kind == 3, other - ncell * s, other)
                own = kind == 1  # behind a physical side: the interior cell's gradient only
                mu_o = cell_mu(w, visc, other, plane)
                if wp.static(side == 0):
                    mu = real(0.5) * (mu_o + mu_c)
                else:
                    mu = real(0.5) * (mu_c + mu_o)
                uf = vec3r()
                nrm = vec3r()  # grad[c, axis]
                for c in range(DIM):
                    u_o = w[nonneg((UROW + c) * plane + other)]
                    if wp.static(side == 0):
                        uf[c] = real(0.5) * (u_o + u_c[c])
                        nrm[c] = (u_c[c] - u_o) / dx
                    else:
                        uf[c] = real(0.5) * (u_c[c] + u_o)
                        nrm[c] = (u_o - u_c[c]) / dx
                # tangential entries grad[c, c] and grad[axis, c] (c != axis)
                diag = vec3r()
                tang = vec3r()
                for c in range(DIM):
                    if wp.static(c != axis):
                        for e in range(2):
                            if wp.static(e == 0):
                                r = wp.static(c * DIM + c)
                            else:
                                r = wp.static(axis * DIM + c)
                            go = g[nonneg(r * plane + source)]
                            if wp.static(side == 0):
                                mean = real(0.5) * (go + g_c[r])
                            else:
                                mean = real(0.5) * (g_c[r] + go)
                            val = wp.where(own, g_c[r], mean)
                            if wp.static(e == 0):
                                diag[c] = val
                            else:
                                tang[c] = val
                div = real(0.0)
                for c in range(DIM):
                    if wp.static(c == axis):
                        div = div + nrm[c]
                    else:
                        div = div + diag[c]
                if wp.static(axis == 1):
                    if axisym != 0:
                        div = div + uf[0] / center(xf, i)
                if wp.static(axis == 0):
                    if axisym != 0 and rf > real(0.0):  # the hoop part u_r / r of div u at the r-face radius
                        div = div + uf[0] / rf
                tau = vec3r()
                work = real(0.0)
                for c in range(DIM):
                    gac = nrm[c]
                    if wp.static(c != axis):
                        gac = tang[c]
                    t = mu * (nrm[c] + gac)
                    if wp.static(c == axis):
                        t = t - real(2.0) / real(3.0) * mu * div
                    tau[c] = t
                    work = work + t * uf[c]
                if wp.static(side == 1):
                    for d in range(DIM):
                        acc[d] = acc[d] + ap * tau[d]
                    acc[DIM] = acc[DIM] + ap * work
                else:
                    for d in range(DIM):
                        acc[d] = acc[d] - am * tau[d]
                    acc[DIM] = acc[DIM] - am * work
            if wp.static(axis == 0):
                if axisym != 0:
                    rc = real(0.5) * (f0 + f1)
                    ur = u_c[0]
                    dur = g_c[0]  # tangential_gradient of u_r along r
                    duz = g_c[wp.static(DIM + 1)]  # of u_z along z (row D + 1)
                    divc = dur + ur / rc + duz
                    tt = real(2.0) * mu_c * ur / rc - real(2.0) / real(3.0) * mu_c * divc
                    acc[0] = acc[0] - tt / rc
        for d in range(DIM1):
            rhs[nonneg((3 * n + d) * plane + cell)] = acc[d]

    @wp.kernel(module=ns.module, enable_backward=False)
    def max_viscous_rate(w: wp.array4d(dtype=real), visc: Vec, xf: Vec, yf: Vec, zf: Vec, hx: int, hy: int, hz: int,
                         nx: int, ny: int, ncell: int, out: Vec):
        """out[0] = max(out[0], max over cells of nu / dx_min^2) (nu = mu_mix / rho), for dt <= 1 / (2 dim out).

        Block-reduced as diagnostics.max_signal_rate (launch: kernels/launch.py reduce_launch): flat interior cell
        b B + l, the block's wp.tile_max, one atomic_max a block (until b61c743 one a cell:
        tools/step_stored_kernels.py); the same value bit for bit."""
        b, lane = wp.tid()
        cell = b * wp.block_dim() + lane
        rate = real(0.0)
        if cell < ncell:
            row = cell / nx
            i = cell - row * nx + hx
            j = row % ny + hy
            k = row / ny + hz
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
            rate = mu / rho / (dx * dx)
        top = wp.tile_max(wp.tile(rate))
        if lane == 0:
            wp.atomic_max(out, 0, top[0])

    ns.viscous_cell_gradients, ns.add_viscous_divergence = viscous_cell_gradients, add_viscous_divergence
    ns.viscous_halo_gradients = viscous_halo_gradients
    ns.max_viscous_rate = max_viscous_rate
    ns.GRADIENT_VALUES = DIM * DIM  # rows of viscous_cell_gradients' output
