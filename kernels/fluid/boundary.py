"""Ghost-cell filling of the primitive array, one launch per grid side.

Kinds (gpucav.fluid.boundaries.KIND_CODES): 0 extrapolation (copy the first interior cell),
1 mirror (wall / symmetry / axis: reflect, u_n -> 2 v_wall - u_n), 2 periodic,
5 no-slip wall (mirror, u_n -> 2 v_wall - u_n and tangential u_t -> 2 U_t - u_t, U_t the sliding-wall
  velocity ``slide0..2``, zero unless the side is a fluid.boundaries.sliding_walls entry),
  where v_wall (``wall_v``, the +axis component, zero unless a coating moves the wall) makes the
  mirror a moving-wall (piston) condition: the face Riemann problem between the inner state and its
  mirror about v_wall has contact velocity exactly v_wall;
3 far field (non-reflecting, characteristic): with outward normal velocity u_n, density rho and
  frozen sound speed c of the first interior cell, the outgoing invariant w+ = p' + z u_n
  (p' = p - p_inf(t), z = rho c) is kept and the incoming one w- = p' - z u_n is prescribed:
      p_b = p_inf + (w+ + w-) / 2,   u_n,b = (w+ - w-) / (2 z).
  Plane condition (``geom`` = 0): w- = 0, exact for plane waves at normal incidence only; a plane
  wave at incidence theta reflects with (cos theta - 1) / (cos theta + 1).
  Radiation condition about an origin (``geom`` > 0; 1 for spherical waves: 3D and r-z, 1/2 for
  cylindrical waves: planar 2D): with u_R = u . e_R the velocity along the ray from the origin
  through the boundary face (distance R), an outgoing spherical wave p' = f(t - R/c) / R has
      p' - z u_R = V,   dV/dt = -geom (c / R) p'
  (exact for a monopole at any frequency: V = -c F / R^2 with F the time integral of f; it is the
  near-field, incompressible part of the flow), so the incoming invariant is set to
      w- = V + z (u_R - u_n),
  which passes an outgoing wave along e_R at any incidence angle and lets a steady source flow
  leave at p = p_inf.  V (``ff_memory``) is integrated by advance_far_field, once per time step.
4 inflow: prescribed primitives (alpha, rho), normal velocity speed * profile(s) into the domain,
  pressure extrapolated.
The nozzle kind (6) is filled by kernels/fluid/jet.py instead.
"""

import warp as wp


def build(real, ns) -> None:
    Arr = wp.array4d(dtype=real)
    Mat = wp.array2d(dtype=real)
    Vec = wp.array(dtype=real)
    side_cell, cell_rho_c, clock_memory_step = ns.side_cell, ns.cell_rho_c, ns.clock_memory_step
    vec3r = ns.vec3r

    @wp.func
    def face_point(dim: int, axis: int, side: int, i: int, j: int, k: int, xf: Vec, yf: Vec, zf: Vec,
                   xc: Vec, yc: Vec, zc: Vec) -> vec3r:
        """Centre of the boundary face of interior cell (i, j, k) normal to ``axis`` on ``side`` (unused axes 0)."""
        x = xc[i]
        y = real(0.0)
        z = real(0.0)
        if dim > 1:
            y = yc[j]
        if dim > 2:
            z = zc[k]
        if axis == 0:
            x = xf[i + side]
        elif axis == 1:
            y = yf[j + side]
        else:
            z = zf[k + side]
        return vec3r(x, y, z)

    @wp.func
    def face_distance(dim: int, axis: int, side: int, i: int, j: int, k: int, xf: Vec, yf: Vec, zf: Vec,
                      xc: Vec, yc: Vec, zc: Vec, ox: real, oy: real, oz: real) -> real:
        """Distance of that face centre from the origin (floored at 1e-30 m)."""
        f = face_point(dim, axis, side, i, j, k, xf, yf, zf, xc, yc, zc)
        d = f - vec3r(ox, oy, oz)
        return wp.max(wp.length(d), real(1e-30))

    @wp.func
    def face_radial_velocity(w: Arr, n: int, dim: int, axis: int, side: int, i: int, j: int, k: int,
                             xf: Vec, yf: Vec, zf: Vec, xc: Vec, yc: Vec, zc: Vec,
                             ox: real, oy: real, oz: real) -> real:
        """u . e_R of interior cell (i, j, k), e_R the unit vector from the origin to its boundary face."""
        f = face_point(dim, axis, side, i, j, k, xf, yf, zf, xc, yc, zc)
        d = f - vec3r(ox, oy, oz)
        inv = real(1.0) / wp.max(wp.length(d), real(1e-30))
        ur = real(0.0)
        for a in range(dim):
            ur = ur + w[2 * n + a, k, j, i] * d[a] * inv
        return ur

    @wp.kernel(module=ns.module, enable_backward=False)
    def fill_halo(mat: Mat, nmat: int, dim: int, axis: int, side: int, kind: int, halo: int, ncell: int,
                  hx: int, hy: int, hz: int, p_inf: real, inflow: Vec, inflow_speed: real, profile: int,
                  radius: real, xc: Vec, yc: Vec, zc: Vec, wall_v: wp.array2d(dtype=real),
                  xf: Vec, yf: Vec, zf: Vec, geom: real, ox: real, oy: real, oz: real,
                  ff_memory: wp.array2d(dtype=real), has_offset: int, p_offset: wp.array2d(dtype=real),
                  slide0: real, slide1: real, slide2: real, w: Arr):
        """Fill ``halo`` ghost layers of side ``side`` (0 low, 1 high) of ``axis`` in w (see module docstring).

        ``has_offset`` != 0 (far field only): the target pressure of face (t1, t0) is p_inf + p_offset[t1, t0]
        (a prescribed outer-flow pressure, e.g. Homann's); 0: p_inf (p_offset is not read)."""
        kk, jj, ii = wp.tid()
        i = ii + hx
        j = jj + hy
        k = kk + hz
        g = ii
        t0 = jj
        t1 = kk
        if axis == 1:
            g = jj
            t0 = ii
        elif axis == 2:
            g = kk
            t0 = ii
            t1 = jj
        # ghost index, mirror source, first interior cell, periodic source along the axis
        ghost = halo - 1 - g
        mirror = halo + g
        first = halo
        period = ghost + ncell
        sgn = real(-1.0)
        if side == 1:
            ghost = halo + ncell + g
            mirror = halo + ncell - 1 - g
            first = halo + ncell - 1
            period = ghost - ncell
            sgn = real(1.0)
        src = first
        if kind == 1 or kind == 5:
            src = mirror
        elif kind == 2:
            src = period
        gi = i
        gj = j
        gk = k
        si = i
        sj = j
        sk = k
        if axis == 0:
            gi = ghost
            si = src
        elif axis == 1:
            gj = ghost
            sj = src
        else:
            gk = ghost
            sk = src
        n = nmat
        nprim = 2 * n + dim + 1
        for v in range(nprim):
            w[v, gk, gj, gi] = w[v, sk, sj, si]
        un = 2 * n + axis
        pidx = 2 * n + dim
        if kind == 1 or kind == 5:
            w[un, gk, gj, gi] = real(2.0) * wall_v[t1, t0] - w[un, sk, sj, si]
            if kind == 5:
                slide = vec3r(slide0, slide1, slide2)
                for d in range(dim):
                    if d != axis:
                        ut = -w[2 * n + d, sk, sj, si]
                        if slide[d] != real(0.0):  # a wall at rest keeps the plain mirror (bitwise)
                            ut = real(2.0) * slide[d] + ut
                        w[2 * n + d, gk, gj, gi] = ut
        elif kind == 3:
            pt = p_inf
            if has_offset != 0:
                pt = p_inf + p_offset[t1, t0]
            p = w[pidx, sk, sj, si]
            rho, c = cell_rho_c(w, mat, nmat, dim, si, sj, sk)
            z = rho * c  # acoustic impedance
            uout = sgn * w[un, sk, sj, si]
            wout = p - pt + z * uout
            win = real(0.0)
            if geom > real(0.0):
                ur = face_radial_velocity(w, n, dim, axis, side, si, sj, sk, xf, yf, zf, xc, yc, zc, ox, oy, oz)
                win = ff_memory[t1, t0] + z * (ur - uout)
            w[pidx, gk, gj, gi] = pt + real(0.5) * (wout + win)
            w[un, gk, gj, gi] = sgn * real(0.5) * (wout - win) / z
        elif kind == 4:
            for v in range(2 * n):
                w[v, gk, gj, gi] = inflow[v]
            for d in range(dim):
                w[2 * n + d, gk, gj, gi] = real(0.0)
            s2 = real(0.0)
            if axis != 0:
                s2 = s2 + xc[i] * xc[i]
            if axis != 1 and dim > 1:
                s2 = s2 + yc[j] * yc[j]
            if axis != 2 and dim > 2:
                s2 = s2 + zc[k] * zc[k]
            shape = real(1.0)
            if profile == 1:
                shape = wp.max(real(1.0) - s2 / (radius * radius), real(0.0))
            elif profile == 2:
                if s2 > radius * radius:
                    shape = real(0.0)
            w[un, gk, gj, gi] = -sgn * inflow_speed * shape

    @wp.kernel(module=ns.module, enable_backward=False)
    def advance_far_field(mat: Mat, nmat: int, dim: int, axis: int, side: int, halo: int, ncell: int,
                          hx: int, hy: int, hz: int, p_inf: real, dt_memory: real, store_rate: int, geom: real,
                          ox: real, oy: real, oz: real, xf: Vec, yf: Vec, zf: Vec, xc: Vec, yc: Vec, zc: Vec,
                          w: Arr, has_offset: int, p_offset: wp.array2d(dtype=real), clock: wp.array(dtype=wp.float64),
                          use_clock: int, stage_c: wp.float64,
                          ff_memory: wp.array2d(dtype=real), ff_rate: wp.array2d(dtype=real)):
        """Radiation-condition memory of one far-field side, per boundary face (t1, t0):
        V += dt_memory * rate (forward Euler from the last accepted time), then, if store_rate,
        rate = -geom c p' / R from the first interior cell (p' = p - p_inf) and the face's distance R
        from the origin (see the module docstring); with ``has_offset`` p_inf + p_offset[t1, t0] for p_inf.
        ``use_clock``: dt_memory and store_rate from the device clock at stage time t + stage_c dt
        (kernels/fluid/clock.py clock_memory_step)."""
        dtm = dt_memory
        store = store_rate
        if use_clock != 0:
            dtc, stc = clock_memory_step(clock, stage_c)
            dtm = real(dtc)
            store = stc
        t1, t0 = wp.tid()
        first = halo
        if side == 1:
            first = halo + ncell - 1
        i, j, k = side_cell(axis, first, t0, t1, hx, hy, hz)
        ff_memory[t1, t0] = ff_memory[t1, t0] + dtm * ff_rate[t1, t0]
        if store != 0:
            p = w[2 * nmat + dim, k, j, i]
            rho, c = cell_rho_c(w, mat, nmat, dim, i, j, k)
            R = face_distance(dim, axis, side, i, j, k, xf, yf, zf, xc, yc, zc, ox, oy, oz)
            pt = p_inf
            if has_offset != 0:
                pt = p_inf + p_offset[t1, t0]
            ff_rate[t1, t0] = -geom * c * (p - pt) / R

    ns.fill_halo = fill_halo
    ns.advance_far_field = advance_far_field
